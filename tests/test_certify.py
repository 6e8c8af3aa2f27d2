"""Certificates: verdicts on the examples, checks without a solver, tampering, JSON,
Theorem 3.6 forward."""

from __future__ import annotations

import dataclasses
import importlib
import json
from pathlib import Path

import numpy as np
import pytest

from graspq_verify import (
    Certificate,
    CertificateError,
    Grasp,
    InvalidArgumentError,
    InvalidGraspError,
    certify,
    check_certificate,
    exact_bracket,
    grasp_distance,
    grasp_matrix,
    socp,
    support_function,
    verify_certificate,
)
from graspq_verify.certify import verdict_for
from graspq_verify.classical import polytope_wrenches
from graspq_verify.cli import main
from graspq_verify.jsonable import jsonable

from .fakes import failing_solver

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
# the module (the package's attribute ``certify`` is the function)
certify_module = importlib.import_module("graspq_verify.certify")
#: The certificate's modules whose names the planted failures replace.
issue_module = importlib.import_module("graspq_verify.certify.issue")
checks_module = importlib.import_module("graspq_verify.certify.checks")


@pytest.fixture(scope="module")
def certified() -> dict:
    out = {}
    for name in ("three_finger_stable", "unstable_top", "pinch_marginal", "fig3_sphere"):
        g = Grasp.load(EXAMPLES / f"{name}.json")
        out[name] = (g, certify(g))
    return out


@pytest.mark.parametrize(
    "name, verdict",
    [
        ("three_finger_stable", "stable"),
        ("unstable_top", "unstable"),
        ("pinch_marginal", "marginal"),
        ("fig3_sphere", "stable"),
    ],
)
def test_example_verdicts_and_checks(certified, name: str, verdict: str) -> None:
    g, cert = certified[name]
    assert cert.verdict == verdict, cert.reason
    checks = check_certificate(g, cert)
    assert all(checks.values()), checks
    assert cert.q_upper - cert.q_lower <= cert.tolerance
    assert cert.Q_lower == max(0.0, cert.q_lower)
    if verdict == "stable":
        assert cert.q_lower > cert.tolerance and cert.certified_radius == pytest.approx(
            cert.q_lower / cert.lipschitz_constant
        )
        assert cert.quality_lower[20] <= cert.Q_upper + 1e-9
    if verdict == "unstable":
        assert cert.q_upper < 0 and all(v == 0 for v in cert.quality_lower.values())


def test_json_round_trip(certified) -> None:
    for g, cert in certified.values():
        back = Certificate.from_json(cert.to_json())
        assert (
            back.verdict == cert.verdict
            and back.q_lower == cert.q_lower
            and back.q_upper == cert.q_upper
        )
        assert verify_certificate(g, back)
    with pytest.raises(InvalidArgumentError, match="^certificate"):
        Certificate.from_json("{}")


def _tampered(cert: Certificate, change) -> Certificate:
    data = json.loads(cert.to_json())
    change(data)
    return Certificate.from_json(json.dumps(data))


TAMPERING = {
    "raise the lower bound": lambda d: d.update(
        q_lower=d["q_lower"] + 0.01, Q_lower=d["Q_lower"] + 0.01
    ),
    "lower the upper bound": lambda d: d.update(
        q_upper=d["q_upper"] - 0.01, Q_upper=max(0.0, d["q_upper"] - 0.01)
    ),
    "inflate the radius": lambda d: d.update(certified_radius=2 * d["certified_radius"] + 0.01),
    "edit a classical value": lambda d: d["quality_lower"].update(
        {"8": d["quality_lower"]["8"] + 0.01}
    ),
    "flip the verdict": lambda d: d.update(
        verdict="stable" if d["verdict"] != "stable" else "unstable"
    ),
    "turn the upper direction": lambda d: d["evidence"].update(
        upper_direction=list(-np.array(d["evidence"]["upper_direction"]))
    ),
}


@pytest.mark.parametrize("how", sorted(TAMPERING))
@pytest.mark.parametrize("name", ["three_finger_stable", "unstable_top"])
def test_tampered_certificates_fail(certified, name: str, how: str) -> None:
    g, cert = certified[name]
    assert not verify_certificate(g, _tampered(cert, TAMPERING[how]))


