"""One family of errors: every deliberate error is a ``GraspqError``; bad arguments are
``InvalidArgumentError`` (a ``ValueError`` naming the field), and only a bad grasp is an
``InvalidGraspError``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import graspq_verify as gv
from graspq_verify import (
    CertificateError,
    GraspqError,
    HullError,
    InvalidArgumentError,
    InvalidGraspError,
)
from graspq_verify.report.build import build_report

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_hierarchy() -> None:
    assert issubclass(InvalidGraspError, InvalidArgumentError)
    assert issubclass(InvalidArgumentError, GraspqError) and issubclass(
        InvalidArgumentError, ValueError
    )
    assert issubclass(HullError, GraspqError) and issubclass(HullError, RuntimeError)
    assert issubclass(CertificateError, GraspqError)


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: gv.Grasp([[0, 0, 0]], [[0, 0, 2]], 1.0), "normals"),
        (lambda: gv.Grasp([[0, 0, 0]], [[0, 0, 1]], -1.0), "mu"),
        (lambda: gv.certify("not a grasp"), "grasp"),
    ],
)
def test_bad_grasps_are_grasp_errors(call, field: str) -> None:
    with pytest.raises(InvalidGraspError, match=f"^{field}:") as err:
        call()
    assert err.value.field == field


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: build_report(profile="enormous"), "profile"),
        (lambda: gv.quality_lower(gv.sample_grasps(2), edges=2), "edges"),
        (lambda: gv.exact_bracket(gv.sample_grasps(1)[0], tol=0.0), "tol"),
        (lambda: gv.evaluate(gv.sample_grasps(2), method="fast"), "method"),
        (lambda: gv.sample_grasps(2, seed=-1), "seed"),
        (lambda: gv.Certificate.from_json("[]"), "certificate"),
    ],
)
def test_bad_arguments_do_not_call_themselves_grasp_errors(call, field: str) -> None:
    with pytest.raises(InvalidArgumentError, match=f"^{field}:") as err:
        call()
    assert not isinstance(err.value, InvalidGraspError) and err.value.field == field


def test_an_unwritable_report_directory_is_an_argument_error(tmp_path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InvalidArgumentError, match="^out:") as err:
        build_report(profile="tiny", out=blocker / "report", progress=False)
    assert not isinstance(err.value, InvalidGraspError)


def test_python_m_runs_the_cli() -> None:
    """``python -m graspq_verify`` is the CLI: same output and exit code as ``graspq-verify``."""
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "graspq_verify",
            "certify",
            str(EXAMPLES / "three_finger_stable.json"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0 and run.stdout.splitlines()[1].startswith("verdict: stable"), (
        run.stderr
    )
    bad = subprocess.run(
        [sys.executable, "-m", "graspq_verify", "certify", str(EXAMPLES / "missing.json")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1


def test_every_error_pickles_with_its_fields() -> None:
    """Errors raised in a Dask task reach the client as themselves (``GraspqError.__reduce__``),
    whatever their constructors take."""
    import pickle

    from graspq_verify.errors import (
        CertificateError,
        HullError,
        InvalidArgumentError,
        InvalidGraspError,
        MissingExtraError,
    )
    from graspq_verify.objects.errors import ContactError, ObjectError

    for err in (
        InvalidArgumentError("tol", "must be > 0"),
        InvalidGraspError("normals", "must be unit vectors"),
        ObjectError("x.stl: no such file"),
        ContactError("finger 1", "misses the object"),
        MissingExtraError("objects", "trimesh"),
        HullError("Qhull failed"),
        CertificateError("no certificate"),
    ):
        back = pickle.loads(pickle.dumps(err))
        assert type(back) is type(err) and str(back) == str(err)
        assert getattr(back, "field", None) == getattr(err, "field", None)
        if isinstance(err, MissingExtraError):
            assert (back.extra, back.name) == ("objects", "trimesh")
