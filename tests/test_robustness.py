"""The robustness layer's claims (``docs/theory.md``, "Robustness", R.1-R.4).

Each test states the inequality it checks.  The radius ``lower`` is a derived bound, so besides
soundness (no grasp closer than ``lower`` found by an attack of the test's own fails force
closure) a test shows it nearly attained (a bound 5% larger would be false on the example).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

from graspq_verify import (
    Certificate,
    Grasp,
    certify,
    norm_bounds,
    quality_outer,
    sample_grasps,
    verify_certificate,
)
from graspq_verify.bounds import grasp_distance
from graspq_verify.certify import check_certificate
from graspq_verify.errors import InvalidArgumentError
from graspq_verify.model import Model
from graspq_verify.model.perturbation import box_norm, contact_norms, contact_values
from graspq_verify.robustness import robustness
from graspq_verify.socp import force_closure_margin

from .strategies import examples, inward_batch

EXAMPLE = Grasp.load("examples/three_finger_stable.json")
#: Qhull's inner polytope at this many edges decides force closure of the attacked grasps.
FINE_EDGES = 16
#: Slack of the pointwise inequalities (R.1, R.3): round-off of the closed forms.
POINTWISE = 1e-12


@st.composite
def stable_grasps(draw, m: int = 3) -> Grasp:
    """A grasp with contacts around the centre and normals roughly inwards (usually stable)."""
    seed = draw(st.integers(0, 2**31 - 1))
    mu = draw(st.floats(0.4, 1.5))
    return inward_batch(1, m=m, mu=mu, noise=0.3, seed=seed)[0]


def _random_perturbation(g: Grasp, distance: float, rng: np.random.Generator) -> Grasp:
    """A grasp at exactly ``distance`` from ``g``: the budget split at random over the contacts'
    offsets and normals (each normal turned about a random axis by the angle whose chord is its
    share)."""
    shares = rng.dirichlet(np.ones(2 * g.m)) * distance
    shift = rng.standard_normal((g.m, 3))
    shift *= (shares[: g.m] / np.linalg.norm(shift, axis=1))[:, None]
    normals = []
    for n, chord in zip(g.normals, shares[g.m :], strict=True):
        t = np.cross(n, rng.standard_normal(3))
        t /= np.linalg.norm(t)
        angle = 2 * np.arcsin(min(chord / 2, 1.0))
        normals.append(np.cos(angle) * n + np.sin(angle) * t)
    return Grasp(g.contacts + shift, np.array(normals), g.mu, g.center_of_mass, g.torsion)


def _steepest(g: Grasp, distance: float) -> Grasp:
    """The test's own descent: at ``q``'s nearest facet direction ``u*`` (the certificate's upper
    direction), the contact whose ``h_i(u*)`` is largest is moved against its gradient (normal
    and offset together) by ``distance``: the first-order steepest descent of ``h_S(u*)``."""
    cert = certify(g)
    u = np.asarray(cert.evidence["upper_direction"])
    r = g.contacts - g.center_of_mass
    h = contact_values(g.normals, r, g.contact_mu, np.zeros(g.m), u[None])
    i = int(np.argmax(h))
    eps = 1e-7
    grad = np.zeros(6)
    for k in range(6):
        step = np.zeros(6)
        step[k] = eps
        n_p, r_p = g.normals[i] + step[:3], r[i] + step[3:]
        n_m, r_m = g.normals[i] - step[:3], r[i] - step[3:]
        hp = contact_values(n_p, r_p, g.contact_mu[i], 0.0, u)
        hm = contact_values(n_m, r_m, g.contact_mu[i], 0.0, u)
        grad[k] = (hp - hm) / (2 * eps)
    grad[:3] -= (grad[:3] @ g.normals[i]) * g.normals[i]  # tangent to the sphere
    direction = -grad / np.linalg.norm(grad)
    normals, contacts = g.normals.copy(), g.contacts.copy()
    dn, dr = direction[:3], direction[3:]
    # split ``distance`` between the two blocks as the gradient does, chord for the normal
    total = np.linalg.norm(dn) + np.linalg.norm(dr)
    chord = distance * np.linalg.norm(dn) / total
    if np.linalg.norm(dn) > 0:
        t = dn / np.linalg.norm(dn)
        angle = 2 * np.arcsin(min(chord / 2, 1.0))
        normals[i] = np.cos(angle) * normals[i] + np.sin(angle) * t
    if np.linalg.norm(dr) > 0:
        contacts[i] = contacts[i] + (distance - chord) * dr / np.linalg.norm(dr)
    return Grasp(contacts, normals, g.mu, g.center_of_mass, g.torsion)


def _force_closure(g: Grasp) -> bool:
    """Force closure by two checks a grasp that is not would fail: the SOCP's margin is positive
    (internal forces strictly inside the cones), and Qhull's circumscribed polytope at
    ``FINE_EDGES`` holds the origin in its interior (``Q_l^+ >= Q > 0`` is necessary; the inner
    ``Q_l^-`` may be 0 for a small ``q``)."""
    outer = float(quality_outer(g, edges=FINE_EDGES)) > 0
    return outer and force_closure_margin(g).extra["sign"] == "positive"


@settings(
    max_examples=examples(4),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target],
)
@given(stable_grasps(), st.integers(0, 2**16))
def test_no_grasp_closer_than_the_certified_radius_fails(g: Grasp, seed: int) -> None:
    """``d(g, g') < lower  =>  g'`` force closure (R.2), against two attacks of the test's own:
    random splits of the budget and the steepest descent of ``h_S`` at ``q``'s nearest facet, at
    ``0.999 lower``.  Also ``lower <= upper``, the counterexample re-certifies as not force
    closure at distance ``upper``, and the certificate with the radius evidence verifies."""
    assume(certify(g).verdict == "stable")
    r = robustness(g, seed=seed % 7)
    assert 0 < r.lower <= r.upper
    assert r.counterexample is not None and r.counterexample_certificate is not None
    assert r.counterexample_certificate.verdict in ("unstable", "marginal")
    assert verify_certificate(r.counterexample, r.counterexample_certificate)
    assert abs(float(grasp_distance(g, r.counterexample)) - r.upper) <= 1e-12 * (1 + r.upper)
    assert verify_certificate(g, r.certificate)
    rng = np.random.default_rng(seed)
    for _ in range(4):
        moved = _random_perturbation(g, 0.999 * r.lower, rng)
        assert _force_closure(moved)
    assert _force_closure(_steepest(g, 0.999 * r.lower))


def test_the_radius_is_nearly_attained() -> None:
    """On the bundled stable grasp ``upper <= 1.05 lower``: the attack's grasp, certified
    unstable, is within 5% of the certified radius, so a bound 5% larger than R.2's would be
    false there (the test fails if the bound were stated tighter than it is)."""
    r = robustness(EXAMPLE)
    assert r.counterexample_certificate is not None
    assert r.counterexample_certificate.verdict == "unstable"
    assert r.lower <= r.upper <= 1.05 * r.lower
    # and 1.05 lower is false as a radius: a grasp at distance < 1.05 lower is not force closure
    assert float(grasp_distance(EXAMPLE, r.counterexample)) < 1.05 * r.lower
    assert r.lower > 4 * r.global_radius  # R.2 against Theorem 3.6's |q| / L


def test_tampered_robustness_claims_are_refused() -> None:
    """A certificate whose radius, weights, atoms or box claims were altered does not verify."""
    r = robustness(EXAMPLE, position=0.01, normal=np.radians(3), friction=0.1)
    text = r.certificate.to_json()
    assert verify_certificate(EXAMPLE, Certificate.from_json(text))

    def altered(change) -> bool:
        data = json.loads(text)
        change(data["evidence"]["robustness"])
        return verify_certificate(EXAMPLE, Certificate.from_json(json.dumps(data)))

    def scale(key: str, factor: float):
        def change(e):
            part, name = key.split(".")
            e[part][name] *= factor

        return change

    assert not altered(scale("radius.lower", 1.2))
    assert not altered(lambda e: e["radius"]["weights"].__setitem__(0, 0.01))
    assert not altered(lambda e: e["radius"]["atoms"].__setitem__("angle", []))
    assert not altered(scale("box.scale", 1.5))
    assert not altered(scale("box.position", 4.0))
    assert not altered(scale("box.q_worst_lower", 1.5))
    assert not altered(lambda e: e.__setitem__("radius", "big"))
    # negative sizes shrink K_box: a box that does not hold would re-check (the reviewer's case)
    assert not altered(lambda e: e["box"].__setitem__("com", -0.009))
    assert not altered(lambda e: e["box"].__setitem__("normal", -0.3))
    assert not altered(lambda e: e["box"].__setitem__("friction", -0.5))
    assert not altered(lambda e: e["box"].__setitem__("normal", 4.0))
    assert not altered(lambda e: e["box"].__setitem__("holds", "true"))


def test_the_radius_is_translation_invariant() -> None:
    """``d`` and force closure see offsets only: moving contacts and centre by one vector moves
    the counterexample with them (the same distance, still certified unstable), and the certified
    ``lower`` moves only within the cutting planes' stopping gap (``RELATIVE_GAP``: Qhull's
    round-off differs on the moved points), each below the other's ``upper``."""
    shift = np.array([3.0, -1.0, 0.5])
    moved = Grasp(
        EXAMPLE.contacts + shift, EXAMPLE.normals, EXAMPLE.mu, EXAMPLE.center_of_mass + shift
    )
    a, b = robustness(EXAMPLE), robustness(moved)
    assert abs(a.lower - b.lower) <= 2 * norm_bounds.RELATIVE_GAP * a.lower
    assert max(a.lower, b.lower) <= min(a.upper, b.upper)
    assert a.counterexample is not None
    carried = Grasp(
        a.counterexample.contacts + shift,
        a.counterexample.normals,
        a.counterexample.mu,
        a.counterexample.center_of_mass + shift,
    )
    assert float(grasp_distance(moved, carried)) == pytest.approx(a.upper, rel=1e-12)
    assert certify(carried).verdict == "unstable"