def test_tampered_evidence_fails(certified) -> None:
    g, cert = certified["three_finger_stable"]
    moved = _tampered(
        cert,
        lambda d: d["evidence"].update(inner_angle=[a + 0.3 for a in d["evidence"]["inner_angle"]]),
    )
    assert not verify_certificate(g, moved)
    pushed = _tampered(
        cert, lambda d: d["evidence"].update(internal_forces=[[0.0, 0.0, 1.0]] * g.m)
    )
    assert not verify_certificate(g, pushed)  # not balanced: |G F| is not small
    g_u, cert_u = certified["unstable_top"]
    flipped = _tampered(
        cert_u, lambda d: d["evidence"].update(witness=list(-np.array(d["evidence"]["witness"])))
    )
    assert not verify_certificate(g_u, flipped)


def test_a_certificate_fails_on_another_grasp(certified) -> None:
    g, cert = certified["three_finger_stable"]
    other = Grasp(g.contacts + 1e-3, g.normals, g.mu)
    assert not verify_certificate(other, cert)
    # even with its grasp record swapped, the evidence does not fit the other grasp
    forged = _tampered(cert, lambda d: d.update(grasp=other.to_dict()))
    assert not verify_certificate(other, forged)
    g_u, cert_u = certified["unstable_top"]
    assert not verify_certificate(g, _tampered(cert_u, lambda d: d.update(grasp=g.to_dict())))


def test_theorem_3_6_forward_within_the_certified_radius(certified) -> None:
    """Every ``g'`` with ``d(g, g') < lower / L`` (contacts kept in the same ball) keeps ``q > 0``:
    checked exactly."""
    g, cert = certified["three_finger_stable"]
    rng = np.random.default_rng(70)
    r = cert.contact_radius
    for _ in range(12):
        dc, dn = rng.standard_normal(g.contacts.shape), rng.standard_normal(g.normals.shape)
        for scale in np.geomspace(1.0, 1e-6, 60):
            contacts = g.contacts + scale * dc
            contacts *= np.minimum(1.0, r / np.linalg.norm(contacts, axis=1))[
                :, None
            ]  # stay in B(r)
            normals = g.normals + scale * dn
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            near = Grasp(contacts, normals, g.mu)
            if grasp_distance(g, near) < 0.99 * cert.certified_radius:
                break
        assert grasp_distance(g, near) < cert.certified_radius
        assert socp.force_closure_margin(near).extra["sign"] == "positive"


def test_symmetric_grasp_is_stable_although_its_bracket_is_wide() -> None:
    """An exactly symmetric grasp defeats the cutting planes (its nearest facets come in symmetric
    families and the gap stalls): the bracket stays wider than ``tol``, but ``q > tol`` is proven,
    so the verdict is ``stable`` with ``converged`` False; the lower end is the best sound bound
    held: the inscribed 20-edge pyramids (exact points of S, every facet checked) are above the
    bracket's own, ``q_lower = Q_20^-`` to Qhull's round-off (1e-9)."""
    g = Grasp.load(EXAMPLES / "three_finger_symmetric.json")
    cert = certify(g)
    own = exact_bracket(g)
    assert not own.converged and own.lower > cert.tolerance
    assert cert.verdict == "stable" and not cert.converged, cert.reason
    assert cert.width == cert.q_upper - cert.q_lower > cert.tolerance
    assert "did not reach" in cert.reason
    assert cert.evidence["lower_edges"] == 20 and cert.q_lower > own.lower
    assert abs(cert.q_lower - cert.quality_lower[20]) <= 1e-9
    assert cert.certified_radius == cert.q_lower / cert.lipschitz_constant
    assert verify_certificate(g, cert)
    assert verify_certificate(g, Certificate.from_json(cert.to_json()))


