"""The certified minimum friction (``minimum_friction.py``): brackets that contain the closed forms,
ends re-checked independently by the SOCPs, evidence that cannot be forged."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspq_verify import Grasp, certify, sample_grasps, socp
from graspq_verify.errors import InvalidArgumentError, InvalidGraspError
from graspq_verify.minimum_friction import (
    MinFriction,
    check_min_friction,
    contact_limits,
    min_friction,
    verify_min_friction,
    with_friction,
    witness_separates,
)
from graspq_verify.model import Model, frames_of

from .strategies import examples

TOL = 1e-6


def _soft_pair(
    theta1: float, theta2: float, torsion: float = 0.01, coplanar: bool = True
) -> tuple[Grasp, float]:
    """Two soft fingers at (+-1, 0, 0) whose inward normals make angles theta_i with the line
    through them; in the xy-plane both (``coplanar``), or the second tilted in the xz-plane."""
    n1 = np.array([np.cos(theta1), np.sin(theta1), 0.0])  # from (-1,0,0) towards +x
    if coplanar:
        n2 = np.array([-np.cos(theta2), -np.sin(theta2), 0.0])
    else:
        n2 = np.array([-np.cos(theta2), 0.0, np.sin(theta2)])
    g = Grasp([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [n1, n2], mu=0.5, torsion=torsion)
    return g, max(math.tan(theta1), math.tan(theta2))


@settings(max_examples=examples(12), deadline=None)
@given(
    st.floats(0.05, 1.2),
    st.floats(0.05, 1.2),
    st.floats(0.001, 0.5),
)
def test_two_soft_fingers_bracket_the_larger_tangent(t1: float, t2: float, gamma: float) -> None:
    """Normals coplanar with the line through two soft fingers: ``mu* = max_i tan(theta_i)``
    exactly, whatever the torsion (docs/theory.md, "Minimum friction": an internal force's
    tilt off the line is normal to that plane, so it only adds tangential force).  Checked:
    ``lower <= max tan <= upper`` to 1e-9 of round-off, ``upper - lower <= tol``."""
    g, expected = _soft_pair(t1, t2, gamma)
    result = min_friction(g, TOL)
    assert result.status == "bracketed", result.reason
    assert result.lower - 1e-9 <= expected <= result.upper + 1e-9
    assert result.width <= TOL
    assert verify_min_friction(g, result)


@settings(max_examples=examples(8), deadline=None)
@given(st.floats(0.2, 1.2), st.floats(0.2, 1.2))
def test_torsion_can_do_with_less_than_the_line_condition(t1: float, t2: float) -> None:
    """Normals not coplanar with the line: the line strictly inside both cones is sufficient
    (Nguyen: ``upper <= max tan + tol``) but not necessary, since torsional moments can
    balance forces tilted towards the normals: with ``gamma = 0.5`` the bracket lies below
    ``max tan`` by more than 1e-4 (a bound at the line condition would be too tight)."""
    g, expected = _soft_pair(t1, t2, 0.5, coplanar=False)
    result = min_friction(g, TOL)
    assert result.status == "bracketed", result.reason
    assert result.upper <= expected + TOL
    assert result.upper < expected - 1e-4
    assert verify_min_friction(g, result)


def test_two_hard_contacts_need_infinite_friction() -> None:
    """No friction closes two hard contacts (or one): ``inf`` with the reason, re-checked."""
    g, _ = _soft_pair(0.3, 0.2, torsion=0.0)
    result = min_friction(g)
    assert result.status == "infinite" and result.lower == result.upper == math.inf
    assert "two hard contacts" in result.reason
    assert verify_min_friction(g, result)
    one = Grasp([[1.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0]], mu=0.5)
    assert min_friction(one).status == "infinite"


@pytest.fixture(scope="module")
def d2_results() -> list[tuple[Grasp, MinFriction]]:
    batch = sample_grasps(40, m=3, r=2.0, mu=1.0, seed=11)
    return [(g, min_friction(g, TOL)) for g in batch]


def test_brackets_close_and_re_check(d2_results: list[tuple[Grasp, MinFriction]]) -> None:
    """On D(2) grasps every result re-checks, and nearly all close to ``tol`` (the rest are
    ``undecided`` with the reason: never an unproven end)."""
    closed = 0
    for g, result in d2_results:
        assert verify_min_friction(g, result, tol=TOL), check_min_friction(g, result)
        assert 0.0 <= result.lower <= result.upper
        if result.status == "bracketed":
            closed += 1
            assert result.upper - result.lower <= TOL
        else:
            assert result.reason
    assert closed >= 0.9 * len(d2_results)


def test_ends_agree_with_the_force_closure_socp(
    d2_results: list[tuple[Grasp, MinFriction]],
) -> None:
    """Independently of the evidence: the force-closure SOCP margin is > 0 at ``upper + 2 tol``
    and < 0 at ``lower - 2 tol`` (its sign is decided beyond ``MARGIN_TOL``)."""
    for g, result in d2_results:
        if result.status != "bracketed" or result.lower < 4 * TOL:
            continue
        lam = result.evidence["torque_scale"]
        above = socp.force_closure_margin(
            with_friction(g, result.upper + 2 * TOL), torque_scale=lam
        )
        below = socp.force_closure_margin(
            with_friction(g, result.lower - 2 * TOL), torque_scale=lam
        )
        assert above.extra["sign"] == "positive", (result.lower, result.upper, above)
        assert below.extra["sign"] in ("negative", "zero"), (result.lower, result.upper, below)


def test_ends_agree_with_certified_quality(d2_results: list[tuple[Grasp, MinFriction]]) -> None:
    """``q > 0`` (certified stable) at ``1.01 upper`` and ``q <= 0`` (not stable) at
    ``0.99 lower``: the minimum friction is where the quality of Lemma 3.5 changes sign."""
    for g, result in d2_results[:6]:
        if result.status != "bracketed" or result.lower == 0.0:
            continue
        assert certify(with_friction(g, 1.01 * result.upper)).verdict == "stable"
        assert certify(with_friction(g, 0.99 * result.lower)).verdict in ("unstable", "marginal")


def test_pinch_axes_are_attained() -> None:
    """The pinch-axis bound ``mu* >= min_{i != j,k} l_i`` (torque about the line through two
    hard contacts, docs/theory.md "Minimum friction") is sound and attained: on some D(2) grasps
    the bracket closes at it, with the axis as the witness (a tighter bound would fail here)."""
    batch = sample_grasps(60, m=3, r=2.0, mu=1.0, seed=5)
    attained = 0
    for g in batch:
        result = min_friction(g, TOL)
        witness = result.evidence["witness"]
        if result.status == "bracketed" and witness is not None and "through" in witness:
            attained += 1
            assert verify_min_friction(g, result)
    assert attained >= 3


def test_the_result_depends_on_the_shape_of_the_friction_only() -> None:
    """Scaling every ``mu_i`` by ``c`` leaves ``s`` unchanged (``mu_i(s) = s mu_i / max mu``),
    to within the bracket's width (the weights may differ by an ulp)."""
    g = sample_grasps(3, m=3, r=1.0, mu=1.0, seed=2)[1]
    shaped = Grasp(g.contacts, g.normals, mu=[0.2, 0.5, 1.0])
    scaled = Grasp(g.contacts, g.normals, mu=[0.6, 1.5, 3.0])
    a, b = min_friction(shaped), min_friction(scaled)
    assert a.status == b.status == "bracketed"
    assert a.lower <= b.upper and b.lower <= a.upper
    assert a.weights == pytest.approx([0.2, 0.5, 1.0], abs=1e-15)