def test_a_pinch_has_radius_zero() -> None:
    """A grasp with ``q = 0`` (the bundled pinch, certified marginal) is its own counterexample:
    ``lower = upper = 0``."""
    g = Grasp.load("examples/pinch_marginal.json")
    r = robustness(g)
    assert r.certificate.verdict == "marginal"
    assert r.lower == 0 and r.upper == 0 and r.counterexample is g and r.ratio == 1


def test_box_in_scaled_units_says_the_same() -> None:
    """Lengths times ``k`` with the torque scale over ``k`` leave every ``W_i`` unchanged, and
    the box ``(k p, theta, f, k p_z)`` is the box ``(p, theta, f, p_z)`` (R.3, Units): ``holds``,
    ``q_worst_lower`` and ``scale`` are equal."""
    k = 0.01
    small = Grasp(EXAMPLE.contacts * k, EXAMPLE.normals, EXAMPLE.mu, EXAMPLE.center_of_mass * k)
    a = robustness(EXAMPLE, position=0.02, normal=np.radians(4), friction=0.1, com=0.01)
    b = robustness(
        small, position=0.02 * k, normal=np.radians(4), friction=0.1, com=0.01 * k,
        torque_scale=1 / k,
    )  # fmt: skip
    assert a.holds is True and b.holds is True
    assert a.q_worst_lower is not None and b.q_worst_lower is not None
    assert abs(a.q_worst_lower - b.q_worst_lower) <= 1e-6 * a.q_worst_lower
    assert a.scale is not None and b.scale is not None
    assert abs(a.scale - b.scale) <= 1e-6 * a.scale


