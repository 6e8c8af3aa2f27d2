"""Algorithms 1 and 2 as printed, and the min-norm-point rejection method."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given

from graspq_verify import (
    Grasp,
    GraspBatch,
    InvalidArgumentError,
    reject_unstable,
    sample_grasps,
    support_function,
    support_subgradient,
    upper_bound,
)
from graspq_verify.rejection import REJECT_MARGIN, reject_polytope, witness_threshold

from .strategies import pinch_grasps


def algorithm_1(g, n_max: int, margin: float):
    """The paper's Algorithm 1 transcribed line by line for one grasp (with the soundness
    margin)."""
    i, u, q = 0, np.zeros(6), np.inf
    witness = None
    while q >= -margin * np.linalg.norm(u) and i < n_max:
        h = support_function(g, u)
        if h < -margin * np.linalg.norm(u):
            witness = u.copy()
        q = min(q, h)
        if witness is not None:
            return True, witness, i + 1
        s = support_subgradient(g, u)
        u = u - s / ((1 + i) * np.linalg.norm(s))
        if np.linalg.norm(u) > 1:
            u = u / np.linalg.norm(u)
        i += 1
    return False, None, i


def test_paper_method_is_algorithm_1_as_printed() -> None:
    batch = sample_grasps(60, seed=8)
    result = reject_unstable(batch, max_iter=100, method="paper")
    r = np.linalg.norm(batch.offsets, axis=-1).max(axis=-1)
    for k, g in enumerate(batch):
        margin = REJECT_MARGIN * (1 + g.mu) * (1 + r[k])
        rejected, witness, used = algorithm_1(g, 100, margin)
        assert rejected == result.unstable[k]
        assert used == result.iterations[k]
        if rejected:
            np.testing.assert_allclose(result.witness[k], witness, atol=1e-12)


def algorithm_2(g, starts: np.ndarray, n_iter: int) -> float:
    """The paper's Algorithm 2 transcribed for one grasp, from given starting directions."""
    q_plus = np.inf
    for u in starts:
        for i in range(1, n_iter + 1):
            q_plus = min(q_plus, support_function(g, u))
            s = support_subgradient(g, u)
            u = u - s / (4 * np.sqrt(i) * np.linalg.norm(s))
            u = u / np.linalg.norm(u)
    return q_plus


def test_upper_bound_is_algorithm_2_as_printed() -> None:
    batch = sample_grasps(4, seed=2)
    result = upper_bound(batch, restarts=3, iters=50, seed=7)
    starts = np.random.default_rng(7).standard_normal((4, 3, 6))
    starts /= np.linalg.norm(starts, axis=-1, keepdims=True)
    for k, g in enumerate(batch):
        assert result.q_upper[k] == pytest.approx(algorithm_2(g, starts[k], 50), abs=1e-12)
        assert support_function(g, result.witness[k]) == pytest.approx(result.q_upper[k], abs=1e-12)
    np.testing.assert_array_equal(result.Q_upper, np.maximum(result.q_upper, 0.0))


def test_determinism_under_a_seed() -> None:
    batch = sample_grasps(30, seed=3)
    a, b = upper_bound(batch, 2, 40, seed=1), upper_bound(batch, 2, 40, seed=1)
    np.testing.assert_array_equal(a.q_upper, b.q_upper)
    np.testing.assert_array_equal(a.witness, b.witness)
    assert not np.array_equal(a.witness, upper_bound(batch, 2, 40, seed=2).witness)
    for method in ("paper", "minnorm"):
        r1, r2 = reject_unstable(batch, method=method), reject_unstable(batch, method=method)
        np.testing.assert_array_equal(r1.unstable, r2.unstable)
        np.testing.assert_array_equal(r1.witness, r2.witness)


