"""One grasp under one model, as every program sees it: the wrench matrix and the cones' data."""

from __future__ import annotations

from collections.abc import Hashable

import numpy as np

from .. import model as contact_model
from ..grasp import Grasp
from ..model import Model


class GraspSetup:
    """One grasp under one model: the wrench matrix and each contact's cone data.

    ``G`` ``(6, 3m + s)`` is ``model.wrench_matrix`` (a soft contact's column per unit moment
    ``tau``), ``soft`` the soft contacts' indices ``(s,)``; ``mu``, ``gamma`` are per contact.

    Parameters
    ----------
    g : Grasp
        The grasp.
    model : Model
        The metric and torque scale.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
    ...              mu=0.5, torsion=0.1)  # two soft fingers
    >>> setup = socp.GraspSetup(g, gv.Model("L1", 1.0))
    >>> setup.G.shape, setup.soft.tolist(), setup.n_x  # 3 m force columns, one per moment
    ((6, 8), [0, 1], 8)
    """

    def __init__(self, g: Grasp, model: Model) -> None:
        self.g, self.model, self.m = g, model, g.m
        # per contact (a grasp stores a number as a float: np.full is cheaper than the broadcast)
        mu, torsion = g.mu, g.torsion
        self.mu = np.full(g.m, mu) if isinstance(mu, float) else np.asarray(mu, dtype=float)
        self.gamma = (
            np.full(g.m, torsion) if isinstance(torsion, float) else np.asarray(torsion, float)
        )
        self.G, self.soft = contact_model.grasp_wrench_matrix(g, model, self.gamma)
        self.n_x = 3 * g.m + len(self.soft)  # forces, then one moment per soft contact

    @property
    def metric(self) -> contact_model.Metric:
        return self.model.metric

    @property
    def rule(self) -> contact_model.MetricRule:
        return self.model.rule

    @property
    def structure(self) -> tuple[Hashable, ...]:
        """What fixes the fast path's conic structure besides the program: m and the soft set."""
        return (self.m, tuple(int(i) for i in self.soft))

    def moment_factor(self) -> np.ndarray:
        """``tau_j / sigma_j = gamma_j / mu_j`` for the soft contacts (the fast path's scaling)."""
        return self.gamma[self.soft] / self.mu[self.soft]

    def scaled_G(self) -> np.ndarray:
        """``G`` in the fast path's variables ``(F, sigma)``: moment columns times ``gamma/mu``."""
        G = self.G.copy()
        G[:, 3 * self.m :] *= self.moment_factor()
        return G

    def moments(self, tau: np.ndarray) -> np.ndarray:
        """The moments ``(m,)`` of every contact from the soft ones' ``tau`` ``(s,)``."""
        out = np.zeros(self.m)
        out[self.soft] = tau
        return out
