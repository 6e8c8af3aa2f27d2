"""``graspq-verify verify``: a certificate re-checks (exit 0), a tampered one fails naming the
check (exit 1), a certificate about another grasp or model is caught, bad files exit 2.

The soundness rule under test: the output says ``verified`` only when every check passed, and
the answer is ``verify_certificate``'s (``check_certificate``'s checks, ``--tol`` as its ``tol``).
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspq_verify import Grasp, GraspBatch, sample_grasps
from graspq_verify.audit import write_claims
from graspq_verify.certify import Certificate, check_certificate, verify_certificate
from graspq_verify.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
VERIFIED = "verified: every claim re-checks"


def _cli(argv: list[str], stdin: str | None = None) -> tuple[int, str, str]:
    """``main(argv)``: exit code, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        if stdin is None:
            code = main(argv)
        else:
            with pytest.MonkeyPatch.context() as mp:
                mp.setattr("sys.stdin", io.StringIO(stdin))
                code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Any]:
    """Grasp files and what ``certify --json`` (stable, unstable, marginal, undecided),
    ``robust --json`` and ``min-friction --json`` print for them."""
    root = tmp_path_factory.mktemp("verify")
    # a force-closure grasp whose certificate takes 0.15 s (test_cli_options's)
    fast = sample_grasps(40, m=3, r=1.0, mu=1.0, seed=11)[0]
    fast.save(root / "stable.json")
    grasps = {
        "stable": str(root / "stable.json"),
        "unstable": str(EXAMPLES / "unstable_top.json"),
        "marginal": str(EXAMPLES / "pinch_marginal.json"),
        # a bracket of width 0.11 straddling tol = 0.2729 (q = 0.2729)
        "undecided": str(EXAMPLES / "three_finger_stable.json"),
    }
    out: dict[str, Any] = {"root": root, "grasps": grasps}
    for verdict, grasp in grasps.items():
        extra = ["--tol", "0.2729"] if verdict == "undecided" else []
        code, text, err = _cli(["certify", grasp, "--json", *extra])
        assert code in (0, 1), err
        assert json.loads(text)["verdict"] == verdict
        path = root / f"{verdict}.cert.json"
        path.write_text(text)
        out[verdict] = str(path)
    code, text, err = _cli(["robust", grasps["stable"], "--json", "--position", "0.001"])
    assert code == 0, err
    (root / "robust.json").write_text(text)
    out["robust"] = str(root / "robust.json")
    code, text, err = _cli(["min-friction", grasps["stable"], "--json"])
    assert code == 0, err
    (root / "min_friction.json").write_text(text)
    out["min_friction"] = str(root / "min_friction.json")
    return out


def _write(root: Path, name: str, data: Any) -> str:
    path = root / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return str(path)


def _failed(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if "[FAILED]" in line]


# --- what certify --json writes verifies ---------------------------------------------------------


@pytest.mark.parametrize("verdict", ["stable", "unstable", "marginal", "undecided"])
def test_certify_json_verifies(files, verdict) -> None:
    """Exit 0, every check named with ok, the verdict's claim printed; ``--json`` gives the same
    checks as ``check_certificate`` on the stated grasp, and ``verified`` is
    ``verify_certificate``'s answer."""
    code, text, err = _cli(["verify", files[verdict]])
    assert code == 0, text + err
    assert VERIFIED in text and not _failed(text)
    assert f"claims: {verdict}:" in text
    cert = Certificate.from_json(Path(files[verdict]).read_text())
    g = Grasp.from_dict(cert.grasp)
    names = list(check_certificate(g, cert))
    assert all(f"[ok] {name}" in text for name in names)
    code, text, _ = _cli(["verify", files[verdict], "--json"])
    result = json.loads(text)
    assert code == 0 and result["verified"] is verify_certificate(g, cert) is True
    assert [c["name"] for c in result["checks"]] == names
    assert result["verdict"] == verdict and result["failed"] == []
    assert result["tolerance"] == cert.tolerance and result["tol"] is None


