"""Certificates: verdicts on the examples, checks without a solver, tampering, JSON, Theorem 3.6 forward."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from graspq_verify import (
    Certificate,
    Grasp,
    InvalidGraspError,
    certify,
    check_certificate,
    grasp_distance,
    socp,
    verify_certificate,
)
from graspq_verify.cli import main

from .fakes import failing_solver

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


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
    with pytest.raises(InvalidGraspError, match="^certificate"):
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
    """Every ``g'`` with ``d(g, g') < lower / L`` (contacts kept in the same ball) keeps ``q > 0``: checked exactly."""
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


def test_symmetric_grasp_is_undecided_with_the_reason() -> None:
    """An exactly symmetric grasp defeats the cutting planes (its nearest facets come in symmetric
    families and the gap stalls): the bracket stays wide, so no verdict, but ``q > 0`` is proven
    and the certificate verifies."""
    g = Grasp.load(EXAMPLES / "three_finger_symmetric.json")
    cert = certify(g)
    assert cert.verdict == "undecided" and "q > 0 is proven" in cert.reason
    assert cert.q_lower > 0 and verify_certificate(g, cert)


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


def test_certify_rejects_bad_arguments() -> None:
    with pytest.raises(InvalidGraspError):
        certify("not a grasp")
    with pytest.raises(InvalidGraspError):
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
    """With every Clarabel solve failing, certificates fall back to ``undecided`` — except the pinch,
    whose bracket is closed form — and whatever is issued still re-checks."""
    import clarabel

    socp.reset_solvers()
    monkeypatch.setattr(clarabel, "DefaultSolver", failing_solver("NumericalError"))
    try:
        for name in ("three_finger_stable", "unstable_top", "pinch_marginal", "fig3_sphere"):
            g = Grasp.load(EXAMPLES / f"{name}.json")
            cert = certify(g)
            expected = "marginal" if name == "pinch_marginal" else "undecided"
            assert cert.verdict == expected, (name, cert.verdict, cert.reason)
            assert verify_certificate(g, cert)
    finally:
        socp.reset_solvers()