@pytest.mark.parametrize(
    "lower, upper, verdict",
    [
        (0.3, 0.5, "stable"),  # wide, but q > tol is proven
        (2e-6, 2e-6, "stable"),
        (-np.inf, -0.2, "unstable"),  # no lower bound needed: q < -tol is proven
        (-0.5, -2e-6, "unstable"),
        (-1e-7, 1e-7, "marginal"),
        (-1e-6, 1e-6, "marginal"),
        (-0.5, 0.5, "undecided"),
        (5e-7, 0.5, "undecided"),  # q > 0 but not beyond tol
        (-np.inf, np.inf, "undecided"),
        (np.nan, 1.0, "undecided"),
    ],
)
def test_verdict_says_what_the_bracket_proves(lower: float, upper: float, verdict: str) -> None:
    """``verdict_for``: stable iff ``lower > tol``, unstable iff ``upper < -tol``, marginal iff
    ``-tol <= lower <= upper <= tol``, whatever the width (tol = 1e-6)."""
    assert verdict_for(lower, upper, 1e-6) == verdict


def _circle_points_bracket_is_wrong(monkeypatch) -> None:
    """Make ``certify`` receive a bracket whose lower end its evidence does not prove."""
    real = issue_module.exact_bracket

    def inflated(g, tol=1e-6, **model):
        b = real(g, tol, **model)
        return dataclasses.replace(b, lower=b.lower + 0.01, upper=b.upper + 0.01)

    monkeypatch.setattr(issue_module, "exact_bracket", inflated)


def test_claims_that_do_not_recheck_are_dropped_never_issued(monkeypatch) -> None:
    """A bracket whose lower end is 0.01 above what its inner polytope proves (planted): the
    certificate recomputes the lower end from the evidence (never above it), so it still
    verifies, and nothing claims more than the evidence gives."""
    _circle_points_bracket_is_wrong(monkeypatch)
    g = Grasp.load(EXAMPLES / "three_finger_stable.json")
    honest = exact_bracket(g)
    cert = certify(g)
    assert verify_certificate(g, cert)
    assert cert.q_lower <= honest.lower + 1e-12


def test_failed_evidence_leaves_an_undecided_certificate_that_rechecks(monkeypatch) -> None:
    """Evidence that does not re-check (the inner points' check planted to fail after certify
    gathered it) is dropped: the certificate is ``undecided``, claims no lower bound, says why,
    and still verifies."""
    g = Grasp.load(EXAMPLES / "three_finger_stable.json")
    real = checks_module._lower_evidence
    calls = {"n": 0}

    def failing_once(g, evidence, model):  # right when certify gathers it, wrong when checked
        calls["n"] += 1
        found = real(g, evidence, model)
        return (found[0], -np.inf) if found and calls["n"] > 1 else found

    monkeypatch.setattr(issue_module, "_lower_evidence", failing_once)
    monkeypatch.setattr(checks_module, "_lower_evidence", failing_once)
    cert = certify(g)
    assert cert.verdict == "undecided" and "did not re-check" in cert.reason
    assert cert.q_lower == -np.inf and cert.certified_radius == 0.0
    assert verify_certificate(g, cert)


def test_no_certificate_is_issued_when_nothing_rechecks(monkeypatch) -> None:
    """When even the weakened certificate fails its checks (the grasp check planted to fail),
    ``certify`` raises ``CertificateError`` instead of returning it."""
    monkeypatch.setattr(checks_module, "_same_grasp", lambda g, cert: False)
    with pytest.raises(CertificateError, match="re-checks"):
        certify(Grasp.load(EXAMPLES / "three_finger_stable.json"))


def test_certificates_of_0_1_0_without_width_still_load() -> None:
    """Certificates written before ``width`` and ``converged`` existed load, with both derived."""
    g = Grasp.load(EXAMPLES / "three_finger_stable.json")
    data = json.loads(certify(g).to_json())
    del data["width"], data["converged"]
    back = Certificate.from_json(json.dumps(data))
    assert back.converged and back.width == back.q_upper - back.q_lower
    assert verify_certificate(g, back)


@pytest.mark.parametrize(
    "name, code", [("three_finger_stable", 0), ("unstable_top", 1), ("pinch_marginal", 1)]
)
def test_cli_certify_exit_codes(name: str, code: int, capsys) -> None:
    assert main(["certify", str(EXAMPLES / f"{name}.json")]) == code
    assert "verdict:" in capsys.readouterr().out
    assert main(["certify", str(EXAMPLES / f"{name}.json"), "--json"]) == code
    cert = Certificate.from_json(capsys.readouterr().out)
    assert verify_certificate(Grasp.load(EXAMPLES / f"{name}.json"), cert)