@pytest.mark.parametrize("method", ["paper", "minnorm"])
@given(pinch_grasps(extra=1))
def test_pinches_are_never_rejected(method: str, g) -> None:
    """A pinch keeps the origin in ``S`` (``q >= 0``): no ``u`` has ``h_S(u) < 0``, and none may be
    reported."""
    assert not reject_unstable(g, method=method).unstable[0]


def test_minnorm_rejects_more_and_explains_what_it_keeps() -> None:
    """Wherever the paper's method rejects and min-norm does not, min-norm holds a point of ``S``
    within ``1e-9`` of its scale of the origin (``q`` is that close to 0): both are then right."""
    batch = sample_grasps(400, seed=12)
    paper, ours = reject_unstable(batch, method="paper"), reject_unstable(batch, method="minnorm")
    assert ours.unstable.sum() > paper.unstable.sum()
    only_paper = paper.unstable & ~ours.unstable
    assert np.all(np.isfinite(ours.q_lower[only_paper]))
    assert np.all(ours.q_lower[only_paper] <= 0) and np.all(paper.q_upper[only_paper] < 0)


def test_result_fields() -> None:
    batch = sample_grasps(50, seed=4)
    r = reject_unstable(batch)
    assert r.unstable.shape == (50,) and r.witness.shape == (50, 6) and r.iterations.shape == (50,)
    assert np.all(np.isnan(r.q_upper[~r.unstable]))
    assert np.all(r.q_upper[r.unstable] < 0)
    assert np.all(np.linalg.norm(r.witness, axis=1) <= 1 + 1e-12)
    assert reject_unstable(batch[0]).unstable.shape == (1,)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(method="fast"), "method"),
        (dict(max_iter=0), "max_iter"),
        (dict(max_iter=2.5), "max_iter"),
    ],
)
def test_bad_arguments(kwargs, field) -> None:
    with pytest.raises(InvalidArgumentError, match=f"^{field}"):
        reject_unstable(sample_grasps(2), **kwargs)
    with pytest.raises(InvalidArgumentError, match="^restarts"):
        upper_bound(sample_grasps(2), restarts=0)


@given(pinch_grasps(extra=1))
def test_pinch_pairs_are_found_and_hold_the_origin(g) -> None:
    """``pinch_pairs`` flags the pinch, and the pinch forces ``+-f`` along the line sum to the zero
    wrench."""
    from graspq_verify.grasp import as_batch
    from graspq_verify.pinch import pinch_pairs
    from graspq_verify.wrench import grasp_matrix

    assert pinch_pairs(as_batch(g))[0]
    d = g.contacts[1] - g.contacts[0]
    F = np.zeros((g.m, 3))
    F[0], F[1] = d, -d  # squeezing: contact 0 pushes towards contact 1
    np.testing.assert_allclose(grasp_matrix(g) @ F.ravel(), 0.0, atol=1e-12)
    assert reject_unstable(g).q_lower[0] == 0.0


def test_spreading_pinch_is_found() -> None:
    """Two contacts pushing apart (normals facing away from each other) also cancel."""
    from graspq_verify import Grasp
    from graspq_verify.grasp import as_batch
    from graspq_verify.pinch import pinch_pairs

    g = Grasp([[1, 0, 0], [-1, 0, 0], [0, 0, 1]], [[1, 0, 0], [-1, 0, 0], [0, 0, -1]], 0.3)
    assert pinch_pairs(as_batch(g))[0]
    assert not reject_unstable(g).unstable[0]
    far = Grasp([[1, 0, 0], [-1, 0, 0], [0, 0, 1]], [[0, 1, 0], [0, 1, 0], [0, 0, -1]], 0.3)
    assert not pinch_pairs(as_batch(far))[0]


