"""One test per claim of the paper (Pokorny & Kragic 2013); each states the inequality it checks.

Later issues add the exact-layer checks (the SOCP values of q and h_S).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from graspq_verify import (
    Grasp,
    GraspBatch,
    contact_radius,
    error_bound,
    grasp_distance,
    lipschitz_constant,
    quality_lower,
    quality_outer,
    reject_unstable,
    rotation_to_normal,
    sample_grasps,
    socp,
    support_function,
    support_subgradient,
    upper_bound,
)
from graspq_verify.classical import polytope_wrenches
from graspq_verify.sampling import fig3_grasp, perturb
from graspq_verify.wrench import adjoint

from .strategies import directions, grasps, inward_batch

#: Qhull computes facet offsets to about 1e-15 on coordinates of order 1; comparisons of two
#: hulls allow this much.
HULL_ATOL = 1e-9


# --- Lemma 3.5: sup_{x in C(n)} <x, w> = <n, w> + mu ||n x w||, hence h_S in closed form --------


def _circle_points(normal: np.ndarray, mu: float, k: int) -> np.ndarray:
    """``k`` equally spaced points of the friction circle C(n), from an arbitrary tangent basis."""
    helper = np.eye(3)[np.argmin(np.abs(normal))]
    t1 = np.cross(normal, helper)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(normal, t1)
    phi = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    return normal + mu * (np.cos(phi)[:, None] * t1 + np.sin(phi)[:, None] * t2)


@given(grasps(m=3), directions())
def test_lemma_3_5_closed_form_is_the_maximum_over_the_circles(g: Grasp, u: np.ndarray) -> None:
    """``0 <= h_S(u) - max_{sampled x} <u, w_i(x)> <= max_i mu ||v_i^t|| (1 - cos(pi / K))``.

    The closed form is an upper bound of every sampled value (it is the supremum), and a
    K-point sampling of a circle misses the supremum by at most the chord sag above.
    """
    k = 4096
    sampled = -np.inf
    for c, n in zip(g.offsets, g.normals):
        x = _circle_points(n, g.mu, k)
        w = np.concatenate([x, np.cross(c, x)], axis=1)
        sampled = max(sampled, float(np.max(w @ u)))
    h = support_function(g, u)
    v = adjoint(g.offsets[None], u[None, None])[0, 0]  # (m, 3)
    vt = v - np.sum(v * g.normals, axis=1, keepdims=True) * g.normals
    sag = g.mu * np.linalg.norm(vt, axis=1).max() * (1.0 - np.cos(np.pi / k))
    assert h >= sampled - 1e-12
    assert h - sampled <= sag + 1e-12


@given(grasps(m=3), directions())
def test_lemma_3_5_gradient_matches_finite_differences_where_smooth(
    g: Grasp, u: np.ndarray
) -> None:
    """Where one contact attains ``h_S`` with a gap and ``n_i x v_i != 0``, ``grad h_S`` equals
    central differences.

    Central differences with step ``s`` err by ``O(s^2 |h'''|)``; with ``||n_i x v_i|| >= 0.05``
    and the maximum unique by ``0.05``, ``s = 1e-6`` leaves an error far below ``1e-6``.
    """
    from graspq_verify.wrench import contact_support

    per_contact = contact_support(
        g.offsets[None], g.normals[None], np.array([g.mu]), u[None, None]
    )[0, 0]
    top = np.sort(per_contact)
    i = int(np.argmax(per_contact))
    v = adjoint(g.offsets[None], u[None, None])[0, 0, i]
    tangential = np.linalg.norm(np.cross(g.normals[i], v))
    # only smooth points of h_S: there Lemma 3.5's gradient formula applies
    assume(top[-1] - top[-2] >= 0.05 and tangential >= 0.05)
    step = 1e-6
    fd = np.array(
        [
            (support_function(g, u + step * e) - support_function(g, u - step * e)) / (2 * step)
            for e in np.eye(6)
        ]
    )
    np.testing.assert_allclose(support_subgradient(g, u), fd, atol=1e-6)


# --- Lemma 3.1 (lower half): S_l^- ⊂ S_kl^- ⊂ S ⊂ S_l^+ ------------------------------------------

NESTED = [(3, 6), (4, 8), (3, 12), (5, 10)]


@pytest.mark.parametrize("l, kl", NESTED)
def test_lemma_3_1_q_l_grows_along_nested_edge_sets(l: int, kl: int) -> None:
    """``Q_l^- <= Q_kl^-`` when the l edges are among the kl edges (``l | kl``).

    With ``f_j`` at angles ``2 pi j / l`` the l-gon's vertices are vertices of the kl-gon, so
    ``S_l^- ⊆ S_kl^-``.  (For ``l`` not dividing ``kl`` the sets do not nest.)
    """
    batch = sample_grasps(300, seed=11 + l, mu=1.0)
    q_l, q_kl = quality_lower(batch, l), quality_lower(batch, kl)
    assert np.all(q_l <= q_kl + HULL_ATOL), np.max(q_l - q_kl)
    assert np.any(q_l > 0)  # the check is not vacuous


@pytest.mark.parametrize("l", [3, 4, 8])
@pytest.mark.parametrize("mu", [0.5, 1.0])
def test_lemma_3_1_inscribed_below_circumscribed(l: int, mu: float) -> None:
    """``0 <= Q_l^+ - Q_l^- <= mu (1 + r)(1/cos(pi/l) - 1)``.

    ``S_l^- ⊂ S ⊂ S_l^+``; every point of the outer polygon lies within ``mu (1/cos(pi/l) - 1)``
    of the inner one, so Lemma 3.2's argument bounds the gap of the inscribed radii.
    """
    batch = sample_grasps(300, seed=5, mu=mu) if mu == 1.0 else inward_batch(300, mu=mu, seed=5)
    lower, outer = quality_lower(batch, l), quality_outer(batch, l)
    gap_bound = mu * (1.0 + contact_radius(batch)) * (1.0 / np.cos(np.pi / l) - 1.0)
    assert np.all(lower <= outer + HULL_ATOL)
    assert np.all(outer - lower <= gap_bound + HULL_ATOL)
    assert np.any(outer > 0)


# --- Lemma 3.2: |Q_l^- - Q| <= Err(r, l) = mu (1 + r)(1 - cos(pi / l)) ---------------------------


@pytest.mark.parametrize("mu", [0.5, 1.0])
def test_lemma_3_2_error_bound(mu: float) -> None:
    """``0 <= Q_L^- - Q_l^- <= Err(r, l)`` for ``L = 24`` and every ``l | L``, on random grasps.

    ``Q_l^- <= Q_L^- <= Q`` (Lemma 3.1) and ``Q - Q_l^- <= Err(r, l)`` (Lemma 3.2) give it,
    with ``r = max_i ||c_i - z||`` per grasp.
    """
    batch = sample_grasps(120, seed=100, mu=mu) if mu == 1.0 else inward_batch(120, mu=mu, seed=1)
    fine = quality_lower(batch, 24)
    assert np.any(fine > 0)
    for l in (3, 4, 6, 8, 12):
        coarse = quality_lower(batch, l)
        err = error_bound(contact_radius(batch), l, mu)
        assert np.all(fine - coarse >= -HULL_ATOL), l
        assert np.all(fine - coarse <= err + HULL_ATOL), (l, np.max(fine - coarse - err))


# --- Lemma 3.4 / Theorem 3.3: the edge assignment is continuous except at -e3 -------------------


@given(st.floats(-0.9, 1.0), st.floats(0.0, 2 * np.pi), st.floats(0.0, 2 * np.pi))
def test_lemma_3_4_assignment_is_continuous_away_from_the_south_pole(
    z: float, phi: float, psi: float
) -> None:
    """``||R(n + s d) - R(n)|| / s`` converges as ``s -> 0`` (R is differentiable, hence
    continuous).

    For ``n_z >= -0.9`` the difference quotients at ``s = 1e-5`` and ``s = 1e-7`` agree to
    ``1e-3`` relative (a jump would make the second one 100 times larger).
    """
    n = np.array([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])
    tangent = np.cross(n, [np.cos(psi), np.sin(psi), 0.3])
    tangent /= np.linalg.norm(tangent)

    def quotient(s: float) -> float:
        moved = np.cos(s) * n + np.sin(s) * tangent  # a geodesic step of length s
        return np.linalg.norm(rotation_to_normal(moved) - rotation_to_normal(n)) / s

    q1, q2 = quotient(1e-5), quotient(1e-7)
    assert abs(q1 - q2) <= 1e-3 * max(q1, 1e-3)
    assert np.allclose(rotation_to_normal(n) @ [0, 0, 1], n, atol=1e-12)


def _rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


@given(st.floats(1e-6, 1e-2), st.floats(0.0, 2 * np.pi), st.floats(0.0, 2 * np.pi))
def test_lemma_3_4_limits_at_the_south_pole_depend_on_the_direction(
    eps: float, t1: float, t2: float
) -> None:
    """Near ``-e3``, ``R(n(eps, theta)) = exp((pi - eps) xi_(-sin theta, cos theta, 0))`` (the
    paper's formula).

    Its limit ``2 v v^T - I`` depends on ``theta``: two approach directions give limits at
    Frobenius distance ``2 sqrt(2) |sin(theta_1 - theta_2)|`` — no continuous extension exists
    (Theorem 3.3) — and ``R(-e3)`` is the ``theta = pi/2`` limit ``diag(1, -1, -1)``.
    """

    def limit(t: float) -> np.ndarray:
        v = np.array([-np.sin(t), np.cos(t), 0.0])
        return 2 * np.outer(v, v) - np.eye(3)

    for t in (t1, t2):
        v = np.array([-np.sin(t), np.cos(t), 0.0])
        n = np.array([np.sin(eps) * np.cos(t), np.sin(eps) * np.sin(t), -np.cos(eps)])
        np.testing.assert_allclose(rotation_to_normal(n), _rodrigues(v, np.pi - eps), atol=1e-9)
        assert np.linalg.norm(rotation_to_normal(n) - limit(t)) <= 2 * eps + 1e-9
    gap = np.linalg.norm(limit(t1) - limit(t2))
    assert gap == pytest.approx(2 * np.sqrt(2) * abs(np.sin(t1 - t2)), abs=1e-12)
    np.testing.assert_allclose(
        rotation_to_normal(np.array([0.0, 0.0, -1.0])), limit(np.pi / 2), atol=1e-15
    )


def test_theorem_3_3_fig3_limits_of_q3_depend_on_the_approach_angle() -> None:
    """Fig. 3: ``lim_{eps -> 0} Q_3(g(eps, theta))`` exists for each ``theta`` but depends on it.

    Along each approach the values at ``eps = 1e-6 .. 1e-8`` (either side) settle within
    ``spread``; the three limits differ from each other by more than 100 spreads, and only
    the ``theta = pi/2`` limit equals ``Q_3`` at ``eps = 0`` (where ``n_3 = -e3`` and
    ``R(-e3)`` is that limit).
    """
    thetas = (-3 * np.pi / 4, np.pi / 2, 3 * np.pi / 4)
    epsilons = (1e-6, 1e-7, 1e-8, -1e-8, -1e-7, -1e-6)
    values = np.array([[quality_lower(fig3_grasp(e, t), 3) for e in epsilons] for t in thetas])
    at_pole = quality_lower(fig3_grasp(0.0, 0.0), 3)
    spread = np.max(values.max(axis=1) - values.min(axis=1)) + 1e-12
    limits = values.mean(axis=1)
    pairwise = np.abs(limits[:, None] - limits[None, :])[np.triu_indices(3, 1)]
    assert np.all(pairwise > 100 * spread), (limits, spread)
    assert abs(limits[1] - at_pole) <= spread
    assert abs(limits[0] - at_pole) > 100 * spread and abs(limits[2] - at_pole) > 100 * spread
    assert np.all(values > 0)


# --- Theorem 3.6 (first part): q is invariant under a common translation ------------------------


@given(grasps(m=3, mu=st.just(1.0)), st.lists(st.floats(-3, 3), min_size=3, max_size=3))
def test_theorem_3_6_translation_invariance(g: Grasp, shift: list) -> None:
    """``Q_l^-(g + t) = Q_l^-(g)`` and ``h_S`` unchanged when contacts and centre move together."""
    t = np.array(shift)
    moved = Grasp(g.contacts + t, g.normals, g.mu, g.center_of_mass + t)
    assert quality_lower(moved, 4) == pytest.approx(quality_lower(g, 4), abs=HULL_ATOL)
    u = np.eye(6)
    np.testing.assert_allclose(support_function(moved, u), support_function(g, u), atol=1e-12)


# --- Lemma 3.7: q >= 0 iff min_{|u| <= 1} h_S(u) = 0; Algorithm 1 rejects only with a witness --


@pytest.mark.parametrize("method", ["paper", "minnorm"])
def test_lemma_3_7_stable_grasps_are_never_rejected(method: str) -> None:
    """``Q_l^- > 0  =>  q > 0  =>  h_S(u) >= 0`` on the unit ball: no grasp with ``Q_8^- > 0`` is
    rejected."""
    batch = GraspBatch.from_grasps(
        list(sample_grasps(300, seed=31)) + list(inward_batch(300, mu=0.5, seed=2))
    )
    stable = quality_lower(batch, 8) > 0
    assert stable.sum() >= 40
    result = reject_unstable(batch, method=method)
    assert not np.any(result.unstable[stable])


@pytest.mark.parametrize("method", ["paper", "minnorm"])
def test_lemma_3_7_rejected_grasps_have_negative_q(method: str) -> None:
    """A rejected grasp has ``|u| <= 1`` and ``h_S(u) < 0``, so ``q <= h_S(u / |u|) < 0`` and every
    ``Q_l^- = 0``.

    The witness is re-evaluated here by ``support_function``, and the consequence ``Q_l^- = 0``
    is checked by Qhull, a method that shares nothing with the subgradient code.
    """
    batch = sample_grasps(300, seed=32)
    result = reject_unstable(batch, method=method)
    rows = np.flatnonzero(result.unstable)
    assert rows.size > 150
    u = result.witness[rows]
    assert np.all(np.linalg.norm(u, axis=1) <= 1 + 1e-12)
    h = support_function(batch.subset(rows), u)
    assert np.all(h < 0)
    np.testing.assert_allclose(
        result.q_upper[rows], h / np.linalg.norm(u, axis=1), rtol=1e-12, atol=1e-14
    )
    assert np.all(quality_lower(batch.subset(rows), 8) == 0.0)


# --- Lemma 3.1 (upper half): Q_l^- <= Q <= Q^+ with Q^+ from Algorithm 2 ------------------------


def test_lemma_3_1_q_l_below_algorithm_2() -> None:
    """``Q_l^- <= Q <= Q^+ = max(0, q^+)`` for every ``l``; ``q^+ = h_S(u)`` at a unit ``u`` is
    ``>= q``."""
    batch = GraspBatch.from_grasps(
        list(sample_grasps(60, seed=33)) + list(inward_batch(60, mu=0.5, seed=3))
    )
    plus = upper_bound(batch, restarts=3, iters=300, seed=0)
    assert np.all(np.abs(np.linalg.norm(plus.witness, axis=1) - 1) < 1e-12)
    np.testing.assert_allclose(support_function(batch, plus.witness), plus.q_upper, atol=1e-12)
    positives = 0
    for l in (3, 4, 6, 8, 12):
        lower = quality_lower(batch, l)
        assert np.all(lower <= plus.Q_upper + HULL_ATOL), (l, np.max(lower - plus.Q_upper))
        positives += int(np.sum(lower > 0))
    assert positives > 20


# --- The exact layer (SOCP over the circular cones) ---------------------------------------------


def test_lemma_3_5_closed_form_equals_the_socp() -> None:
    """``|h_S^closed(u) - h_S^SOCP(u)| <= 1e-7`` (Clarabel's gap tolerance is 1e-9 relative)."""
    batch = sample_grasps(15, seed=50)
    rng = np.random.default_rng(50)
    for g in batch:
        for u in rng.standard_normal((3, 6)):
            res = socp.support_function(g, u)
            assert res.optimal
            assert res.value == pytest.approx(support_function(g, u), abs=1e-7)


def _exact_bracket_positive(g: Grasp, l: int = 24) -> tuple:
    """``(lower, upper)`` on ``Q`` from the exact layer for a force-closure grasp.

    Lower: the inscribed radius of ``l`` points per friction circle, each certified in ``S``
    (``socp.contains_ball``).  Upper: ``rho(u)`` along the unit normal of that polytope's
    nearest facet (``socp.ray_length``).
    """
    from scipy.spatial import ConvexHull

    contact = np.repeat(np.arange(g.m), l)
    angle = np.tile(2 * np.pi * np.arange(1, l + 1) / l, g.m)
    points = socp.circle_wrenches(g, contact, angle)
    ball = socp.contains_ball(g, 0.0, points, contact, angle)
    assert ball.extra["contained"] is True
    hull = ConvexHull(points)
    nearest = hull.equations[np.argmin(-hull.equations[:, -1]), :-1]
    rho = socp.ray_length(g, nearest)
    assert rho.optimal
    return ball.value, rho.value


def test_lemma_3_1_exactly() -> None:
    """Every vertex of ``S_l^-`` lies in ``S`` (SOCP membership), and ``Q_l^- <= Q <= Q_l^+`` with
    ``Q`` from the exact layer: ``Q = 0`` where the force-closure sign is negative, else
    ``lower <= Q <= upper`` certified as in ``_exact_bracket_positive``."""
    batch = GraspBatch.from_grasps(
        list(sample_grasps(10, seed=51)) + list(inward_batch(12, mu=0.8, noise=0.2, seed=52))
    )
    checked_positive = 0
    for g in batch:
        for w in polytope_wrenches(g, 5)[0]:
            assert socp.contains_wrench(g, w).extra["contained"] is True
        sign = socp.force_closure_margin(g).extra["sign"]
        inner = {l: quality_lower(g, l) for l in (3, 4, 6, 8)}
        outer = {l: quality_outer(g, l) for l in (3, 4, 6, 8)}
        if sign == "negative":
            assert all(v == 0.0 for v in inner.values())
        elif sign == "positive":
            lower, upper = _exact_bracket_positive(g)
            assert all(v <= upper + HULL_ATOL for v in inner.values())
            assert all(v >= lower - HULL_ATOL for v in outer.values())
            checked_positive += 1
    assert checked_positive >= 3


def test_theorem_3_6_lipschitz_bound() -> None:
    """``|q(g) - q(g')| <= L d(g, g')``, ``L = (1 + mu)(1 + r)``, on pairs of nearby grasps.

    Where both are unstable (negative force-closure sign), ``q = -dist(0, S)`` exactly (SOCP,
    to 1e-8).  Where ``q > 0``, certified brackets stand in: ``lower(g) - upper(g') <= L d``.
    """
    rng = np.random.default_rng(53)
    base = list(sample_grasps(12, seed=53)) + list(inward_batch(10, mu=0.8, noise=0.2, seed=54))
    exact_pairs = bracket_pairs = 0
    for g in base:
        for step in (1e-3, 1e-2):
            h = perturb(g, step, rng)
            L = lipschitz_constant(max(contact_radius(g), contact_radius(h)), g.mu)
            d = grasp_distance(g, h)
            signs = [socp.force_closure_margin(x).extra["sign"] for x in (g, h)]
            if signs == ["negative", "negative"]:
                qg = -socp.distance_to_wrench_set(g).value
                qh = -socp.distance_to_wrench_set(h).value
                assert abs(qg - qh) <= L * d + 2e-8
                exact_pairs += 1
            elif signs == ["positive", "positive"]:
                (lo_g, up_g), (lo_h, up_h) = _exact_bracket_positive(g), _exact_bracket_positive(h)
                assert lo_g - up_h <= L * d + HULL_ATOL and lo_h - up_g <= L * d + HULL_ATOL
                bracket_pairs += 1
    assert exact_pairs >= 10 and bracket_pairs >= 3


def test_force_closure_sign_agrees_with_qhull_and_algorithm_1() -> None:
    """``Q_l^- > 1e-6  =>  sign = positive``; rejected by Algorithm 1 (``h_S(u) < 0``)  =>
    ``sign = negative``."""
    batch = GraspBatch.from_grasps(
        list(sample_grasps(40, seed=55)) + list(inward_batch(20, mu=0.8, noise=0.2, seed=56))
    )
    q8 = quality_lower(batch, 8)
    rejected = reject_unstable(batch, method="paper").unstable
    assert q8.max() > 1e-6 and rejected.any()
    for k, g in enumerate(batch):
        sign = socp.force_closure_margin(g).extra["sign"]
        if q8[k] > 1e-6:
            assert sign == "positive", k
        if rejected[k]:
            assert sign == "negative", k