def test_cli_certify_bad_input(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"contacts": [[0, 0, 1]], "normals": [[0, 0, 2]], "mu": 0.5}))
    assert main(["certify", str(bad)]) == 2
    assert "normals" in capsys.readouterr().err
    assert main(["certify", str(EXAMPLES / "unstable_top.json"), "--tol", "-1"]) == 2
    # ragged contacts (numpy cannot even take their shape), for a grasp and for a batch
    ragged = tmp_path / "ragged.json"
    for contacts in ([[1, 0, 0], [0, 1]], [[[1, 0, 0], [0, 1]]]):
        ragged.write_text(json.dumps({"contacts": contacts, "normals": contacts, "mu": 0.5}))
        for command in (["certify", str(ragged)], ["evaluate", str(ragged)]):
            assert main(command) == 2
            assert "contacts" in capsys.readouterr().err
    for command, field in (
        (["certify", str(tmp_path), "--index", "0"], "dataset"),  # a directory, not a dataset
        (["certify", "--object", "ycb:cracker_box", "--index", "0"], "index"),
    ):
        assert main(command) == 2
        assert f"invalid input: {field}:" in capsys.readouterr().err


def test_certify_rejects_bad_arguments() -> None:
    with pytest.raises(InvalidGraspError, match="^grasp"):
        certify("not a grasp")
    with pytest.raises(InvalidArgumentError, match="^certificate"):
        verify_certificate(Grasp.load(EXAMPLES / "unstable_top.json"), {"verdict": "stable"})


def test_renormalised_normals_still_match() -> None:
    """Found by fuzzing: loading a grasp normalises its normals again, which can move them by an ulp
    (these normals do move); the certificate must still be recognised as the grasp's."""
    normals = [
        [0.4626269395113354, -0.28473245577728235, 0.8395854592984643],
        [-0.755398783778719, -0.3784502745415972, 0.5349280953221863],
    ]
    g = Grasp([[1.0, 0.0, 0.0], [-1.0, 0.5, 0.0]], normals, 0.5)
    assert not np.array_equal(Grasp.from_dict(g.to_dict()).normals, g.normals)
    cert = certify(g)
    assert check_certificate(g, cert)["same grasp"] and verify_certificate(g, cert)


def test_a_failing_solver_never_yields_a_wrong_verdict(monkeypatch) -> None:
    """With every Clarabel solve failing, certificates fall back to ``undecided`` — except the
    pinch, whose bracket is closed form, and the unstable grasp, whose witness ``h_S(u) < 0`` is a
    closed form (Lemma 3.7) — and whatever is issued still re-checks."""
    import clarabel

    socp.reset_solvers()
    monkeypatch.setattr(clarabel, "DefaultSolver", failing_solver("NumericalError"))
    try:
        for name in ("three_finger_stable", "unstable_top", "pinch_marginal", "fig3_sphere"):
            g = Grasp.load(EXAMPLES / f"{name}.json")
            cert = certify(g)
            expected = {"pinch_marginal": "marginal", "unstable_top": "unstable"}.get(
                name, "undecided"
            )
            assert cert.verdict == expected, (name, cert.verdict, cert.reason)
            assert verify_certificate(g, cert)
    finally:
        socp.reset_solvers()


def test_an_upper_direction_below_the_threshold_is_the_witness(monkeypatch) -> None:
    """A bracket that proves ``q <= h_S(u) < -tol`` but carries no rejection witness (planted by
    removing it): ``h_S(u) < -threshold`` makes the upper direction itself the witness of Lemma
    3.7, so the verdict is still ``unstable`` and the certificate re-checks."""
    real = issue_module.exact_bracket
    monkeypatch.setattr(
        issue_module,
        "exact_bracket",
        lambda g, tol=1e-6, **model: dataclasses.replace(real(g, tol, **model), witness=None),
    )
    g = Grasp.load(EXAMPLES / "unstable_top.json")
    cert = certify(g)
    assert (
        cert.verdict == "unstable" and cert.evidence["witness"] == cert.evidence["upper_direction"]
    )
    assert verify_certificate(g, cert)