def test_minnorm_reaches_the_ceiling_on_strictly_unstable_grasps() -> None:
    """Issue 3's coverage goal on 400 seeded grasps of D(2), mu = 1: of the grasps with
    ``q < -1e-6`` at least 99.5% are rejected.  Every grasp left unrejected has its
    ``q = -dist(0, S)`` computed by the SOCP distance (an independent method); a miss is one with
    ``dist > 1e-6 + 1e-8`` (the solver's tolerance).  Rejected grasps all have a witness, so
    ``q <= q_upper < 0``."""
    from graspq_verify import socp

    batch = sample_grasps(400, seed=44)
    result = reject_unstable(batch, max_iter=400)
    assert np.all(result.q_upper[result.unstable] < 0)
    misses = 0
    for k in np.flatnonzero(~result.unstable):
        res = socp.distance_to_wrench_set(batch[k])
        assert res.optimal
        misses += res.value > 1e-6 + 1e-8
    strict_rejected = int(np.sum(result.q_upper[result.unstable] < -1e-6))
    assert strict_rejected > 250
    assert strict_rejected / (strict_rejected + misses) >= 0.995


def test_witness_threshold_is_a_positive_margin_on_the_lipschitz_scale() -> None:
    """``witness_threshold = REJECT_MARGIN (1 + mu)(1 + r) > 0`` with ``r = max_i |c_i - z|``
    recomputed here (relative tolerance 1e-14): a witness needs ``h_S(u) < -threshold |u|``, so a
    negative threshold would accept directions with ``h_S(u) >= 0``."""
    from graspq_verify.rejection import witness_threshold

    batch = sample_grasps(20, mu=0.7, seed=131)
    r = np.max(np.linalg.norm(batch.contacts, axis=-1), axis=-1)  # z = 0 in D(2)
    expected = REJECT_MARGIN * (1.0 + 0.7) * (1.0 + r)
    threshold = witness_threshold(batch)
    assert np.all(threshold > 0)
    np.testing.assert_allclose(threshold, expected, rtol=1e-14, atol=0.0)


def test_pinch_supporting_direction_is_not_a_witness() -> None:
    """examples/pinch_marginal.json has ``q = 0``: its closed-form supporting direction ``u`` has
    ``|h_S(u)| <= 1e-15``, and the acceptance rule ``h < -t |u|`` (``t = witness_threshold > 0``)
    rejects it, in the original and in whitened coordinates.  On synthetic support values the rule
    accepts exactly ``h < -t |u|``: ``0``, ``+t/2`` and ``-t/2`` (times ``|u|``) are not witnesses,
    ``-2 t`` is.  Neither search may report the pinch as unstable."""
    from graspq_verify.pinch import pinch_support
    from graspq_verify.rejection import _Working, witness_threshold
    from graspq_verify.whitening import whiten
    from graspq_verify.wrench import contact_frames

    g = Grasp.load("examples/pinch_marginal.json")
    batch = g.as_batch()
    pinch = pinch_support(batch)
    u = pinch.direction
    assert pinch.pinched[0] and abs(support_function(g, u[0])) <= 1e-15
    frames = contact_frames(batch.offsets, batch.normals)
    t = witness_threshold(batch)
    work = _Working(frames, batch.mu, t, np.arange(1))
    h, _ = work.support(u)
    assert not work.witnesses(h, u)[0]
    factors = np.array([0.0, 0.5, -0.5, -2.0])
    many = _Working(
        np.repeat(frames, 4, axis=0), np.repeat(batch.mu, 4), np.repeat(t, 4), np.arange(4)
    )
    np.testing.assert_array_equal(
        many.witnesses(factors * t[0], np.repeat(u, 4, axis=0)), [False, False, False, True]
    )
    white, w = whiten(frames, batch.offsets)
    u_white = np.linalg.solve(w.B[0], u[0])[None]  # B u' = u
    scale = np.linalg.norm(w.B[0] @ u_white[0])
    whitened = _Working(
        np.repeat(white, 4, axis=0),
        np.repeat(batch.mu, 4),
        np.repeat(t, 4),
        np.arange(4),
        B=np.repeat(w.B, 4, axis=0),
    )
    h_white, _ = whitened.support(np.repeat(u_white, 4, axis=0))
    assert abs(h_white[0]) <= 1e-15 and not whitened.witnesses(h_white[:1], u_white)[0]
    np.testing.assert_array_equal(
        whitened.witnesses(factors * t[0] * scale, np.repeat(u_white, 4, axis=0)),
        [False, False, False, True],
    )
    for method in ("paper", "minnorm"):
        assert not reject_unstable(g, method=method).unstable[0]


