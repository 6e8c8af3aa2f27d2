"""The contact models and metrics of ``model/`` (issue 14), checked against independent formulas.

Each claim is derived in ``docs/theory.md``, "Contact models and metrics (issue 14)"; every test
states the inequality it checks and its tolerance.  The references here share no code with the
package beyond building grasps: the support function is Lemma 3.5's basis-free form extended to
soft fingers, the discretised sets come from ``model.contact_points`` (that is what is claimed
about), their inscribed radii from scipy's Qhull directly.

For the two bounds (the discretisation error, item 3, and the Lipschitz constant, item 4) the file
also holds the *sharp* per-contact constants derived in the theory section (``_sharp_error``,
``_sharp_lipschitz``: attained for hard contacts, sound and tighter than today's for soft
fingers), checks that they are sound, that they are attained, and that the constants ``model/``
uses are attained only in a degenerate limit.  ``model/`` keeps the paper's form of both
constants (``r`` becomes ``lambda r``, soft fingers add ``gamma lambda``), so that the paper's
model keeps the paper's numbers; ``test_model_*_is_never_below_the_sharp_one`` checks that they
are never below the sharp ones (which would make them false) and states how loose they are.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from graspq_verify import Grasp
from graspq_verify.model import (
    Model,
    contact_points,
    error_bounds,
    frames_of,
    latitude_rings,
    lipschitz_constants,
    minkowski_points,
    unit_inradius,
    unit_points,
    wrench_scale,
)

from .strategies import directions, examples, points_in_ball, unit_vectors

#: Relative round-off allowed between two closed forms of the same support value, relative to the
#: wrench scale (every term is at most that large): about 5000 ulps.
REL = 1e-12
#: Qhull's facet offsets (joggled input, option ``QJ``) are accurate to about this.
HULL_ATOL = 1e-9


# --- independent references ----------------------------------------------------------------------


def _support_per_contact(g: Grasp, lam: float, u: np.ndarray) -> np.ndarray:
    """``h_i(u) = <n_i, v> + sqrt(mu_i^2 |n_i x v|^2 + gamma_i^2 lam^2 <n_i, b>^2)``,
    ``v = a + lam b x r_i``, for directions ``u`` ``(k, 6)``: ``(k, m)``."""
    a, b = u[:, None, :3], u[:, None, 3:]
    n = g.normals[None]
    v = a + lam * np.cross(b, g.offsets[None])
    vn = np.sum(n * v, axis=-1)
    vt = np.linalg.norm(np.cross(n, v), axis=-1)
    bn = np.sum(n * b, axis=-1)
    return vn + np.hypot(g.contact_mu * vt, g.contact_torsion * lam * bn)


def _aggregate(per_contact: np.ndarray, metric: str) -> np.ndarray:
    """L1: ``max_i h_i``.  Linf (signed): ``sum_i max(0, h_i)`` where some ``h_i > 0``, else
    ``max_i h_i``."""
    top = per_contact.max(axis=-1)
    if metric == "L1":
        return top
    return np.where(top > 0, np.maximum(per_contact, 0.0).sum(axis=-1), top)


def _model_support(g: Grasp, model: Model, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Frames.support`` of one grasp at directions ``u`` ``(k, 6)``."""
    return frames_of(g.as_batch(), model).repeat(len(u)).support(u)


def _scale(g: Grasp, model: Model) -> float:
    return float(wrench_scale(g.as_batch(), model)[0])