def test_cli_says_the_verdict_and_whether_the_bracket_reached_tol(capsys) -> None:
    """``certify`` on the symmetric example: exit 0 (stable), the text says the width and that the
    tolerance was not reached; the JSON carries ``width`` and ``converged`` and re-checks."""
    path = str(EXAMPLES / "three_finger_symmetric.json")
    assert main(["certify", path]) == 0
    out = capsys.readouterr().out
    model, verdict = out.splitlines()[:2]
    assert model == "model: mu 0.5, hard contacts, metric L1, torque scale 1"
    assert verdict.startswith("verdict: stable") and "tolerance 1e-06 not reached" in out
    assert main(["certify", path, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "stable" and data["converged"] is False and data["width"] > 1e-6
    assert verify_certificate(Grasp.load(path), Certificate.from_json(json.dumps(data)))
    assert main(["certify", str(EXAMPLES / "three_finger_stable.json")]) == 0
    assert "tolerance 1e-06 reached" in capsys.readouterr().out


# --- forgeries found by an adversarial review (issue 13): each would have verified before --------


def _forged(cert: Certificate, **changes) -> Certificate:
    data = json.loads(cert.to_json())
    evidence = changes.pop("evidence", {})
    data.update(changes)
    data["evidence"].update(evidence)
    return Certificate.from_json(json.dumps(jsonable(data)))


def _forged_marginal(cert: Certificate, **changes) -> Certificate:
    """``cert`` claiming ``marginal`` with ``q`` in ``[0, 0]`` (and ``changes``)."""
    zero = dict.fromkeys(("q_lower", "q_upper", "Q_lower", "Q_upper", "width"), 0.0)
    return _forged(cert, verdict="marginal", certified_radius=0.0, **zero, **changes)


def test_points_whose_hull_misses_the_origin_prove_no_lower_bound(certified) -> None:
    """``min_k lambda_k`` bounds ``q`` only when it is positive (the origin inside the polytope):
    the inscribed 4-edge polytope of the unstable example has ``min_k lambda_k = -0.438`` while
    ``q = -0.557``, so a certificate claiming ``q >= -0.438`` from it must not verify."""
    g, cert = certified["unstable_top"]
    assert certify_module.lower_from_points(polytope_wrenches(g, 4)[0]) == -np.inf
    forged = _forged(
        cert, q_lower=-0.4383, width=cert.q_upper + 0.4383, evidence={"lower_edges": 4}
    )
    assert cert.q_lower < -0.557 and not verify_certificate(g, forged)


def test_tiny_witnesses_and_internal_forces_are_judged_at_unit_scale(certified) -> None:
    """A witness ``1e-170 (a, 0)`` with ``<n_i, a> < 0`` for every contact, on the stable example
    (``q = 0.273``): its squared entries underflow, so ``|u| = 0`` and ``h_S`` loses its friction
    term; judged at ``u / |u|`` (``h_S > 0``) it is no witness, and the certificate claiming
    ``Q_l^- = 0`` because of it must not verify.  Internal forces ``1e-170 (n_i + 3 t_i)``, far
    outside the cones (``mu = 0.5``), must not pass as force closure."""
    g, cert = certified["three_finger_stable"]
    a = np.linalg.solve(g.normals, -np.ones(3))  # <n_i, a> = -1: separates without friction
    a = a / np.max(np.abs(a))
    assert np.all(g.normals @ a < 0)
    u = np.concatenate([a, np.zeros(3)]) * 1e-170
    forged = _forged(cert, quality_lower={4: 0.0, 8: 0.0, 20: 0.0}, evidence={"witness": u})
    assert support_function(g, certify_module.unit_direction(u)) > 0
    assert not verify_certificate(g, forged)
    tangents = np.cross(g.normals, np.roll(g.normals, 1, axis=0))
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    outside = 1e-170 * (g.normals + 3.0 * tangents)
    assert not verify_certificate(g, _forged(cert, evidence={"internal_forces": outside}))


def test_huge_and_subnormal_directions_give_their_unit_direction_bound(certified) -> None:
    """``upper_from_direction`` is ``h_S`` at the unit direction whatever the entries' size:
    ``1e200 e_1`` (its norm overflows: ``u / |u| = 0`` and ``h_S = 0`` before) and ``1e-165 u``
    give ``h_S(u / |u|)`` to 1e-15; a certificate claiming ``q <= 0`` by ``1e200 e_1`` for the
    stable example does not verify."""
    g, cert = certified["three_finger_stable"]
    e1 = np.eye(6)[0]
    margin = 2.0 * certify_module.float_bound(g)  # the stated bound's round-off margin
    assert certify_module.upper_from_direction(g, 1e200 * e1) == pytest.approx(
        support_function(g, e1) + margin, abs=1e-15
    )
    u = np.asarray(cert.evidence["upper_direction"])
    assert abs(certify_module.upper_from_direction(g, 1e-165 * u) - cert.q_upper) <= 1e-15
    forged = _forged_marginal(
        cert,
        evidence={
            "upper_direction": 1e200 * e1,
            "inner_contact": None,
            "inner_angle": None,
            "lower_forces": cert.evidence["lower_forces"],
        },
    )
    assert not verify_certificate(g, forged)


def test_forces_outside_the_cones_pay_for_their_excess() -> None:
    """``lower_from_forces`` moves each force into its cone at the cost ``e_i (1 + |c_i - z|)``:
    the bound is ``-(|G F| + sum_i e_i (1 + r_i)) / sum_i f_i``.  A pinch at reach 1e9 whose line
    lies just outside both cones (``tan = 1 + 0.9e-12``) has ``G F = 0`` but ``q < 0``: the bound
    it proves is below ``-e (1 + 1e9)``, not 0, and at most the upper bound ``h_S(-e_tz)``."""
    t = 1.0 + 0.9e-12
    n1 = np.array([-1.0, 0.0, t]) / np.hypot(1.0, t)
    n2 = np.array([1.0, 0.0, t]) / np.hypot(1.0, t)
    g = Grasp([[1e9, 0, 0], [-1e9, 0, 0], [0, 1e9, 0]], [n1, n2, [0.0, -1.0, 0.0]], 1.0)
    F = np.array([[-0.5, 0, 0], [0.5, 0, 0], [0, 0, 0]]) / (2.0 * np.dot([-0.5, 0, 0], n1))
    fn = np.sum(F * g.normals, axis=1)
    excess = np.maximum(np.linalg.norm(F - fn[:, None] * g.normals, axis=1) - g.mu * fn, 0.0)
    assert np.linalg.norm(grasp_matrix(g) @ F.ravel()) == 0.0 and np.all(excess[:2] > 0)
    assert abs(np.sum(fn) - 1.0) <= 1e-15
    bound = certify_module.lower_from_forces(g, F)
    assert bound <= -np.sum(excess * (1.0 + 1e9)) / np.sum(fn) < 0
    assert bound <= support_function(g, -np.eye(6)[5])


def test_round_off_slack_cannot_flip_a_verdict() -> None:
    """The stored numbers may differ from the recomputed ones by ``1e-12`` relative, but the
    verdict is judged on the recomputed ones: a pinch (``q = 0``) with a stated tolerance of
    ``1e-13`` and ``q_lower = 9e-13`` above what its forces prove is not ``stable`` (the verdict
    check itself fails, whatever the force-closure check says)."""
    g = Grasp.load(EXAMPLES / "pinch_marginal.json")
    cert = certify(g)
    forged = _forged(
        cert,
        verdict="stable",
        tolerance=1e-13,
        q_lower=9e-13,
        Q_lower=9e-13,
        q_upper=1e-3,
        Q_upper=1e-3,
        width=1e-3 - 9e-13,
        converged=False,
    )
    assert check_certificate(g, forged)["verdict follows from the bracket"] is False
    assert not verify_certificate(g, forged)


def test_a_requested_tolerance_refuses_certificates_issued_at_a_larger_one(certified) -> None:
    """``marginal`` at a stated tolerance of 1e9 is literally true for the unstable example
    (``|q| = 0.557 <= 1e9``) and verifies as such; ``verify_certificate(..., tol=1e-6)`` refuses
    it, and still accepts the honest certificate issued at 1e-6."""
    g, cert = certified["unstable_top"]
    loose = _forged(cert, verdict="marginal", tolerance=1e9, converged=True, certified_radius=0.0)
    assert verify_certificate(g, loose) and not verify_certificate(g, loose, tol=1e-6)
    assert verify_certificate(g, cert, tol=1e-6)
    with pytest.raises(InvalidArgumentError, match="^tol"):
        verify_certificate(g, cert, tol=-1.0)


# --- round-off cannot be forged into a claim (an adversarial review of issue 14) ----------------


def _pinwheel(P: float, D: float, mu: float) -> Grasp:
    """Four hard contacts in the plane z = 0 turning about e_z: every ``h_i(0, e_z) = mu P - D``
    exactly (no square root), which round-off can show as 0 at reach ~1e11."""
    c = np.array([[P, -D, 0], [-P, D, 0], [D, P, 0], [-D, -P, 0]], dtype=float)
    n = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]], dtype=float)
    return Grasp(c, n, mu)


