"""The certified bracket: it contains the classical values, agrees with the exact layer,
and closes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

from graspq_verify import (
    Grasp,
    GraspBatch,
    InvalidArgumentError,
    InvalidGraspError,
    certify,
    exact_bracket,
    quality_lower,
    sample_grasps,
    socp,
    support_function,
    upper_bound,
    verify_certificate,
)
from graspq_verify.model import Model, into_cones

from .strategies import examples, inward_batch, pinch_grasps

HULL_ATOL = 1e-9


@pytest.fixture(scope="module")
def bracketed() -> tuple:
    batch = GraspBatch.from_grasps(
        list(sample_grasps(16, seed=60)) + list(inward_batch(14, mu=0.8, noise=0.2, seed=61))
    )
    return batch, [exact_bracket(g) for g in batch]


def test_brackets_close_to_the_tolerance(bracketed) -> None:
    batch, brackets = bracketed
    assert all(b.converged and b.width <= 1e-6 for b in brackets), [
        b.reason for b in brackets if not b.converged
    ]
    assert sum(b.lower > 0 for b in brackets) >= 5 and sum(b.upper < 0 for b in brackets) >= 5


def test_bracket_contains_the_classical_values(bracketed) -> None:
    """``Q_l^- <= max(0, upper)`` for every ``l`` (Lemma 3.1) and ``max(0, lower) <= Q^+``
    (Algorithm 2)."""
    batch, brackets = bracketed
    plus = upper_bound(batch, restarts=3, iters=300).Q_upper
    for l in (3, 4, 8, 12):
        lower_l = quality_lower(batch, l)
        for k, b in enumerate(brackets):
            assert lower_l[k] <= max(0.0, b.upper) + HULL_ATOL, (l, k)
    for k, b in enumerate(brackets):
        assert max(0.0, b.lower) <= plus[k] + 1e-12, k


def test_bracket_sign_agrees_with_the_force_closure_margin(bracketed) -> None:
    batch, brackets = bracketed
    for g, b in zip(batch, brackets):
        sign = socp.force_closure_margin(g).extra["sign"]
        if b.lower > 1e-6:
            assert sign == "positive"
        if b.upper < -1e-6:
            assert sign == "negative"


def test_bracket_evidence(bracketed) -> None:
    """The direction attains the upper bound; forces or inner points attain the lower bound."""
    batch, brackets = bracketed
    for g, b in zip(batch, brackets):
        assert support_function(g, b.direction) == pytest.approx(b.upper, abs=1e-12)
        if b.lower <= 0:
            F = b.forces
            fn = np.sum(F * g.normals, axis=1)
            assert np.all(np.linalg.norm(F - fn[:, None] * g.normals, axis=1) <= g.mu * fn + 1e-12)
            assert -np.linalg.norm(socp.grasp_matrix(g) @ F.ravel()) == pytest.approx(
                b.lower, abs=1e-15
            )
        else:
            assert b.inner_contact.shape == b.inner_angle.shape and b.inner_contact.size >= 7


def test_marginal_and_flat_grasps() -> None:
    pinch = Grasp.load("examples/pinch_marginal.json")
    b = exact_bracket(pinch)
    assert b.converged and -1e-6 <= b.lower <= 0 <= b.upper <= 1e-6


def test_into_cones_moves_forces_inside() -> None:
    g = sample_grasps(1, seed=3)[0]
    F = np.random.default_rng(0).standard_normal((3, 3))
    F[:, :] += 2 * g.normals  # a positive normal part
    G = into_cones(g, F)
    fn = np.sum(G * g.normals, axis=1)
    assert np.all(np.linalg.norm(G - fn[:, None] * g.normals, axis=1) <= g.mu * fn + 1e-15)
    assert np.sum(fn) == pytest.approx(1.0, abs=1e-15)


def test_bad_arguments() -> None:
    with pytest.raises(InvalidArgumentError, match="^tol"):
        exact_bracket(sample_grasps(1)[0], tol=0.0)
    with pytest.raises(InvalidGraspError, match="^grasp"):
        exact_bracket(sample_grasps(2))


@settings(max_examples=examples(40))
@given(pinch_grasps(extra=1))
def test_pinch_brackets(g) -> None:
    """A pinch has ``q >= 0``: its bracket's upper end is never negative and the exact layer never
    calls it unstable.  When the closed-form supporting direction closes it (method "pinch"),
    ``-1e-12 <= q <= tol``; a force-closure sign then needs ``upper > 0`` (q tiny but positive)."""
    b = exact_bracket(g)
    assert b.upper >= -1e-12
    sign = socp.force_closure_margin(g).extra["sign"]
    assert sign != "negative"
    if b.method == "pinch":
        assert b.converged and -1e-12 <= b.lower <= b.upper <= 1e-6
        if sign == "positive":
            assert b.upper > 0


def test_dupridge_point_sets_still_close() -> None:
    """Grasps of D(2), mu = 1, found by the soak, whose refined inner polytopes stop Qhull's
    default options with QH6271 (a wide merge at a duplicated ridge): numbers 1718 and 1878 of
    2000 with seed 0 (finished by ``C-0``, ``Qs`` or ``Q14``) and 3769 of 20 000 with seed 1 (only
    by ``Q9`` or the 1e-12 pre-merge).  The bracket closes to 1e-6 and its lower bound is
    positive and below the upper one."""
    for n, seed, k in ((2000, 0, 1718), (2000, 0, 1878), (20000, 1, 3769)):
        b = exact_bracket(sample_grasps(n, mu=1.0, seed=seed)[k])
        assert b.converged and 0 < b.lower <= b.upper <= b.lower + 1e-6


def test_a_stalled_bracket_stops_early_and_says_why() -> None:
    """The exactly symmetric example closes its gap by only about 3x per 10 rounds: the bracket
    stops at round 20 (``STALL_AFTER``), not 60, with the rate in its reason; its lower bound is
    still positive and below the upper one (``q > 0`` is proven)."""
    from pathlib import Path

    from graspq_verify.bracket import STALL_AFTER

    g = Grasp.load(Path(__file__).resolve().parents[1] / "examples" / "three_finger_symmetric.json")
    b = exact_bracket(g)
    assert not b.converged and b.rounds == STALL_AFTER and "shrank only" in b.reason
    assert 0 < b.lower < b.upper


def test_supporting_facets_subtracts_the_slack_of_perturbed_facets(monkeypatch) -> None:
    """``supporting_facets`` with a Qhull whose offsets are off by round-off-sized amounts (a fake
    ``ConvexHull`` in ``graspq_verify.qhull`` returning the real facets with the nearest one moved
    out by ``d / 2`` and the farthest moved in by ``d``, ``d = 1e-10``, below the ``1e-9`` rejection
    scale): every returned distance is at most the true distance of its hyperplane,
    ``lambda_k <= max_j <p_j, v_k> + 1e-14`` recomputed from the points, and ``min_k lambda_k`` at
    most the true inscribed radius (scipy's unperturbed hull) + 1e-14.  The farthest facet's
    vertices stick out by ``d``, so the measured slack is ``d`` and every returned distance is the
    reported ``lambda_k - d`` (to 1e-14).  An offset error of ``5e-6`` (far beyond the scale)
    raises ``HullError``."""
    from pathlib import Path

    from scipy.spatial import ConvexHull

    import graspq_verify.qhull as qhull_module
    from graspq_verify.bracket import supporting_facets
    from graspq_verify.classical import wrench_scaling
    from graspq_verify.errors import HullError
    from graspq_verify.wrench import circle_wrenches, contact_frames

    g = Grasp.load(Path(__file__).resolve().parents[1] / "examples" / "three_finger_stable.json")
    frames = contact_frames(g.offsets[None], g.normals[None])[0]
    contact = np.repeat(np.arange(3), 8)
    angle = np.tile(2 * np.pi * np.arange(8) / 8, 3) + 0.3 * contact
    points = circle_wrenches(frames, g.mu, contact, angle)
    assert np.all(wrench_scaling(points) == 1.0)  # Qhull sees the points themselves
    radius = float(np.min(-ConvexHull(points).equations[:, -1]))
    assert radius > 0

    def perturbed(d: float) -> type:
        class Perturbed:
            def __init__(self, pts: np.ndarray, qhull_options: str | None = None) -> None:
                eq = ConvexHull(pts, qhull_options=qhull_options).equations.copy()
                lam = -eq[:, -1]
                eq[np.argmin(lam), -1] -= 0.5 * d  # nearest facet: lambda + d/2 (outward)
                eq[np.argmax(lam), -1] += d  # farthest facet: lambda - d (cuts into the points)
                self.equations = eq

        return Perturbed

    d = 1e-10
    monkeypatch.setattr(qhull_module, "ConvexHull", perturbed(d))
    lam, normals = supporting_facets(points)
    true = np.max(points @ normals.T, axis=0)  # the distance of each returned hyperplane
    assert np.all(lam <= true + 1e-14), float(np.max(lam - true))
    assert float(np.min(lam)) <= radius + 1e-14
    reported = -perturbed(d)(points).equations[:, -1]
    np.testing.assert_allclose(lam, reported - d, rtol=0, atol=1e-14)
    monkeypatch.setattr(qhull_module, "ConvexHull", perturbed(5e-6))
    with pytest.raises(HullError, match="misses a point"):
        supporting_facets(points)

    class Beyond:  # only the nearest facet moved out by d: no point sticks out, the slack is 0
        def __init__(self, pts: np.ndarray, qhull_options: str | None = None) -> None:
            eq = ConvexHull(pts, qhull_options=qhull_options).equations.copy()
            eq[np.argmin(-eq[:, -1]), -1] -= d
            self.equations = eq

    monkeypatch.setattr(qhull_module, "ConvexHull", Beyond)
    lam, normals = supporting_facets(points)
    # a facet reported beyond every point is capped at max_j <p_j, v_k>: min_k lambda_k <= radius
    assert np.all(lam <= np.max(points @ normals.T, axis=0) + 1e-14)
    assert float(np.min(lam)) <= radius + 1e-14


def _independent_facet_distances(points: np.ndarray) -> tuple:
    """Unit facet normals ``v_k`` of ``conv(points)`` by scipy's Qhull (default options, then
    ``Qx C-0`` and ``Qs`` if it stops), checked to support the points to 1e-9, and each normal's
    true distance ``max_j <p_j, v_k>``: computed without the package."""
    from scipy.spatial import ConvexHull, QhullError

    for options in (None, "Qx C-0", "Qs"):
        try:
            eq = ConvexHull(points, qhull_options=options).equations
        except QhullError:
            continue
        length = np.linalg.norm(eq[:, :-1], axis=1)
        normals, lam = eq[:, :-1] / length[:, None], -eq[:, -1] / length
        true = np.max(points @ normals.T, axis=0)
        assert np.all(np.abs(true - lam) <= 1e-9), float(np.max(np.abs(true - lam)))
        return normals, true
    raise AssertionError("Qhull failed on the evidence polytope under every option set")


def _assert_lower_below_own_facets(g: Grasp, b, label) -> None:
    """``lower <= min_k max_j <p_j, v_k> + 1e-12`` over the facets of the evidence polytope, and
    ``lower <= min_k h_S(v_k) + 1e-12`` (each unit ``v_k`` bounds ``q`` from above)."""
    from graspq_verify.wrench import circle_wrenches, contact_frames

    frames = contact_frames(g.offsets[None], g.normals[None])[0]
    points = circle_wrenches(frames, g.mu, b.inner_contact, b.inner_angle)
    normals, true = _independent_facet_distances(points)
    assert b.lower <= float(np.min(true)) + 1e-12, (label, b.lower, float(np.min(true)))
    assert b.lower <= float(np.min(support_function(g, normals))) + 1e-12, label


def test_bracket_lower_bounds_are_below_their_own_facets() -> None:
    """For 160 seeded grasps (140 of D(2) at ``mu = 1``, 20 of ``inward_batch``): every bracket has
    ``lower <= upper`` and ``upper = h_S(direction)`` to 1e-12, and every one with ``lower > 0`` has
    ``lower <= min_k max_j <p_j, v_k> + 1e-12`` over the facets ``v_k`` of its own evidence polytope
    (points rebuilt from ``inner_contact`` / ``inner_angle``, hull recomputed by scipy) and
    ``lower <= min_k h_S(v_k) + 1e-12``."""
    batch = GraspBatch.from_grasps(
        list(sample_grasps(140, mu=1.0, seed=170)) + list(inward_batch(20, mu=0.8, seed=171))
    )
    assert _brackets_below_their_own_facets(batch, range(len(batch))) >= 15


def _brackets_below_their_own_facets(batch: GraspBatch, which, **options) -> int:
    """Check ``lower <= upper``, ``upper = h_S(direction)`` (1e-12) and, for ``lower > 0``, the
    bounds by the evidence's own facets on the grasps ``which``; returns how many had
    ``lower > 0``."""
    positive = 0
    for k in which:
        g = batch[k]
        b = exact_bracket(g, **options)
        assert b.lower <= b.upper, k
        assert abs(support_function(g, b.direction) - b.upper) <= 1e-12, k
        if b.lower > 0:
            positive += 1
            _assert_lower_below_own_facets(g, b, k)
    return positive


def test_early_round_lower_bounds_are_below_their_own_facets() -> None:
    """The same inequalities after two cutting-plane rounds (``max_rounds=2``), where the nearest
    facets of the small polytopes are far apart, on those of 400 grasps of D(2) (``mu = 1``) and
    40 of ``inward_batch`` that a 20-step rejection does not decide: ``lower <= upper``,
    ``upper = h_S(direction)`` to 1e-12, and for ``lower > 0`` the bound by the evidence's own
    facets and by ``h_S`` of their normals (both + 1e-12)."""
    from graspq_verify import reject_unstable

    batch = GraspBatch.from_grasps(
        list(sample_grasps(400, mu=1.0, seed=170)) + list(inward_batch(40, mu=0.8, seed=171))
    )
    open_ = np.flatnonzero(~reject_unstable(batch, max_iter=20).unstable)
    assert _brackets_below_their_own_facets(batch, open_, max_rounds=2) >= 50


def test_pinch_at_tiny_scales_keeps_its_bracket_ordered() -> None:
    """Regression (issue 13): a pinch whose coordinates include components near 1e-174 and a third
    contact near 1e-168 (found by fresh draws) gave the "converged" bracket ``[-0.0, -2.9e-190]``:
    the computed ``h_S(u)`` fell below the computed lower end by round-off.  ``h_S(u) >= <u, G F>
    >= -|G F|`` in exact arithmetic, so the bracket is now ``-1e-12 <= lower <= upper <= tol``,
    with no negative zero, and the certificate is ``marginal`` and re-checks."""
    axis = [0.8701362502903042, 8.64351252892462e-174, 0.4928112274803904]
    contacts = [
        [0.7155796392203865, 7.108221930739264e-174, 0.40527639234260165],
        [-0.7155796392203865, -7.108221930739264e-174, -0.40527639234260165],
        [-2.250060719483871e-168, 1.5636838922213628e-168, 1.9327e-318],
    ]
    normals = [
        -np.asarray(axis),
        np.asarray(axis),
        [0.9967374492969064, 6.851678140109565e-183, 0.08071218724019902],
    ]
    g = Grasp(np.array(contacts), np.array(normals), 0.5)
    b = exact_bracket(g)
    assert b.method == "pinch" and b.converged
    assert -1e-12 <= b.lower <= b.upper <= 1e-6 and not np.signbit(b.lower)
    cert = certify(g)
    assert cert.verdict == "marginal" and verify_certificate(g, cert)


def _tilted_jaws(n: int, seed: int) -> list[Grasp]:
    """Soft-finger jaws 3 cm apart with noisy contacts and normals (torsion 0.005, lambda 20):
    the first inner polytope of many does not hold the origin though the grasp is stable."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        c = np.array([[0, 0.03, 0], [0, -0.03, 0]]) + rng.normal(0, 0.005, (2, 3))
        nrm = np.array([[0, -1.0, 0], [0, 1.0, 0]]) + rng.normal(0, 0.1, (2, 3))
        out.append(Grasp(c, nrm / np.linalg.norm(nrm, axis=1, keepdims=True), 0.5, torsion=0.005))
    return out