def test_given_grasp_that_is_the_certificates_verifies(files) -> None:
    """GRASP equal to the certificate's grasp (the file certify read): its check passes, and
    every claim is re-checked on GRASP."""
    code, text, _ = _cli(["verify", files["stable"], files["grasps"]["stable"]])
    assert code == 0 and VERIFIED in text
    assert f"[ok] grasp is {files['grasps']['stable']}'s" in text


def test_standard_input(files) -> None:
    """``-`` reads the certificate from standard input (``certify --json | verify -``)."""
    code, text, _ = _cli(["verify", "-"], stdin=Path(files["unstable"]).read_text())
    assert code == 0 and VERIFIED in text


# --- tampered certificates fail, naming the check ---------------------------------------------


def _tamper(cert: dict[str, Any], kind: str) -> None:
    """Change one thing the certificate states (in place)."""
    if kind == "value":  # a higher lower end than the evidence proves
        cert["q_lower"] += 0.01
        cert["Q_lower"] = cert["q_lower"]
        cert["width"] = cert["q_upper"] - cert["q_lower"]
    elif kind == "upper value":
        cert["q_upper"] -= 0.01
        cert["Q_upper"] = cert["q_upper"]
        cert["width"] = cert["q_upper"] - cert["q_lower"]
    elif kind == "verdict":
        cert["verdict"] = "marginal"
    elif kind == "classical":
        cert["quality_lower"]["8"] += 1e-3
    elif kind == "radius":
        cert["certified_radius"] *= 2.0
    elif kind == "error bound null":  # read as NaN: it used to pass as "recomputed"
        cert["error_bound"]["8"] = None
    elif kind == "forces":  # internal forces that do not balance
        cert["evidence"]["internal_forces"][0] = [0.0, 0.0, 5.0]
    elif kind == "points":  # inner points at other angles
        cert["evidence"]["inner_angle"] = [a + 0.5 for a in cert["evidence"]["inner_angle"]]
    elif kind == "direction":
        cert["evidence"]["upper_direction"] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    elif kind == "evidence type":
        cert["evidence"]["inner_angle"] = "zero"
    elif kind == "grasp":  # the stated grasp moved: the evidence is not about it
        cert["grasp"]["contacts"][0][0] += 0.05
    elif kind == "mu":
        cert["grasp"]["mu"] = 0.9
    elif kind == "model":
        cert["model"]["torque_scale"] = 0.5
    else:
        raise AssertionError(kind)


#: Tampering -> a check that must fail (its name's start).
TAMPERED = {
    "value": "lower bound: exact points of S hold B(0, q_lower)",
    "upper value": "upper bound: h_S(direction) <= q_upper",
    "verdict": "verdict follows from the bracket",
    "classical": "Q_l^- and Err(r, l) recomputed",
    "radius": "Lipschitz radius (Theorem 3.6)",
    "error bound null": "Q_l^- and Err(r, l) recomputed",
    "forces": "force closure: internal forces inside the cones",
    "points": "lower bound: exact points of S hold B(0, q_lower)",
    "direction": "upper bound: h_S(direction) <= q_upper",
    "evidence type": "evidence readable",
    "grasp": "",  # some check recomputed on the moved grasp
    "mu": "",
    "model": "",
}


@pytest.mark.parametrize("kind", sorted(TAMPERED))
def test_tampered_certificate_fails_naming_the_check(files, kind, tmp_path) -> None:
    """Exit 1, the failed check named on a FAILED line and in ``--json``'s ``failed``, never
    ``verified``; the library agrees (``verify_certificate`` is False)."""
    cert = json.loads(Path(files["stable"]).read_text())
    _tamper(cert, kind)
    path = _write(tmp_path, "tampered.json", cert)
    code, text, err = _cli(["verify", path])
    assert code == 1, text + err
    assert VERIFIED not in text and "NOT verified: failed" in text
    failed = _failed(text)
    assert failed and all(line.startswith("[FAILED] ") for line in failed)
    assert any(line[len("[FAILED] ") :].startswith(TAMPERED[kind]) for line in failed), failed
    code, text, _ = _cli(["verify", path, "--json"])
    result = json.loads(text)
    assert code == 1 and result["verified"] is False and result["failed"]
    forged = Certificate.from_json(Path(path).read_text())
    assert not verify_certificate(Grasp.from_dict(forged.grasp), forged)