def test_round_off_at_large_reach_cannot_forge_a_marginal_verdict() -> None:
    """At reach 2e11 (the paper's model) ``fl(mu P) = D`` although ``mu P - D = -1.5e-5`` exactly
    (``Fraction`` arithmetic): the closed form shows ``h_S(0, e_z) = 0`` and forces
    ``(-P, D, 0), ...`` balance to exactly 0 in floating point.  A certificate claiming
    ``marginal`` (``q`` in ``[0, 0]``) from that evidence is refused: stated bounds carry the
    round-off margin ``2 B`` (``float_bound``), and ``B`` is far above the 1e-12 slack that let it
    through before."""
    from fractions import Fraction

    P, mu, D = 199613645627.8675, 0.8290031447562416, 165480339961.76016
    assert Fraction(mu) * Fraction(P) - Fraction(D) < Fraction(-1, 10**5)  # q < -1e-5, exactly
    g = _pinwheel(P, D, mu)
    cert = certify(g)
    assert cert.verdict != "marginal" and verify_certificate(g, cert)
    forces = 2.0**-37 * np.array([[-P, D, 0], [P, -D, 0], [-D, -P, 0], [D, P, 0]])
    forged = _forged_marginal(
        cert,
        converged=True,
        quality_lower={l: float("nan") for l in cert.quality_lower},
        evidence={
            **{k: None for k in cert.evidence},
            "upper_direction": [0, 0, 0, 0, 0, 1.0],
            "lower_forces": forces.tolist(),
        },
    )
    assert not verify_certificate(g, forged)
    assert certify_module.float_bound(g) > 1e-6  # the margin says why no marginal is possible