def test_a_stable_grasp_outside_the_first_polytope_is_bracketed_without_the_long_rejection(
    monkeypatch,
) -> None:
    """Stable jaws whose first polytope misses the origin: a few cutting-plane rounds put it
    inside (``PROBE_ROUNDS``), so the 1000-step rejection does not run; the bracket still
    closes and contains the classical values, ``Q_8^- <= max(0, upper)`` and
    ``max(0, lower) <= Q_8^+`` (Lemma 3.1: the inscribed and circumscribed discretisations)."""
    from graspq_verify import bracket, quality_outer
    from graspq_verify.model import frames_of

    long_runs: list[int] = []
    reject = bracket.reject_unstable

    def recording(g, max_iter, model):
        if max_iter > bracket.QUICK_REJECT:
            long_runs.append(max_iter)
        return reject(g, max_iter=max_iter, model=model)

    monkeypatch.setattr(bracket, "reject_unstable", recording)
    model = Model(torque_scale=20.0)

    def first_distance(g: Grasp) -> float:
        inner = bracket._first_polytope(g, frames_of(g.as_batch(), model), model)[1]
        assert inner is not None and inner.lam is not None
        return float(inner.lam.min())

    outside = [g for g in _tilted_jaws(80, seed=7) if first_distance(g) <= 0][:6]
    probed = 0
    for g in outside:
        runs = len(long_runs)
        br = exact_bracket(g, model=model)
        assert br.converged and br.width <= 1e-6, br.reason
        lo, hi = quality_lower(g, 8, model=model), quality_outer(g, 8, model=model)
        assert lo <= max(0.0, br.upper) + HULL_ATOL and max(0.0, br.lower) <= hi + HULL_ATOL
        if br.lower > 0:
            probed += 1
            assert len(long_runs) == runs  # decided by the probe
    assert probed >= 3