def test_rigid_motions_keep_the_minimum_friction() -> None:
    """``mu*`` is a property of the grasp's geometry: translating and rotating everything
    (contacts, normals, centre of mass) moves the bracket by round-off only (within 2 tol)."""
    g = sample_grasps(5, m=3, r=1.5, mu=1.0, seed=9)[3]
    rng = np.random.default_rng(4)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    shift = rng.normal(size=3)
    moved = Grasp(g.contacts @ q.T + shift, g.normals @ q.T, g.mu, g.center_of_mass @ q.T + shift)
    a, b = min_friction(g), min_friction(moved)
    assert a.status == b.status == "bracketed"
    assert abs(a.lower - b.lower) <= 2 * TOL and abs(a.upper - b.upper) <= 2 * TOL


def _forge(result: MinFriction, **changes: object) -> MinFriction:
    forged = copy.deepcopy(result)
    for key, value in changes.items():
        setattr(forged, key, value)
    return forged


def test_forged_results_are_refused(d2_results: list[tuple[Grasp, MinFriction]]) -> None:
    """A tighter end than the evidence proves, a witness or forces moved, another grasp, a
    false 'infinite': each is refused by the check (no solver)."""
    g, result = next((g, r) for g, r in d2_results if r.status == "bracketed" and r.lower > 0.1)
    assert verify_min_friction(g, result)
    width = result.upper - result.lower
    higher = _forge(result, lower=result.lower + 10 * width, upper=result.upper + 10 * width)
    assert not verify_min_friction(g, higher)
    lower_upper = _forge(result, upper=result.lower - 10 * width, lower=result.lower - 11 * width)
    assert not verify_min_friction(g, lower_upper)
    raised = _forge(result, lower=result.upper)  # lower end beyond its witness
    raised.width, raised.converged = 0.0, True
    assert not verify_min_friction(g, raised)
    shifted = copy.deepcopy(result)
    shifted.evidence["forces"] = (np.asarray(shifted.evidence["forces"]) * [1, -1, 1]).tolist()
    assert not verify_min_friction(g, shifted)
    other = Grasp(g.contacts + 0.01, g.normals, g.mu, g.center_of_mass)
    assert not verify_min_friction(other, result)
    fake = _forge(result, status="infinite", lower=math.inf, upper=math.inf, width=math.inf)
    assert not verify_min_friction(g, fake)
    assert not verify_min_friction(g, MinFriction.from_json(higher.to_json()))
    assert verify_min_friction(g, MinFriction.from_json(result.to_json()))