def _points_support(points: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``max_j <p_ij, u>`` per contact: points ``(m, N, 6)``, ``u`` ``(k, 6)`` -> ``(k, m)``."""
    return np.einsum("mjd,kd->kmj", points, u).max(axis=-1)


def _inscribed(points: np.ndarray) -> float:
    """Inscribed radius about the origin of ``conv(points)``: ``max(0, min_facets -offset)``."""
    hull = ConvexHull(points, qhull_options="QJ")
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def _distance(g: Grasp, h: Grasp) -> float:
    """The paper's ``d(g, g') = sum_i |r_i - r'_i| + sum_i |n_i - n'_i|``."""
    return float(
        np.linalg.norm(g.offsets - h.offsets, axis=1).sum()
        + np.linalg.norm(g.normals - h.normals, axis=1).sum()
    )


def _sigma(mu, gamma, lam, r):
    """``sigma_max([[mu, mu lam r], [0, gamma lam]])``: the largest ``|M_i^T u|`` over unit ``u``
    and every orientation of ``r_i`` (docs/theory.md, 14.3).  ``mu sqrt(1 + lam^2 r^2)`` when
    ``gamma = 0``."""
    gl, mlr = gamma * lam, mu * lam * r
    return 0.5 * (np.hypot(mu + gl, mlr) + np.hypot(mu - gl, mlr))


def _sharp_error(g: Grasp, model: Model, edges: int) -> float:
    """The sharp discretisation bound (docs/theory.md, 14.3): per contact the least of
    ``(1 - rho_i) sigma_i``, ``(1 - cos(D/2)) sigma_i + cos(D/2) (1 - c) mu_i R_i`` and
    ``(1 - c) mu_i R_i + gamma_i lam``, with ``c = cos(pi / l)``, ``R_i = sqrt(1 + lam^2 r_i^2)``,
    ``D = pi / K`` and ``rho_i = c`` for a hard contact, the rings' inradius for a soft one (all
    three are ``(1 - c) mu_i R_i`` for a hard contact); max (L1) or sum (Linf) over the contacts."""
    lam = model.torque_scale
    mu, gamma = g.contact_mu, g.contact_torsion
    r = np.linalg.norm(g.offsets, axis=1)
    c = math.cos(math.pi / edges)
    half = math.pi / (2 * latitude_rings(edges))
    rho = np.where(gamma > 0, unit_inradius(edges, True), c)
    sigma = _sigma(mu, gamma, lam, r)
    tangential = mu * np.sqrt(1.0 + (lam * r) ** 2)
    per = np.minimum.reduce(
        [
            (1.0 - rho) * sigma,
            (1.0 - math.cos(half)) * sigma + math.cos(half) * (1.0 - c) * tangential,
            (1.0 - c) * tangential + gamma * lam,
        ]
    )
    return float(per.max() if model.metric == "L1" else per.sum())


def _sharp_lipschitz(g: Grasp, model: Model) -> float:
    """The sharp Lipschitz constant (theory 14.4): ``max_i max(C_i, lam sqrt(1 + mu_i^2))``,
    ``C_i = min(A sigma_i / mu, sqrt(A^2 + lam^2 (A r + gamma)^2))``, ``A = sqrt(1 + mu^2)`` (both
    ``sqrt((1 + mu^2)(1 + lam^2 r^2))`` for a hard contact)."""
    lam = model.torque_scale
    mu, gamma = g.contact_mu, g.contact_torsion
    r = np.linalg.norm(g.offsets, axis=1)
    root = np.sqrt(1.0 + mu * mu)
    c_n = np.minimum(
        root * _sigma(mu, gamma, lam, r) / mu, np.sqrt(root**2 + (lam * (root * r + gamma)) ** 2)
    )
    return float(np.maximum(c_n, lam * root).max())


def _attained(observed: float, bound: float, floor: float) -> None:
    """``floor * bound < observed <= bound (1 + 1e-9)``: the bound holds at this worst case and is
    attained to ``floor`` there, so the bound times ``floor`` (0.9: 10% tighter) would be false."""
    assert observed <= bound * (1.0 + 1e-9) + 1e-15, (observed, bound)
    assert observed > floor * bound, (observed / bound, floor)


# --- strategies ----------------------------------------------------------------------------------

METRICS = ("L1", "Linf")
_LAMBDA = st.floats(-1.0, 1.0).map(lambda e: float(10.0**e))  # log-uniform in [0.1, 10]


@st.composite
def model_grasps(draw, m: int = 3, soft: bool | None = None, r: float = 2.5) -> Grasp:
    """A grasp of ``m`` contacts in ``B(r)`` about ``z`` with per-contact ``mu`` in [0.1, 2] and
    torsion ``gamma_i`` in [0.02, 1] (``soft=True``), 0 (``soft=False``) or either, per contact."""
    z = draw(points_in_ball(0.5))
    contacts = np.array([draw(points_in_ball(r)) for _ in range(m)]) + z
    normals = np.array([draw(unit_vectors()) for _ in range(m)])
    mu = np.array([draw(st.floats(0.1, 2.0)) for _ in range(m)])
    if soft is False:
        torsion = np.zeros(m)
    else:
        torsion = np.array([draw(st.floats(0.02, 1.0)) for _ in range(m)])
        if soft is None:
            torsion = torsion * np.array([draw(st.booleans()) for _ in range(m)])
    return Grasp(contacts, normals, mu, z, torsion)


@st.composite
def many_directions(draw, k: int = 8) -> np.ndarray:
    return np.array([draw(directions()) for _ in range(k)])


@st.composite
def nearby_grasps(draw, g: Grasp) -> Grasp:
    """``g`` with every contact and normal moved, at a scale from 1e-7 to 3 (the same ``mu``,
    ``gamma``; the centre of mass moved too, which moves every ``r_i``)."""
    scale = draw(st.sampled_from([1e-7, 1e-4, 1e-2, 0.3, 3.0]))
    dc = np.array([draw(points_in_ball(scale)) for _ in range(g.m)])
    dz = draw(points_in_ball(scale))
    normals = g.normals + np.array([draw(points_in_ball(scale)) for _ in range(g.m)])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(lengths > 1e-3, normals / np.maximum(lengths, 1e-300), g.normals)
    return Grasp(g.contacts + dc, normals, g.contact_mu, g.center_of_mass + dz, g.contact_torsion)


# --- 1. the support function in closed form -------------------------------------------------------


@settings(max_examples=examples(60))
@given(model_grasps(soft=None), st.sampled_from(METRICS), _LAMBDA, many_directions())
def test_support_closed_form_matches_the_basis_free_formula(g, metric, lam, u) -> None:
    """``|h_i^model(u) - h_i^ref(u)| <= 1e-12 s`` per contact and for the metric's (signed)
    aggregate, ``s`` the wrench scale ``max_i (1 + mu_i)(1 + lam r_i) + gamma_i lam``.

    ``h_i^ref`` is the basis-free form ``<n, v> + sqrt(mu^2 |n x v|^2 + gamma^2 lam^2 <n, b>^2)``;
    the model evaluates it in the frame ``R(n_i)``.
    """
    model = Model(metric, lam)
    tol = REL * _scale(g, model)
    ref = _support_per_contact(g, lam, u)
    frames = frames_of(g.as_batch(), model).repeat(len(u))
    assert np.max(np.abs(frames.contact_support(u) - ref)) <= tol
    value, _ = frames.support(u)
    assert np.max(np.abs(value - _aggregate(ref, metric))) <= tol


def _contact_wrenches(n, t1, t2, r, mu, gamma, lam):
    """``s -> (f, lam (r x f + tau n))``, ``f = n + mu (s_1 t1 + s_2 t2)``, ``tau = gamma s_3``:
    ``W_i`` as the image of the unit ball, from its definition."""

    def wrench(s: np.ndarray) -> np.ndarray:
        f = n + mu * (s[:, :1] * t1 + s[:, 1:2] * t2)
        tau = gamma * s[:, 2:3]
        return np.concatenate([f, lam * (np.cross(r, f) + tau * n)], axis=1)

    return wrench


@settings(max_examples=examples(40))
@given(model_grasps(m=2, soft=None), _LAMBDA, directions())
def test_support_closed_form_is_the_maximum_over_the_contact_set(g, lam, u) -> None:
    """``max_{|s| <= 1} <u, w_i(s)> = h_i(u)``: no sampled wrench of ``W_i`` exceeds
    ``h_i(u) + 1e-12 s``, and the maximiser ``s* = (mu y_1, mu y_2, gamma y_3) / |.|`` (frame
    coordinates ``y``) is a wrench of ``W_i`` with ``<u, w_i(s*)> = h_i(u)`` to ``1e-12 s``.

    ``W_i = {(f, lam (r_i x f + tau n_i)) : f = n_i + f_t, |f_t|^2/mu_i^2 + tau^2/gamma_i^2 <= 1}``
    is built here from its definition (any tangent basis), not from the model's frames.
    """
    tol = REL * _scale(g, Model("L1", lam))
    h = _support_per_contact(g, lam, u[None])[0]
    rng = np.random.default_rng(0)
    s = rng.standard_normal((4000, 3))
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    s *= rng.uniform(0.0, 1.0, (len(s), 1)) ** 0.2  # mostly near the boundary
    for i in range(g.m):
        n, r = g.normals[i], g.offsets[i]
        t1 = np.cross(n, np.eye(3)[np.argmin(np.abs(n))])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        mu, gamma = g.contact_mu[i], g.contact_torsion[i]
        wrench = _contact_wrenches(n, t1, t2, r, mu, gamma, lam)
        assert np.max(wrench(s) @ u) <= h[i] + tol
        v = u[:3] + lam * np.cross(u[3:], r)
        y = np.array([mu * (t1 @ v), mu * (t2 @ v), gamma * lam * (n @ u[3:])])
        star = y / np.linalg.norm(y) if np.linalg.norm(y) > 0 else np.zeros(3)
        assert abs(float(wrench(star[None])[0] @ u) - h[i]) <= tol


@settings(max_examples=examples(40))
@given(model_grasps(soft=None), st.sampled_from(METRICS), _LAMBDA, many_directions(k=4))
def test_support_point_attains_the_value_and_lies_in_the_set(g, metric, lam, u) -> None:
    """For the point ``p(u)`` of ``Frames.support``: ``|<p, u> - h(u)| <= 1e-12 s`` and
    ``<p, u'> <= h(u') + 1e-12 s`` at 200 other unit ``u'`` (``p`` supports the value there:
    ``p ∈ S``, or ``S_inf``; for the signed Linf value too, theory 14.1).
    """
    model = Model(metric, lam)
    tol = REL * _scale(g, model)
    value, point = _model_support(g, model, u)
    assert np.max(np.abs(np.sum(point * u, axis=1) - value)) <= tol
    rng = np.random.default_rng(1)
    other = rng.standard_normal((200, 6))
    other /= np.linalg.norm(other, axis=1, keepdims=True)
    h_other = _aggregate(_support_per_contact(g, lam, other), metric)
    assert np.max(point @ other.T - h_other[None, :]) <= tol


# --- 2. the discretisations ---------------------------------------------------------------------

EDGES = [3, 4, 5, 6, 7, 8, 12, 16, 33]


def _rings_inradius(edges: int) -> float:
    """``cos(pi/l) / sqrt(1 + cos(pi/l)^2 tan(pi / 2K)^2)``: the band next to the equator."""
    c = math.cos(math.pi / edges)
    return c / math.sqrt(1.0 + (c * math.tan(math.pi / (2 * latitude_rings(edges)))) ** 2)


@pytest.mark.parametrize("edges", EDGES)
@pytest.mark.parametrize("soft", [False, True])
def test_unit_inradius_is_qhulls_and_the_closed_form(edges: int, soft: bool) -> None:
    """``|unit_inradius - min_facets(-offset)| <= 1e-12`` (Qhull on ``unit_points``; the hard
    l-gon's hull in its plane) and ``= cos(pi/l)`` (hard) or ``cos(pi/l) / sqrt(1 + cos^2(pi/l)
    tan^2(pi/2K))`` (soft) to 1e-14; the samples lie on the unit sphere to 1e-15."""
    pts = unit_points(edges, soft)
    assert np.max(np.abs(np.linalg.norm(pts, axis=1) - 1.0)) <= 1e-15
    hull = ConvexHull(pts if soft else pts[:, :2])
    rho = unit_inradius(edges, soft)
    assert abs(float(np.min(-hull.equations[:, -1])) - rho) <= 1e-12
    closed = _rings_inradius(edges) if soft else math.cos(math.pi / edges)
    assert abs(rho - closed) <= 1e-14


@pytest.mark.parametrize("edges", EDGES)
def test_ball_to_rings_hull_hausdorff_distance_is_one_minus_inradius(edges: int) -> None:
    """``d_H(B, conv P) = max_{|y|=1} (1 - h_P(y)) = 1 - rho``: at 20000 seeded directions
    ``1 - h_P(y) <= 1 - rho + 1e-12``; the worst facet's normal (mid-azimuth ``pi/l``, elevation
    ``atan(cos(pi/l) tan(pi/2K))``) attains ``1 - rho`` to 1e-12; and the circumscribed points
    ``P / rho`` have every facet at distance ``>= 1 - 1e-12`` (their hull contains ``B``)."""
    pts = unit_points(edges, True)
    rho = unit_inradius(edges, True)
    rng = np.random.default_rng(edges)
    y = rng.standard_normal((20000, 3))
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    assert np.max(1.0 - np.max(y @ pts.T, axis=1)) <= 1.0 - rho + 1e-12
    c = math.cos(math.pi / edges)
    eps = math.atan(c * math.tan(math.pi / (2 * latitude_rings(edges))))
    phi = math.pi / edges
    worst = np.array([math.cos(eps) * math.cos(phi), math.cos(eps) * math.sin(phi), math.sin(eps)])
    assert abs((1.0 - float(np.max(pts @ worst))) - (1.0 - rho)) <= 1e-12
    outer = ConvexHull(pts / rho)
    assert float(np.min(-outer.equations[:, -1])) >= 1.0 - 1e-12


# --- 3. the discretisation error (Lemma 3.2 for the model) ---------------------------------------


def _discrete_support(g: Grasp, model: Model, edges: int, u: np.ndarray) -> np.ndarray:
    """``h_P(u)`` of the inscribed discretisation: L1 ``max_ij <p_ij, u>``; Linf
    ``sum_i max(0, max_j <p_ij, u>)`` (the support of ``⊕_i conv({0} ∪ P_i)``)."""
    per = _points_support(contact_points(g.as_batch(), model, edges)[0], u)
    return per.max(axis=1) if model.metric == "L1" else np.maximum(per, 0.0).sum(axis=1)


def _exact_support(g: Grasp, model: Model, u: np.ndarray) -> np.ndarray:
    per = _support_per_contact(g, model.torque_scale, u)
    return per.max(axis=1) if model.metric == "L1" else np.maximum(per, 0.0).sum(axis=1)


@settings(max_examples=examples(60))
@given(
    model_grasps(soft=None),
    st.sampled_from(METRICS),
    _LAMBDA,
    st.sampled_from([3, 4, 6, 8, 13]),
    many_directions(k=16),
)
def test_discretisation_support_gap_is_within_the_error_bound(g, metric, lam, edges, u) -> None:
    """``-1e-12 s <= h_S(u) - h_P(u) <= Err^sharp + 1e-12 s <= Err + 1e-12 s`` at unit ``u``.

    ``h_S`` is the exact support (L1: ``max_i h_i``; Linf: ``sum_i max(0, h_i)``), ``h_P`` that of
    the hull of ``contact_points``; ``Err`` is ``model.error_bounds`` and ``Err^sharp`` the sharp
    constant of theory 14.3.  This pointwise gap is what the proof of ``0 <= Q - Q_l^- <= Err``
    uses (theory 14.3), so it is checked exactly, without computing ``Q``.
    """
    model = Model(metric, lam)
    tol = REL * _scale(g, model) * g.m
    gap = _exact_support(g, model, u) - _discrete_support(g, model, edges, u)
    sharp = _sharp_error(g, model, edges)
    bound = float(error_bounds(g.as_batch(), model, edges)[0])
    assert np.min(gap) >= -tol
    assert np.max(gap) <= sharp + tol
    assert sharp <= bound + tol


def _mid_edge_direction(edges: int, lam: float, r: float) -> np.ndarray:
    """The direction where a hard contact at ``z + r n``, ``n = e3``, misses most:
    ``v = a + lam b x r_i = sqrt(1 + lam^2 r^2) t`` along the mid-edge tangent ``t`` (azimuth
    ``pi / l`` of the frame ``R(e3) = I``)."""
    t = np.array([math.cos(math.pi / edges), math.sin(math.pi / edges), 0.0])
    big = math.sqrt(1.0 + (lam * r) ** 2)
    a = t / big
    b = (lam * r / big) * np.cross(np.array([0.0, 0.0, 1.0]), t)  # b x (r e3) = r t
    return np.concatenate([a, b])


@pytest.mark.parametrize("metric", METRICS)
@pytest.mark.parametrize("edges", [3, 6, 16])
def test_error_bound_is_attained_at_its_worst_case(metric: str, edges: int) -> None:
    """``gap / Err > 0.999`` for ``m = 3`` identical hard contacts at the centre of mass
    (``r = 0``), normal ``e3``, ``u`` the mid-edge tangent: there ``gap = m^{[Linf]} mu (1 -
    cos(pi/l)) = Err`` exactly.  (``Err`` shrunk by 10% fails here.  For ``r > 0`` the model's
    ``Err`` is loose by ``(1 + lam r) / sqrt(1 + lam^2 r^2)``:
    ``test_model_error_bound_is_never_below_the_sharp_one``.)"""
    m = 3
    g = Grasp(np.zeros((m, 3)), np.tile([0.0, 0.0, 1.0], (m, 1)), 0.7)
    model = Model(metric, 1.0)
    u = _mid_edge_direction(edges, 1.0, 0.0)[None]
    gap = float((_exact_support(g, model, u) - _discrete_support(g, model, edges, u))[0])
    bound = float(error_bounds(g.as_batch(), model, edges)[0])
    _attained(gap, bound, 0.999)


@pytest.mark.parametrize("lam, r", [(1.0, 0.0), (1.0, 1.0), (0.5, 3.0), (4.0, 0.7)])
@pytest.mark.parametrize("edges", [3, 8])
def test_sharp_error_bound_is_attained_by_hard_contacts(lam: float, r: float, edges: int) -> None:
    """``gap / Err^sharp > 0.999``, ``Err^sharp = (1 - cos(pi/l)) mu sqrt(1 + lam^2 r^2)``: one hard
    contact at ``z + r n`` and the direction of ``_mid_edge_direction``, for any ``lam r``.
    (There ``gap / Err = sqrt(1 + lam^2 r^2) / (1 + lam r)``, the model's slack; theory 14.3.)"""
    g = Grasp([[0.0, 0.0, r]], [[0.0, 0.0, 1.0]], 0.9)
    model = Model("L1", lam)
    u = _mid_edge_direction(edges, lam, r)[None]
    gap = float((_exact_support(g, model, u) - _discrete_support(g, model, edges, u))[0])
    _attained(gap, _sharp_error(g, model, edges), 0.999)


def _worst_ring_direction(edges: int, mu: float, twist: float) -> np.ndarray:
    """For a soft contact at ``z`` (``r = 0``), ``n = e3``, ``gamma lam = twist``: the unit ``u``
    whose ``y = (mu a_1, mu a_2, twist b_3)`` points at the rings' nearest facet (mid-azimuth,
    elevation ``eps``), as long as ``|u| = 1`` allows."""
    c = math.cos(math.pi / edges)
    eps = math.atan(c * math.tan(math.pi / (2 * latitude_rings(edges))))
    phi = math.pi / edges
    size = 1.0 / math.hypot(math.cos(eps) / mu, math.sin(eps) / twist)
    a = (size * math.cos(eps) / mu) * np.array([math.cos(phi), math.sin(phi), 0.0])
    b = np.array([0.0, 0.0, size * math.sin(eps) / twist])
    return np.concatenate([a, b])


def test_soft_error_bound_is_attained_only_in_the_limit() -> None:
    """Soft fingers: ``gap / Err > 0.9`` at ``l = 256``, ``r = 0``, ``gamma lam / mu = 0.053`` (the
    model's ``Err`` is approached only as ``l -> inf``, ``r = 0``, ``gamma lam / mu -> 0``;
    theory 14.3), and ``gap / Err^sharp > 0.999`` at ``r = 0``, ``gamma lam = mu`` (where the
    model's ratio is 1/2)."""
    for edges, mu, twist, floor_model, floor_sharp in [
        (256, 1.0, 0.053, 0.9, 0.0),
        (8, 0.8, 0.8, 0.0, 0.999),
    ]:
        lam = 2.0
        g = Grasp([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], mu, (0.0, 0.0, 0.0), twist / lam)
        model = Model("L1", lam)
        u = _worst_ring_direction(edges, mu, twist)[None]
        gap = float((_exact_support(g, model, u) - _discrete_support(g, model, edges, u))[0])
        _attained(gap, float(error_bounds(g.as_batch(), model, edges)[0]), floor_model)
        _attained(gap, _sharp_error(g, model, edges), floor_sharp)


@pytest.mark.parametrize("torsion", [0.0, 0.5])
def test_model_error_bound_is_never_below_the_sharp_one(torsion: float) -> None:
    """``Err^sharp <= Err`` (1e-15 relative) at ``mu = 1``, ``lam r = 1``, ``l = 8``, where the
    paper-form ``Err`` is loose: ``Err / Err^sharp = 1.414`` hard, ``1.712`` soft with
    ``gamma = 0.5`` (asserted within 1e-3, so a change of either constant is noticed)."""
    g = Grasp([[0.0, 1.0, 0.0]], [[0.0, 0.0, 1.0]], 1.0, (0.0, 0.0, 0.0), torsion)
    model = Model("L1", 1.0)
    ratio = float(error_bounds(g.as_batch(), model, 8)[0]) / _sharp_error(g, model, 8)
    assert ratio >= 1.0 - 1e-15
    assert ratio == pytest.approx(1.414 if torsion == 0.0 else 1.712, abs=1e-3)


def _tripod(m: int, seed: int, torsion: float = 0.0, mu: float = 0.8) -> Grasp:
    """``m`` contacts around the z axis with nearly inward normals: force closure for these."""
    rng = np.random.default_rng(seed)
    ang = 2.0 * np.pi * np.arange(m) / m + rng.uniform(-0.2, 0.2, m)
    c = np.stack([np.cos(ang), np.sin(ang), rng.uniform(-0.2, 0.2, m)], axis=1)
    n = -c / np.linalg.norm(c, axis=1, keepdims=True) + 0.1 * rng.standard_normal((m, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return Grasp(c, n, mu, rng.uniform(-0.1, 0.1, 3), torsion)


def _q_lower(g: Grasp, model: Model, edges: int, circumscribed: bool = False) -> float:
    pts = contact_points(g.as_batch(), model, edges, circumscribed)[0]
    return _inscribed(pts.reshape(-1, 6) if model.metric == "L1" else minkowski_points(pts))


@pytest.mark.parametrize(
    "metric, m, torsion, coarse, fine",
    [("L1", 3, 0.0, 6, 24), ("L1", 3, 0.3, 6, 12), ("Linf", 3, 0.0, 3, 6), ("Linf", 2, 0.3, 4, 8)],
)
def test_inscribed_radii_respect_the_error_bound(metric, m, torsion, coarse, fine) -> None:
    """With ``l`` coarse and ``L`` fine (``Q_L^- <= Q <= Q_L^+``, theory 14.2), for two stable
    grasps, up to ``1e-9`` (Qhull):

    ``0 < Q_l^- <= Q_L^+``, ``Q_L^- - Q_l^- <= Err_l`` (a consequence of ``Q - Q_l^- <= Err_l``)
    and ``Q_L^+ - Q_l^- <= Err_l + Err_L / rho_L`` (the outer points miss ``S`` by at most
    ``(1 / rho - 1) / (1 - rho)`` times the inner bound).
    """
    model = Model(metric, 1.5)
    for seed in (1, 2):
        g = _tripod(m, seed, torsion)
        b = g.as_batch()
        q_l, q_fine, q_outer = (
            _q_lower(g, model, coarse),
            _q_lower(g, model, fine),
            _q_lower(g, model, fine, circumscribed=True),
        )
        err_l = float(error_bounds(b, model, coarse)[0])
        err_fine = float(error_bounds(b, model, fine)[0])
        rho_fine = unit_inradius(fine, torsion > 0)
        assert 0.0 < q_l <= q_outer + HULL_ATOL
        assert q_fine - q_l <= err_l + HULL_ATOL
        assert q_outer - q_l <= err_l + err_fine / rho_fine + HULL_ATOL


# --- 4. the Lipschitz constant (Theorem 3.6 for the model) ----------------------------------------


@settings(max_examples=examples(60))
@given(st.data(), model_grasps(soft=None), st.sampled_from(METRICS), _LAMBDA, many_directions())
def test_support_is_lipschitz_in_the_grasp(data, g, metric, lam, u) -> None:
    """``|h(u; g) - h(u; g')| <= L^sharp d(g, g') + 1e-12 s (1 + d) <= L d + ...`` at unit ``u``,
    for the L1 value and the signed Linf value, ``L`` = ``model.lipschitz_constants`` (``r_i`` of
    ``g`` only), ``L^sharp`` theory 14.4's; ``g'`` is ``g`` moved at scales 1e-7..3.
    """
    h = data.draw(nearby_grasps(g))
    model = Model(metric, lam)
    d = _distance(g, h)
    tol = REL * max(_scale(g, model), _scale(h, model)) * g.m * (1.0 + d)
    here, _ = _model_support(g, model, u)
    there, _ = _model_support(h, model, u)
    change = float(np.max(np.abs(here - there)))
    sharp = _sharp_lipschitz(g, model)
    assert change <= sharp * d + tol
    assert sharp <= float(lipschitz_constants(g.as_batch(), model)[0]) + REL


def _rotate_normal(eps: float) -> np.ndarray:
    """``e3`` rotated by ``eps`` about ``e2``."""
    return np.array([math.sin(eps), 0.0, math.cos(eps)])


def _normal_worst_case(mu: float, lam: float, r: float, eps: float) -> tuple[float, float, Grasp]:
    """A hard contact at ``z + r e2``, ``n = e3``, and ``u`` with ``v = sqrt(1 + lam^2 r^2) w``,
    ``w = (1, 0, -mu) / sqrt(1 + mu^2)`` (``v`` orthogonal to the support point ``n + mu e1``):
    turning ``n`` about ``e2`` changes ``h`` at the rate ``sqrt((1 + mu^2)(1 + lam^2 r^2))``.
    Returns ``(|Delta h|, d, g)``."""
    w = np.array([1.0, 0.0, -mu]) / math.sqrt(1.0 + mu * mu)
    big = math.sqrt(1.0 + (lam * r) ** 2)
    u = np.concatenate([w / big, (lam * r / big) * np.cross([0.0, 1.0, 0.0], w)])[None]
    g = Grasp([[0.0, r, 0.0]], [[0.0, 0.0, 1.0]], mu)
    h = Grasp([[0.0, r, 0.0]], [_rotate_normal(eps)], mu)
    model = Model("L1", lam)
    change = abs(float(_model_support(h, model, u)[0][0] - _model_support(g, model, u)[0][0]))
    return change, _distance(g, h), g


def _offset_worst_case(mu: float, lam: float, r: float, step: float) -> tuple[float, float, Grasp]:
    """A hard contact at ``z + r e3``, ``n = e3``, ``u = (0, e2)``: moving it by
    ``step (-1, 0, mu) / sqrt(1 + mu^2)`` changes ``h`` by exactly ``lam sqrt(1 + mu^2) step``."""
    u = np.array([[0.0, 0.0, 0.0, 0.0, 1.0, 0.0]])
    move = step * np.array([-1.0, 0.0, mu]) / math.sqrt(1.0 + mu * mu)
    g = Grasp([[0.0, 0.0, r]], [[0.0, 0.0, 1.0]], mu)
    h = Grasp([[0.0, 0.0, r] + move], [[0.0, 0.0, 1.0]], mu)
    model = Model("L1", lam)
    change = abs(float(_model_support(h, model, u)[0][0] - _model_support(g, model, u)[0][0]))
    return change, _distance(g, h), g


@pytest.mark.parametrize("lam", [0.5, 1.0])
def test_lipschitz_constant_is_attained_at_its_worst_case(lam: float) -> None:
    """``|Delta h| / (L d) > 0.9`` for the model's ``L``: at ``mu = 0.01``, ``r = 0`` (the normal
    term, ``L = 1 + mu``) and at ``lam = 4``, ``r = 0.1`` (the offset term, ``L = (1 + mu) lam``),
    where ``L`` is within ``(1 + mu) / sqrt(1 + mu^2)`` of the truth.  (``L`` shrunk by 10% fails
    here; away from ``mu -> 0`` the model's ``L`` is loose:
    ``test_model_lipschitz_constant_is_never_below_the_sharp_one``.)"""
    change, d, g = _normal_worst_case(0.01, lam, 0.0, 1e-4)
    model = Model("L1", lam)
    _attained(change, float(lipschitz_constants(g.as_batch(), model)[0]) * d, 0.9)
    change, d, g = _offset_worst_case(0.01, 4.0, 0.1, 1e-3)
    model = Model("L1", 4.0)
    _attained(change, float(lipschitz_constants(g.as_batch(), model)[0]) * d, 0.9)


@pytest.mark.parametrize(
    "mu, lam, r", [(1.0, 1.0, 1.0), (0.5, 1.0, 2.0), (2.0, 0.3, 3.0), (0.3, 2.0, 0.0)]
)
def test_sharp_lipschitz_constant_is_attained_by_hard_contacts(mu, lam, r) -> None:
    """``|Delta h| / (L^sharp d) > 0.999`` with ``L^sharp = sqrt(1 + mu^2) max(sqrt(1 + lam^2 r^2),
    lam)``: the normal construction where the first term is the larger, the offset construction
    (``r`` replaced by 0.1, ``lam = 4``) for the second.  (The model's ``L`` is larger by
    ``(1 + mu)(1 + lam r) / sqrt((1 + mu^2)(1 + lam^2 r^2))`` there; theory 14.4.)"""
    change, d, g = _normal_worst_case(mu, lam, r, 1e-5)
    model = Model("L1", lam)
    sharp = _sharp_lipschitz(g, model)
    assert abs(sharp - math.sqrt((1 + mu * mu) * max(1 + (lam * r) ** 2, lam * lam))) <= 1e-12
    if 1 + (lam * r) ** 2 >= lam * lam:
        _attained(change, sharp * d, 0.999)
    change, d, g = _offset_worst_case(mu, 4.0, 0.1, 1e-3)
    _attained(change, _sharp_lipschitz(g, Model("L1", 4.0)) * d, 0.999)


def test_sharp_lipschitz_constant_is_attained_by_a_soft_finger() -> None:
    """Soft finger at ``z``, ``gamma lam = mu = 1``: ``L^sharp = sqrt(2)`` and the normal
    construction (``b = 0``, no moment) reaches ``|Delta h| / (L^sharp d) > 0.999`` (the model's
    ``L = (1 + mu) + gamma lam = 3`` is loose by 2.1 there)."""
    g = Grasp([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], 1.0, (0.0, 0.0, 0.0), 1.0)
    h = Grasp([[0.0, 0.0, 0.0]], [_rotate_normal(1e-5)], 1.0, (0.0, 0.0, 0.0), 1.0)
    model = Model("L1", 1.0)
    w = np.array([1.0, 0.0, -1.0]) / math.sqrt(2.0)
    u = np.concatenate([w, np.zeros(3)])[None]
    change = abs(float(_model_support(h, model, u)[0][0] - _model_support(g, model, u)[0][0]))
    sharp = _sharp_lipschitz(g, model)
    assert abs(sharp - math.sqrt(2.0)) <= 1e-12
    _attained(change, sharp * _distance(g, h), 0.999)


@pytest.mark.parametrize("torsion", [0.0, 0.5])
def test_model_lipschitz_constant_is_never_below_the_sharp_one(torsion: float) -> None:
    """``L^sharp <= L`` (1e-15 relative) at ``mu = 1``, ``lam r = 1``, where the paper-form ``L``
    is loose: ``L / L^sharp = 2`` hard, ``2.18`` soft with ``gamma = 0.5`` (within 1e-2)."""
    g = Grasp([[0.0, 1.0, 0.0]], [[0.0, 0.0, 1.0]], 1.0, (0.0, 0.0, 0.0), torsion)
    model = Model("L1", 1.0)
    ratio = float(lipschitz_constants(g.as_batch(), model)[0]) / _sharp_lipschitz(g, model)
    assert ratio >= 1.0 - 1e-15
    assert ratio == pytest.approx(2.0 if torsion == 0.0 else 2.18, abs=1e-2)


# --- 5. the certified stable radius ---------------------------------------------------------------


def _with(g: Grasp, contacts: np.ndarray, normals: np.ndarray) -> Grasp:
    """``g`` with other contacts and (normalised) normals, the same ``mu``, ``gamma`` and ``z``."""
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    return Grasp(contacts, normals, g.contact_mu, g.center_of_mass, g.contact_torsion)


def _descent_move(g: Grasp, model: Model, u: np.ndarray, size: float) -> Grasp:
    """``g`` with each contact and normal moved against the gradient of its ``h_i(u)`` (central
    differences of the reference), scaled so that ``d(g, g') = size`` (bisection)."""
    lam, step = model.torque_scale, 1e-7
    grad_c, grad_n = np.zeros((g.m, 3)), np.zeros((g.m, 3))
    for i in range(g.m):
        for k in range(3):
            e = np.zeros((g.m, 3))
            e[i, k] = step
            for grad, plus, minus in (
                (grad_c, _with(g, g.contacts + e, g.normals), _with(g, g.contacts - e, g.normals)),
                (grad_n, _with(g, g.contacts, g.normals + e), _with(g, g.contacts, g.normals - e)),
            ):
                h_plus = _support_per_contact(plus, lam, u[None])[0, i]
                h_minus = _support_per_contact(minus, lam, u[None])[0, i]
                grad[i, k] = (h_plus - h_minus) / (2 * step)

    def moved(t: float) -> Grasp:
        return _with(g, g.contacts - t * grad_c, g.normals - t * grad_n)

    lo, hi = 0.0, 1.0
    while _distance(g, moved(hi)) < size:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _distance(g, moved(mid)) < size else (lo, mid)
    return moved(lo)


@pytest.mark.parametrize("torsion", [0.0, 0.3])
def test_certified_stable_radius(torsion: float) -> None:
    """``q(g) >= lower > 0`` and ``d(g, g') < lower / L`` give ``q(g') > 0``.

    ``lower = Q_l^-(g)`` (Qhull, ``l = 12``), ``g'`` moved by ``d = 0.6 lower / L`` against the
    gradient of every ``h_i`` at the direction of ``P(g)``'s nearest facet and, separately, by
    a seeded random move.  Checked, to 1e-9: ``Q_l^-(g') >= lower - L d - Err_l(g') > 0`` (items
    3-5 together; ``Q_l^-(g') > 0`` proves ``q(g') > 0``), and the sharp ``L^sharp`` gives the
    same conclusion on its larger radius ``0.6 lower / L^sharp``.
    """
    model = Model("L1", 1.5)
    edges = 12
    g = _tripod(3, 3, torsion)
    pts = contact_points(g.as_batch(), model, edges)[0].reshape(-1, 6)
    hull = ConvexHull(pts, qhull_options="QJ")
    k = int(np.argmin(-hull.equations[:, -1]))
    lower = float(-hull.equations[k, -1])
    u_star = hull.equations[k, :6]
    assert lower > 0
    rng = np.random.default_rng(5)
    for lipschitz in (
        float(lipschitz_constants(g.as_batch(), model)[0]),
        _sharp_lipschitz(g, model),
    ):
        radius = lower / lipschitz
        moves = [_descent_move(g, model, u_star, 0.6 * radius)]
        dc, dn = rng.standard_normal((3, 3)), rng.standard_normal((3, 3))
        scale = 0.6 * radius / (np.linalg.norm(dc, axis=1).sum() + np.linalg.norm(dn, axis=1).sum())
        moves.append(_with(g, g.contacts + scale * dc, g.normals + scale * dn))
        for h in moves:
            d = _distance(g, h)
            assert d < radius
            q_h = _inscribed(contact_points(h.as_batch(), model, edges)[0].reshape(-1, 6))
            floor = lower - lipschitz * d - float(error_bounds(h.as_batch(), model, edges)[0])
            assert q_h >= floor - HULL_ATOL
            assert q_h > 0.0


# --- 6. the torque scale is a change of contacts --------------------------------------------------


@settings(max_examples=examples(50))
@given(model_grasps(soft=None), st.sampled_from(METRICS), _LAMBDA, many_directions(k=4))
def test_torque_scale_is_a_change_of_contacts(g, metric, lam, u) -> None:
    """The model with torque scale ``lam`` equals the unscaled one on contacts
    ``z + lam (c_i - z)`` with torsion ``lam gamma_i`` (hard contacts: the contacts alone), to
    ``1e-12 s``: support values (each model's support point attains the other's value),
    ``contact_points``, ``error_bounds`` (same
    ``Err``; the Lipschitz constants differ, ``d`` being measured in other units)."""
    scaled = Grasp(
        g.center_of_mass + lam * g.offsets,
        g.normals,
        g.contact_mu,
        g.center_of_mass,
        lam * g.contact_torsion,
    )
    model, unit = Model(metric, lam), Model(metric, 1.0)
    tol = REL * _scale(g, model) * g.m
    value, point = _model_support(g, model, u)
    value_1, point_1 = _model_support(scaled, unit, u)
    assert np.max(np.abs(value - value_1)) <= tol
    # each support point attains the other model's value (the points themselves may differ where
    # the maximiser is not unique: a contact at z with u along its tangent plane)
    assert np.max(np.abs(np.einsum("kj,kj->k", point, u) - value_1)) <= tol
    assert np.max(np.abs(np.einsum("kj,kj->k", point_1, u) - value)) <= tol
    pts, pts_1 = (contact_points(x.as_batch(), mdl, 5) for x, mdl in ((g, model), (scaled, unit)))
    assert np.max(np.abs(pts - pts_1)) <= tol
    err, err_1 = (
        error_bounds(g.as_batch(), model, 5)[0],
        error_bounds(scaled.as_batch(), unit, 5)[0],
    )
    assert abs(err - err_1) <= tol


# --- 7. relations between the models -------------------------------------------------------------


@settings(max_examples=examples(60))
@given(model_grasps(soft=None), _LAMBDA, many_directions(k=16))
def test_linf_support_is_between_l1_and_m_times_l1(g, lam, u) -> None:
    """Where ``h_1(u) > 0``: ``h_1(u) <= h_inf(u) <= m h_1(u)`` (to ``1e-12 s m``); where
    ``h_1(u) <= 0`` the signed Linf value is ``h_1(u)`` exactly; ``sign`` of both agree.  Hence
    ``Q_1 <= Q_inf <= m Q_1``, and the signed ``q_inf`` is ``q_1`` when ``q_1 <= 0`` (theory
    14.7)."""
    h1, _ = _model_support(g, Model("L1", lam), u)
    hinf, _ = _model_support(g, Model("Linf", lam), u)
    tol = REL * _scale(g, Model("L1", lam)) * g.m
    pos = h1 > 0
    assert np.all(h1[pos] <= hinf[pos] + tol)
    assert np.all(hinf[pos] <= g.m * h1[pos] + tol)
    assert np.array_equal(hinf[~pos], h1[~pos])
    assert np.all((hinf > 0) == pos)


@settings(max_examples=examples(60))
@given(model_grasps(soft=True), st.sampled_from(METRICS), _LAMBDA, many_directions(k=16))
def test_soft_support_exceeds_hard_by_at_most_gamma_lambda(g, metric, lam, u) -> None:
    """Per contact ``0 <= h_i^soft(u) - h_i^hard(u) <= gamma_i lam |<n_i, b>|``; aggregated
    ``0 <= h^soft - h^hard <= lam max_i gamma_i`` (L1) or ``lam sum_i gamma_i`` (Linf), to
    ``1e-12 s m``.  So the soft model tends to the hard one as ``gamma -> 0`` at rate ``gamma lam``;
    the rate is attained (next test)."""
    hard = Grasp(g.contacts, g.normals, g.contact_mu, g.center_of_mass)
    model = Model(metric, lam)
    tol = REL * _scale(g, model) * g.m
    frames_soft = frames_of(g.as_batch(), model).repeat(len(u))
    frames_hard = frames_of(hard.as_batch(), model).repeat(len(u))
    diff = frames_soft.contact_support(u) - frames_hard.contact_support(u)
    bn = np.abs(u[:, 3:] @ g.normals.T)
    assert np.min(diff) >= -tol
    assert np.all(diff <= g.contact_torsion * lam * bn + tol)
    total = frames_soft.support(u)[0] - frames_hard.support(u)[0]
    most = lam * (g.contact_torsion.max() if metric == "L1" else g.contact_torsion.sum())
    assert np.min(total) >= -tol
    assert np.max(total) <= most + tol


@pytest.mark.parametrize("gamma", [1.0, 1e-2, 1e-5])
def test_soft_minus_hard_attains_gamma_lambda(gamma: float) -> None:
    """At ``u = (0, n)`` (a pure moment about the normal; contact on its normal line through
    ``z``) ``h^soft = gamma lam`` and ``h^hard = 0`` to ``1e-12``: the rate of ``soft -> hard``
    cannot be improved."""
    lam = 3.0
    n = np.array([0.0, 0.6, 0.8])
    g = Grasp([0.7 * n], [n], 0.5, (0.0, 0.0, 0.0), gamma)  # r along n: v = lam n x r = 0
    hard = Grasp([0.7 * n], [n], 0.5)
    u = np.concatenate([np.zeros(3), n])[None]
    soft_h = _model_support(g, Model("L1", lam), u)[0][0]
    hard_h = _model_support(hard, Model("L1", lam), u)[0][0]
    assert abs((soft_h - hard_h) - gamma * lam) <= 1e-12


def test_bounds_take_one_grasp_as_a_batch_of_one() -> None:
    """``error_bounds`` and ``lipschitz_constants`` of a ``Grasp`` are those of its batch of one
    (they raised numpy's einsum error); anything else is refused naming ``grasp``."""
    from graspq_verify import InvalidGraspError

    g = Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], -np.eye(3), 0.7, torsion=0.1)
    model = Model("Linf", torque_scale=0.5)
    np.testing.assert_array_equal(error_bounds(g, model, 8), error_bounds(g.as_batch(), model, 8))
    np.testing.assert_array_equal(
        lipschitz_constants(g, model), lipschitz_constants(g.as_batch(), model)
    )
    with pytest.raises(InvalidGraspError) as info:
        error_bounds("not a grasp", model, 8)  # type: ignore[arg-type]
    assert info.value.field == "grasp"
