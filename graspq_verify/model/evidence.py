"""Exact points of the model's set, named by their contact and angles: the evidence of brackets
and certificates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..tolerances import tol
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
    atoms = frames.rule.place(atom_points(frames, contact, angle, elevation), contact)
    if group is None:
        return atoms
    if not frames.rule.grouped:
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


@dataclass
class Atoms:
    """An inner polytope's evidence: atoms ``(contact, angle, elevation)`` and, for Linf, the
    group (point) of each atom (``evidence_points``).  ``elevation`` is None without soft fingers,
    ``group`` None unless the metric's points are groups (``MetricRule.grouped``)."""

    contact: np.ndarray
    angle: np.ndarray
    elevation: np.ndarray | None
    group: np.ndarray | None

    def prefix(self, points: int) -> Atoms:
        """The atoms of the first ``points`` evidence points."""
        if self.group is None:
            cut = points
        else:
            cut = int(np.searchsorted(self.group, points))  # groups are numbered in order
        return Atoms(
            self.contact[:cut],
            self.angle[:cut],
            None if self.elevation is None else self.elevation[:cut],
            None if self.group is None else self.group[:cut],
        )

    def extend(self, other: Atoms) -> Atoms:
        group = None
        if self.group is not None and other.group is not None:
            group = np.concatenate([self.group, other.group + int(self.group.max()) + 1])
        return Atoms(
            np.concatenate([self.contact, other.contact]),
            np.concatenate([self.angle, other.angle]),
            _joined(self.elevation, other.elevation),
            group,
        )

    def points(self, frames: Frames) -> np.ndarray:
        """The evidence points these atoms name (``evidence_points``)."""
        return evidence_points(frames, self.contact, self.angle, self.elevation, self.group)

    def select(self, fresh: np.ndarray) -> Atoms:
        """The atoms of the evidence points kept (``fresh``, one flag per point)."""
        if self.group is None:
            keep = fresh
            group = None
        else:
            keep = fresh[self.group]
            group = (np.cumsum(fresh) - 1)[self.group[keep]]
        return Atoms(
            self.contact[keep],
            self.angle[keep],
            None if self.elevation is None else self.elevation[keep],
            group,
        )


def _joined(a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray | None:
    return None if a is None or b is None else np.concatenate([a, b])


def first_atoms(frames: Frames, contact: np.ndarray, angle: np.ndarray) -> Atoms:
    """The first inner polytope's atoms: the given circle points of every contact, the two pure
    moments (poles of the ball) of each soft finger and, when the metric's points are groups
    (Linf), the support points at ``+-e_k``: the set's extent along every axis (the atoms alone
    span only the L1 set, up to ``m`` times smaller: 20-round stalls were seen)."""
    elevation = None
    if frames.twist is not None:
        elevation = np.full(len(contact), np.pi / 2)
        soft = np.flatnonzero(frames.torsion[0] > 0)
        contact = np.concatenate([contact, np.repeat(soft, 2)])
        angle = np.concatenate([angle, np.zeros(2 * len(soft))])
        elevation = np.concatenate([elevation, np.tile([0.0, np.pi], len(soft))])
    atoms = Atoms(contact, angle, elevation, None)
    if frames.rule.grouped:
        atoms.group = np.arange(len(contact))
        axes = np.concatenate([np.eye(6), -np.eye(6)])
        _, _, extent = support_cuts(frames, axes, np.full(12, -np.inf))
        atoms = atoms.extend(extent)
    return atoms


def wide_faces(frames: Frames) -> bool:
    """Whether the set's body has wide flat or symmetric faces near the origin (soft fingers,
    grouped metrics such as Linf): a cutting-plane round then cuts several facets at once."""
    return frames.twist is not None or frames.rule.grouped


def support_cuts(
    frames: Frames, normals: np.ndarray, radii: np.ndarray
) -> tuple[np.ndarray, np.ndarray, Atoms]:
    """The support value at each unit normal (upper bounds on ``q``) and the support points that
    cut their facet, with their atoms: L1, each contact's support point; Linf, the sum over the
    contacts with ``h_i > 0`` (the support point of ``S_inf``)."""
    h, per, angle, elevation = support_atoms(frames, normals)
    k, m = per.shape
    contact = np.broadcast_to(np.arange(m), (k, m))
    soft = frames.twist is not None
    if not frames.rule.grouped:
        atoms = Atoms(contact.ravel(), angle.ravel(), elevation.ravel() if soft else None, None)
        new = evidence_points(frames, atoms.contact, atoms.angle, atoms.elevation, None)
        cuts = (
            np.einsum("fmj,fj->fm", new.reshape(k, m, 6), normals) > radii[:, None] + tol.cut_margin
        )
        cuts = cuts.ravel()
        atoms = Atoms(
            atoms.contact[cuts],
            atoms.angle[cuts],
            None if atoms.elevation is None else atoms.elevation[cuts],
            None,
        )
        return h, new[cuts], atoms
    on = per > 0
    group = np.broadcast_to(np.arange(k)[:, None], (k, m))[on]
    atoms = Atoms(contact[on], angle[on], elevation[on] if soft else None, group)
    if len(group) == 0:
        return h, np.zeros((0, 6)), atoms
    # a direction where no h_i > 0 has no atoms (its support point would be the origin): the
    # groups of the others are numbered densely
    present = np.unique(group)
    dense = np.searchsorted(present, group)
    new = evidence_points(frames, atoms.contact, atoms.angle, atoms.elevation, dense)
    cuts = np.einsum("fj,fj->f", new, normals[present]) > radii[present] + tol.cut_margin
    keep = cuts[dense]
    renumber = np.cumsum(cuts) - 1
    atoms = Atoms(
        atoms.contact[keep],
        atoms.angle[keep],
        None if atoms.elevation is None else atoms.elevation[keep],
        renumber[dense[keep]],
    )
    return h, new[cuts], atoms


def evidence_matches(
    frames: Frames, elevation: np.ndarray | None, group: np.ndarray | None
) -> bool:
    """Whether stored atoms have the fields the model's points need: elevations exactly with
    soft fingers, groups exactly with a grouped metric (Linf)."""
    return (elevation is not None) == (frames.twist is not None) and (group is not None) == (
        frames.rule.grouped
    )