def test_minnorm_holds_the_origin_of_stable_grasps() -> None:
    """On stable grasps (``Q_8^- > 1e-3``, so ``q > 0``) that no pinch decides, the min-norm search
    ends inside its radius within its budget: ``-INSIDE_TOL (1 + mu)(1 + r) <= q_lower <= 0`` (the
    bound recomputed here, with ``1e-15`` relative slack) and ``iterations < max_iter``.  (With the
    witness margin's sign flipped the inside radius is negative, no iterate ever reaches it, the
    lower bound is lost and the whole budget is spent.)"""
    from graspq_verify import quality_lower
    from graspq_verify.pinch import pinch_pairs
    from graspq_verify.rejection import INSIDE_TOL

    batch = sample_grasps(300, mu=1.0, seed=21)
    stable = np.flatnonzero((quality_lower(batch, 8) > 1e-3) & ~pinch_pairs(batch))
    assert stable.size >= 5
    chosen = GraspBatch.from_grasps(
        [batch[k] for k in stable] + [Grasp.load("examples/three_finger_stable.json")]
    )
    result = reject_unstable(chosen, max_iter=400)
    r = np.max(np.linalg.norm(chosen.offsets, axis=-1), axis=-1)
    radius = INSIDE_TOL * (1.0 + chosen.mu) * (1.0 + r)
    assert not np.any(result.unstable)
    assert np.all(np.isfinite(result.q_lower))
    assert np.all(result.q_lower <= 0.0)
    assert np.all(result.q_lower >= -radius * (1.0 + 1e-15))
    assert np.all(result.iterations < 400)


# --- contact models: per-contact mu, soft fingers, torque scales, both metrics --------------------


def _model_batch(n: int, seed: int, soft: bool) -> GraspBatch:
    """``n`` grasps of D(2) with per-contact ``mu ~ U(0.3, 1.2)``, a centre of mass off the origin
    and, when ``soft``, torsion ``U(0.05, 0.5)`` on the first contact and on about 70% of the
    others (every grasp has a soft finger; some mix soft and hard contacts)."""
    base = sample_grasps(n, 3, 2.0, 1.0, seed=seed)
    rng = np.random.default_rng(seed + 1)
    mu = rng.uniform(0.3, 1.2, (n, 3))
    z = rng.uniform(-0.2, 0.2, (n, 3))
    torsion: float | np.ndarray = 0.0
    if soft:
        t = rng.uniform(0.05, 0.5, (n, 3))
        t[:, 1:] *= rng.random((n, 2)) < 0.7
        torsion = t
    return GraspBatch(base.contacts + z[:, None, :], base.normals, mu, z, torsion)


def _qhull_lower(batch: GraspBatch, metric: str, torque_scale: float, edges: int) -> np.ndarray:
    """``Q_l^-`` per grasp by scipy's Qhull on ``model.contact_points`` (Linf: their Minkowski
    generators): ``max(0, min_k -offset_k)``; a set Qhull finds flat has ``Q_l^- = 0``."""
    from scipy.spatial import ConvexHull, QhullError

    from graspq_verify.model import contact_points, minkowski_points, model_of

    points = contact_points(batch, model_of(metric, torque_scale), edges)
    out = np.zeros(len(batch))
    for k in range(len(batch)):
        p = points[k].reshape(-1, 6) if metric == "L1" else minkowski_points(points[k])
        try:
            hull = ConvexHull(p)
        except QhullError:
            continue
        out[k] = max(0.0, float(np.min(-hull.equations[:, -1])))
    return out