def test_unstable_without_a_witness_fails(files, tmp_path) -> None:
    cert = json.loads(Path(files["unstable"]).read_text())
    cert["evidence"]["witness"] = [-x for x in cert["evidence"]["witness"]]
    code, text, _ = _cli(["verify", _write(tmp_path, "w.json", cert)])
    assert code == 1 and "[FAILED] witness: h_S(u) < 0 (Lemma 3.7)" in text


def test_marginal_at_a_huge_tolerance_is_refused_by_tol(files, tmp_path) -> None:
    """A ``marginal`` claim says only ``|q| <= tolerance``: issued at 1e9 it re-checks (and the
    output prints that tolerance), and ``--tol`` refuses it, as ``verify_certificate(tol=)``."""
    cert = json.loads(Path(files["marginal"]).read_text())
    cert["tolerance"] = 1e9
    cert["converged"] = True
    path = _write(tmp_path, "wide.json", cert)
    code, text, _ = _cli(["verify", path])
    assert code == 0 and "tolerance: the certificate's 1e+09" in text
    assert "marginal: |q| <= 1e+09" in text
    code, text, _ = _cli(["verify", path, "--tol", "1e-6"])
    assert code == 1 and "[FAILED] tolerance at most --tol" in text
    assert "--tol 1e-06 (given)" in text
    forged = Certificate.from_json(Path(path).read_text())
    assert not verify_certificate(Grasp.from_dict(forged.grasp), forged, tol=1e-6)


@pytest.mark.parametrize(("tol", "code"), [("1e-6", 0), ("1e-3", 0), ("1e-7", 1)])
def test_tol_is_verify_certificates_tol(files, tol, code) -> None:
    """``--tol T`` passes exactly when ``verify_certificate(g, cert, tol=T)`` does, and the
    output reports it; the checks' round-off slack is the same whatever T."""
    got, text, _ = _cli(["verify", files["stable"], "--tol", tol, "--json"])
    result = json.loads(text)
    cert = Certificate.from_json(Path(files["stable"]).read_text())
    assert got == code
    assert result["verified"] is verify_certificate(
        Grasp.from_dict(cert.grasp), cert, tol=float(tol)
    )
    assert result["tol"] == float(tol)
    others = [c for c in result["checks"] if c["name"] != "tolerance at most --tol"]
    assert all(c["passed"] for c in others)  # no other check moved with T


# --- the certificate must be about the grasp and model the user has --------------------------


def _changed(grasp: Grasp, field: str) -> Grasp:
    contacts, normals = grasp.contacts.copy(), grasp.normals.copy()
    mu, torsion, com = grasp.contact_mu.copy(), grasp.contact_torsion.copy(), grasp.center_of_mass
    if field == "contacts":
        contacts[1, 2] += 1e-9
    elif field == "normals":
        normals[0] = normals[0] + np.array([1e-6, 0.0, 0.0])
        normals[0] /= np.linalg.norm(normals[0])
    elif field == "mu":
        mu[2] = 0.5
    elif field == "torsion":
        torsion = torsion + 0.01
    elif field == "center_of_mass":
        com = com + np.array([0.0, 0.0, 1e-3])
    else:
        raise AssertionError(field)
    return Grasp(contacts, normals, mu, com, torsion)


@pytest.mark.parametrize("field", ["contacts", "normals", "mu", "torsion", "center_of_mass"])
def test_grasp_that_differs_is_caught(files, field, tmp_path) -> None:
    """A valid certificate checked against another grasp: exit 1, the grasp check failed
    naming the field, and no other claim checked (none is reported as passed)."""
    stated = Grasp.load(files["grasps"]["stable"])
    path = tmp_path / "other.json"
    _changed(stated, field).save(path)
    code, text, err = _cli(["verify", files["stable"], str(path)])
    assert code == 1, err
    (line,) = _failed(text)
    assert line.startswith(f"[FAILED] grasp is {path}'s: {field}: differs from the certificate's")
    assert "[ok]" not in text and VERIFIED not in text
    result = json.loads(_cli(["verify", files["stable"], str(path), "--json"])[1])
    assert result["verified"] is False and len(result["checks"]) == 1
    assert result["checks"][0]["detail"].startswith(f"{field}: differs")