def test_two_soft_fingers_bracket_by_the_closed_form_as_by_qhull(monkeypatch) -> None:
    """Jaws with exactly opposite normals and tilted ones (both rank 5, C.2): the bracket whose
    inner polytope's facets come from C.2 (``pair_facets.union_facets``, used in every round)
    and the one from Qhull (``ENABLED = False``) bracket the same ``q``: ``max(lower) <=
    min(upper) + 1e-12``, both closed to 1e-6; the certificate re-checks
    (``verify_certificate``)."""
    from graspq_verify import bracket, pair_facets

    solved: list[bool] = []
    union = pair_facets.union_facets

    def counting(*args, **kwargs):
        found = union(*args, **kwargs)
        solved.append(found is not None)
        return found

    monkeypatch.setattr(pair_facets, "union_facets", counting)
    model = Model(torque_scale=20.0)
    opposite = [
        Grasp([[0, w, 0.004], [0, -w, -0.002]], [[0, -1.0, 0], [0, 1.0, 0]], mu, torsion=0.005)
        for w, mu in ((0.03, 0.5), (0.05, 1.0), (0.02, 0.3))
    ]
    for g in opposite + _tilted_jaws(3, seed=11):
        solved.clear()
        on = bracket.exact_bracket(g, model=model)
        assert solved and all(solved)
        monkeypatch.setattr(pair_facets, "ENABLED", False)
        off = bracket.exact_bracket(g, model=model)
        monkeypatch.setattr(pair_facets, "ENABLED", True)
        assert on.converged and off.converged, (on.reason, off.reason)
        assert max(on.lower, off.lower) <= min(on.upper, off.upper) + 1e-12
        assert verify_certificate(g, certify(g, model=model))


