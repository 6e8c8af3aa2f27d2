"""The exact layer: both paths agree, statuses are reported, certificates mean what they say."""

from __future__ import annotations

import numpy as np
import pytest

from graspq_verify import (
    Grasp,
    InvalidArgumentError,
    InvalidGraspError,
    hull_quality,
    model,
    quality_lower,
    reject_unstable,
    sample_grasps,
    socp,
    support_function,
    wrench,
)
from graspq_verify.classical import polytope_wrenches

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
    for g, kw in (
        (sample_grasps(1, seed=1)[0], {}),
        (model_grasps(1, seed=2)[0], {"metric": "Linf", "torque_scale": 3.0}),
    ):
        for res in (
            socp.distance_to_wrench_set(g, **kw),
            socp.support_function(g, np.eye(6)[0], **kw),
            socp.ray_length(g, np.eye(6)[0], **kw),
            socp.force_closure_margin(g, **kw),
            socp.contains_wrench(g, np.zeros(6), **kw),
        ):
            assert res.status == status and not res.optimal and res.value is None
            assert res.attempts == (status,) * 3  # the first try and both retries
            assert res.forces is None and "moments" not in res.extra
        assert socp.force_closure_margin(g, **kw).extra["sign"] == "undecided"
        assert socp.contains_wrench(g, np.zeros(6), **kw).extra["contained"] is None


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
    assert len(res.attempts) == 3  # the first try and both retries


def test_cvxpy_path_retries_a_failed_attempt(monkeypatch) -> None:
    """Like the fast path, the cvxpy path retries with ``RETRY_SETTINGS`` and records each."""
    import cvxpy as cp

    real, calls = cp.Problem.solve, []

    def flaky(self, *args, **kwargs):
        calls.append(kwargs.get("tol_feas"))
        if len(calls) == 1:
            raise cp.error.SolverError("injected")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(cp.Problem, "solve", flaky)
    g = model_grasps(1, seed=3)[0]
    res = socp.support_function(g, np.eye(6)[0], path="cvxpy", metric="Linf")
    assert res.optimal and res.attempts == ("solver_error: injected", "optimal")
    assert calls == [socp.SETTINGS["tol_feas"], None]  # then Clarabel's default tolerances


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


# --- contact models: per-contact mu, soft fingers, torque scale, the Linf metric ---------------

#: Relative accuracy of an SOCP value against a closed form, in units of the wrench scale.
MODEL_RTOL = 1e-7
TORQUE_SCALES = (0.3, 1.0, 3.0)


def model_grasps(n: int, seed: int, soft: bool = True) -> list[Grasp]:
    """Seeded grasps, often force closure (``inward_batch``), with ``mu_i`` in ``[0.2, 1.5]`` per
    contact and, when ``soft``, torsion ``gamma_i`` 0 at contact 0, in ``[0.05, 0.5]`` at contact
    1 and either at contact 2 (so hard and soft contacts mix, and some grasp has two soft)."""
    rng = np.random.default_rng(seed)
    batch = inward_batch(n, mu=1.0, noise=0.3, seed=seed)
    out = []
    for k, g in enumerate(batch):
        mu = rng.uniform(0.2, 1.5, 3)
        torsion = np.zeros(3)
        if soft:
            torsion[1] = rng.uniform(0.05, 0.5)
            torsion[2] = 0.0 if k % 2 else rng.uniform(0.05, 0.5)
        out.append(Grasp(g.contacts, g.normals, mu, g.center_of_mass, torsion))
    return out


def unit_directions(k: int, seed: int) -> np.ndarray:
    u = np.random.default_rng(seed).standard_normal((k, 6))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def closed_forms(g: Grasp, metric: str, torque_scale: float, u: np.ndarray):
    """``h_i(u)`` per contact ``(k, m)`` (``model.frames_of``) and the wrench scale."""
    mod = model.model_of(metric, torque_scale)
    frames = model.frames_of(g.as_batch(), mod)
    h_i = frames.repeat(len(u)).contact_support(u)
    signed = frames.repeat(len(u)).support(u)[0]
    return h_i, signed, float(model.wrench_scale(g.as_batch(), mod)[0])


