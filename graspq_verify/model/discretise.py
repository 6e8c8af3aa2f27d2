"""The contacts' wrench sets sampled for Qhull: the paper's ``l``-gons and the soft fingers' rings.

Discretisations for Qhull (``unit_points``): a hard contact keeps the paper's ``l``-gon on its
circle (inradius ``cos(pi / l)``); a soft finger's ball is sampled on ``2 ceil(l / 4) - 1``
latitude rings of ``l`` points and the two poles, the equator being the ``l``-gon, with the
inradius of their hull in closed form (``unit_inradius``).  Scaling the points by
``1 / inradius`` gives a set whose hull contains the ball: the circumscribed discretisation.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from ..cones import check_edges, friction_edges, rotation_of_unit
from ..errors import InvalidGraspError
from ..grasp import GraspBatch
from .scale import arms
from .spec import Model


def latitude_rings(edges: int) -> int:
    """Number of latitude steps of a soft finger's sampled ball: ``K = 2 ceil(l / 4)``.

    ``K`` is even, so the equator (the friction circle: no moment) is one of the rings, and the
    latitude step ``pi / K`` is about the azimuth step ``2 pi / l``.
    """
    return 2 * math.ceil(edges / 4)


@cache
def unit_points(edges: int, soft: bool) -> np.ndarray:
    """Points ``s`` of the unit ball's boundary sampled for ``l = edges`` (read-only ``(N, 3)``).

    Hard: the paper's ``(cos 2 pi j / l, sin 2 pi j / l, 0)``, ``j = 1..l``.  Soft: rings at
    polar angles ``theta_k = k pi / K`` (``K = latitude_rings(l)``, ``k = 1..K-1``) of ``l``
    points at the same azimuths, then the two poles ``(0, 0, +-1)``; the equator ring is the
    ``l``-gon.
    """
    edges = check_edges(edges, most=None)
    phi = 2.0 * np.pi * np.arange(1, edges + 1) / edges
    if not soft:
        pts = np.stack([np.cos(phi), np.sin(phi), np.zeros(edges)], axis=1)
    else:
        k = latitude_rings(edges)
        theta = np.pi * np.arange(1, k) / k
        ring = [
            np.stack(
                [np.sin(t) * np.cos(phi), np.sin(t) * np.sin(phi), np.full(edges, np.cos(t))], 1
            )
            for t in theta
        ]
        pts = np.concatenate(ring + [np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])])
    pts.setflags(write=False)
    return pts


@cache
def unit_inradius(edges: int, soft: bool) -> float:
    """Inradius of ``conv(unit_points(l, soft))`` about the origin (closed form).

    Hard: ``cos(pi / l)``.  Soft: every facet of the rings' hull is the trapezoid (or, at a pole,
    the triangle) spanned by two adjacent rings ``theta_1 < theta_2`` over two adjacent azimuths;
    by the symmetry about the mid-azimuth its plane is at distance
    ``c sin(theta_2 - theta_1) / sqrt(c^2 (sin theta_1 - sin theta_2)^2 + (cos theta_1 - cos
    theta_2)^2)`` with ``c = cos(pi / l)``; the inradius is the least of these.  It is also the
    Hausdorff distance's complement: ``B(0, rho) ⊆ conv ⊆ B(0, 1)``.
    """
    edges = check_edges(edges, most=None)
    c = math.cos(math.pi / edges)
    if not soft:
        return c
    k = latitude_rings(edges)
    theta = [math.pi * j / k for j in range(k + 1)]
    dist = []
    for t1, t2 in zip(theta[:-1], theta[1:]):
        s1, s2, c1, c2 = math.sin(t1), math.sin(t2), math.cos(t1), math.cos(t2)
        dist.append(c * math.sin(t2 - t1) / math.hypot(c * (s1 - s2), c1 - c2))
    return min(dist)


def split_by_kind(batch: GraspBatch) -> np.ndarray:
    """Boolean mask of the grasps with a soft finger (their contacts are all sampled as balls)."""
    return np.asarray(np.any(batch.contact_torsion > 0, axis=1))


def kind_parts(batch: GraspBatch) -> list[np.ndarray]:
    """The batch's grasps split by kind (``split_by_kind``): the indices of each kind present,
    hard first.  The kinds are sampled apart (their point counts differ)."""
    soft = split_by_kind(batch)
    return [idx for idx in (np.flatnonzero(~soft), np.flatnonzero(soft)) if len(idx)]


def contact_points(
    batch: GraspBatch, model: Model, edges: int, circumscribed: bool = False
) -> np.ndarray:
    """The discretised ``W_i`` of every contact as wrench points, ``(n, m, N, 6)``.

    Grasps without torsion: the paper's edges ``f_ij`` (``cones.friction_edges``; the
    circumscribed polygon has radius ``mu / cos(pi / l)``) and their wrenches; the arrays are
    today's exactly.  A batch with torsion must be all-soft or all-hard (``split_by_kind``): then
    every contact is sampled with ``unit_points(l, soft=True)`` (a hard contact's samples fall in
    its disc, its equator being the ``l``-gon), scaled by ``1 / unit_inradius`` when
    circumscribed.
    """
    arm = arms(batch, model)
    soft = split_by_kind(batch)
    if not np.any(soft):
        f = friction_edges(batch.normals, batch.mu, edges, circumscribed)  # (n, m, l, 3)
        torques = np.cross(arm[..., None, :], f)
        return np.concatenate([f, torques], axis=-1)
    if not np.all(soft):
        raise InvalidGraspError(
            "torsion",
            "grasps with and without torsion have different point counts; pass each kind "
            "separately (model.split_by_kind)",
        )
    s = unit_points(edges, True)
    if circumscribed:
        s = s / unit_inradius(edges, True)
    rot = rotation_of_unit(batch.normals)  # (n, m, 3, 3)
    t1, t2, nz = rot[..., :, 0], rot[..., :, 1], rot[..., :, 2]
    mu = batch.contact_mu[..., None, None]
    f = nz[..., None, :] + mu * (
        s[:, 0, None] * t1[..., None, :] + s[:, 1, None] * t2[..., None, :]
    )
    torques = np.cross(arm[..., None, :], f)
    moment = (batch.contact_torsion[..., None] * s[:, 2]) * model.torque_scale  # (n, m, N)
    torques = torques + moment[..., None] * batch.normals[..., None, :]
    return np.concatenate([f, torques], axis=-1)


def soft_pairs(batch: GraspBatch) -> np.ndarray:
    """Mask of the grasps of two contacts, both soft fingers: their discretised sets are two
    affine images of the sampled ball (``contact_maps``), which ``pair_facets`` solves."""
    two = batch.contacts.shape[1] == 2
    return np.asarray(two & np.all(batch.contact_torsion > 0, axis=1))


def pair_maps(batch: GraspBatch, model: Model) -> tuple[np.ndarray, np.ndarray] | None:
    """``(e_i, M_i)`` ``(2, 6)``, ``(2, 6, 3)`` of a one-grasp batch of two soft fingers under a
    metric whose polytope points are single contact points (L1): the bracket's inner polytope is
    then ``conv(e_1 + M_1 U_1 ∪ e_2 + M_2 U_2)`` (``pair_facets.union_facets``).  None
    otherwise."""
    if model.rule.grouped or not bool(soft_pairs(batch)[0]):
        return None
    maps = contact_maps(batch, model, 3)
    assert maps is not None  # both contacts are soft
    return maps[0][0], maps[1][0]


def contact_maps(
    batch: GraspBatch, model: Model, edges: int, circumscribed: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The soft fingers' discretised ``W_i`` as affine images of one point set: ``(e, M, s)``.

    ``contact_points(batch, model, edges, circumscribed)[k, i] = e[k, i] + s @ M[k, i].T`` (to
    round-off), with ``e_i = (n_i, lambda r_i x n_i)`` ``(n, m, 6)``, ``M_i = [mu_i T1_i, mu_i
    T2_i, gamma_i T3_i]`` ``(n, m, 6, 3)`` (the package docstring's frame) and ``s`` the unit
    points ``(N, 3)`` (scaled by ``1 / unit_inradius`` when circumscribed).  None for a batch
    with a hard contact (its samples are an ``l``-gon, not the ball's): the closed form of two
    contacts (``pair_facets``) needs every contact soft.
    """
    if not np.all(batch.contact_torsion > 0):
        return None
    arm = arms(batch, model)
    s = unit_points(edges, True)
    if circumscribed:
        s = s / unit_inradius(edges, True)
    rot = rotation_of_unit(batch.normals)  # (n, m, 3, 3)
    t1, t2, nz = rot[..., :, 0], rot[..., :, 1], rot[..., :, 2]
    mu = batch.contact_mu[..., None]
    e = np.concatenate([nz, np.cross(arm, nz)], axis=-1)
    c1 = np.concatenate([mu * t1, np.cross(arm, mu * t1)], axis=-1)
    c2 = np.concatenate([mu * t2, np.cross(arm, mu * t2)], axis=-1)
    moment = (batch.contact_torsion * model.torque_scale)[..., None] * batch.normals
    c3 = np.concatenate([np.zeros_like(nz), moment], axis=-1)
    return e, np.stack([c1, c2, c3], axis=-1), s


def stated_edges(
    batch: GraspBatch, model: Model, edges: tuple[int, ...], most: dict[str, int]
) -> tuple[int, ...]:
    """The edge counts whose ``Q_l^-`` is stated for a one-grasp ``batch``: all of them for hard
    contacts under L1 (the paper's ``m l`` points), else those whose Qhull input has at most
    ``most[metric]`` points (``MetricRule.polytope_size``)."""
    soft = bool(batch.has_torsion)
    if model.metric == "L1" and not soft:
        return edges
    m = batch.contacts.shape[1]
    return tuple(
        l
        for l in edges
        if model.rule.polytope_size(m, len(unit_points(l, soft))) <= most[model.metric]
    )
