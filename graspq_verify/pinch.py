"""Antipodal pinches: two hard contacts whose line lies inside both friction cones, where ``S``
is flat through the origin and ``q = 0`` in closed form."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .grasp import GraspBatch
from .model import (
    Model,
    arms,
    check_scale,
    frames_of,
    model_from,
)
from .tolerances import tol
from .wrench import row_norms


@dataclass(frozen=True)
class Pinch:
    """Pinches in closed form, per grasp of a batch.

    ``pinched``: two hard contacts pinch (see ``pinch_pairs``), so ``0 in S`` and ``q >= 0``.
    ``direction``: for a pinched grasp, the unit ``u = +-(a_i x d, d)`` (``d`` along the pinch
    line, ``a_i = lambda (c_i - z)`` the moment arm under the torque scale), the only candidate
    supporting direction at the origin: it has ``v_i = v_j = 0``.  ``h`` is the model's (signed)
    support value at ``u`` (``h_S(u)`` for L1): ``h <= 0`` (to round-off) means the origin is on
    the boundary of ``S`` (of ``S_inf`` too) — ``q = 0`` exactly and ``Q_l^- = 0`` for every
    ``l`` — while ``h > 0`` for both signs means the pinch sits inside a force-closure grasp; in
    any case ``0 <= q <= h``.  ``forces`` are the pinch forces ``(m, 3)`` per grasp, scaled to
    ``sum <F_i, n_i> = 1`` (so also ``<F_i, n_i> <= 1`` each), with ``G F = 0`` under every torque
    scale.  ``nan`` where not pinched.
    """

    pinched: np.ndarray
    direction: np.ndarray
    h: np.ndarray
    forces: np.ndarray


def pinch_pairs(batch: GraspBatch) -> np.ndarray:
    """For each grasp, whether two of its hard contacts pinch: the joining line lies in both cones.

    Then ``f = +-(c_j - c_i)`` (squeezing or spreading) is in ``K_i``, ``-f`` in ``K_j``, and
    their wrenches cancel (the torques ``lambda ((c_i - z) x f + (c_j - z) x (-f)) = lambda
    (c_i - c_j) x f`` vanish for every torque scale ``lambda``), so the origin is in ``S`` and
    ``q >= 0``: no witness can exist.  The cone test keeps a ``1e-12`` margin and uses each
    contact's own ``mu_i``.  Only pairs of hard contacts (torsion 0) count: a pinch's use is
    ``q = 0`` exactly (``pinch_support``), and with a soft finger in the pair the origin is
    interior (a supporting ``u`` would need ``v_i = v_j = 0`` and ``<n_i, b> = 0``, so ``u = 0``).
    """
    return pinch_support(batch, directions=False).pinched


def pinch_support(
    batch: GraspBatch,
    directions: bool = True,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    *,
    model: Model | None = None,
) -> Pinch:
    """Closed-form pinch test and, for pinched grasps, the supporting direction at the origin.

    Which pairs pinch does not depend on the model; the direction ``u`` uses the model's moment
    arms and ``h`` its support value (``metric``, ``torque_scale``: ``model.model_of``).
    """
    model = model_from(model, metric, torque_scale)
    check_scale(batch, model)
    c, n = batch.contacts, batch.normals
    size = len(batch)
    found = np.zeros(size, dtype=bool)
    direction = np.full((size, 6), np.nan)
    forces = np.full((size, batch.m, 3), np.nan)
    best = np.full(size, np.inf)
    cos_cone = 1.0 / np.sqrt(1.0 + batch.contact_mu**2)  # (n, m)
    hard = batch.contact_torsion == 0.0
    frames = frames_of(batch, model) if directions else None
    arm = arms(batch, model) if directions else None
    for i in range(batch.m):
        for j in range(i + 1, batch.m):
            d = c[:, j] - c[:, i]
            length = np.sqrt(np.einsum("ij,ij->i", d, d))
            d = d / np.where(length > 0, length, 1.0)[:, None]
            along_i, along_j = np.einsum("ij,ij->i", d, n[:, i]), np.einsum("ij,ij->i", d, n[:, j])
            cos_i, cos_j = cos_cone[:, i] + tol.pinch_cone, cos_cone[:, j] + tol.pinch_cone
            squeeze = (along_i >= cos_i) & (-along_j >= cos_j)  # f = +d at c_i
            spread = (-along_i >= cos_i) & (along_j >= cos_j)  # f = -d at c_i
            here = (squeeze | spread) & (length > 0) & hard[:, i] & hard[:, j]
            found |= here
            if not directions or not np.any(here):
                continue
            assert frames is not None and arm is not None  # computed above when ``directions``
            u = np.concatenate([np.cross(arm[:, i], d), d], axis=1)
            u /= row_norms(u)[:, None]
            push = np.where(squeeze, 1.0, -1.0)[:, None] * d  # the force at c_i
            pair = np.zeros((size, batch.m, 3))
            pair[:, i], pair[:, j] = push, -push
            # positive on the pinching rows (both cosines above the cones'); the others' 0/0
            # never leaves the division (only ``here`` rows are kept)
            with np.errstate(invalid="ignore", divide="ignore"):
                pair /= (
                    np.einsum("ij,ij->i", push, n[:, i]) - np.einsum("ij,ij->i", push, n[:, j])
                )[:, None, None]
            for sign in (1.0, -1.0):
                h, _ = frames.support(sign * u, centre=False)
                better = here & (h < best)
                best[better] = h[better]
                direction[better] = sign * u[better]
                forces[better] = pair[better]
    return Pinch(found, direction, np.where(found, best, np.nan), forces)