def assert_in_cones(
    g: Grasp, forces: np.ndarray, moments: np.ndarray, margin: float = 0.0, atol: float = 1e-8
) -> None:
    """``|(F_t, (mu_i / gamma_i) tau_i)| <= mu_i F_n - margin`` (``tau_i = 0`` where ``gamma_i =
    0``): at ``margin = 0``, ``|F_t|^2 / mu_i^2 + tau_i^2 / gamma_i^2 <= F_n^2``."""
    fn = np.sum(forces * g.normals, axis=1)
    ft = np.linalg.norm(forces - fn[:, None] * g.normals, axis=1)
    mu, gamma = g.contact_mu, g.contact_torsion
    assert np.all(moments[gamma == 0] == 0)
    scaled = np.where(gamma > 0, mu * moments / np.where(gamma > 0, gamma, 1.0), 0.0)
    assert np.all(np.hypot(ft, scaled) <= mu * fn - margin + atol), (ft, moments, fn, margin)


def primal_wrench(g: Grasp, res, torque_scale: float) -> np.ndarray:
    """``G x`` from the returned forces and moments (``model.wrench_matrix``)."""
    G, soft = model.wrench_matrix(g.as_batch(), model.model_of("L1", torque_scale))
    x = np.concatenate([res.forces.ravel(), res.extra["moments"][soft]])
    return G[0] @ x


def test_programs_use_the_model_wrench_matrix() -> None:
    """The programs' ``G`` is ``model.wrench_matrix`` bit for bit (hard grasps take a shortcut
    around the batch), the first round's ``grasp_matrix`` with the defaults, and its rank is
    ``grasp_matrix_rank``'s for every torque scale."""
    for g in model_grasps(2, seed=370) + model_grasps(2, seed=371, soft=False):
        for scale in TORQUE_SCALES:
            mod = model.model_of("L1", scale)
            G, soft = model.wrench_matrix(g.as_batch(), mod)
            setup = socp.GraspSetup(g, mod)
            np.testing.assert_array_equal(setup.G, G[0])
            np.testing.assert_array_equal(setup.soft, soft)
            rank = socp.grasp_matrix_rank(g, torque_scale=scale)
            assert rank == socp.grasp_matrix_rank(g) == np.linalg.matrix_rank(G[0])
        if not g.has_torsion:
            np.testing.assert_array_equal(socp.GraspSetup(g, model.DEFAULT).G, socp.grasp_matrix(g))


@pytest.mark.parametrize("torque_scale", TORQUE_SCALES)
@pytest.mark.parametrize("metric", ["L1", "Linf"])
def test_support_matches_the_model_closed_form(metric: str, torque_scale: float) -> None:
    """For grasps with per-contact ``mu`` and mixed hard / soft contacts, on both paths:
    the SOCP ``h(u)`` equals the closed form (``model.frames_of(...).support``: ``max_i h_i``
    for L1, ``sum_i max(0, h_i)`` for Linf, which is ``support`` wherever some ``h_i > 0``) to
    ``1e-7`` of the wrench scale; the returned forces and moments lie in the cones and attain
    the value (``<u, G x>``); the duals are ``h_S(u)`` (L1) and ``max(0, h_i(u))`` (Linf)."""
    u = unit_directions(3, seed=300)
    for g in model_grasps(3, seed=301):
        h_i, signed, scale = closed_forms(g, metric, torque_scale, u)
        for k in range(len(u)):
            expected = h_i[k].max() if metric == "L1" else np.maximum(h_i[k], 0.0).sum()
            if h_i[k].max() > 0:
                assert signed[k] == pytest.approx(expected, abs=1e-12 * scale)
            for path in socp.PATHS:
                res = socp.support_function(
                    g, u[k], path=path, metric=metric, torque_scale=torque_scale
                )
                assert res.optimal, (path, res.status)
                assert abs(res.value - expected) <= MODEL_RTOL * scale, (path, res.value, expected)
                assert_in_cones(g, res.forces, res.extra["moments"])
                wrench = primal_wrench(g, res, torque_scale)
                assert u[k] @ wrench == pytest.approx(res.value, abs=1e-9 * scale)
                duals = [expected] if metric == "L1" else np.maximum(h_i[k], 0.0)
                np.testing.assert_allclose(res.dual, duals, atol=1e-6 * scale)