def test_witnesses_are_decided_exactly() -> None:
    """The pinch axis separates exactly at its own limit (a floating-point ``u`` could not: the
    two contacts on the axis have ``h_i = 0``), and not a hair above it."""
    g = Grasp(
        [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.3]],
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], np.array([0.0, -1.0, 0.2]) / np.hypot(1.0, 0.2)],
        mu=1.0,
    )
    # the third contact's torque about the x axis through the first two: v = e_x x c_3
    axis = {"anchor": 0, "through": 1}
    v = np.cross([2.0, 0.0, 0.0], g.contacts[2] - g.contacts[0])
    n = g.normals[2]
    vn = v @ n
    limit = abs(vn) / np.linalg.norm(v - vn * n)
    # the third contact's torque about the axis is negative for b = c_1 - c_0 (anchor 0,
    # through 1) when <v, n> > 0, so the separating orientation is the other one
    separating = {"anchor": 1, "through": 0} if vn > 0 else axis
    other = axis if separating is not axis else {"anchor": 1, "through": 0}
    assert witness_separates(g, separating, 0.999999 * limit, 1.0)
    assert not witness_separates(g, other, 0.5 * limit, 1.0)
    assert not witness_separates(g, separating, 1.000001 * limit, 1.0)
    # the same axis as a floating-point u = (0, +-e_x): z = 0 lies on the axis, so this u has
    # the exact zeros at the two contacts, and its closed-form limit for the third is the same
    frames = frames_of(g.as_batch(), Model("L1", 1.0))
    limits = [
        contact_limits(frames, np.ones(3), sign * np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0]))[2]
        for sign in (1.0, -1.0)
    ]
    assert max(limits) == pytest.approx(limit, rel=1e-12)


def test_bad_input() -> None:
    g = sample_grasps(1, m=3, r=1.0, mu=1.0, seed=0)[0]
    with pytest.raises(InvalidArgumentError, match="tol"):
        min_friction(g, tol=-1.0)
    with pytest.raises(InvalidArgumentError, match="mu_max"):
        min_friction(g, mu_max=float("nan"))
    with pytest.raises(InvalidGraspError, match="grasp"):
        min_friction("not a grasp")  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="min_friction"):
        MinFriction.from_json("[1, 2]")


