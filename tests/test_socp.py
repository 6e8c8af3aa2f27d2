"""The exact layer: both paths agree, statuses are reported, certificates mean what they say."""

from __future__ import annotations

import numpy as np
import pytest

from graspq_verify import (
    Grasp,
    InvalidArgumentError,
    InvalidGraspError,
    hull_quality,
    quality_lower,
    reject_unstable,
    sample_grasps,
    socp,
    support_function,
)
from graspq_verify.hull import polytope_wrenches

from .fakes import FakeSolution, failing_solver
from .strategies import inward_batch

#: Two solves of the same program by Clarabel (tolerances 1e-9) agree to this.
PATH_ATOL = 1e-6


@pytest.fixture(scope="module")
def grasps() -> list:
    return list(sample_grasps(12, seed=40)) + list(inward_batch(8, mu=0.5, seed=41))


def test_paths_agree(grasps) -> None:
    rng = np.random.default_rng(0)
    for g in grasps:
        u = rng.standard_normal(6)
        u /= np.linalg.norm(u)
        for fn, args in (
            (socp.support_function, (u,)),
            (socp.ray_length, (u,)),
            (socp.distance_to_wrench_set, ()),
            (socp.force_closure_margin, ()),
        ):
            fast, ref = fn(g, *args, path="fast"), fn(g, *args, path="cvxpy")
            assert fast.optimal and ref.optimal, (fn.__name__, fast.status, ref.status)
            assert fast.value == pytest.approx(ref.value, abs=PATH_ATOL), fn.__name__
        assert (
            socp.force_closure_margin(g).extra["sign"]
            == socp.force_closure_margin(g, path="cvxpy").extra["sign"]
        )


def test_distance_certificates(grasps) -> None:
    """``G F`` is a point of ``S`` at distance ``dist``; the dual direction has ``h_S = -dist`` (to
    tolerance)."""
    for g in grasps:
        res = socp.distance_to_wrench_set(g)
        assert res.optimal
        if res.value > 1e-6:
            h = support_function(g, res.dual)  # an upper bound on q = -dist
            assert abs(h + res.value) <= 1e-8
            # the forces satisfy the constraints of S
            n_part = np.sum(res.forces * g.normals, axis=1)
            tangential = np.linalg.norm(res.forces - n_part[:, None] * g.normals, axis=1)
            assert np.all(tangential <= g.mu * n_part + 1e-8) and np.sum(n_part) == pytest.approx(
                1, abs=1e-8
            )


def test_membership() -> None:
    g = sample_grasps(1, seed=5)[0]
    vertices = polytope_wrenches(g, 6)[0]
    for w in vertices:
        assert socp.contains_wrench(g, w).extra["contained"] is True
    far = 10 * vertices[0]
    res = socp.contains_wrench(g, far)
    assert res.extra["contained"] is False and res.value > 1.0
    assert support_function(g, res.dual) == pytest.approx(
        far @ res.dual - res.value, abs=1e-7
    )  # it separates
    assert socp.contains_wrench(g, np.zeros(6), with_origin=True).extra["contained"] is True


def test_ray_length_bounds_q_from_above() -> None:
    """``Q_l^- <= Q <= rho(u)`` for unit ``u``; ``rho(u) u`` lies in ``W``."""
    batch = inward_batch(10, mu=0.6, seed=7)
    lower = quality_lower(batch, 8)
    rng = np.random.default_rng(1)
    for g, q in zip(batch, lower):
        for _ in range(3):
            u = rng.standard_normal(6)
            u /= np.linalg.norm(u)
            rho = socp.ray_length(g, u)
            assert rho.value >= q - 1e-9
            assert socp.contains_wrench(g, rho.value * u, with_origin=True).extra["contained"]