def test_linf_support_dominates_l1_support() -> None:
    """``S ⊆ S_inf``: ``h_inf(u) >= h_S(u)`` for every ``u`` (both by SOCP, both paths), with
    equality for one contact."""
    u = unit_directions(6, seed=310)
    for g in model_grasps(2, seed=311):
        for k, path in enumerate(socp.PATHS * 3):
            l1 = socp.support_function(g, u[k], path=path, torque_scale=3.0)
            linf = socp.support_function(g, u[k], path=path, metric="Linf", torque_scale=3.0)
            assert l1.optimal and linf.optimal
            assert linf.value >= l1.value - 1e-8
    one = Grasp([[0.3, 0.1, 1.0]], [[0.0, 0.0, -1.0]], [0.7], torsion=[0.2])
    for k in range(3):
        l1, linf = (socp.support_function(one, u[k], metric=m) for m in ("L1", "Linf"))
        assert linf.value == pytest.approx(max(0.0, l1.value), abs=1e-8)


@pytest.mark.parametrize("scale", [0.3, 3.0])
def test_torque_scale_is_the_unscaled_model_on_moved_contacts(scale: float) -> None:
    """For hard contacts, ``torque_scale = s`` is the unscaled model on contacts moved to
    ``z + s (c_i - z)``: support, ray length, distance, membership and margin agree (both
    metrics, both paths)."""
    u = unit_directions(2, seed=320)
    for g in model_grasps(2, seed=321, soft=False):
        z = g.center_of_mass
        moved = Grasp(z + scale * g.offsets, g.normals, g.mu, z)
        for metric in ("L1", "Linf"):
            for path in socp.PATHS:
                for fn, args in (
                    (socp.support_function, (u[0],)),
                    (socp.ray_length, (u[1],)),
                    (socp.contains_wrench, (0.2 * u[0],)),
                    (socp.distance_to_wrench_set, ()),
                    (socp.force_closure_margin, ()),
                ):
                    a = fn(g, *args, path=path, metric=metric, torque_scale=scale)
                    b = fn(moved, *args, path=path, metric=metric)
                    assert a.optimal and b.optimal, (fn.__name__, a.status, b.status)
                    assert a.value == pytest.approx(b.value, abs=PATH_ATOL), fn.__name__


def test_soft_antipodal_pinch_is_force_closure_and_hard_is_not() -> None:
    """Two antipodal contacts with friction: soft fingers (``gamma = 0.2``) resist the moment
    about their joining line, so ``rank [G | torsion columns] = 6`` and the margin (``mu / 2``,
    the squeezing forces) is positive; hard ones (``gamma = 0``) leave rank 5: ``"zero"``."""
    contacts, normals = [[1.0, 0, 0], [-1.0, 0, 0]], [[-1.0, 0, 0], [1.0, 0, 0]]
    soft = Grasp(contacts, normals, 0.5, torsion=0.2)
    hard = Grasp(contacts, normals, 0.5, torsion=0.0)
    assert socp.grasp_matrix_rank(soft) == 6 and socp.grasp_matrix_rank(hard) == 5
    for path in socp.PATHS:
        for scale in TORQUE_SCALES:
            res = socp.force_closure_margin(soft, path=path, torque_scale=scale)
            assert res.extra["sign"] == "positive" and res.extra["rank"] == 6
            assert res.value == pytest.approx(0.25, abs=1e-7)
            assert_in_cones(soft, res.forces, res.extra["moments"], margin=res.value)
            np.testing.assert_allclose(primal_wrench(soft, res, scale), 0.0, atol=1e-8)
            res = socp.force_closure_margin(hard, path=path, torque_scale=scale)
            assert res.extra["sign"] == "zero" and res.extra["rank"] == 5 and res.value > 0
    # the soft pinch holds a moment about the x axis; the hard one cannot: q_1 = 0 exactly
    twist = np.array([0, 0, 0, 1.0, 0, 0])
    assert socp.ray_length(soft, twist).value > 0.1
    assert socp.ray_length(hard, twist).value == pytest.approx(0.0, abs=1e-7)


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")  # retried, in ``attempts``
def test_soft_programs_agree_across_paths() -> None:
    """Soft grasps, per-contact ``mu``, both metrics and every torque scale: distance, ray
    length, membership and margin agree between the paths to ``PATH_ATOL`` and the margin's
    sign agrees; the margin does not depend on the metric or the torque scale; the distance's
    dual direction has closed-form ``h_S(dual) = -dist``."""
    u = unit_directions(1, seed=330)[0]
    signs = set()
    for g in model_grasps(4, seed=331):
        margins = []
        for metric in ("L1", "Linf"):
            for scale in TORQUE_SCALES:
                kw = {"metric": metric, "torque_scale": scale}
                for fn, args in (
                    (socp.ray_length, (u,)),
                    (socp.contains_wrench, (0.3 * u,)),
                    (socp.distance_to_wrench_set, ()),
                    (socp.force_closure_margin, ()),
                ):
                    fast, ref = fn(g, *args, path="fast", **kw), fn(g, *args, path="cvxpy", **kw)
                    assert fast.optimal and ref.optimal, (fn.__name__, fast.status, ref.status)
                    assert fast.value == pytest.approx(ref.value, abs=PATH_ATOL), fn.__name__
                    for res in (fast, ref):  # the margin's cones are shrunk by its value
                        s = res.value if fn is socp.force_closure_margin else 0.0
                        assert_in_cones(g, res.forces, res.extra["moments"], margin=s)
                    if fn is socp.force_closure_margin:
                        assert fast.extra["sign"] == ref.extra["sign"]
                        signs.add(fast.extra["sign"])
                        margins.append(fast.value)
                dist = socp.distance_to_wrench_set(g, **kw)
                if dist.value > 1e-6:
                    h_i, _, size = closed_forms(g, "L1", scale, dist.dual[None])
                    assert abs(h_i.max() + dist.value) <= MODEL_RTOL * size
        assert np.ptp(margins) <= 1e-7
    assert signs == {"positive", "negative"}  # both branches are exercised