def test_a_stated_bound_cannot_pass_its_proof_at_tiny_torque_scales() -> None:
    """At a tiny torque scale ``q`` is tiny (``2.9e-7`` at ``1e-6``; the review used ``1e-10``,
    where the former absolute slack of 1e-12 let a stated ``q_upper`` sit below the proven lower
    bound and a stated ``q_lower`` 16% above its proof).  Now a stated bound may be tighter than
    its recomputation by ``B`` at most (a few ulps of the wrench scale): a stated ``q_upper``
    10% of the width below ``q_lower``, and a ``q_lower`` 16% above its proof, are refused."""
    g = Grasp.load(EXAMPLES / "three_finger_stable.json")
    cert = certify(g, 1e-13, torque_scale=1e-6)
    assert cert.verdict == "stable" and verify_certificate(g, cert)
    width = cert.q_upper - cert.q_lower
    low = _forged(cert, q_upper=cert.q_lower - 0.1 * width, Q_upper=cert.q_lower - 0.1 * width)
    assert not verify_certificate(g, low)
    high = cert.q_lower + 0.16 * cert.q_lower
    up = max(cert.q_upper, high)
    assert not verify_certificate(
        g, _forged(cert, q_lower=high, Q_lower=high, q_upper=up, Q_upper=up, width=up - high)
    )