def _unit(v: list[float]) -> np.ndarray:
    arr = np.asarray(v, dtype=float)
    return arr / np.linalg.norm(arr)


def test_nearly_collinear_contacts_end_undecided_or_bracketed() -> None:
    """Found by review: four contacts collinear up to round-off, and a pinch with a third
    contact 3e-7 from its line, once sent a trial friction to infinity.  Now each result
    re-checks, with an upper end only where internal forces prove one."""
    rng = np.random.default_rng(5)
    c = np.outer(rng.normal(size=4), _unit(list(rng.normal(size=3))))
    line = Grasp(c, [_unit(list(x)) for x in rng.normal(size=(4, 3))], 1.0)
    near = Grasp(
        [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 3e-7, -2e-7]],
        [_unit([1, 0.05, -0.02]), _unit([-1, 0.1, 0.03]), _unit([0.3, -0.5, 0.8])],
        1.0,
    )
    for g in (line, near):
        result = min_friction(g)
        assert verify_min_friction(g, result)
        if result.status != "bracketed":
            assert result.reason


def test_statuses_need_finite_tolerances(d2_results: list[tuple[Grasp, MinFriction]]) -> None:
    """Found by review: ``tolerance = inf`` made ``upper = inf`` look 'bracketed'; an
    'infinite' result with a negative width passed.  Both are refused now."""
    g, result = d2_results[0]
    forged = _forge(result, tolerance=math.inf, upper=math.inf, width=math.inf, lower=0.0)
    forged.status, forged.converged = "bracketed", True
    assert not verify_min_friction(g, forged)
    pair, _ = _soft_pair(0.3, 0.2, torsion=0.0)
    honest = min_friction(pair)
    assert verify_min_friction(pair, honest)
    for bad in ({"width": -3.0}, {"converged": True}, {"tolerance": float("nan")}):
        assert not verify_min_friction(pair, _forge(honest, **bad))
    with pytest.raises(InvalidArgumentError, match="lower"):
        MinFriction.from_json(
            result.to_json().replace(f'"lower": {result.lower!r}', '"lower": 1' + "0" * 400)
        )


# --- on meshes (the objects extra) ------------------------------------------------------------


def test_a_tilted_jaw_across_a_box_needs_the_tangent_of_its_tilt() -> None:
    """Soft jaws closing along ``(cos phi, sin phi, 0)`` on the faces ``x = +-a`` of a box: both
    inward normals are ``-+e_x``, coplanar with the closing line, so ``mu* = tan phi`` exactly
    (docs/theory.md M5); along ``e_x`` (``phi = 0``) any friction will do: ``[0, tol/2]``."""
    import trimesh

    from graspq_verify.objects import load_object, parallel_jaw

    box = load_object(trimesh.creation.box(extents=[0.08, 0.3, 0.3]))
    for phi in (0.0, 0.1, 0.35, 0.6):
        axis = [math.cos(phi), math.sin(phi), 0.0]
        g = parallel_jaw(box, [0.0, 0.01, 0.02], axis, width=0.3, mu=0.5, torsion=0.002)
        result = min_friction(g, TOL)
        assert result.status == "bracketed", result.reason
        assert result.lower - 1e-9 <= math.tan(phi) <= result.upper + 1e-9
        assert verify_min_friction(g, result)


def test_an_offset_jaw_across_a_cylinder() -> None:
    """Jaws along ``e_x`` at height ``d`` across a cylinder of radius ``R`` (256 facets) touch
    where the inward normal makes ``asin(d / R)`` with the line: ``mu* = d / sqrt(R^2 - d^2)``
    up to the facets' angle (the hit facet's normal is within ``pi / 256`` of the radius)."""
    import trimesh

    from graspq_verify.objects import load_object, parallel_jaw

    R = 0.05
    cylinder = load_object(trimesh.creation.cylinder(radius=R, height=0.2, sections=256))
    for d in (0.005, 0.02, 0.035):
        g = parallel_jaw(cylinder, [0.0, d, 0.0], [1.0, 0.0, 0.0], width=0.2, torsion=0.002)
        result = min_friction(g, TOL)
        theta = math.asin(d / R)
        slack = math.pi / 256 / math.cos(theta + math.pi / 256) ** 2  # d tan / d theta
        assert result.status == "bracketed"
        assert verify_min_friction(g, result)
        assert abs(result.upper - math.tan(theta)) <= slack
        assert abs(result.lower - math.tan(theta)) <= slack