def test_every_grasp_sampled_in_a_box_that_holds_keeps_the_worst_case() -> None:
    """``holds`` and ``q_worst_lower`` (R.3): seeded grasps drawn in the box (corners of it:
    every contact moved by the full position, every normal by the full angle, friction at its
    lowest) are force closure with ``q(g') >= q_worst_lower`` (their certified upper end is not
    below it); the attack's grasp has ``q_worst_lower <= q_worst_upper``."""
    theta, p, f = np.radians(3), 0.01, 0.1
    r = robustness(EXAMPLE, position=p, normal=theta, friction=f)
    assert r.holds is True and r.q_worst_lower is not None and r.q_worst_upper is not None
    assert r.q_worst_lower <= r.q_worst_upper
    rng = np.random.default_rng(5)
    for _ in range(6):
        shift = rng.standard_normal((3, 3))
        shift *= p / np.linalg.norm(shift, axis=1, keepdims=True)
        normals = []
        for n in EXAMPLE.normals:
            t = np.cross(n, rng.standard_normal(3))
            t /= np.linalg.norm(t)
            normals.append(np.cos(theta) * n + np.sin(theta) * t)
        moved = Grasp(EXAMPLE.contacts + shift, normals, EXAMPLE.contact_mu * (1 - f))
        cert = certify(moved)
        assert cert.verdict == "stable"
        assert cert.q_upper >= r.q_worst_lower