def test_fewer_contacts_is_caught(files, tmp_path) -> None:
    g = Grasp.load(files["grasps"]["stable"])
    path = tmp_path / "two.json"
    Grasp(g.contacts[:2], g.normals[:2], g.mu, g.center_of_mass).save(path)
    code, text, _ = _cli(["verify", files["stable"], str(path)])
    assert code == 1 and "contacts: 2 given, the certificate's grasp has 3" in text


def test_a_certificate_of_another_grasp_does_not_verify_for_this_one(files, tmp_path) -> None:
    """The certificate of the grasp with ``mu = 0.6`` is genuine (it verifies on its own grasp)
    but it is not about the file with ``mu = 0.5``: checked against that file it fails."""
    other = tmp_path / "mu06.json"
    data = json.loads(Path(files["grasps"]["undecided"]).read_text())
    data["mu"] = 0.6
    other.write_text(json.dumps(data))
    code, cert, _ = _cli(["certify", str(other), "--json"])
    path = _write(tmp_path, "mu06.cert.json", cert)
    assert _cli(["verify", path])[0] == 0
    code, text, _ = _cli(["verify", path, files["grasps"]["undecided"]])
    assert code == 1 and "mu: differs from the certificate's by up to 0.1" in text


@pytest.mark.parametrize(
    ("option", "value", "code", "field"),
    [
        ("--metric", "Linf", 1, "metric"),
        ("--metric", "L1", 0, "metric"),
        ("--torque-scale", "0.5", 1, "torque_scale"),
        ("--torque-scale", "1", 0, "torque_scale"),
    ],
)
def test_model_the_certificate_must_be_of(files, option, value, code, field) -> None:
    got, text, _ = _cli(["verify", files["stable"], option, value])
    assert got == code
    if code == 1:
        (line,) = _failed(text)
        assert f"{field}: the certificate's" in line


def test_batch_of_one_grasp_is_a_grasp(files, tmp_path) -> None:
    path = tmp_path / "one.npz"
    GraspBatch.from_grasps([Grasp.load(files["grasps"]["stable"])]).save(path)
    assert _cli(["verify", files["stable"], str(path)])[0] == 0


# --- the robust command's record, the audit's certificates, the minimum friction -----------------


def test_robust_record_verifies(files) -> None:
    code, text, err = _cli(["verify", files["robust"]])
    assert code == 0, text + err
    assert text.startswith("robust record:") and VERIFIED in text
    for name in ("radius (polytope)", "box holds", "box scale", "robust record: lower"):
        assert f"[ok] {name}" in text
    assert "record.upper:" in text  # an attained end: listed as not checked


@pytest.mark.parametrize(
    ("argv", "holds"),
    [
        (["unstable", "--json"], None),  # a witness's radius, no box
        (["stable", "--json", "--position", "0.3"], False),  # the attack breaks the box
    ],
)
def test_other_robust_records_verify(files, argv, holds, tmp_path) -> None:
    """An unstable grasp's record (radius from a witness) and a record whose box the attack
    broke (holds false: the certificate claims nothing of the box's holding) both verify."""
    code, text, err = _cli(["robust", files["grasps"][argv[0]], *argv[1:]])
    assert json.loads(text)["holds"] is holds, err
    code, out, err = _cli(["verify", _write(tmp_path, "r.json", text)])
    assert code == 0 and VERIFIED in out, out + err
    assert ("[ok] radius (witness)" in out) is (argv[0] == "unstable")


