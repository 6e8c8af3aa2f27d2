"""The CLI is a thin layer: exit codes, one-line errors, numbers equal to the library's."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graspq_verify import Grasp, quality_lower, quality_outer, sample_grasps
from graspq_verify.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_quality_json_matches_the_library(capsys) -> None:
    path = EXAMPLES / "three_finger_stable.json"
    assert main(["quality", str(path), "--edges", "6", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    g = Grasp.load(path)
    assert out["Q_lower"] == quality_lower(g, 6)
    assert out["Q_outer"] == quality_outer(g, 6)
    assert out["Q_lower"] > 0


def test_quality_human_output_and_batches(tmp_path, capsys) -> None:
    assert main(["quality", str(EXAMPLES / "pinch_marginal.json")]) == 0
    assert "affine rank 5 < 6" in capsys.readouterr().out
    path = tmp_path / "b.npz"
    sample_grasps(4, seed=1).save(path)
    assert main(["quality", str(path), "--mu", "0.5"]) == 0
    assert "of 4 grasps have Q_8^- > 0" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args",
    [
        ["quality", "missing.json"],
        ["quality", "EXAMPLE", "--edges", "2"],
        ["quality", "EXAMPLE", "--mu", "-1"],
        ["nonsense"],
    ],
)
def test_bad_input_exits_2_with_one_line(args, capsys) -> None:
    args = [str(EXAMPLES / "three_finger_stable.json") if a == "EXAMPLE" else a for a in args]
    code = None
    try:
        code = main(args)
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err


def test_help_lists_the_commands(capsys) -> None:
    assert main(["--help"]) == 0  # main returns argparse's exit code, never raises it
    assert "quality" in capsys.readouterr().out


def test_a_closed_pipe_is_not_an_error() -> None:
    """``graspq-verify certify FILE | head -1`` style: the reader closes stdout before the output is
    flushed.  Nothing may reach stderr (no "invalid input", no traceback) and the exit code is 1."""
    import subprocess
    import sys

    code = (
        "import sys; from graspq_verify.cli import main; "
        f"sys.exit(main(['certify', {str(EXAMPLES / 'three_finger_stable.json')!r}]))"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait() == 1 and err == b""


# --- the minimum friction and real objects (issue 15) ---------------------------------------


def test_min_friction_matches_the_library(tmp_path, capsys) -> None:
    from graspq_verify import min_friction

    batch = sample_grasps(3, m=3, r=2.0, mu=1.0, seed=3)
    path = tmp_path / "b.npz"
    batch.save(path)
    assert main(["min-friction", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["upper"] for r in out] == [min_friction(g).upper for g in batch]
    assert main(["min-friction", str(EXAMPLES / "pinch_marginal.json")]) == 1
    assert "minimum friction: inf (two hard contacts" in capsys.readouterr().out
    assert main(["min-friction", str(path), "--tol", "0"]) == 2
    assert "tol" in capsys.readouterr().err
    assert main(["min-friction", str(path), "--rtol", "1e-6", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["upper"] for r in out] == [min_friction(g, rtol=1e-6).upper for g in batch]
    assert main(["min-friction", str(path), "--rtol", "2"]) == 2
    assert "rtol" in capsys.readouterr().err


@pytest.fixture(scope="module")
def box_file(tmp_path_factory) -> Path:
    import trimesh

    path = tmp_path_factory.mktemp("objects") / "box.stl"
    trimesh.creation.box(extents=[0.1, 0.06, 0.04]).export(str(path))
    return path


def test_evaluate_on_an_object(box_file, tmp_path, capsys) -> None:
    """Sampled grasps of a mesh through the pipeline; the named torque conventions need the
    object; a jaw without torsion says why every Q is 0."""
    out = tmp_path / "r.csv"
    argv = ["evaluate", "--object", str(box_file), "--sample", "40", "--jaw", "--torsion", "0.005"]
    assert main(argv + ["--torque-scale", "graspit", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["grasps"] == 40 and summary["stable"] > 0
    assert len(out.read_text().splitlines()) == 41
    assert main(["evaluate", "--object", str(box_file), "--sample", "30", "--jaw"]) == 0
    assert "two hard contacts are never force closure" in capsys.readouterr().err
    assert main(["evaluate", "--object", str(box_file), "--sample", "30", "--contacts", "4"]) == 0
    assert "30 grasps" in capsys.readouterr().out
    assert main(["quality", str(EXAMPLES / "pinch_marginal.json"), "--torque-scale", "dexnet"]) == 2
    assert "or --object SOURCE (certify and evaluate take it)" in capsys.readouterr().err


def test_certify_finger_rays(box_file, tmp_path, capsys) -> None:
    rays = {
        "origins": [[-0.2, 0.0, 0.0], [0.2, 0.01, 0.0], [0.0, -0.2, 0.01]],
        "directions": [[1, 0, 0], [-1, 0, 0], [0, 1, 0]],
        "mu": 0.5,
    }
    path = tmp_path / "rays.json"
    path.write_text(json.dumps(rays))
    assert main(["certify", "--object", str(box_file), "--rays", str(path)]) == 0
    assert "verdict: stable" in capsys.readouterr().out
    rays["origins"][0] = [-0.2, 0.5, 0.0]  # passes above the box
    path.write_text(json.dumps(rays))
    assert main(["certify", "--object", str(box_file), "--rays", str(path)]) == 2
    assert "finger 0" in capsys.readouterr().err
    broken = tmp_path / "broken.stl"
    broken.write_bytes(b"\x00garbage")
    for argv in (
        ["certify", "--object", str(broken), "--rays", str(path)],
        ["certify", "--object", str(box_file)],
        ["certify", "--object", str(box_file), "--rays", str(tmp_path / "none.json")],
        ["evaluate", "--object", str(tmp_path / "none.stl"), "--sample", "3"],
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("graspq-verify: invalid input:") and len(err.splitlines()) == 1


def test_the_torque_conventions_are_the_objects() -> None:
    """The CLI names the objects' conventions without importing trimesh: the same tuple."""
    from graspq_verify.cli import common
    from graspq_verify.objects.mesh import TORQUE_CONVENTIONS

    assert common.TORQUE_CONVENTIONS == TORQUE_CONVENTIONS
