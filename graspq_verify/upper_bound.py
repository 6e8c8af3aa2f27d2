"""The paper's Algorithm 2: an upper bound ``q^+ = min h_S(u) >= q`` by subgradient restarts on
the sphere, for a grasp or a batch, under every contact model."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import validate
from .grasp import AnyGrasp, as_batch
from .model import (
    Model,
    check_scale,
    frames_of,
    model_from,
)
from .wrench import row_norms


@dataclass(frozen=True)
class UpperBoundResult:
    """Algorithm 2: ``q_upper >= q`` with the unit direction ``witness`` attaining it.

    What ``upper_bound`` returns, one entry per grasp.

    Attributes
    ----------
    q_upper : numpy.ndarray of shape (n,)
        The least support value found, ``>= q`` (wrench units).
    Q_upper : numpy.ndarray of shape (n,)
        ``Q_upper = max(0, q_upper)``, ``>= Q``.
    witness : numpy.ndarray of shape (n, 6)
        The unit direction ``u`` with ``h(u) = q_upper``.

    See Also
    --------
    upper_bound

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> res = gv.upper_bound(gv.Grasp(c, -c, mu=0.5), seed=0)
    >>> res.q_upper.round(4).tolist(), res.witness.shape
    ([0.2876], (1, 6))
    """

    q_upper: np.ndarray
    Q_upper: np.ndarray
    witness: np.ndarray


def upper_bound(
    g: AnyGrasp,
    restarts: int = 5,
    iters: int = 1000,
    seed: int = 0,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    *,
    model: Model | None = None,
) -> UpperBoundResult:
    """Algorithm 2: ``q^+ = min h_S(u) >= q`` over ``M = restarts`` subgradient runs on ``S^5``.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The grasps (contacts and centre of mass in one length unit; inward normals).
    restarts : int, default 5
        ``M``: runs per grasp, each from its own random start.
    iters : int, default 1000
        ``N``: subgradient steps per run.
    seed : int, default 0
        Seed of ``numpy.random.default_rng`` for the starting directions (``>= 0``).
    metric : {"L1", "Linf"}, default "L1"
        The metric (a ``Model`` is accepted too).
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it.
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).

    Returns
    -------
    UpperBoundResult
        ``q_upper``, ``Q_upper`` and the unit ``witness`` per grasp (arrays also for one grasp).

    Raises
    ------
    InvalidArgumentError
        ``restarts`` or ``iters`` not an integer ``>= 1``; ``seed`` not an integer ``>= 0``; a
        bad ``metric``, ``torque_scale`` or ``model``; a torque scale that makes the wrench
        scale overflow.
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.

    See Also
    --------
    reject_unstable : Algorithm 1, a witness of ``q < 0``.
    exact_bracket : ``q`` bracketed from both sides.

    Notes
    -----
    Algorithm 2 of [1]_.  Each run starts at a uniform random ``u`` on ``S^5``
    (``numpy.random.default_rng(seed)``) and takes ``N = iters`` steps
    ``u <- (u - s / (4 sqrt(i) |s|)) / |.|``.  The restarts of all grasps run side by side.
    ``Q^+ = max(0, q^+)``.

    ``h`` is the model's signed support value (``Frames.support``: ``h_S`` for ``"L1"``; for
    ``"Linf"`` ``h_inf``, or ``max_i h_i`` where every ``h_i < 0``) and ``s`` its support point;
    the signed ``q`` is the minimum of ``h`` on the sphere, so every ``u`` tried bounds it
    (the bound holds whether or not the runs converge).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> up = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])  # all from above
    >>> batch = gv.GraspBatch([c, up], [-c, -up], 0.5)
    >>> res = gv.upper_bound(batch, seed=0)
    >>> res.q_upper.round(4).tolist(), res.Q_upper.round(4).tolist()
    ([0.2876, -0.6892], [0.2876, 0.0])
    >>> bool(np.allclose(gv.support_function(batch, res.witness), res.q_upper))
    True
    >>> bool(gv.quality_lower(batch[0], 8) <= res.Q_upper[0])  # Q_8^- <= Q <= Q^+
    True
    """
    restarts, iters = validate.integer("restarts", restarts), validate.integer("iters", iters)
    seed = validate.integer("seed", seed, least=0)
    model = model_from(model, metric, torque_scale)
    batch = as_batch(g)
    check_scale(batch, model)
    n, restarts, iters = len(batch), int(restarts), int(iters)
    rng = np.random.default_rng(seed)
    u = rng.standard_normal((n, restarts, 6))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    frames = frames_of(batch, model).repeat(restarts)
    u = u.reshape(n * restarts, 6)
    best: np.ndarray = np.full(n * restarts, np.inf)
    best_u = u.copy()
    for i in range(1, iters + 1):
        h, s = frames.support(u, centre=True)
        better = h < best
        best[better] = h[better]
        best_u[better] = u[better]
        norm = row_norms(s)[:, None]
        u = u - s / (4.0 * np.sqrt(i) * np.where(norm > 0, norm, 1.0))
        u /= row_norms(u)[:, None]
    best, best_u = best.reshape(n, restarts), best_u.reshape(n, restarts, 6)
    j = np.argmin(best, axis=1)
    rows = np.arange(n)
    q_upper = best[rows, j]
    return UpperBoundResult(q_upper, np.maximum(q_upper, 0.0), best_u[rows, j])