@pytest.mark.parametrize(
    ("where", "change", "check"),
    [
        ("record", {"lower": 0.5}, "robust record: lower is its certificate's"),
        ("record", {"holds": False}, "robust record: holds is its certificate's"),
        ("record", {"scale": 1e3}, "robust record: scale is its certificate's"),
        ("radius", {"lower": 0.5}, "radius (polytope)"),
        ("box", {"position": 0.5}, "box holds"),
        ("box", {"scale": 1e4}, "box scale"),
        ("box", {"scale": -1.0}, "robustness evidence"),  # was skipped, unchecked
    ],
)
def test_tampered_robust_record_fails(files, where, change, check, tmp_path) -> None:
    record = json.loads(Path(files["robust"]).read_text())
    if where == "record":
        record.update(change)
    else:
        record["certificate"]["evidence"]["robustness"][where].update(change)
    code, text, _ = _cli(["verify", _write(tmp_path, "robust.json", record)])
    assert code == 1 and VERIFIED not in text
    assert any(line.startswith(f"[FAILED] {check}") for line in _failed(text)), _failed(text)


def test_audit_certificates_verify(files, tmp_path) -> None:
    """``audit`` writes one certificate per impossible claim (certificates/grasp-*.json): each
    verifies; a claim's certificate checked against another grasp of the batch does not."""
    batch = GraspBatch.from_grasps([Grasp.load(files["grasps"][v]) for v in ("stable", "unstable")])
    claims = tmp_path / "claims.csv"
    write_claims(claims, batch, claimed_q=[5.0, 0.0])  # Q = 5 is impossible
    out = tmp_path / "audit"
    code, _, err = _cli(["audit", str(claims), "--out", str(out)])
    assert code == 1, err
    written = sorted((out / "certificates").glob("grasp-*.json"))
    assert [p.name for p in written] == ["grasp-00000.json"]
    code, text, _ = _cli(["verify", str(written[0])])
    assert code == 0 and VERIFIED in text
    code, text, _ = _cli(["verify", str(written[0]), files["grasps"]["unstable"]])
    assert code == 1 and "[FAILED] grasp is" in text


def test_min_friction_result_verifies_and_tampering_fails(files, tmp_path) -> None:
    code, text, _ = _cli(["verify", files["min_friction"]])
    assert code == 0 and VERIFIED in text and text.startswith("min-friction result:")
    data = json.loads(Path(files["min_friction"]).read_text())
    data["upper"] = data["lower"]  # a friction the internal forces were not found at
    data["width"] = 0.0
    code, text, _ = _cli(["verify", _write(tmp_path, "mf.json", data)])
    assert code == 1 and "[FAILED] upper end: internal forces strictly inside the cones" in text
    code, text, err = _cli(["verify", files["min_friction"], "--metric", "Linf"])
    assert code == 2 and "metric" in err


# --- bad input: exit 2, one line naming the field, never a traceback ---------------------------


def _bad_certificate(files: dict[str, Any], name: str) -> Any:
    cert = json.loads(Path(files["stable"]).read_text())
    if name == "verdict":
        cert["verdict"] = "great"
    elif name == "tolerance":
        cert["tolerance"] = -1.0
    elif name == "q_lower":
        cert["q_lower"] = "high"
    elif name == "grasp":
        cert["grasp"]["mu"] = -1.0
    elif name == "evidence":
        cert["evidence"] = [1, 2]
    elif name == "model":
        cert["model"] = {"metric": "L7", "torque_scale": 1.0}
    elif name == "certificate":
        del cert["evidence"]
    elif name == "extra":
        cert["extra"] = 1
    return cert


@pytest.mark.parametrize(
    ("name", "field"),
    [
        ("verdict", "verdict"),
        ("tolerance", "tolerance"),
        ("q_lower", "q_lower"),
        ("grasp", "grasp"),
        ("evidence", "evidence"),
        ("model", "metric"),
        ("certificate", "certificate"),
        ("extra", "extra"),
    ],
)
def test_malformed_certificate_exits_2(files, name, field, tmp_path) -> None:
    path = _write(tmp_path, "bad.json", _bad_certificate(files, name))
    code, text, err = _cli(["verify", path])
    assert code == 2 and text == "", err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert f"invalid input: {field}" in err, err