def test_linf_distance_is_the_l1_distance_and_linf_membership_uses_s_inf() -> None:
    """``distance_to_wrench_set(metric="Linf")`` is the L1 set's distance (``dist(0, S_inf) = 0``
    always): ``-dist`` is the signed Linf quality when ``q_1 <= 0``.  Membership, ray length and
    support use ``S_inf`` itself: it holds the origin and ``sum_i`` of support points."""
    g = Grasp([[0, 0, 1.0], [0.5, 0, 1.0]], [[0, 0, -1.0], [0, 0, -1.0]], [0.5, 0.8], torsion=0.1)
    for path in socp.PATHS:
        l1 = socp.distance_to_wrench_set(g, path=path)
        linf = socp.distance_to_wrench_set(g, path=path, metric="Linf")
        assert l1.value > 0.1 and linf.value == pytest.approx(l1.value, abs=1e-9)
        assert linf.extra["set"] == "L1"
        origin = socp.contains_wrench(g, np.zeros(6), path=path, metric="Linf")
        assert origin.extra["contained"] is True and origin.extra["set"] == "Linf"
        assert socp.contains_wrench(g, np.zeros(6), path=path).extra["contained"] is False
    # the sum of both contacts' unit normal forces is in S_inf (each <F_i, n_i> = 1), not in S
    both = socp.circle_wrenches(g, [0, 1], [0.0, 0.0], [0.0, 0.0])  # pure moments
    total = both.sum(axis=0)
    assert socp.contains_wrench(g, total, metric="Linf").extra["contained"] is True
    assert socp.contains_wrench(g, total, with_origin=True).extra["contained"] is False