@pytest.mark.parametrize("soft", [False, True])
def test_models_witnesses_recheck_and_no_stable_grasp_is_rejected(soft: bool) -> None:
    """For per-contact ``mu`` (with soft fingers or not) under torque scales 0.3 and 3, both
    metrics and both methods: every witness re-checks with the closed form
    (``Frames.contact_support``): ``max_i h_i(u) < -REJECT_MARGIN |u| L``, ``L =
    model.wrench_scale``, and ``q_upper`` is ``max_i h_i(u / |u|)``, which for Linf is the signed
    value ``Frames.support`` gives.  Linf rejects exactly what L1 rejects (the same question).  No
    grasp with ``Q_8^- > 1e-9`` (Qhull on the model's inscribed points; its sign does not depend
    on the torque scale, the points being mapped by ``diag(I, lambda I)``) is rejected.
    Algorithm 2's ``q_upper`` is at least the min-norm lower bound ``q_lower`` wherever that is
    known, and at least ``Q_l^-`` (L1's or Linf's own, a lower bound on ``q``; Linf on ``l = 6``
    edges, ``l = 4`` with soft fingers, so that the Minkowski generators stay few) on the five
    most stable grasps."""
    from graspq_verify.model import frames_of, model_of, wrench_scale

    batch = _model_batch(120, 60 + int(soft), soft)
    q8 = _qhull_lower(batch, "L1", 1.0, 8)
    stable = q8 > 1e-9
    assert 5 <= stable.sum() < len(batch) - 60
    first = np.argsort(-q8)[:5]  # the most stable: Linf's coarse l = 4 keeps them stable
    for torque_scale, metric in itertools.product((0.3, 3.0), ("L1", "Linf")):
        model = model_of(metric, torque_scale)
        frames = frames_of(batch, model)
        scale = wrench_scale(batch, model)
        np.testing.assert_array_equal(
            witness_threshold(batch, metric, torque_scale), REJECT_MARGIN * scale
        )
        results = {
            method: reject_unstable(batch, method=method, metric=metric, torque_scale=torque_scale)
            for method in ("paper", "minnorm")
        }
        for method, result in results.items():
            rows = np.flatnonzero(result.unstable)
            assert rows.size > 40
            assert not np.any(result.unstable & stable), (metric, method)
            u = result.witness[rows]
            norm = np.linalg.norm(u, axis=1)
            h = frames.take(rows).contact_support(u).max(axis=1)
            assert np.all(h < -REJECT_MARGIN * norm * scale[rows])
            np.testing.assert_array_equal(result.q_upper[rows], h / norm)
            signed, _ = frames.take(rows).support(u / norm[:, None])  # h(u / |u|), to round-off
            assert np.all(np.abs(result.q_upper[rows] - signed) <= 1e-14 * scale[rows])
        if metric == "Linf":
            l1 = reject_unstable(batch, metric="L1", torque_scale=torque_scale)
            np.testing.assert_array_equal(results["minnorm"].unstable, l1.unstable)
            np.testing.assert_array_equal(results["minnorm"].witness, l1.witness)
        bound = upper_bound(
            batch, restarts=3, iters=150, seed=5, metric=metric, torque_scale=torque_scale
        )
        h_at, _ = frames.support(bound.witness)
        np.testing.assert_array_equal(h_at, bound.q_upper)
        q_lower = results["minnorm"].q_lower
        known = np.isfinite(q_lower)
        assert known.sum() >= stable.sum()
        assert np.all(bound.q_upper[known] >= q_lower[known])
        edges = 8 if metric == "L1" else 4 if soft else 6  # Linf: 7^3 generators either way
        lower = _qhull_lower(batch.subset(first), metric, torque_scale, edges)
        assert np.all(lower > 0)
        assert np.all(bound.q_upper[first] >= lower), (torque_scale, metric)