def test_linf_support_cuts_skip_directions_with_no_positive_contact() -> None:
    """Linf cuts at directions of which some have every ``h_i <= 0`` (no atom: their support
    point would be the origin) and some do not: the groups of the others are numbered densely,
    each returned point is the sum of its group's atoms (``Atoms.points``) and one per direction
    with an atom.  (The probe of an unstable grasp met such a set of directions.)"""
    from graspq_verify.model import frames_of, support_cuts
    from graspq_verify.model.evidence import support_atoms

    up = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])  # pushed from above only
    g = Grasp(up, -up, 0.5)
    frames = frames_of(g.as_batch(), Model(metric="Linf"))
    rng = np.random.default_rng(3)
    v = rng.normal(size=(2, 6))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    # +z (no contact can pull) four times first: with the others' groups not renumbered, the
    # first drawn direction's would be group 4 of at most three atoms
    v = np.concatenate([np.repeat(np.eye(6)[2:3], 4, axis=0), v])
    per = support_atoms(frames, v)[1]
    none = np.all(per <= 0, axis=1)
    assert np.all(none[:4]) and not np.all(none)
    _, new, atoms = support_cuts(frames, v, np.full(len(v), -np.inf))
    assert atoms.group is not None and len(new) == int(np.sum(~none))
    assert np.array_equal(np.unique(atoms.group), np.arange(len(new)))
    np.testing.assert_allclose(atoms.points(frames), new, rtol=0, atol=1e-12)


def test_linf_brackets_of_grasps_with_no_discretised_quality() -> None:
    """Grasps of D(2) with ``Q_8^- = 0`` under Linf (unstable or marginal): each bracket is
    ordered and contains ``Q_8^-``, ``Q_8^- <= max(0, upper)`` (Lemma 3.1), and closes."""
    pool = sample_grasps(400, 3, 2.0, 1.0, seed=0)
    q8 = quality_lower(pool, 8, metric="Linf")
    for k in np.flatnonzero(q8 == 0)[:20]:
        br = exact_bracket(pool[int(k)], metric="Linf")
        assert br.lower <= br.upper and br.converged, br.reason
        assert q8[k] <= max(0.0, br.upper) + HULL_ATOL