def test_force_closure_sign_on_special_grasps() -> None:
    pinch = Grasp([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5)
    res = socp.force_closure_margin(pinch)
    assert res.extra["rank"] == 5 and res.extra["sign"] == "zero" and res.value > 0
    single = Grasp([[0, 0, 1]], [[0, 0, -1]], 0.5)
    assert socp.force_closure_margin(single).extra["sign"] == "negative"
    stable = Grasp.load("examples/three_finger_stable.json")
    res = socp.force_closure_margin(stable)
    assert res.extra["sign"] == "positive"
    G = socp.grasp_matrix(stable)
    np.testing.assert_allclose(G @ res.forces.ravel(), 0, atol=1e-8)  # internal forces


def test_contains_ball_certifies_the_inner_polytope() -> None:
    g = Grasp.load("examples/three_finger_stable.json")
    contact = np.repeat(np.arange(3), 16)
    angle = np.tile(2 * np.pi * np.arange(1, 17) / 16, 3)
    points = socp.circle_wrenches(g, contact, angle)
    q16 = quality_lower(g, 16)
    yes = socp.contains_ball(g, 0.99 * q16, points, contact, angle)
    assert yes.extra["contained"] is True and yes.value == pytest.approx(q16, abs=1e-9)
    assert socp.contains_ball(g, 1.01 * q16, points, contact, angle).extra["contained"] is False
    tampered = points.copy()
    tampered[0] *= 1.5  # no longer a point of S
    res = socp.contains_ball(g, 0.5 * q16, tampered, contact, angle)
    assert res.extra["contained"] is False and not res.extra["members"][0]


@pytest.fixture
def fresh_solvers():
    """Fault injection replaces Clarabel's solver class: no persistent solver may outlive it."""
    socp.reset_solvers()
    yield
    socp.reset_solvers()


@pytest.mark.parametrize(
    "status", ["InsufficientProgress", "NumericalError", "MaxIterations", "AlmostSolved"]
)
def test_solver_failures_are_reported_not_turned_into_numbers(
    monkeypatch, fresh_solvers, status: str
) -> None:
    import clarabel

    monkeypatch.setattr(clarabel, "DefaultSolver", failing_solver(status))
    g = sample_grasps(1, seed=1)[0]
    for res in (
        socp.distance_to_wrench_set(g),
        socp.support_function(g, np.eye(6)[0]),
        socp.ray_length(g, np.eye(6)[0]),
        socp.force_closure_margin(g),
        socp.contains_wrench(g, np.zeros(6)),
    ):
        assert res.status == status and not res.optimal and res.value is None
        assert res.attempts == (status,) * 3  # the first try and both retries
    assert socp.force_closure_margin(g).extra["sign"] == "undecided"
    assert socp.contains_wrench(g, np.zeros(6)).extra["contained"] is None


def test_a_failed_first_attempt_is_retried_and_recorded(monkeypatch, fresh_solvers) -> None:
    import clarabel

    real = clarabel.DefaultSolver
    calls = []

    def flaky(P, q, A, b, cones, settings):
        calls.append(settings.tol_gap_abs)
        if len(calls) == 1:

            class Once:
                def update(self, **data) -> None:
                    pass

                def solve(self):
                    return FakeSolution("InsufficientProgress", A.shape[1], A.shape[0])

            return Once()
        return real(P, q, A, b, cones, settings)

    monkeypatch.setattr(clarabel, "DefaultSolver", flaky)
    g = sample_grasps(1, seed=1)[0]
    res = socp.distance_to_wrench_set(g)
    assert res.optimal and res.attempts == ("InsufficientProgress", "Solved")
    assert calls[0] == socp.SETTINGS["tol_gap_abs"] and calls[1] > calls[0]


def test_cvxpy_solver_errors_are_reported(monkeypatch) -> None:
    import cvxpy as cp

    def broken(self, *args, **kwargs):
        raise cp.error.SolverError("injected")

    monkeypatch.setattr(cp.Problem, "solve", broken)
    res = socp.distance_to_wrench_set(sample_grasps(1, seed=1)[0], path="cvxpy")
    assert not res.optimal and res.value is None and res.status.startswith("solver_error")


def test_bad_arguments() -> None:
    g = sample_grasps(1)[0]
    with pytest.raises(InvalidArgumentError, match="^u"):
        socp.support_function(g, np.ones(5))
    with pytest.raises(InvalidArgumentError, match="^path"):
        socp.distance_to_wrench_set(g, path="slow")
    with pytest.raises(InvalidGraspError, match="^grasp"):
        socp.distance_to_wrench_set(sample_grasps(2))
    with pytest.raises(InvalidArgumentError, match="^points"):
        socp.contains_ball(g, 0.1, np.zeros((3, 6)))
    assert hull_quality(g, 8).value.shape == (1,)
    assert reject_unstable(g).unstable.shape == (1,)


@pytest.mark.parametrize("mu", [0.1, 0.3, 1.0, 2.5])
def test_friction_scaling_agrees_across_closed_form_and_both_paths(mu: float) -> None:
    """At ``mu`` in {0.1, 0.3, 1, 2.5} (the cones' ``mu <F_i, n_i>`` is built separately by each
    path): ``|h_fast(u) - h(u)| <= 1e-7`` and ``|h_cvxpy(u) - h(u)| <= 1e-7`` against Lemma 3.5's
    closed form ``h``, for seeded unit ``u``; the distance, force-closure margin and ray length of
    the fast (direct Clarabel) path equal the cvxpy path's to ``PATH_ATOL``; and where
    ``dist(0, S) > 1e-6`` the fast path's dual direction has ``|h(dual) + dist| <= 1e-7``."""
    grasps = list(sample_grasps(2, mu=mu, seed=150)) + list(
        inward_batch(2, mu=mu, noise=0.2, seed=151)
    )
    rng = np.random.default_rng(152)
    for g in grasps:
        assert g.mu == mu
        u = rng.standard_normal((3, 6))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        closed = support_function(g, u)
        for k in range(3):
            fast = socp.support_function(g, u[k], path="fast")
            ref = socp.support_function(g, u[k], path="cvxpy")
            assert fast.optimal and ref.optimal
            assert abs(fast.value - closed[k]) <= 1e-7, (mu, k, fast.value, closed[k])
            assert abs(ref.value - closed[k]) <= 1e-7, (mu, k, ref.value, closed[k])
        for fn, args in (
            (socp.distance_to_wrench_set, ()),
            (socp.force_closure_margin, ()),
            (socp.ray_length, (u[0],)),
        ):
            fast, ref = fn(g, *args, path="fast"), fn(g, *args, path="cvxpy")
            assert fast.optimal and ref.optimal, (fn.__name__, fast.status, ref.status)
            assert abs(fast.value - ref.value) <= PATH_ATOL, (fn.__name__, fast.value, ref.value)
        dist = socp.distance_to_wrench_set(g)
        if dist.value > 1e-6:
            assert abs(support_function(g, dist.dual) + dist.value) <= 1e-7