@settings(max_examples=examples(60), deadline=None)
@given(stable_grasps(), st.integers(0, 2**31 - 1), st.floats(0.0, 0.5))
def test_sensitivity_bounds_hold_pointwise(g: Grasp, seed: int, twist: float) -> None:
    """R.1 ``|h_i(u; g') - h_i(u; g)| <= K_i(u) d_i`` and R.3 ``h_i(u; g) - h_i(u; g') <=
    D_i(u)`` at random directions, moves and frictions (soft fingers with torsion ``twist``)."""
    rng = np.random.default_rng(seed)
    soft = Grasp(g.contacts, g.normals, g.mu, g.center_of_mass, twist)
    model = Model()
    u = rng.standard_normal((8, 6))
    size = 10 ** rng.uniform(-4, 0)
    moved = _random_perturbation(soft, size, rng)
    r, r2 = soft.contacts - soft.center_of_mass, moved.contacts - moved.center_of_mass
    mu, tw = soft.contact_mu, soft.contact_torsion
    h = contact_values(soft.normals[None], r[None], mu, tw, u[:, None])
    h2 = contact_values(moved.normals[None], r2[None], mu, tw, u[:, None])
    d = np.linalg.norm(soft.normals - moved.normals, axis=1) + np.linalg.norm(r - r2, axis=1)
    k = contact_norms(soft.as_batch(), model, u[None])[0]
    assert np.all(np.abs(h2 - h) <= k * d + POINTWISE * (1 + np.abs(h)))
    # the box: the same moves, friction lowered by f; the drop is at most D_i(u)
    f = rng.uniform(0, 0.9)
    chord = float(np.max(np.linalg.norm(soft.normals - moved.normals, axis=1)))
    shift = float(np.max(np.linalg.norm(r - r2, axis=1)))
    h3 = contact_values(moved.normals[None], r2[None], mu * (1 - f), tw, u[:, None])
    drop = box_norm(soft.as_batch(), model, u[None], chord, shift, f)[0]
    assert np.all(h - h3 <= drop[:, None] + POINTWISE * (1 + np.abs(h)))


def test_the_offset_sensitivity_is_attained() -> None:
    """R.1 is sharp in its offset term: a hard contact at the centre with ``u = (0, b)``,
    ``b`` orthogonal to the cone's rim direction ``(n + mu t) / s``, moved by ``delta`` along
    ``t' = b x (n + mu t) / |.|`` gains exactly ``s lam |b| |delta| = K(u) d``."""
    mu, delta = 0.8, 1e-3
    n, t = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    rim = (n + mu * t) / np.sqrt(1 + mu * mu)
    b = np.cross(rim, [0.0, 1.0, 0.0])
    b /= np.linalg.norm(b)
    u = np.concatenate([np.zeros(3), b])
    # lam b x dr = delta |b| rim needs dr = delta rim x b / |b| (b ⊥ rim)
    dr = delta * np.cross(rim, b)
    g = Grasp([[0.0, 0.0, 0.0]], [n], mu)
    before = contact_values(n, np.zeros(3), mu, 0.0, u)
    after = contact_values(n, dr, mu, 0.0, u)
    k = contact_norms(g.as_batch(), Model(), u[None, None])[0, 0, 0]
    assert after - before == pytest.approx(k * delta, rel=1e-9)


def _bracketed(g: Grasp, metric: str, lam: float) -> None:
    r = robustness(g, metric=metric, torque_scale=lam)
    assert 0 < r.lower <= r.upper < np.inf
    assert r.counterexample_certificate is not None
    assert r.counterexample_certificate.verdict in ("unstable", "marginal")
    assert r.counterexample_certificate.contact_model == Model(metric, lam)
    assert verify_certificate(g, r.certificate)


