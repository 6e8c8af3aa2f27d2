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
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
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