@pytest.mark.parametrize(
    ("content", "field"),
    [
        (None, "certificate"),  # no such file
        ("", "certificate"),
        ("{not json", "certificate"),
        ("[1, 2]", "certificate"),
        ('{"findings": [], "grasps": []}', "certificate"),  # an audit summary
        ("GRASP", "certificate"),  # a grasp file given as CERT
    ],
)
def test_unreadable_files_exit_2(files, content, field, tmp_path) -> None:
    if content is None:
        path = str(tmp_path / "missing.json")
    elif content == "GRASP":
        path = files["grasps"]["stable"]
    else:
        path = _write(tmp_path, "bad.json", content)
    code, text, err = _cli(["verify", path])
    assert code == 2 and text == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith(
        f"graspq-verify: invalid input: {field}"
    )


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["--tol", "-1"], "tol"),
        (["--tol", "nan"], "tol"),
        (["--torque-scale", "0"], "torque_scale"),
        (["--torque-scale", "graspit"], "torque-scale"),
        (["--metric", "L2"], "metric"),
    ],
)
def test_bad_options_exit_2(files, argv, field) -> None:
    code, _, err = _cli(["verify", files["stable"], *argv])
    assert code == 2 and field in err and len(err.strip().splitlines()) == 1


def test_bad_grasp_file_exits_2(files, tmp_path) -> None:
    batch = GraspBatch.from_grasps([Grasp.load(files["grasps"]["stable"])] * 2)
    two = tmp_path / "two.npz"
    batch.save(two)
    code, _, err = _cli(["verify", files["stable"], str(two)])
    assert code == 2 and "invalid input: grasp" in err
    code, _, err = _cli(["verify", files["stable"], str(tmp_path / "missing.json")])
    assert code == 2 and len(err.strip().splitlines()) == 1


# --- the certificates shipped for the guide -------------------------------------------------------


def test_example_certificates() -> None:
    """``examples/certificates`` (docs/guide/certificates.md runs them): the certificate of
    ``three_finger_stable.json`` verifies against that file, and ``forged.cert.json`` is it with
    a higher bracket (and what follows from it), which fails on the lower bound only."""
    folder = EXAMPLES / "certificates"
    grasp = str(EXAMPLES / "three_finger_stable.json")
    good = folder / "three_finger_stable.cert.json"
    assert _cli(["verify", str(good), grasp])[0] == 0
    shipped, forged = (
        json.loads((folder / n).read_text()) for n in (good.name, "forged.cert.json")
    )
    assert (
        Grasp.from_dict(shipped["grasp"]).contacts.tolist() == Grasp.load(grasp).contacts.tolist()
    )
    changed = {k for k in shipped if forged[k] != shipped[k]}
    assert changed == {"q_lower", "Q_lower", "q_upper", "Q_upper", "width", "converged"} | {
        "certified_radius",
        "reason",
    }
    assert forged["q_lower"] > shipped["q_upper"]
    code, text, _ = _cli(["verify", str(folder / "forged.cert.json")])
    assert code == 1 and _failed(text) == [
        "[FAILED] lower bound: exact points of S hold B(0, q_lower)"
    ]


def test_what_no_check_reads_is_listed(files, tmp_path) -> None:
    """An evidence key this version does not know and the grasp's ``meta`` are listed as not
    checked (the reader ignores them), never among the checks that passed."""
    cert = json.loads(Path(files["stable"]).read_text())
    cert["evidence"]["proof_of_Q"] = 0.9
    cert["grasp"]["meta"] = {"Q": 0.9}
    code, text, _ = _cli(["verify", _write(tmp_path, "extra.json", cert), "--json"])
    result = json.loads(text)
    assert code == 0 and result["verified"] is True
    assert {"evidence.proof_of_Q", "grasp.meta", "reason", "method"} <= set(result["not_checked"])
    assert not any("proof_of_Q" in c["name"] for c in result["checks"])
