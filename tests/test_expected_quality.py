"""The Monte-Carlo robust quality (``robustness/expected.py``): mathematics, not only that it runs.

- with every sigma 0 each draw is the grasp itself, bit for bit, so the mean is ``evaluate``'s
  value exactly, the signed mean ``quality_lower(signed=True)``'s, ``p`` is 0 or 1 and every
  interval is that one point (the Wilson interval excepted);
- the draws have the distributions the docstring states (moments of the position, angle,
  friction and centre-of-mass perturbations; the normals' tilt direction uniform);
- the Wilson interval equals its closed form (the roots of the score equation) and covers a
  seeded Bernoulli simulation at its exact binomial coverage; the t interval is ``t s /
  sqrt(N)`` with scipy's quantile and contains the mean of a much larger independent run in
  most of 20 independent runs;
- ``p_force_closure`` counts exactly the draws whose friction exceeds the ``l``-edge critical
  friction (found by bisection), and the Wilson interval contains the closed-form probability;
- Dex-Net's robust-quality parameters (the rows of ``docs/guide/conventions.md``) mean what ours
  do: its rotation ``expm(skew(xi))`` is ours, its translation and friction draws (scipy, called
  as Dex-Net calls it) have our draws' distributions under the stated mapping;
- a seed reproduces the result bit for bit, translating the whole grasp and centre of mass
  leaves it unchanged to round-off, bad arguments are refused naming them;
- the pose version (objects extra): with every sigma 0 it is ``evaluate(jaw_from_pose(..))``
  exactly, its pose draws have the stated distribution, and on a box (closed-form contacts) the
  draws whose jaws miss are exactly those whose centre leaves the face.

Every draw is seeded; the grasps are small (``l = 3`` or ``4`` edges, tens of samples) so that
the file runs in a few seconds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.special
import scipy.stats

from graspq_verify import Grasp, GraspBatch, Model, evaluate, quality_lower
from graspq_verify.errors import GraspqError, InvalidArgumentError
from graspq_verify.robustness.expected import (
    FRICTION_FLOOR,
    ExpectedQuality,
    expected_pose_quality,
    expected_quality,
    perturb_grasps,
    perturb_poses,
    rotations,
    t_interval,
    wilson_interval,
)

EXAMPLES = ("three_finger_stable", "pinch_marginal", "unstable_top", "three_finger_symmetric")


def example(name: str) -> Grasp:
    return Grasp.load(f"examples/{name}.json")


def examples_batch() -> GraspBatch:
    grasps = [example(name) for name in EXAMPLES if example(name).m == 3]
    return GraspBatch(
        [g.contacts for g in grasps],
        [g.normals for g in grasps],
        [float(g.mu) for g in grasps],
        [g.center_of_mass for g in grasps],
    )


def tilted(alpha: float, mu: float) -> Grasp:
    """Three contacts on the unit circle, normals turned by ``alpha`` from the radial direction,
    all the same way: the normal forces' moment about ``z`` must be met by friction, so the
    least friction for force closure is ``tan(alpha)`` (``min_friction`` certifies it)."""
    ang = 2.0 * np.pi * np.arange(3) / 3
    radial = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    tangent = np.stack([-np.sin(ang), np.cos(ang), np.zeros(3)], axis=1)
    return Grasp(radial, -np.cos(alpha) * radial + np.sin(alpha) * tangent, mu)


# --- every sigma 0: the grasp itself ----------------------------------------------------------


def test_zero_sigmas_give_evaluates_value_exactly() -> None:
    batch = examples_batch()
    r = expected_quality(batch, samples=3, edges=4)
    values = evaluate(batch, 4).values
    signed = quality_lower(batch, 4, signed=True)
    assert np.array_equal(r.mean_Q, values)  # bit for bit, not to round-off
    assert np.array_equal(r.mean_q, np.where(values > 0, values, np.minimum(signed, 0.0)))
    assert np.array_equal(r.p_force_closure, (values > 0).astype(float))
    assert set(np.unique(r.p_force_closure)) <= {0.0, 1.0}
    assert np.array_equal(r.std_Q, np.zeros(len(batch))) and r.missed.tolist() == [0] * len(batch)
    assert np.array_equal(r.mean_Q_interval[0], values)
    assert np.array_equal(r.mean_Q_interval[1], values)
    assert np.array_equal(r.mean_q_interval[1], r.mean_q)
    assert "Student t" in r.method and "Wilson" in r.method
    draws = perturb_grasps(batch, 3)
    for field in ("contacts", "normals", "mu", "center_of_mass", "torsion"):
        assert np.array_equal(getattr(draws, field), np.repeat(getattr(batch, field), 3, axis=0))


def test_zero_sigmas_on_one_soft_grasp_with_per_contact_friction() -> None:
    """A ``Grasp`` gives floats; soft fingers and per-contact ``mu`` (another code path of the
    pipeline) keep their form through the draws, so the value is still the same bits."""
    g0 = example("three_finger_stable")
    g = Grasp(g0.contacts, g0.normals, [0.4, 0.5, 0.6], torsion=[0.05, 0.0, 0.1])
    model = Model("L1", 0.5)
    r = expected_quality(g, samples=2, edges=4, model=model)
    assert isinstance(r, ExpectedQuality) and isinstance(r.mean_Q, float)
    assert r.mean_Q == float(evaluate(g, 4, model=model).values[0]) > 0
    assert r.p_force_closure == 1.0 and r.missed == 0 and r.samples == 2
    assert r.mean_Q == expected_quality(g, samples=2, edges=4, torque_scale=0.5).mean_Q


# --- the draws have the stated distributions --------------------------------------------------


def test_perturbations_have_the_stated_distributions() -> None:
    """4000 draws of one grasp: the sample moments match the docstring's distributions to 5%
    (each estimate's relative standard error is below 1.2%, so 5% is over 4 standard errors)."""
    g = example("three_finger_stable")
    n = 4000
    sp, sn, sf, sc = 0.01, 0.1, 0.2, 0.03
    d = perturb_grasps(g, n, sp, sn, sf, sc, seed=7)
    moved = d.contacts - g.contacts
    assert abs(moved.std() / sp - 1) < 0.05 and abs(moved.mean()) < 0.05 * sp
    cos = np.clip(np.einsum("kij,ij->ki", d.normals, g.normals), -1.0, 1.0)
    angle = np.arccos(cos)  # the half-normal angle theta = sn |Y|: E = sn sqrt(2 / pi)
    assert abs(angle.mean() / (sn * math.sqrt(2 / math.pi)) - 1) < 0.05
    assert abs(np.sqrt(np.mean(angle**2)) / sn - 1) < 0.05  # E theta^2 = sn^2
    assert np.allclose(np.linalg.norm(d.normals, axis=2), 1.0, atol=1e-15, rtol=0)
    # the tilt's direction in the tangent plane is uniform: its mean resultant is ~1/sqrt(n)
    for i in range(3):
        tilt = d.normals[:, i] - cos[:, i, None] * g.normals[i]
        tilt /= np.linalg.norm(tilt, axis=1, keepdims=True)
        assert np.linalg.norm(tilt.mean(axis=0)) < 0.05
    factor = d.mu / float(g.mu)  # one factor per draw, max(floor, 1 + sf X)
    assert abs(factor.mean() - 1) < 0.05 * sf and abs(factor.std() / sf - 1) < 0.05
    assert np.all(factor >= FRICTION_FLOOR)
    com = d.center_of_mass - g.center_of_mass
    assert abs(com.std() / sc - 1) < 0.05
    assert np.array_equal(d.torsion, np.zeros(n))


def test_friction_draws_are_floored() -> None:
    g = example("three_finger_stable")
    d = perturb_grasps(g, 200, friction_sigma=5.0, seed=3)
    factor = d.mu / float(g.mu)
    assert np.any(factor == FRICTION_FLOOR) and np.all(factor >= FRICTION_FLOOR)


# --- the intervals ----------------------------------------------------------------------------


def wilson_roots(k: int, n: int, z: float) -> tuple[float, float]:
    """The two roots of the score equation ``(k/n - p0)^2 = z^2 p0 (1 - p0) / n``, written as
    ``a p0^2 + b p0 + c = 0`` and solved by the quadratic formula (another algebraic form than
    the library's)."""
    p = k / n
    a, b, c = 1 + z * z / n, -(2 * p + z * z / n), p * p
    disc = math.sqrt(max(b * b - 4 * a * c, 0.0))
    return (-b - disc) / (2 * a), (-b + disc) / (2 * a)


@pytest.mark.parametrize("n, confidence", [(1, 0.95), (10, 0.9), (37, 0.95), (400, 0.99)])
def test_wilson_interval_is_its_closed_form(n: int, confidence: float) -> None:
    z = float(scipy.stats.norm.ppf(0.5 + confidence / 2))
    k = np.arange(n + 1)
    lo, hi = wilson_interval(k, n, confidence)
    roots = np.array([wilson_roots(int(j), n, z) for j in k])
    assert np.allclose(lo, roots[:, 0], atol=1e-13, rtol=0)
    assert np.allclose(hi, roots[:, 1], atol=1e-13, rtol=0)
    assert lo[0] == 0.0 and hi[-1] == 1.0 and np.all(lo <= k / n) and np.all(k / n <= hi)


@pytest.mark.parametrize("p, n", [(0.05, 60), (0.3, 60), (0.5, 25)])
def test_wilson_interval_covers_a_seeded_bernoulli_simulation(p: float, n: int) -> None:
    """20 000 seeded binomial draws: the share of intervals containing ``p`` is within 4
    binomial standard errors (0.6%) of the exact coverage ``sum_k pmf(k) [lo_k <= p <= hi_k]``
    (0.970, 0.934 and 0.957 for these cases), and that is within 2.5% of the nominal 95%: the
    Wilson interval's coverage oscillates about the nominal (Brown, Cai and DasGupta, Statist.
    Sci. 16, 2001), where the Wald interval ``p +- z sqrt(p (1 - p) / n)`` covers 0.806 at
    ``p = 0.05, n = 60``."""
    reps = 20_000
    k = np.random.default_rng(11).binomial(n, p, size=reps)
    lo, hi = wilson_interval(k, n, 0.95)
    simulated = np.mean((lo <= p) & (p <= hi))
    ks = np.arange(n + 1)
    lo_k, hi_k = wilson_interval(ks, n, 0.95)
    exact = float(np.sum(scipy.stats.binom.pmf(ks, n, p) * ((lo_k <= p) & (p <= hi_k))))
    assert abs(simulated - exact) < 4 * math.sqrt(exact * (1 - exact) / reps)
    assert abs(exact - 0.95) < 0.025


def test_t_interval_is_its_closed_form() -> None:
    x = np.random.default_rng(5).normal(2.0, 0.5, size=(4, 30))
    mean, std, lo, hi = t_interval(x, 0.9)
    assert np.allclose(mean, x.mean(axis=1), atol=1e-15, rtol=0)
    assert np.allclose(std, x.std(axis=1, ddof=1), atol=1e-15, rtol=0)
    half = scipy.stats.t.ppf(0.95, 29) * std / math.sqrt(30)
    assert np.allclose(hi - mean, half, atol=1e-14, rtol=0)
    assert np.allclose(mean - lo, half, atol=1e-14, rtol=0)
    one = t_interval(x[:, :1], 0.9)
    assert np.array_equal(one[0], x[:, 0]) and np.all(np.isnan(one[1]))
    assert np.all(one[2] == -np.inf) and np.all(one[3] == np.inf)


def test_mean_interval_contains_a_large_runs_mean() -> None:
    """20 copies of a grasp, each its own 20 draws (one call), against an independent run of
    1000 draws (another seed): at 95% at least 17 of the 20 intervals contain the large run's
    mean (19 expected; fewer than 17 has probability ~1.6% for a correct interval, and the large
    run's own error is ~7% of a half-width); each half-width is ``t_{19, 0.975} s / sqrt(20)``."""
    g = example("three_finger_stable")
    sigmas = dict(position_sigma=0.03, normal_sigma=0.05, friction_sigma=0.1)
    copies = GraspBatch([g.contacts] * 20, [g.normals] * 20, g.mu)
    runs = expected_quality(copies, samples=20, seed=1, edges=3, **sigmas)
    big = expected_quality(g, samples=1000, seed=2, edges=3, **sigmas)
    lo, hi = runs.mean_Q_interval
    assert big.p_force_closure == 1.0  # Q is then continuous near its mean: no mass at 0
    inside = (lo <= big.mean_Q) & (big.mean_Q <= hi)
    assert inside.sum() >= 17, inside
    assert len(np.unique(runs.mean_Q)) == 20  # each copy has its own draws
    half = scipy.stats.t.ppf(0.975, 19) * runs.std_Q / math.sqrt(20)
    assert np.allclose(hi - runs.mean_Q, half, atol=1e-14, rtol=0)
    assert big.mean_Q_interval[0] <= big.mean_Q <= big.mean_Q_interval[1]


def test_p_counts_the_draws_above_the_critical_friction() -> None:
    """``tilted(0.2, 0.3)`` is force closure on the 4-edge pyramids exactly when ``mu >
    mu_4*`` (``Q_4^-`` grows with ``mu``: each edge ``n + mu t`` at a smaller ``mu`` is a convex
    combination of ``n``, the mean of the edges, and that edge at a larger one); ``mu_4*`` by
    bisection.  The draws' friction factors decide ``p`` exactly, and the closed form
    ``P(mu (1 + sigma X) > mu_4*) = Phi((1 - mu_4* / mu) / sigma)`` lies in the Wilson
    interval."""
    mu, sigma, samples = 0.3, 0.3, 300
    g = tilted(0.2, mu)
    lo, hi = 0.0, 1.0
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        if quality_lower(Grasp(g.contacts, g.normals, mid), 4) > 0:
            hi = mid
        else:
            lo = mid
    assert math.tan(0.2) < lo < mu  # the l-edge critical friction is above the true one
    r = expected_quality(g, samples=samples, friction_sigma=sigma, seed=4, edges=4)
    factor = perturb_grasps(g, samples, friction_sigma=sigma, seed=4).mu / mu
    assert not np.any(np.abs(factor * mu - hi) < 1e-9)  # no draw on the threshold
    assert r.p_force_closure == np.mean(factor * mu > hi)
    p_true = float(scipy.special.ndtr((1 - hi / mu) / sigma))
    assert r.p_interval[0] <= p_true <= r.p_interval[1]
    assert 0.3 < r.p_force_closure < 0.9 and r.mean_q < r.mean_Q  # the misses' margins are < 0


def test_dexnet_parameters_map_onto_ours() -> None:
    """The Dex-Net rows of ``docs/guide/conventions.md`` (``random_variables.py`` of
    BerkeleyAutomation/dex-net), shown with scipy as Dex-Net calls it, 4000 seeded draws each:

    - ``sigma_grasp_rot``: Dex-Net turns by ``scipy.linalg.expm(skew(xi))``, ``xi ~
      multivariate_normal(0, sigma_rot**2)``: ``rotations(xi)`` is that matrix (to 1e-14);
    - ``sigma_grasp_trans``: ``multivariate_normal(center, sigma_trans**2)`` has the standard
      deviation ``sigma_trans`` per axis, ``translation_sigma``'s (``perturb_poses``);
    - ``sigma_friction_coef = v``: ``ParamsGaussianRV`` passes it to ``multivariate_normal`` as
      the covariance, so Dex-Net's friction has the standard deviation ``sqrt(v)``; with
      ``friction_sigma = sqrt(v) / friction_coef`` ours has the same distribution away from the
      floor (equal moments to 5%, a two-sample Kolmogorov-Smirnov test does not separate them).
    """
    from scipy.linalg import expm

    rng = np.random.default_rng(6)
    for xi in 0.3 * rng.standard_normal((20, 3)):
        skew = np.array([[0, -xi[2], xi[1]], [xi[2], 0, -xi[0]], [-xi[1], xi[0], 0]])
        assert np.allclose(rotations(xi), expm(skew), atol=1e-14, rtol=0)
    n, sigma = 4000, 0.002
    dex_t = scipy.stats.multivariate_normal(np.zeros(3), sigma**2).rvs(size=n, random_state=1)
    pose = np.eye(4)
    ours_t = perturb_poses(pose[None], np.zeros(1), (1, 0, 0), n, sigma, 0.0, rng)[:, :3, 3]
    for draws in (dex_t, ours_t):
        assert abs(draws.std(axis=0) / sigma - 1).max() < 0.05
    v, mu0 = 0.01, 0.5
    dex = scipy.stats.multivariate_normal(mu0, v).rvs(size=n, random_state=2)
    g = example("three_finger_stable")
    ours = perturb_grasps(Grasp(g.contacts, g.normals, mu0), n, friction_sigma=v**0.5 / mu0).mu
    for draws in (dex, ours):
        assert abs(draws.std() / v**0.5 - 1) < 0.05 and abs(draws.mean() - mu0) < 0.01
    assert scipy.stats.ks_2samp(dex, ours).pvalue > 0.01


# --- seeds, invariance, bad input -------------------------------------------------------------


def test_a_seed_reproduces_the_result() -> None:
    g = example("three_finger_symmetric")
    kw = dict(samples=12, position_sigma=0.05, normal_sigma=0.2, friction_sigma=0.5, edges=3)
    a, b = expected_quality(g, seed=9, **kw), expected_quality(g, seed=9, **kw)
    assert a == b and a.mean_Q == b.mean_Q and a.std_q == b.std_q
    assert expected_quality(g, seed=10, **kw).mean_Q != a.mean_Q


def test_translating_grasp_and_centre_of_mass_changes_nothing() -> None:
    """The same draws of the translated grasp are the translated draws: ``Q`` depends on ``c -
    z`` only, so the values agree to Qhull's round-off on coordinates of order 1 (1e-9,
    ``tol.report_translation``'s bound)."""
    g = example("three_finger_stable")
    shift = np.array([0.3, -2.0, 1.5])
    moved = Grasp(g.contacts + shift, g.normals, g.mu, g.center_of_mass + shift)
    kw = dict(samples=20, position_sigma=0.05, normal_sigma=0.1, friction_sigma=0.3, com_sigma=0.05)
    a, b = (
        expected_quality(g, seed=3, edges=3, **kw),
        expected_quality(moved, seed=3, edges=3, **kw),
    )
    for field in ("mean_Q", "mean_q", "std_Q", "p_force_closure"):
        assert abs(getattr(a, field) - getattr(b, field)) < 1e-9, field
    assert a.p_interval == b.p_interval


BAD = [
    ("samples", {"samples": 0}),
    ("samples", {"samples": 2.5}),
    ("samples", {"samples": True}),
    ("position_sigma", {"position_sigma": -0.1}),
    ("position_sigma", {"position_sigma": float("nan")}),
    ("normal_sigma", {"normal_sigma": float("inf")}),
    ("normal_sigma", {"normal_sigma": [0.1, 0.2]}),
    ("friction_sigma", {"friction_sigma": -1}),
    ("com_sigma", {"com_sigma": "0.1"}),
    ("seed", {"seed": -1}),
    ("seed", {"seed": 1.5}),
    ("confidence", {"confidence": 0.0}),
    ("confidence", {"confidence": 1.0}),
    ("confidence", {"confidence": float("nan")}),
    ("edges", {"edges": 2}),
    ("workers", {"workers": 0}),
    ("model", {"model": Model("Linf"), "metric": "Linf"}),
    ("torque_scale", {"torque_scale": -1.0}),
    ("position_sigma", {"position_sigma": 1e100, "samples": 20}),  # beyond a grasp's limits
    ("friction_sigma", {"friction_sigma": 1e100, "samples": 200}),
]


@pytest.mark.parametrize("field, kwargs", BAD, ids=[f"{f}-{i}" for i, (f, _) in enumerate(BAD)])
def test_bad_arguments_are_refused_naming_them(field: str, kwargs: dict[str, object]) -> None:
    g = example("three_finger_stable")
    with pytest.raises(InvalidArgumentError) as err:
        expected_quality(g, **{"samples": 2, **kwargs})  # type: ignore[arg-type]
    assert isinstance(err.value, GraspqError) and err.value.field == field
    assert str(err.value).startswith(field)


# --- the gripper pose (objects extra) ---------------------------------------------------------

#: The test box: 3 cm between the faces the jaws close on, 4 by 5 cm across them.
BOX = (0.03, 0.04, 0.05)


def box_and_pose() -> tuple[object, np.ndarray]:
    """A box centred at the origin and a Franka pose closing along ``x`` through ``(0, 0.004,
    -0.006)``, approaching along ``-z``: the contacts are ``(-+0.015, 0.004, -0.006)``."""
    trimesh = pytest.importorskip("trimesh")
    from graspq_verify.objects import GRIPPERS, load_object

    obj = load_object(trimesh.creation.box(extents=BOX))
    g = GRIPPERS["franka_panda"]
    pose = np.eye(4)
    pose[:3, :3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]  # x -> x, z -> -z
    pose[:3, 3] = np.array([0.0, 0.004, -0.006]) + g.offset * np.array([0.0, 0.0, 1.0])
    return obj, pose


def test_pose_zero_sigmas_give_evaluates_value_exactly() -> None:
    obj, pose = box_and_pose()
    from graspq_verify.objects import jaw_from_pose

    jaw = jaw_from_pose(obj, pose, 0.06, "franka_panda", torsion=0.005)
    assert np.allclose(jaw.contacts, [[-0.015, 0.004, -0.006], [0.015, 0.004, -0.006]])
    r = expected_pose_quality(obj, pose, 0.06, "franka_panda", samples=3, torsion=0.005, edges=3)
    assert r.mean_Q == float(evaluate(jaw, 3).values[0]) > 0
    assert r.p_force_closure == 1.0 and r.missed == 0 and r.std_Q == 0.0
    far = pose.copy()
    far[0, 3] += 1.0  # the jaws close on nothing: every draw misses
    none = expected_pose_quality(obj, far, 0.06, "franka_panda", samples=4, edges=3)
    assert none.missed == 4 and none.mean_Q == 0.0 and none.p_force_closure == 0.0


def test_pose_draws_have_the_stated_distribution() -> None:
    """Each draw's jaw centre is the centre moved by ``N(0, sigma_t^2 I)`` and its rotation
    ``exp([xi]_x) R`` with ``xi ~ N(0, sigma_r^2 I)``: the angle ``|xi|`` is Maxwell, ``E |xi| =
    2 sigma_r sqrt(2 / pi)``; drawn in the stated order (translations, then rotations)."""
    _, pose = box_and_pose()
    a, d, n, st, sr = np.array([0.0, 0.0, 1.0]), np.array([0.1034]), 4000, 0.002, 0.05
    drawn = perturb_poses(pose[None], d, a, n, st, sr, np.random.default_rng(8))
    rng = np.random.default_rng(8)
    dt, xi = rng.standard_normal((1, n, 3))[0], rng.standard_normal((1, n, 3))[0]
    centre = pose[:3, 3] + d[0] * pose[:3, :3] @ a
    moved = drawn[:, :3, 3] + d[0] * np.einsum("kij,j->ki", drawn[:, :3, :3], a)
    assert np.allclose(moved, centre + st * dt, atol=1e-15, rtol=0)
    assert np.allclose(drawn[:, :3, :3], rotations(sr * xi) @ pose[:3, :3], atol=1e-15, rtol=0)
    rel = np.einsum("kji,jl->kil", drawn[:, :3, :3], pose[:3, :3])  # R'^T R ~ exp(-[xi])
    angle = np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert abs(angle.mean() / (2 * sr * math.sqrt(2 / math.pi)) - 1) < 0.05
    assert np.allclose(np.einsum("kji,kjl->kil", drawn[:, :3, :3], drawn[:, :3, :3]), np.eye(3))
    assert np.array_equal(perturb_poses(pose[None], d, a, 3, 0.0, 0.0, rng), np.stack([pose] * 3))


def test_pose_draws_that_leave_the_face_are_the_misses() -> None:
    """Translations (and friction) only, on the box: the jaw line stays parallel to ``x``, so a
    draw gives a grasp exactly when its centre stays over the face, ``|y| <= 0.02`` and ``|z|
    <= 0.025``, and both jaws (6 cm apart) outside the 3 cm of box, ``|x| <= 0.03 - 0.015``;
    every such draw is an antipodal pair of soft fingers, force closure at any friction.  So
    ``missed`` is the count of the others, ``p = 1 - missed / N``, and ``mean_Q`` the hits'
    values (one ``evaluate`` of the same contacts at the drawn friction) over ``N``; the draws
    are reproduced in their stated order (translations, rotations, friction factors)."""
    obj, pose = box_and_pose()
    from graspq_verify.objects import jaw_from_pose

    samples, st, sf = 40, 0.02, 0.3
    r = expected_pose_quality(
        obj, pose, 0.06, "franka_panda", samples=samples, translation_sigma=st,
        friction_sigma=sf, seed=5, torsion=0.005, edges=3,
    )  # fmt: skip
    rng = np.random.default_rng(5)
    dt = rng.standard_normal((samples, 3)) * st
    rng.standard_normal((samples, 3))  # the rotations', unused at rotation_sigma = 0
    factor = np.maximum(FRICTION_FLOOR, 1 + sf * rng.standard_normal(samples))
    centre = np.array([0.0, 0.004, -0.006]) + dt
    off = (np.abs(centre[:, 1]) > BOX[1] / 2) | (np.abs(centre[:, 2]) > BOX[2] / 2)
    off |= np.abs(centre[:, 0]) > 0.03 - BOX[0] / 2  # a jaw starts inside the box
    assert 0 < off.sum() < samples and r.missed == off.sum()
    assert r.p_force_closure == 1 - off.sum() / samples
    poses = np.stack([pose] * samples)
    poses[:, :3, 3] += dt
    jaws = jaw_from_pose(obj, poses[~off], 0.06, "franka_panda", torsion=0.005)
    drawn = GraspBatch(
        jaws.contacts, jaws.normals, obj.mu * factor[~off], jaws.center_of_mass, jaws.torsion
    )
    q = evaluate(drawn, 3).values
    assert abs(r.mean_Q - q.sum() / samples) < 1e-12
    assert abs(r.mean_Q - evaluate(jaws, 3).values.sum() / samples) > 1e-6  # friction mattered


def test_pose_arguments_are_refused_naming_them() -> None:
    obj, pose = box_and_pose()
    cases = [
        ("rotation_sigma", {"rotation_sigma": -1.0}),
        ("translation_sigma", {"translation_sigma": float("nan")}),
        ("width", {"width": 0.09}),  # above the Franka hand's 0.08
        ("pose", {"pose": pose[:3]}),
        ("gripper", {"gripper": "panda"}),
        ("samples", {"samples": 0}),
        ("mu", {"mu": 0.0}),
        ("torsion", {"torsion": [0.1, 0.1, 0.1]}),
    ]
    for field, kwargs in cases:
        args = {"pose": pose, "width": 0.06, "gripper": "franka_panda", **kwargs}
        with pytest.raises(InvalidArgumentError) as err:
            expected_pose_quality(obj, **args)  # type: ignore[arg-type]
        assert err.value.field == field, (field, err.value)
