"""The cutting-plane ``Q_l^-`` (``facet_search``; ``docs/theory.md``, C.1) against the full hull.

The reference is scipy's Qhull on all of the discretised set's points (the contacts' union for
L1, the ``(N + 1)^m`` Minkowski points for Linf), with no package code between: ``Q_l^- =
max(0, min_k lambda_k)``.  C.1 claims the search returns that value; the two Qhull calls see
different points, so they are compared to 1e-12 relative (or both 0).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from graspq_verify import Grasp, GraspBatch, exact_bracket, quality_lower
from graspq_verify import facet_search as fs
from graspq_verify.model import Model, contact_points, minkowski_points
from graspq_verify.tolerances import tol

from .strategies import examples, points_in_ball, unit_vectors

#: (metric, torsion, edges, torque scale): the models whose ``quality_lower`` searches (soft L1 at
#: l = 8 has 78 union points; every Linf grasp with a positive L1 margin).
MODELS = [
    ("L1", 0.3, 8, 1.0),
    ("L1", 0.05, 8, 2.0),
    ("Linf", 0.0, 8, 1.0),
    ("Linf", 0.0, 4, 0.5),
    ("Linf", 0.2, 4, 1.0),
]
RELATIVE = 1e-12


@st.composite
def inward_grasps(draw, m: int = 3) -> Grasp:
    """``m`` contacts at radius 0.5-2 whose normals point roughly at the centre (often force
    closure, so that the nearest facet is a real one), ``z`` in ``B(0.3)``, ``mu`` in [0.3, 1.5],
    per-contact ``mu`` half the time."""
    direction = np.array([draw(unit_vectors()) for _ in range(m)])
    radius = np.array([draw(st.floats(0.5, 2.0)) for _ in range(m)])
    noise = np.array([draw(points_in_ball(0.6)) for _ in range(m)])
    normals = -direction + noise
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    mu = np.array([draw(st.floats(0.3, 1.5)) for _ in range(m)])
    if draw(st.booleans()):
        mu = np.full(m, mu[0])
    z = draw(points_in_ball(0.3))
    return Grasp(direction * radius[:, None] + z, normals, mu if np.ptp(mu) else mu[0], z)


def _batch(g: Grasp, torsion: float) -> GraspBatch:
    """The grasp as a batch of one with ``torsion`` at every contact."""
    mu = np.asarray(g.mu)
    one = mu[None] if mu.ndim else float(mu)
    return GraspBatch(g.contacts[None], g.normals[None], one, g.center_of_mass[None], torsion)


def _full_hull(points: np.ndarray) -> tuple[float, float]:
    """``max(0, min_k lambda_k)`` of ``conv(points)`` by scipy's Qhull directly (0 for a flat
    set, which has no interior), and the points' largest norm (the round-off rule's unit)."""
    scale = float(np.max(np.linalg.norm(points, axis=1)))
    try:
        hull = ConvexHull(points)
    except QhullError:
        return 0.0, scale
    return max(0.0, float(np.min(-hull.equations[:, -1]))), scale


def _reference(g: GraspBatch, metric: str, edges: int, scale: float) -> tuple[float, float]:
    points = contact_points(g, Model(metric, torque_scale=scale), edges)[0]
    union, unit = _full_hull(points.reshape(-1, 6))
    if metric == "L1" or union <= 0:
        return union, unit
    own, unit = _full_hull(minkowski_points(points))
    return max(union, own), unit


@settings(max_examples=examples(12), deadline=None)
@given(g=inward_grasps(), case=st.sampled_from(MODELS))
def test_cutting_plane_value_equals_the_full_hull(g, case) -> None:
    """C.1: ``|Q_search - Q_hull| <= 1e-12 Q_hull`` (both 0 where the origin is not interior),
    ``Q_hull`` from Qhull on all the points; a ``Q_hull`` within ``tol.roundoff`` of the points'
    scale is round-off, which both report as 0."""
    metric, torsion, edges, scale = case
    batch = _batch(g, torsion)
    got = float(quality_lower(batch, edges, metric=metric, torque_scale=scale)[0])
    want, unit = _reference(batch, metric, edges, scale)
    if got == 0.0 and want <= tol.roundoff * unit:  # both paths report round-off as 0
        return
    assert abs(got - want) <= RELATIVE * want, (got, want)


@settings(max_examples=examples(12), deadline=None)
@given(g=inward_grasps(), case=st.sampled_from(MODELS), seed=st.integers(0, 2**32 - 1))
def test_search_value_is_the_least_support_value_and_attained(g, case, seed) -> None:
    """C.1's chain ``b <= d(P) <= h_P(v)``: the returned value ``d`` (unsigned) is at most
    ``max(0, h_P(u))`` for every unit ``u`` (here 2000 seeded ones and ``+-e_k``), within
    ``1e-12 (1 + d)``, and
    ``h_P(v) - d <= tol.facet_gap * scale`` at the returned normal (a value above the least
    support value, or a normal that does not attain it, fails)."""
    metric, torsion, edges, scale = case
    batch = _batch(g, torsion)
    model = Model(metric, torque_scale=scale)
    points = contact_points(batch, model, edges)[0]
    rule = None if metric == "L1" else model.rule
    found = fs.nearest_facet(points, rule)
    if found is None:  # the caller's full hull answers then (tested above)
        return
    u = np.random.default_rng(seed).normal(size=(2000, 6))
    u = np.concatenate([u / np.linalg.norm(u, axis=1, keepdims=True), np.eye(6), -np.eye(6)])
    h, _ = fs.discrete_support(points, rule, u)
    assert found.value <= max(0.0, h.min()) + 1e-12 * (1 + found.value)
    if found.value > 0:
        attained, _ = fs.discrete_support(points, rule, found.normal[None])
        bound = float(np.max(np.linalg.norm(points, axis=-1)) * points.shape[0])
        assert attained[0] - found.value <= 1e-14 * bound + 1e-15


def test_a_search_that_cannot_close_falls_back_to_the_full_hull(monkeypatch) -> None:
    """With one round allowed the search gives up (None) and Qhull on all the points answers
    (hard contacts under Linf, 729 points): the same values to 1e-12 relative."""
    rng = np.random.default_rng(7)
    direction = rng.normal(size=(6, 3, 3))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    normals = -direction + 0.3 * rng.normal(size=direction.shape)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    batch = GraspBatch(direction, normals, 1.0, np.zeros((6, 3)))
    searched = quality_lower(batch, 8, metric="Linf")
    monkeypatch.setattr(fs, "MAX_ROUNDS", 1)
    assert fs.nearest_facet(contact_points(batch, Model("Linf"), 8)[0], Model("Linf").rule) is None
    fallback = quality_lower(batch, 8, metric="Linf")
    assert np.any(searched > 0)
    np.testing.assert_allclose(fallback, searched, rtol=RELATIVE, atol=0)


def test_soft_fingers_under_linf_at_eight_edges_have_a_value() -> None:
    """Three soft fingers under Linf at l = 8 (19683 Minkowski points: refused before the
    search): ``Q_8^-`` is at least the L1 value (``S ⊆ S_inf``) and at most the certified
    ``Q_inf`` (the inscribed samples lie in the set), within the bracket's width."""
    rng = np.random.default_rng(2)
    direction = rng.normal(size=(3, 3))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    normals = -direction + 0.2 * rng.normal(size=direction.shape)
    g = Grasp(
        direction, normals / np.linalg.norm(normals, axis=-1, keepdims=True), 0.8, np.zeros(3), 0.2
    )
    q8 = quality_lower(g, 8, metric="Linf")
    assert q8 >= quality_lower(g, 8) > 0
    bracket = exact_bracket(g, metric="Linf")
    assert q8 <= bracket.upper + 1e-12


@pytest.mark.parametrize("m, n_points, searched", [(3, 26, True), (3, 8, False), (2, 26, False)])
def test_which_unions_are_searched(m, n_points, searched) -> None:
    """The measured switch (``SEARCH_MIN_POINTS``, ``SEARCH_MIN_CONTACTS``): three soft fingers
    at l = 8 are searched; three hard contacts and a soft parallel jaw are hulled whole."""
    assert fs.worth_searching(m, n_points) is searched