def test_brackets_on_a_ycb_object_agree_with_the_socp() -> None:
    """Every sampled grasp of one YCB object (soft jaws and 3-contact surface grasps): force
    closure by the SOCP margin at ``upper + 2 tol`` (``s > MARGIN_TOL``), none at
    ``lower - 2 tol`` (``s <= MARGIN_TOL``)."""
    import warnings

    from graspq_verify.objects import load_object, sample_antipodal, sample_surface_grasps

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = load_object("ycb:006_mustard_bottle")
    jaws = sample_antipodal(obj, 15, mu=0.5, seed=1, torsion=0.003)
    surface = sample_surface_grasps(obj, 15, m=3, mu=0.5, seed=1)
    checked = 0
    for g in [*jaws, *surface]:
        result = min_friction(g, TOL)
        assert verify_min_friction(g, result)
        if result.status != "bracketed":
            continue
        lam = result.evidence["torque_scale"]
        above = socp.force_closure_margin(
            with_friction(g, result.upper + 2 * TOL), torque_scale=lam
        )
        assert above.extra["sign"] == "positive"
        if result.lower > 2 * TOL:
            below = socp.force_closure_margin(
                with_friction(g, result.lower - 2 * TOL), torque_scale=lam
            )
            # below a pinch axis' bound the margin is exactly 0 (the pinching pair balances with
            # the third contact unloaded), which the SOCP reports within MARGIN_TOL as undecided
            assert below.extra["sign"] != "positive"
            assert below.value is None or below.value <= socp.MARGIN_TOL
        checked += 1
    assert checked >= 25


def _separation_cvxpy(g: Grasp, s: float, lam: float) -> float | None:
    """The search's separation program written again in cvxpy from the grasp itself (force
    space, no frames): ``max sum r_i`` with ``sum a_i = 1``, ``a_i - r_i >= |(s w_i v_t,
    gamma_i lam <b, n_i>)|``, ``r >= 0``, where ``v_i = a + lam b x (c_i - z)`` for ``u = (a,
    b)`` and ``a_i = -<v_i, n_i>``; None when infeasible."""
    import cvxpy as cp

    from graspq_verify.minimum_friction import friction_weights

    u = cp.Variable(6)
    r = cp.Variable(g.m)
    w = friction_weights(g)
    cons, total = [r >= 0], 0
    for i in range(g.m):
        arm = lam * (g.contacts[i] - g.center_of_mass)
        # v = a + lam b x arm_i = a - [arm_i]_x b
        cross = np.array([[0, -arm[2], arm[1]], [arm[2], 0, -arm[0]], [-arm[1], arm[0], 0]])
        v = u[:3] - cross @ u[3:]
        n = g.normals[i]
        a = -(n @ v)
        tangential = v - n * (n @ v)
        parts = [s * w[i] * tangential]
        if g.contact_torsion[i] > 0:
            parts.append(cp.reshape(g.contact_torsion[i] * lam * (n @ u[3:]), (1,), order="C"))
        cons.append(cp.norm(cp.hstack(parts)) <= a - r[i])
        total = total + a
    cons.append(total == 1)
    problem = cp.Problem(cp.Maximize(cp.sum(r)), cons)
    problem.solve(solver=cp.CLARABEL)
    return None if problem.status in ("infeasible", "infeasible_inaccurate") else problem.value