def test_soft_antipodal_pair_is_not_a_pinch_and_the_hard_one_is() -> None:
    """Contacts ``(+-1, 0, 0)``, inward normals ``(-+1, 0, 0)``, ``mu = 0.5``: hard, they pinch
    (``q = 0``: the closed-form direction has ``h <= 1e-15``, Qhull finds the points flat) for every
    torque scale; with torsion 0.2 they are force closure (``Q_l^- > 0.05``: ``l = 8`` for L1, 4
    for Linf), never flagged a pinch, never rejected, and Algorithm 2's bound is at least
    ``Q_l^-``, for both metrics."""
    from graspq_verify.pinch import pinch_pairs, pinch_support

    contacts, normals = [[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]]
    hard = Grasp(contacts, normals, 0.5)
    soft = Grasp(contacts, normals, 0.5, torsion=0.2)
    assert pinch_pairs(hard.as_batch())[0] and not pinch_pairs(soft.as_batch())[0]
    for metric in ("L1", "Linf"):
        for torque_scale in (0.3, 1.0, 3.0):
            kw = dict(metric=metric, torque_scale=torque_scale)
            pinch = pinch_support(hard.as_batch(), **kw)
            assert pinch.pinched[0] and abs(pinch.h[0]) <= 1e-15
            assert not pinch_support(soft.as_batch(), **kw).pinched[0]
            assert _qhull_lower(hard.as_batch(), metric, torque_scale, 8)[0] == 0.0
            lower = _qhull_lower(soft.as_batch(), metric, torque_scale, 8 if metric == "L1" else 4)[
                0
            ]
            assert lower > 0.05
            for method in ("paper", "minnorm"):
                assert not reject_unstable(hard, method=method, **kw).unstable[0]
                assert not reject_unstable(soft, method=method, **kw).unstable[0]
            assert reject_unstable(hard, **kw).q_lower[0] == 0.0  # the pinch shortcut
            assert upper_bound(soft, restarts=3, iters=200, **kw).q_upper[0] >= lower