def test_linf_is_bracketed() -> None:
    """Linf with a torque scale: ``0 < lower <= upper`` with a counterexample that certifies not
    force closure under the same model, and the radius evidence verifies."""
    _bracketed(EXAMPLE, "Linf", 0.7)


def test_per_contact_friction_is_bracketed() -> None:
    """Per-contact ``mu`` (four contacts): the same (the attack's segment keeps each contact's
    friction)."""
    c = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 0, 1]])
    _bracketed(Grasp(c, -c, [0.8, 0.7, 0.9, 0.6]), "L1", 1.0)


@pytest.mark.slow
def test_soft_fingers_are_bracketed() -> None:
    """The same for soft fingers (slow: soft-finger certificates take 5-60 s each, issue 29,
    and the radius certifies the grasp, its counterexample and the shortcut's candidates)."""
    soft = Grasp(EXAMPLE.contacts, EXAMPLE.normals, EXAMPLE.mu, EXAMPLE.center_of_mass, 0.05)
    _bracketed(soft, "L1", 0.5)


def test_an_unstable_grasp_stays_unstable_within_its_radius() -> None:
    """Unstable grasps (R.2): every grasp within the witness radius is still not force closure
    (random moves at 0.999 of it keep ``max_i h_i(u) < 0`` at the witness, so the SOCP finds no
    margin), and the evidence verifies."""
    g = Grasp.load("examples/unstable_top.json")
    r = robustness(g)
    assert r.certificate.verdict == "unstable"
    assert 0 < r.lower <= r.upper
    assert verify_certificate(g, r.certificate)
    found = 0
    for h in sample_grasps(40, m=3, r=2.0, mu=1.0, seed=3)[:3]:  # unstable, with an upper end
        rh = robustness(h)
        assert rh.certificate.verdict == "unstable"
        if rh.counterexample is not None:
            # the upper end is attained by a grasp certified stable
            found += 1
            assert rh.counterexample_certificate is not None
            assert rh.counterexample_certificate.verdict == "stable"
            assert rh.lower <= rh.upper == float(grasp_distance(h, rh.counterexample))
    assert found == 3
    u = np.asarray(r.evidence["radius"]["witness"])
    rng = np.random.default_rng(2)
    for _ in range(5):
        moved = _random_perturbation(g, 0.999 * r.lower, rng)
        rr = moved.contacts - moved.center_of_mass
        h = contact_values(moved.normals, rr, moved.contact_mu, np.zeros(g.m), u[None])
        assert np.max(h) < 0
        assert certify(moved).verdict == "unstable"


def test_bad_boxes_are_refused_naming_the_field() -> None:
    """Negative sizes, an angle of pi or more, a friction loss of 1 or more: ``GraspqError``
    naming the field."""
    for kwargs, field in (
        ({"position": -1.0}, "position"),
        ({"normal": np.pi}, "normal"),
        ({"friction": 1.0}, "friction"),
        ({"com": float("nan")}, "com"),
        ({"position": [0.1, 0.2]}, "position"),
    ):
        with pytest.raises(InvalidArgumentError) as info:
            robustness(EXAMPLE, **kwargs)
        assert info.value.field == field
    plain = check_certificate(EXAMPLE, certify(EXAMPLE))  # a certificate without robustness claims
    assert all(plain.values()) and not any(name.startswith(("radius", "box")) for name in plain)


def test_no_radius_is_claimed_when_no_polytope_holds_the_origin(monkeypatch) -> None:
    """When the cutting planes end without a polytope around the origin (a nearly marginal
    stable grasp), ``lower`` is 0 and the certificate claims no radius, so it still verifies."""
    from graspq_verify import norm_bounds as nb
    from graspq_verify.robustness import stability

    real = nb.refine

    def failing(frames, norm, max_rounds=nb.MAX_ROUNDS):
        found = real(frames, norm, max_rounds)
        # three points: a flat polytope, which holds no ball around the origin
        return nb.PolytopeBound(
            -np.inf, -np.inf, found.direction, found.estimate, found.atoms.prefix(3), 0, "planted"
        )

    monkeypatch.setattr(stability.norm_bounds, "refine", failing)
    r = robustness(EXAMPLE)
    assert r.lower == 0
    assert "radius" not in r.evidence
    assert verify_certificate(EXAMPLE, r.certificate)