def test_the_search_program_agrees_with_a_cvxpy_formulation() -> None:
    """``friction._separating`` (Clarabel matrices from the model's frames) against the same
    program written in cvxpy from the grasp's forces: infeasible together, and where feasible
    its solution's objective ``sum_i (a_i - |...|)`` equals cvxpy's optimum to 1e-6."""
    from graspq_verify.minimum_friction import (
        _frames,
        _separating,
        friction_weights,
        normalising_scale,
    )

    batch = sample_grasps(8, m=3, r=2.0, mu=1.0, seed=13)
    soft, _ = _soft_pair(0.4, 0.7, 0.05, coplanar=False)
    checked = 0
    for g in [*batch, soft]:
        result = min_friction(g)
        if result.status != "bracketed" or result.lower < 1e-3:
            continue
        lam = normalising_scale(g)
        frames, w = _frames(g, lam), friction_weights(g)
        for s in (0.5 * result.lower, 0.95 * result.lower, 1.05 * result.upper + 1e-3):
            outcome, u = _separating(frames, w, s)
            reference = _separation_cvxpy(g, s, lam)
            if s > result.upper:
                assert outcome in ("closed", "failed") and reference is None
                continue
            assert outcome == "separated" and reference is not None
            y0, yt, y3 = frames.coordinates(u[None])
            radial = s * w * np.hypot(yt[0, :, 0], yt[0, :, 1])
            if y3 is not None:
                radial = np.hypot(radial, frames.torsion[0] * y3[0])
            assert float(np.sum(-y0[0] - radial)) == pytest.approx(reference, abs=1e-6)
            checked += 1
    assert checked >= 10  # separated trials on at least 5 grasps, the soft pair among them


def test_a_relative_tolerance_closes_large_minimum_frictions() -> None:
    """Three of the five grasps of ``sample_grasps(300, seed=0)`` that end undecided at an
    absolute 1e-6 (docs/theory.md), mu* between 80 and 600, where the solvers' resolution (a few
    1e-8 of mu*) leaves the absolute 1e-6 undecided: ``rtol = 1e-6`` brackets each to a width
    ``<= 1e-6 lower`` (the stated ``tolerance``), the result re-checks, and the two proven
    brackets overlap (both hold mu*: ``max(lowers) <= min(uppers)``)."""
    batch = sample_grasps(300, seed=0).subset(np.array([75, 113, 228]))
    for g in batch:
        absolute = min_friction(g)
        relative = min_friction(g, rtol=1e-6)
        assert absolute.status == "undecided" and absolute.lower > 50.0, absolute.reason
        assert relative.status == "bracketed", relative.reason
        assert relative.tolerance == 1e-6 * relative.lower
        assert relative.width <= 1e-6 * relative.lower
        assert verify_min_friction(g, relative)
        assert not verify_min_friction(g, relative, tol=1e-6)  # issued wider than 1e-6
        assert max(absolute.lower, relative.lower) <= min(absolute.upper, relative.upper)
    small = sample_grasps(1, seed=3)[0]  # below 1/rtol the absolute width rules
    assert min_friction(small, rtol=1e-9).tolerance == 1e-6


@pytest.mark.parametrize("rtol", [-0.1, 1.0, float("nan"), [1e-6, 1e-6], True])
def test_bad_relative_tolerance(rtol: object) -> None:
    with pytest.raises(InvalidArgumentError, match="^rtol"):
        min_friction(sample_grasps(1, seed=3)[0], rtol=rtol)  # type: ignore[arg-type]


def test_the_result_does_not_depend_on_what_the_thread_solved_before() -> None:
    """``min_friction(g)`` is a function of ``g``: the same grasps bracketed in one order, and
    again in the reverse order after certifying others on the same thread, give bitwise equal
    ends and evidence (each call starts from fresh SOCP solvers; a reused solver's answer
    drifts in the last digits, which without the reset changed every result's evidence here)."""
    batch = list(sample_grasps(16, m=3, r=2.0, mu=1.0, seed=23))
    forwards = [min_friction(g, TOL) for g in batch[:12]]
    for g in batch[12:]:
        certify(g)
    backwards = [min_friction(g, TOL) for g in reversed(batch[:12])][::-1]
    for a, b in zip(forwards, backwards, strict=True):
        assert (a.lower, a.upper, a.status) == (b.lower, b.upper, b.status)
        assert a.evidence == b.evidence
