"""Every option of every sub-command applies or is refused: never silently dropped.

The parsers are enumerated (``build_parser``), so a new option is covered the day it is added:
the test fails until ``TRIALS`` says which non-default value to try or ``SAME_ANSWER`` says why
the option legitimately leaves the answer unchanged.  For each option and each kind of input the
command accepts (a grasp JSON, a batch NPZ, a batch CSV, a dataset directory, ``--object``), the
command is run without and with the option, and

    answer(with) != answer(without)    or    exit code 2 with the option's name in the message,

where the answer is the exit code, the printed output without the ``model:`` line (a command
that stated the option without applying it would otherwise pass) and without timings, and the
content of the files it wrote.  ``bench`` and ``report`` run for minutes: their library entry
points are replaced by recorders, and the answer is what reached them.  ``robust`` takes seconds a
run: each of its options runs on the kinds that reach different code for it (``ONLY``).
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspq_verify import GraspBatch, sample_grasps
from graspq_verify.audit import write_claims
from graspq_verify.cli import build_parser, main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: Options that leave the answer unchanged by design, each with its reason.
SAME_ANSWER = {
    ("", "--version"): "prints the version and exits",
    ("", "--verbose"): "logging only",
    ("", "--quiet"): "logging and progress bars only",
    ("quality", "--json"): "the same values as JSON (test_cli compares them with the library)",
    ("certify", "--json"): "the certificate as JSON (test_cli re-checks it)",
    ("robust", "--json"): "the same numbers as JSON (test_cli_robust re-checks its certificate)",
    ("evaluate", "--json"): "the summary as JSON",
    ("evaluate", "--out"): "where the values are written (test_cli reads them back)",
    ("evaluate", "--jobs"): "the same values on local Dask workers (test_distributed: bitwise)",
    ("evaluate", "--scheduler"): "the same values on a Dask cluster (test_distributed)",
    ("min-friction", "--json"): "the results as JSON",
    ("sample", "--out"): "where the dataset is written",
    ("audit", "--out"): "where the report is written",
    ("audit", "--workers"): "threads: the same certificates (certify is deterministic)",
    ("audit", "--json"): "the summary as JSON",
    ("verify", "--json"): "the same checks as JSON (test_cli_verify compares them)",
}

#: The non-default value of each option (``None``: a flag), per sub-command.
TRIALS: dict[tuple[str, str], str | None] = {
    ("quality", "--edges"): "6",
    ("quality", "--mu"): "0.1",
    ("quality", "--torsion"): "0.05",
    ("quality", "--metric"): "Linf",
    ("quality", "--torque-scale"): "0.5",
    ("certify", "--index"): "1",
    ("certify", "--tol"): "0.01",
    ("certify", "--object"): "MESH2",
    ("certify", "--rays"): "RAYS2",
    ("certify", "--mu"): "0.1",
    ("certify", "--torsion"): "0.3",
    ("certify", "--metric"): "Linf",
    ("certify", "--torque-scale"): "0.5",
    ("robust", "--index"): "0",
    ("robust", "--position"): "0.002",
    ("robust", "--normal-deg"): "2",
    ("robust", "--friction"): "0.1",
    ("robust", "--com"): "0.002",
    ("robust", "--samples"): "5",
    ("robust", "--seed"): "1",
    ("robust", "--object"): "MESH2",
    ("robust", "--rays"): "RAYS2",
    ("robust", "--mu"): "0.1",
    ("robust", "--torsion"): "0.05",
    ("robust", "--metric"): "Linf",
    ("robust", "--torque-scale"): "0.5",
    ("evaluate", "--edges"): "6",
    ("evaluate", "--mu"): "0.1",
    ("evaluate", "--torsion"): "0.05",
    ("evaluate", "--metric"): "Linf",
    ("evaluate", "--torque-scale"): "0.5",
    ("evaluate", "--object"): "MESH2",
    ("evaluate", "--sample"): "5",
    ("evaluate", "--jaw"): None,
    ("evaluate", "--contacts"): "4",
    ("evaluate", "--seed"): "1",
    ("evaluate", "--chunk"): "2",
    ("evaluate", "--certified"): None,
    ("min-friction", "--tol"): "0.01",
    ("min-friction", "--rtol"): "0.5",
    ("min-friction", "--mu"): "0.1",
    ("min-friction", "--torsion"): "0.05",
    ("min-friction", "--metric"): "Linf",
    ("min-friction", "--torque-scale"): "0.5",
    ("sample", "--n"): "5",
    ("sample", "--chunk"): "2",
    ("sample", "--m"): "4",
    ("sample", "--r"): "1",
    ("sample", "--mu"): "0.5",
    ("sample", "--seed"): "1",
    ("bench", "--quick"): None,
    ("bench", "--seed"): "1",
    ("report", "--profile"): "tiny",
    ("report", "--out"): "OUT2",
    ("report", "--store"): "STORE2",
    ("report", "--seed"): "1",
    ("report", "--fresh"): None,
    ("report", "--no-progress"): None,
    ("report", "--jobs"): "2",
    ("report", "--scheduler"): "tcp://127.0.0.1:8786",
    ("audit", "--edges"): "8",
    ("audit", "--convention"): "dexnet",
    ("audit", "--normals"): "outward",
    ("audit", "--metric"): "Linf",
    ("audit", "--torque-scale"): "0.5",
    ("audit", "--tol"): "0.01",
    ("verify", "--tol"): "1e-9",
    ("verify", "--metric"): "Linf",
    ("verify", "--torque-scale"): "0.5",
}

#: The kinds of input each sub-command accepts.
KINDS = {
    "quality": ("json", "npz", "csv"),
    "certify": ("json", "npz", "csv", "dataset", "object"),
    "robust": ("npz", "object"),
    "evaluate": ("json", "npz", "csv", "dataset", "object"),
    "min-friction": ("json", "npz", "csv"),
    "sample": ("none",),
    "bench": ("none",),
    "report": ("none",),
    "audit": ("claims_csv", "claims_npz"),
    "verify": ("certificate",),
}

#: Options run on some of their command's kinds only.  ``robust`` reads its grasp with certify's
#: readers (``_indexed_grasp``, ``_rays_grasp``: certify's rows prove ``--mu`` and ``--torsion``
#: on every kind) and its runs take seconds, so each of its options runs where it reaches different
#: code: the file options on the batch (an unstable grasp, no box: its run takes a second), the box
#: and ``--samples`` where the base has a box and draws (the object's grasp), ``--metric`` where it
#: is cheapest (the same ``_model`` call on either).  ``--index``, ``--object`` and ``--rays`` run
#: on both: where they do not apply they are refused.
ONLY = {
    ("robust", option): kinds
    for kinds, options in (
        (("npz",), ("--mu", "--torsion", "--torque-scale", "--seed")),
        (
            ("object",),
            ("--position", "--normal-deg", "--friction", "--com", "--samples", "--metric"),
        ),
    )
    for option in options
}

#: Options that need an extra (the dataset directory: pyarrow; --object: trimesh).
NEEDS = {"dataset": "pyarrow", "object": "trimesh"}


def _options(parser: argparse.ArgumentParser) -> list[str]:
    """The long (else short) name of every optional argument of ``parser``."""
    names = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        if not action.option_strings:
            continue  # positional
        longs = [s for s in action.option_strings if s.startswith("--")]
        names.append(longs[0] if longs else action.option_strings[0])
    return names


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    (sub,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {"": parser, **sub.choices}


def _cases() -> list[tuple[str, str, str]]:
    cases = []
    for command, parser in _subparsers().items():
        for option in _options(parser):
            if (command, option) in SAME_ANSWER or command == "":
                continue
            for kind in ONLY.get((command, option), KINDS[command]):
                cases.append((command, option, kind))
    return cases


def test_every_option_is_tried_or_excused() -> None:
    """Each option of each parser has a trial value or a stated reason (a new option fails here
    until it has one); no entry names an option that does not exist."""
    known = {(c, o) for c, p in _subparsers().items() for o in _options(p)}
    missing = sorted(known - set(TRIALS) - set(SAME_ANSWER))
    assert not missing, f"options with no trial and no reason: {missing}"
    stale = sorted((set(TRIALS) | set(SAME_ANSWER)) - known)
    assert not stale, f"entries for options that do not exist: {stale}"
    assert all(c in KINDS for c, _ in known if c)
    stale = sorted(k for k in ONLY if k not in known or not set(ONLY[k]) <= set(KINDS[k[0]]))
    assert not stale, f"ONLY names options or kinds that do not exist: {stale}"
    print(f"{len(known)} options, {len(_cases())} option/input cases")


# --- inputs ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> dict[str, Any]:
    """One file of each kind; the batch's grasp 0 is force closure, so every model change moves
    its value."""
    root = tmp_path_factory.mktemp("inputs")
    # a force-closure grasp (Q_8^- = 0.069) whose certificates are fast under every model
    # (0.15 s hard, 0.5 s soft, 2.7 s Linf): the stable example's soft ones take 5-30 s
    g = sample_grasps(40, m=3, r=1.0, mu=1.0, seed=11)[0]
    g.save(root / "grasp.json")
    others = sample_grasps(2, m=3, r=1.0, mu=1.0, seed=4)
    batch = GraspBatch.from_grasps([g, others[0], others[1]])
    files: dict[str, Any] = {"root": root, "json": str(root / "grasp.json")}
    # min-friction's grasp JSON: one whose minimum friction depends on the torsion
    others[0].save(root / "random.json")
    files["random_json"] = str(root / "random.json")
    batch.save(root / "batch.npz")
    files["npz"] = str(root / "batch.npz")
    write_claims(root / "batch.csv", batch, claimed_fc=[True, False, False])
    files["csv"] = str(root / "batch.csv")
    claimed = [0.2, 0.0, 0.0]
    write_claims(root / "claims.csv", batch, claimed_q=claimed)
    write_claims(root / "claims.npz", batch, claimed_q=claimed)
    files["claims_csv"], files["claims_npz"] = str(root / "claims.csv"), str(root / "claims.npz")
    return files


def _dataset(inputs: dict[str, Any]) -> str:
    pytest.importorskip("pyarrow")
    from graspq_verify.dataset import write_batch

    out = inputs["root"] / "dataset"
    if not out.exists():
        write_batch(GraspBatch.load(inputs["npz"]), out, chunk=2)
    return str(out)


def _mesh(inputs: dict[str, Any], name: str, scale: float) -> str:
    trimesh = pytest.importorskip("trimesh")
    path = inputs["root"] / f"{name}.stl"
    if not path.exists():
        mesh = trimesh.creation.box(extents=(0.08 * scale, 0.05, 0.12))
        mesh.export(path)
    return str(path)


def _rays(inputs: dict[str, Any], name: str, tilt: float) -> str:
    path = inputs["root"] / f"{name}.json"
    if not path.exists():
        origins = [[0.2, 0.0, 0.0], [-0.2, 0.01, 0.0], [0.0, 0.2, 0.01]]
        directions = [[-1.0, 0.0, tilt], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
        norms = np.linalg.norm(directions, axis=1, keepdims=True)
        path.write_text(
            json.dumps({"origins": origins, "directions": (directions / norms).tolist()})
        )
    return str(path)


def _base(command: str, kind: str, inputs: dict[str, Any], out: Path) -> list[str]:
    """The command line of ``command`` on input ``kind`` with every option at its default."""
    if command == "min-friction" and kind == "json":
        return [command, inputs["random_json"]]
    if command in ("quality", "min-friction"):
        return [command, inputs[kind]]
    if command == "certify":
        if kind == "json":
            return [command, inputs["json"]]
        if kind == "dataset":
            return [command, _dataset(inputs), "--index", "0"]
        if kind == "object":
            mesh, rays = _mesh(inputs, "box", 1.0), _rays(inputs, "rays", 0.0)
            return [command, "--object", mesh, "--rays", rays, "--mu", "0.5"]
        return [command, inputs[kind], "--index", "0"]
    if command == "robust":
        if kind == "object":
            # a stable grasp with a box and draws, so that every box option and --samples apply
            mesh, rays = _mesh(inputs, "box", 1.0), _rays(inputs, "rays", 0.0)
            box = ["--position", "0.001", "--samples", "3"]
            return [command, "--object", mesh, "--rays", rays, "--mu", "0.5", *box]
        # grasp 1 is not force closure: its radius (a witness's) takes a second, and moves with
        # the physics, the model and the seed of its search
        return [command, inputs[kind], "--index", "1"]
    if command == "evaluate":
        if kind == "dataset":
            return [command, _dataset(inputs)]
        if kind == "object":
            # grasp 7 of these is force closure (its value moves with every model option)
            return [command, "--object", _mesh(inputs, "box", 1.0), "--sample", "8"]
        return [command, inputs[kind]]
    if command == "sample":
        return [command, "--n", "4", "--chunk", "4", "--out", str(out / "dataset")]
    if command == "bench":
        return [command]
    if command == "report":
        return [command, "--out", str(out / "report")]
    if command == "audit":
        return [command, inputs[kind], "--out", str(out / "audit")]
    if command == "verify":
        return [command, _certificate(inputs)]
    raise AssertionError(command)


def _certificate(inputs: dict[str, Any]) -> str:
    """``certify --json`` of the grasp JSON (at tolerance 1e-6, metric L1, torque scale 1)."""
    path = inputs["root"] / "certificate.json"
    if not path.exists():
        from graspq_verify import Grasp, certify

        path.write_text(certify(Grasp.load(inputs["json"])).to_json())
    return str(path)


def _with(argv: list[str], option: str, value: str | None) -> list[str]:
    """``argv`` with ``option`` set to ``value`` (replacing the base's own value)."""
    if option in argv:
        k = argv.index(option)
        if value is None:
            return argv
        return argv[: k + 1] + [value] + argv[k + 2 :]
    return argv + ([option] if value is None else [option, value])


# --- running -----------------------------------------------------------------------------------

TIMING = re.compile(r"^(seconds|chunks):|\bs per\b|^wrote ")


class _Recorder:
    """A stand-in for a slow library entry point: remembers its arguments."""

    def __init__(self, result: Any) -> None:
        self.calls: list[Any] = []
        self.result = result

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        self.calls.append((args, kwargs))
        return self.result


def _stub_slow_commands(monkeypatch) -> list[_Recorder]:
    from graspq_verify import benchmark, report

    rows = _Recorder([])
    errors = _Recorder({"grasps": 0, "not_closed": 0, "lower": [], "upper": []})
    scaling = _Recorder([])
    built = _Recorder({"claims": [], "comparisons": [], "environment": {"wall_seconds": 0.0}})
    monkeypatch.setattr(benchmark, "pipeline_table", rows)
    monkeypatch.setattr(benchmark, "error_table", errors)
    monkeypatch.setattr(benchmark, "scaling_table", scaling)
    monkeypatch.setattr(benchmark, "format_rows", lambda *a, **k: "")
    monkeypatch.setattr(report, "build_report", built)
    return [rows, errors, scaling, built]


def _files(out: Path) -> dict[str, Any]:
    """What a run wrote under ``out``: JSON documents parsed (paths in them dropped), datasets
    loaded, other files as bytes."""
    found: dict[str, Any] = {}
    for path in sorted(p for p in out.rglob("*") if p.is_file()):
        key = str(path.relative_to(out))
        if path.suffix == ".json":
            data = json.loads(path.read_text())
            if isinstance(data, dict):
                data = {k: v for k, v in data.items() if k not in ("out", "source", "seconds")}
            found[key] = data
        elif path.suffix == ".parquet":
            import pyarrow.parquet as pq

            found[key] = pq.read_table(path).to_pydict()
        elif path.suffix in (".html", ".md", ".png"):
            continue  # renderings of audit.json
        else:
            found[key] = path.read_bytes()
    return found


def _run(argv: list[str], out: Path, capsys, stubs: list[_Recorder]) -> tuple[Any, ...]:
    for stub in stubs:
        stub.calls.clear()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own refusals
        code = exc.code
    captured = capsys.readouterr()
    lines = [
        line.replace(str(out), "OUT")
        for line in captured.out.splitlines()
        if not line.startswith("model:") and not TIMING.search(line)
    ]
    calls = [
        [(args, {k: v for k, v in kwargs.items() if k != "progress"}) for args, kwargs in s.calls]
        for s in stubs
    ]
    return code, lines, _files(out), calls, captured.err


#: The answer of each command on each input kind without any option (computed once).
_BEFORE: dict[tuple[str, str], tuple[Any, ...]] = {}


@pytest.mark.parametrize(("command", "option", "kind"), _cases())
def test_option_applies_or_is_refused(command, option, kind, inputs, tmp_path, capsys, monkeypatch):
    """answer(with the option) != answer(without), or exit 2 naming the option."""
    stubs = _stub_slow_commands(monkeypatch)
    value = TRIALS[(command, option)]
    if value in ("MESH2", "RAYS2", "OUT2", "STORE2"):
        value = {
            "MESH2": lambda: _mesh(inputs, "box2", 1.6),
            "RAYS2": lambda: _rays(inputs, "rays2", 0.3),
            "OUT2": lambda: str(tmp_path / "b" / "report2"),
            "STORE2": lambda: str(tmp_path / "b" / "store2"),
        }[value]()
    (tmp_path / "b").mkdir()
    if (command, kind) not in _BEFORE:  # the run without the option, once per input kind
        out = inputs["root"] / f"base-{command}-{kind}"
        out.mkdir()
        base = _base(command, kind, inputs, out)
        _BEFORE[(command, kind)] = _run(base, out, capsys, stubs)
        assert _BEFORE[(command, kind)][0] in (0, 1), f"{base} failed: {_BEFORE[command, kind][4]}"
    before = _BEFORE[(command, kind)]
    argv = _with(_base(command, kind, inputs, tmp_path / "b"), option, value)
    after = _run(argv, tmp_path / "b", capsys, stubs)
    name = option.lstrip("-").replace("-", "_")
    if after[0] == 2:
        message = after[4].strip()
        assert name in message or option in message, (argv, message)
        assert len(message.splitlines()) == 1, message
        return
    assert after[:4] != before[:4], f"{argv}: the answer did not change ({after[1]})"