def test_pinch_direction_uses_the_scaled_moment_arms() -> None:
    """A hard pinch off the centre of mass (``z = (0, 0.5, 0.2)``): under torque scale
    ``lambda`` the supporting direction is ``(lambda r_i x d, d)`` normalised, with
    ``|h| <= 1e-15``; the unscaled ``(r_i x d, d)`` is not supporting there (``h > 0.1`` for
    both signs, since the origin is in ``S``)."""
    from graspq_verify.model import frames_of, model_of
    from graspq_verify.pinch import pinch_support

    g = Grasp([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5, center_of_mass=[0, 0.5, 0.2])
    d = np.array([-1.0, 0.0, 0.0])
    for lam in (0.3, 3.0):
        pinch = pinch_support(g.as_batch(), torque_scale=lam)
        u = np.concatenate([np.cross(lam * g.offsets[0], d), d])
        assert abs(pinch.h[0]) <= 1e-15
        np.testing.assert_allclose(np.abs(pinch.direction[0]), np.abs(u / np.linalg.norm(u)))
        plain = np.concatenate([np.cross(g.offsets[0], d), d])
        plain /= np.linalg.norm(plain)
        frames = frames_of(g.as_batch(), model_of("L1", lam))
        assert np.all(frames.repeat(2).support(np.stack([plain, -plain]))[0] > 0.1)


@pytest.mark.parametrize("torque_scale", [0.3, 3.0])
def test_torque_scale_is_moving_the_contacts(torque_scale: float) -> None:
    """``torque_scale = s`` is the unscaled model on the contacts ``z + s (c_i - z)`` (and, for a
    soft finger, the torsion ``s gamma_i``, since its moment row is ``(0, s n_i)``): the same
    grasps are rejected, by both methods, and Algorithm 2's bounds agree to ``1e-9``."""
    for soft in (False, True):
        batch = _model_batch(300, 70, soft)
        z = batch.center_of_mass[:, None, :]
        moved = GraspBatch(
            z + torque_scale * batch.offsets,
            batch.normals,
            batch.mu,
            batch.center_of_mass,
            torque_scale * batch.torsion,
        )
        for method in ("paper", "minnorm"):
            scaled = reject_unstable(batch, method=method, torque_scale=torque_scale)
            assert scaled.unstable.sum() > 100
            np.testing.assert_array_equal(
                scaled.unstable, reject_unstable(moved, method=method).unstable
            )
        a = upper_bound(batch.subset(np.arange(40)), 2, 30, torque_scale=torque_scale)
        b = upper_bound(moved.subset(np.arange(40)), 2, 30)
        np.testing.assert_allclose(a.q_upper, b.q_upper, rtol=1e-9, atol=1e-12)


def test_reject_polytope_under_models() -> None:
    """On a batch mixing grasps with and without soft fingers (run in two parts), under torque
    scale 3 and both metrics: every separating witness re-checks on the model's inscribed points
    (``max_ij <u, w_ij> < -REJECT_MARGIN |u| L``) and no grasp with ``Q_8^- > 1e-9`` is separated;
    the result equals the two parts run alone."""
    from graspq_verify.model import contact_points, model_of, wrench_scale

    hard, soft = _model_batch(60, 80, False), _model_batch(60, 81, True)
    mixed = GraspBatch(
        np.concatenate([hard.contacts, soft.contacts]),
        np.concatenate([hard.normals, soft.normals]),
        np.concatenate([hard.mu, soft.mu]),
        np.concatenate([hard.center_of_mass, soft.center_of_mass]),
        np.concatenate([np.zeros((60, 3)), soft.torsion]),
    )
    hard, soft = mixed.subset(np.arange(60)), mixed.subset(np.arange(60, 120))  # same normals
    stable = [_qhull_lower(b, "L1", 3.0, 8) > 1e-9 for b in (hard, soft)]
    for metric in ("L1", "Linf"):
        model = model_of(metric, 3.0)
        result = reject_polytope(mixed, 8, metric=metric, torque_scale=3.0)
        parts = [reject_polytope(b, 8, metric=metric, torque_scale=3.0) for b in (hard, soft)]
        for name in ("unstable", "witness", "q_upper", "iterations"):
            joined = np.concatenate([getattr(p, name) for p in parts])
            np.testing.assert_array_equal(getattr(result, name), joined)
        for part, b in zip(parts, (hard, soft)):
            rows = np.flatnonzero(part.unstable)
            assert rows.size > 20
            vertices = contact_points(b, model, 8).reshape(len(b), -1, 6)[rows]
            u = part.witness[rows]
            h = np.max(np.einsum("nkj,nj->nk", vertices, u), axis=1)
            assert np.all(
                h < -REJECT_MARGIN * np.linalg.norm(u, axis=1) * wrench_scale(b, model)[rows]
            )
            assert not np.any(part.unstable & stable[b is soft])


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(metric="L2"), "metric"),
        (dict(torque_scale=0.0), "torque_scale"),
        (dict(torque_scale=np.nan), "torque_scale"),
    ],
)
def test_bad_model_arguments(kwargs, field) -> None:
    batch = sample_grasps(2)
    for call in (reject_unstable, upper_bound, lambda b, **kw: reject_polytope(b, 8, **kw)):
        with pytest.raises(InvalidArgumentError, match=f"^{field}"):
            call(batch, **kwargs)


def test_torque_scale_that_overflows_is_refused() -> None:
    """A torque scale that pushes the wrench scale beyond ``MAX_WRENCH_SCALE`` names
    ``torque_scale``."""
    g = Grasp([[1e99, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5)
    for call in (reject_unstable, upper_bound):
        with pytest.raises(InvalidArgumentError, match="^torque_scale"):
            call(g, torque_scale=1e60)
