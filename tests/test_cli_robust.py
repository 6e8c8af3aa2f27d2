"""``graspq-verify robust``: exit codes on the bundled examples, one-line refusals naming the
option, and the certificate of ``--json`` re-checked by ``verify_certificate`` after a round trip
through a file.  Each run on the stable example takes seconds: one run per exit code."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from graspq_verify import Grasp, certify, verify_certificate
from graspq_verify.bounds import grasp_distance
from graspq_verify.certify import Certificate
from graspq_verify.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
STABLE = str(EXAMPLES / "three_finger_stable.json")
UNSTABLE = str(EXAMPLES / "unstable_top.json")


def _number(pattern: str, text: str) -> float:
    found = re.search(pattern, text, re.M)
    assert found, (pattern, text)
    return float(found.group(1))


def test_a_stable_grasp_without_a_box_exits_0(capsys) -> None:
    """The model line first, the verdict, the bracket ``lower <= upper`` (the certified radius
    is about 0.45) and Theorem 3.6's global radius below it."""
    assert main(["robust", STABLE]) == 0
    out = capsys.readouterr().out
    assert out.startswith("model: mu 0.5, hard contacts, metric L1, torque scale 1\n")
    assert "verdict: stable" in out
    lower = _number(r"^stability radius: lower (\S+)", out)
    upper = _number(r"upper (\S+) \(attained\)", out)
    assert 0.4 < lower <= upper < 0.5
    assert "its certificate says unstable" in out
    assert _number(r"^global radius: (\S+)", out) < lower
    assert "holds:" not in out and "expected Q" not in out  # no box, no draws


def test_an_unstable_grasp_exits_1(capsys) -> None:
    assert main(["robust", UNSTABLE]) == 1
    out = capsys.readouterr().out
    assert "verdict: unstable" in out
    assert "stays not force closure" in out  # its radius is the one it stays unstable within


def test_a_large_box_fails_with_exit_1(capsys) -> None:
    """A box of position 1 on a grasp of radius 1: a grasp in it is certified unstable (holds:
    no); --samples adds the Monte-Carlo lines."""
    assert main(["robust", STABLE, "--position", "1", "--samples", "5"]) == 1
    out = capsys.readouterr().out
    assert "box: position 1, normal 0 deg, friction 0, com 0" in out
    assert "holds: no" in out
    assert _number(r"^q_worst_upper: (\S+)", out) < 0
    assert re.search(r"^expected Q: \S+ in \[\S+, \S+\] \(5 draws", out, re.M)
    assert re.search(r"^P\(force closure\): \S+ in \[\S+, \S+\] \(95% Wilson", out, re.M)


def test_a_small_box_holds_and_its_certificate_re_checks(tmp_path, capsys) -> None:
    """Position 0.01, normal 3 degrees, friction 0.1: provably holds (exit 0).  The JSON's
    counterexample is at distance ``upper`` and certifies not force closure; its certificate,
    written to a file and read back, passes ``verify_certificate`` with the box's evidence, and
    a tampered radius does not."""
    argv = ["robust", STABLE, "--position", "0.01", "--normal-deg", "3", "--friction", "0.1"]
    assert main([*argv, "--samples", "5", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    g = Grasp.load(STABLE)
    assert record["model"] == {"metric": "L1", "torque_scale": 1.0}
    assert record["verdict"] == "stable"
    assert record["box"] == {
        "position": 0.01,
        "normal": math.radians(3),
        "friction": 0.1,
        "com": 0.0,
        "normal_deg": 3.0,
    }
    assert record["holds"] is True and record["scale"] >= 1.0
    assert 0 < record["q_worst_lower"] <= record["q_worst_upper"]
    assert 0 < record["global_radius"] < record["lower"] <= record["upper"]
    assert record["ratio"] == pytest.approx(record["upper"] / record["lower"])
    moved = Grasp.from_dict(record["counterexample"])
    assert set(record["counterexample"]) == {
        "contacts",
        "normals",
        "mu",
        "center_of_mass",
        "torsion",
    }
    assert float(grasp_distance(g, moved)) == pytest.approx(record["upper"], rel=1e-9)
    assert record["counterexample_verdict"] == "unstable"
    assert certify(moved).verdict == "unstable"  # the grasp as written re-certifies
    assert record["box_counterexample"] is None
    expected = record["expected"]
    assert expected["samples"] == 5
    lo, hi = expected["p_interval"]
    assert lo <= expected["p_force_closure"] <= hi
    lo, hi = expected["mean_Q_interval"]
    assert lo <= expected["mean_Q"] <= hi
    # the certificate, through a file
    path = tmp_path / "certificate.json"
    path.write_text(json.dumps(record["certificate"]))
    cert = Certificate.from_json(path.read_text())
    evidence = cert.evidence["robustness"]
    assert evidence["box"]["holds"] is True and evidence["radius"]["lower"] == record["lower"]
    assert verify_certificate(g, cert)
    evidence["radius"]["lower"] *= 2  # a claim twice the proven radius
    assert not verify_certificate(g, cert)


@pytest.mark.parametrize(
    ("args", "name"),
    [
        (["--position", "-0.01"], "position"),
        (["--position", "nan"], "position"),
        (["--com", "-1"], "com"),
        (["--friction", "-0.1"], "friction"),
        (["--friction", "1"], "friction"),
        (["--normal-deg", "-1"], "normal_deg"),
        (["--normal-deg", "180"], "normal_deg"),
        (["--normal-deg", "270"], "normal_deg"),
        (["--position", "0.01", "--samples", "0"], "samples"),
        (["--samples", "10"], "samples"),  # no box: nothing would be perturbed
        (["--samples", "x"], "samples"),
        (["--seed", "-1"], "seed"),
        (["--index", "1"], "index"),  # a grasp file holds one grasp
        (["--rays", "rays.json"], "rays"),  # --rays goes with --object
        (["--torque-scale", "graspit"], "torque_scale"),  # an object's convention
        (["--mu", "-1"], "mu"),
    ],
)
def test_bad_input_exits_2_naming_the_option(args, name, capsys) -> None:
    """One line on stderr naming the option, nothing on stdout: checked before any work."""
    try:
        code = main(["robust", STABLE, *args])
    except SystemExit as exc:  # argparse's own refusals, as test_cli catches them
        code = exc.code
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert name in err or f"--{name.replace('_', '-')}" in err, err
    assert captured.out == ""


def test_no_grasp_exits_2(capsys) -> None:
    assert main(["robust"]) == 2
    assert "file:" in capsys.readouterr().err


def test_help_says_the_box_sizes_are_the_standard_deviations(capsys) -> None:
    assert main(["robust", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "the box sizes used as the Gaussian standard deviations" in text
    for option in ("--position", "--normal-deg", "--friction", "--com", "--samples", "--seed"):
        assert option in text