def test_elevated_circle_wrenches_lie_in_the_set_and_certify_a_ball() -> None:
    """``circle_wrenches`` with ``elevation`` (polar, ``pi / 2`` the friction circle: the
    evidence convention of ``model.atom_points``) under a torque scale gives points of ``W_i``:
    each passes SOCP membership for both metrics; ``contains_ball`` accepts them in closed form,
    and for Linf also the sums of groups of atoms (``group``), which lie in ``S_inf`` but not in
    ``S``.  Defaults: bit for bit the first round's friction-circle points."""
    g = model_grasps(4, seed=340)[0]
    scale = 3.0
    contact = np.repeat(np.arange(3), 12)
    angle = np.tile(2 * np.pi * np.arange(1, 7) / 6, 6)
    elevation = np.tile(np.repeat([0.4, 2.2], 6), 3)
    points = socp.circle_wrenches(g, contact, angle, elevation, torque_scale=scale)
    frames = model.frames_of(g.as_batch(), model.model_of("L1", scale))
    np.testing.assert_array_equal(points, model.atom_points(frames, contact, angle, elevation))
    for k in range(0, len(points), 5):
        for metric in ("L1", "Linf"):
            res = socp.contains_wrench(g, points[k], metric=metric, torque_scale=scale)
            assert res.extra["contained"] is True, (k, metric, res.value)
    for metric in ("L1", "Linf"):
        res = socp.contains_ball(
            g, -1.0, points, contact, angle, elevation=elevation, metric=metric, torque_scale=scale
        )
        assert res.optimal and np.all(res.extra["members"])
    # Linf: 12 groups of three atoms, one per contact (shuffled: equal labels would be flat)
    rng = np.random.default_rng(341)
    group = np.concatenate([rng.permutation(12) for _ in range(3)])
    sums = np.zeros((12, 6))
    np.add.at(sums, group, points)
    kw = {"elevation": elevation, "group": group, "metric": "Linf", "torque_scale": scale}
    res = socp.contains_ball(g, -1.0, sums, contact, angle, **kw)
    assert res.optimal and np.all(res.extra["members"])
    assert not socp.contains_wrench(g, sums[0], torque_scale=scale).extra["contained"]
    with pytest.raises(InvalidArgumentError) as err:  # groups are Linf evidence only
        socp.contains_ball(g, -1.0, sums, contact, angle, **{**kw, "metric": "L1"})
    assert err.value.field == "group"
    with pytest.raises(InvalidArgumentError) as err:  # one atom per contact in a group
        socp.contains_ball(g, -1.0, sums, contact, angle, **{**kw, "group": group // 3})
    assert err.value.field == "group"
    hard = sample_grasps(1, seed=5)[0]
    idx, a = np.array([0, 1, 2, 2]), np.array([0.3, 1.0, 2.0, 6.0])
    frames = wrench.contact_frames(hard.offsets[None], hard.normals[None])[0]
    np.testing.assert_array_equal(
        socp.circle_wrenches(hard, idx, a), wrench.circle_wrenches(frames, hard.mu, idx, a)
    )


def test_persistent_solvers_are_kept_apart_by_structure(fresh_solvers) -> None:
    """The fast path's cache key names the soft contacts and the metric: interleaving grasps of
    the same ``m`` with different soft sets (same number, other places) and metrics on one
    thread gives each its own closed-form value."""
    base = model_grasps(1, seed=350, soft=False)[0]
    variants = [
        Grasp(base.contacts, base.normals, base.mu, base.center_of_mass, t)
        for t in ([0, 0, 0], [0.3, 0, 0], [0, 0, 0.3], [0.2, 0.4, 0])
    ]
    u = unit_directions(4, seed=351)
    for k in range(len(u)):
        for g in variants:
            for metric in ("L1", "Linf"):
                h_i, _, scale = closed_forms(g, metric, 1.0, u[k : k + 1])
                expected = h_i.max() if metric == "L1" else np.maximum(h_i, 0.0).sum()
                res = socp.support_function(g, u[k], metric=metric)
                assert res.value == pytest.approx(expected, abs=MODEL_RTOL * scale)
    keys = set(socp.fast._LOCAL.solvers)
    assert len(keys) == len(variants) * 2  # one solver per (soft set, metric)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"metric": "L2"}, "metric"),
        ({"metric": None}, "metric"),
        ({"torque_scale": -1.0}, "torque_scale"),
        ({"torque_scale": float("nan")}, "torque_scale"),
        ({"torque_scale": 0.0}, "torque_scale"),
        ({"torque_scale": True}, "torque_scale"),
        ({"torque_scale": [1.0, 1.0]}, "torque_scale"),
    ],
)
def test_bad_model_arguments_name_their_field(kwargs: dict, field: str) -> None:
    g = model_grasps(1, seed=360)[0]
    u = np.eye(6)[0]
    calls = [
        lambda: socp.support_function(g, u, **kwargs),
        lambda: socp.support_function(g, u, path="cvxpy", **kwargs),
        lambda: socp.distance_to_wrench_set(g, **kwargs),
        lambda: socp.contains_wrench(g, u, **kwargs),
        lambda: socp.ray_length(g, u, **kwargs),
        lambda: socp.force_closure_margin(g, **kwargs),
        lambda: socp.grasp_matrix_rank(g, **kwargs),
        lambda: socp.circle_wrenches(g, [0], [0.0], **kwargs),
        lambda: socp.contains_ball(g, 0.1, np.eye(7, 6), **kwargs),
    ]
    for call in calls:
        with pytest.raises(InvalidArgumentError) as err:
            call()
        assert err.value.field == field and not isinstance(err.value, InvalidGraspError)
