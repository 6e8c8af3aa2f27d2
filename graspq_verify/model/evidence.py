"""Exact points of the model's set, named by their contact and angles: the evidence of brackets
and certificates.
"""

from __future__ import annotations

import numpy as np

from .frames import Frames

# --- exact points of S as evidence (bracket, certify) ---------------------------------------------
#
# A point of ``W_i`` is named by its contact ``i``, an azimuth ``a`` and an elevation ``theta``:
# ``s = (sin theta cos a, sin theta sin a, cos theta)`` on the unit sphere (hard contacts:
# ``theta = pi / 2``, the friction circle, and the elevation is not stored).  An L1 evidence point
# is one such atom; a Linf point is the sum of the atoms of one group (distinct contacts), a point
# of ``S_inf`` since each atom lies in ``conv({0} ∪ W_i)``.


def unit_of(angle: np.ndarray, elevation: np.ndarray | None) -> np.ndarray:
    """``s`` ``(k, 3)`` of azimuths and elevations (``None``: the circle, ``s_3 = 0``)."""
    if elevation is None:
        return np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=1)
    sin_e = np.sin(elevation)
    return np.stack([sin_e * np.cos(angle), sin_e * np.sin(angle), np.cos(elevation)], axis=1)


def atom_points(
    frames: Frames, contact: np.ndarray, angle: np.ndarray, elevation: np.ndarray | None
) -> np.ndarray:
    """Wrenches ``(k, 6)`` of the atoms ``(contact, angle, elevation)`` of one grasp's ``frames``
    (hard contacts: ``w_i(n_i + mu (cos a t1_i + sin a t2_i))``, the paper's circle points)."""
    return frames.ball_points(contact, unit_of(angle, elevation))


def evidence_points(
    frames: Frames,
    contact: np.ndarray,
    angle: np.ndarray,
    elevation: np.ndarray | None,
    group: np.ndarray | None,
) -> np.ndarray:
    """The evidence points: the atoms themselves (``group`` None), or the sums of each group's
    atoms (Linf).  Raises ``ValueError`` if a group repeats a contact (not a point of ``S_inf``)
    or groups are given for L1."""
    atoms = atom_points(frames, contact, angle, elevation)
    if group is None:
        return atoms
    if frames.metric != "Linf":
        raise ValueError("grouped evidence points are Linf points")
    group = np.asarray(group)
    if group.shape != contact.shape or group.size == 0 or np.any(group < 0):
        raise ValueError("one non-negative group index per atom is needed")
    if np.any(group != np.round(group)):
        raise ValueError("one non-negative group index per atom is needed")
    group = group.astype(np.int64)
    pairs = group * (int(contact.max()) + 1) + contact
    if len(np.unique(pairs)) != len(pairs):
        raise ValueError("a Linf evidence point sums one atom per contact at most")
    n_groups = int(group.max()) + 1
    if n_groups > len(group):
        raise ValueError("group indices must number the points 0, 1, ... (one atom at least each)")
    points = np.zeros((n_groups, 6))
    np.add.at(points, group, atoms)
    used = np.zeros(n_groups, dtype=bool)
    used[group] = True
    return points[used]


def support_atoms(
    frames: Frames, normals: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per direction ``(k, 6)`` of one grasp: the model's signed support value ``(k,)``, each
    contact's ``h_i`` ``(k, m)`` and the azimuth and elevation of its support point ``(k, m)``
    (elevation ``pi / 2`` for hard contacts)."""
    k = len(normals)
    rep = frames.repeat(k)
    h, _ = rep.support(normals)
    y0, yt, y3 = rep.coordinates(normals)
    per = rep.contact_support(normals)
    angle = np.arctan2(yt[..., 1], yt[..., 0])
    if y3 is None:
        elevation = np.full(angle.shape, np.pi / 2)
    else:
        tangential = rep.mu * np.sqrt(yt[..., 0] * yt[..., 0] + yt[..., 1] * yt[..., 1])
        elevation = np.where(rep.torsion > 0, np.arctan2(tangential, rep.torsion * y3), np.pi / 2)
    return h, per, angle, elevation