def test_evidence_indices_must_be_integers_and_edges_must_be_stated() -> None:
    """Inner-point contacts or Linf groups given as non-integers (``0.5`` was truncated to 0), and
    ``lower_edges`` for an edge count whose Qhull input the certificate does not state (Linf at
    ``l = 20``: 9261 Minkowski points, 6 million for soft fingers), are refused, not evaluated."""
    g = Grasp.load(EXAMPLES / "three_finger_stable.json")
    cert = certify(g, metric="Linf")
    assert cert.verdict == "stable" and cert.evidence.get("inner_group") is not None
    group = [k + 0.5 for k in cert.evidence["inner_group"]]
    assert not verify_certificate(g, _forged(cert, evidence={"inner_group": group}))
    contact = [k + 0.25 for k in cert.evidence["inner_contact"]]
    assert not verify_certificate(g, _forged(cert, evidence={"inner_contact": contact}))
    keys = ("inner_contact", "inner_angle", "inner_group")
    edges = {"lower_edges": 20, **{k: None for k in keys}}
    assert not verify_certificate(g, _forged(cert, evidence=edges))


def test_witness_certificates_re_check_and_refuse_non_witnesses() -> None:
    """``witness_certificate``: an ``unstable`` certificate from a rejection witness alone
    (``q <= h_S(u) + 2 B < -tol``, Lemma 3.7) re-checks on every rejected D(2) grasp and agrees
    with ``certify``'s verdict; a direction that is no witness (a stable grasp's, or one that
    does not separate) gives None, and a tightened ``q_upper`` does not verify."""
    import copy

    from graspq_verify import reject_unstable, sample_grasps
    from graspq_verify.certify import witness_certificate

    batch = sample_grasps(120, m=3, r=2.0, mu=1.0, seed=21)
    rejection = reject_unstable(batch)
    rejected = np.flatnonzero(rejection.unstable)
    assert rejected.size > 60
    for k in rejected:
        cert = witness_certificate(batch[k], rejection.witness[k])
        assert cert is not None and cert.verdict == "unstable" and cert.q_lower == -np.inf
        assert verify_certificate(batch[k], cert, tol=1e-6)
        assert cert.q_upper >= certify(batch[k]).q_lower  # both bound the same q
    g = batch[int(rejected[0])]
    forged = copy.deepcopy(witness_certificate(g, rejection.witness[rejected[0]]))
    assert forged is not None
    forged.q_upper -= 1.0
    assert not verify_certificate(g, forged)
    stable = Grasp.load(EXAMPLES / "three_finger_stable.json")
    assert witness_certificate(stable, rejection.witness[rejected[0]]) is None
    assert witness_certificate(g, -np.asarray(rejection.witness[rejected[0]])) is None


@pytest.mark.parametrize("tol", [1e-6, 1e-11])
def test_without_classical_values_the_bracket_and_verdict_are_the_same(tol: float) -> None:
    """``certify(g, classical=False)``: the same ``q_lower``, ``q_upper``, verdict, method and
    evidence as ``classical=True``; each ``Q_l^-`` is the full certificate's or NaN (no claim),
    NaN only where the bracket closed to ``tol`` without a witness (at ``tol = 1e-11`` some do
    not close, and then the values are computed for the lower end: the symmetric grasp's lower
    end is its inscribed 20-edge pyramids); and it re-checks."""
    from graspq_verify import sample_grasps

    symmetric = Grasp.load(EXAMPLES / "three_finger_symmetric.json")
    batch = [symmetric, *sample_grasps(30, m=3, r=2.0, mu=1.0, seed=29)]
    open_brackets = unstated = 0
    for g in batch:
        full, lean = certify(g, tol), certify(g, tol, classical=False)
        assert verify_certificate(g, lean, tol=tol), check_certificate(g, lean)
        same = ("q_lower", "q_upper", "verdict", "converged", "method", "evidence", "reason")
        assert [getattr(lean, k) for k in same] == [getattr(full, k) for k in same]
        open_brackets += not full.converged
        for l, value in lean.quality_lower.items():
            if np.isnan(value):
                assert full.evidence["witness"] is None
                unstated += 1
            else:
                assert value == full.quality_lower[l]
        if full.evidence["witness"] is not None:
            assert all(v == 0.0 for v in lean.quality_lower.values())
    assert unstated > 0  # the Qhull calls it saves
    if tol < 1e-6:
        assert open_brackets > 1  # the case that needs the values
    assert certify(symmetric, tol, classical=False).evidence["lower_edges"] == 20
    with pytest.raises(InvalidArgumentError, match="classical"):
        certify(batch[0], classical="no")  # type: ignore[arg-type]
