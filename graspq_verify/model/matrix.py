"""The exact convex formulation's data: the grasp matrix under the model (soft fingers' moment
columns, the torque scale)."""

from __future__ import annotations

import numpy as np

from ..grasp import Grasp, GraspBatch
from ..wrench import grasp_matrix_of
from .scale import arms, check_scale
from .spec import DEFAULT, Model


def wrench_matrix(batch: GraspBatch, model: Model = DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """The grasp matrix under the model: ``(n, 6, 3m + s)`` and the soft contacts' indices.

    Columns ``3i..3i+2`` map a force ``F_i`` to ``(F_i, lambda r_i x F_i)``; one more column per
    soft contact (``torsion > 0``, listed in the second result, ``(s,)``) maps its moment
    ``tau_i`` to ``(0, lambda tau_i n_i)``.  The cones are
    ``|F_i - <F_i, n_i> n_i|^2 / mu_i^2 + tau_i^2 / gamma_i^2 <= <F_i, n_i>^2``.
    """
    G = grasp_matrix_of(arms(batch, model))
    soft = np.flatnonzero(np.any(batch.contact_torsion > 0, axis=0))
    if len(soft) == 0:
        return G, soft
    extra = np.zeros((len(batch), 6, len(soft)))
    extra[:, 3:, :] = model.torque_scale * np.swapaxes(batch.normals[:, soft, :], 1, 2)
    return np.concatenate([G, extra], axis=2), soft


def grasp_wrench_matrix(g: Grasp, model: Model, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``wrench_matrix`` of one grasp ``(6, 3m + s)`` and its soft contacts ``(s,)``, the torque
    scale checked (``check_scale``); ``gamma`` is the grasp's torsion per contact.  Hard contacts
    skip the batch round trip: ``G`` of the arms ``lambda r_i``."""
    if np.any(gamma > 0):
        batch = g.as_batch()
        check_scale(batch, model)
        G, soft = wrench_matrix(batch, model)
        return G[0], soft
    lam = model.torque_scale
    if lam != 1.0:
        check_scale(g.as_batch(), model)
    return grasp_matrix_of(g.offsets if lam == 1.0 else lam * g.offsets), np.zeros(0, dtype=np.intp)
