"""Every code block of ``README.md``, of the user guide (``docs/guide/**/*.md``) and of
``examples/**/*.md`` runs as printed.

The blocks are enumerated, so that a new one is covered without a change here:

* a ``python`` block executes from the repository root (where its paths point); ``PYTHON_CHECKS``
  adds assertions on what some blocks compute;
* a shell block (``bash``, ``sh``, or untagged, as the set-up commands are) is split into
  commands (lines, ``&&`` chains).  A ``graspq-verify`` command runs through ``cli.main`` and must
  exit with the code its line states (``# exit N``; 0 if it states none), a ``--out`` directory
  moved to a temporary one.  Any other command must be listed: in ``REDUCED`` (it runs with
  smaller sizes, and why) or in ``NOT_RUN`` (why not; the files it names must exist, and a command
  said to be CI's must be one of ``.ci/run``).  An unlisted command fails its block;
* a ``text`` block is what the preceding shell block's last command prints, compared line by line.

A MyST directive (an info string in braces, such as ``{note}``) is the docs build's, not code,
and is not run.  Any other kind of block fails.  No block may leave files in the repository.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import subprocess
import sys
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [
    "README.md",
    *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs" / "guide").rglob("*.md")),
    *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "examples").rglob("*.md")),
]
SHELL = {"bash", "sh", "shell", ""}
#: Commands that run with smaller sizes: the options replaced (or added), and why.
REDUCED: dict[str, tuple[dict[str, str], str]] = {
    "graspq-verify sample --n 1000000 --out d2 --chunk 20000 --seed 0": (
        {"--n": "1000", "--chunk": "250"},
        "a million grasps take tens of minutes to evaluate on two cores; 1000 grasps in 4 "
        "chunks run the same code (the chunk tasks on a 2-worker cluster in the next command)",
    ),
    "python examples/audit/run_audit.py --out /tmp/audit-examples": (
        {"--n": "20", "--examples": "2", "--shrink-seconds": "0"},
        "about two minutes as written (600 grasps, 25 examples per property, shrinking)",
    ),
}
#: Commands that do not run here, and why.  ``CI`` marks those that must be steps of .ci/run.
CI = "a step of .ci/run, which CI runs on every change"
NOT_RUN: dict[str, str] = {
    "pip install -e .": "installs this checkout: the tests run where it is installed",
    'pip install -e ".[test,objects,distributed]"': f"set-up: {CI}",
    'pip install -e ".[dev,test]"': "set-up: installs the pinned dev tools (CI installs the same)",
    "pre-commit install": "set-up: installs git hooks into the developer's clone",
    "python -m pytest": f"the test suite itself: {CI}",
    "ruff check .": f"lint: {CI}",
    "ruff format --check .": f"format: {CI}",
    "mypy": f"types: {CI}",
    "HYPOTHESIS_PROFILE=thorough python -m pytest tests/test_hostile.py tests/test_fuzz.py": (
        "1000 examples a test: many minutes"
    ),
    "python benchmarks/rejection.py": "a benchmark: timings, longer than a test should take",
    "bash .ci/run": "builds a fresh virtualenv and runs all of CI",
    'pip install -e ".[docs]"': f"set-up of the docs build: {CI}",
    "sphinx-build -W -b html docs docs/_build/html": f"the docs build (about a minute): {CI}",
}
#: What a command that is not run writes (exempt from the check that the files it names exist).
OUTPUTS = {"docs/_build/html"}
#: A ``graspq-verify`` command that draws more grasps than this must be listed in ``REDUCED``.
MOST_GRASPS = 10_000
#: The module of an extra that a command needs (skipped without it), by subcommand or option.
COMMAND_EXTRAS = {
    "sample": "pyarrow",
    "--jobs": "distributed",
    "--scheduler": "distributed",
    "--object": "trimesh",
}
#: The same for a python block, by a name it uses.
BLOCK_EXTRAS = {"graspq_verify.objects": "trimesh", "audit_callable": "hypothesis"}


@dataclass
class Block:
    doc: str
    line: int
    lang: str
    code: str
    output: Block | None = None  # the text block that follows a shell block
    follows: Block | None = None  # for a text block: the shell block it is the output of

    @property
    def id(self) -> str:
        return f"{self.doc}:{self.line}"


def read_blocks(doc: str) -> list[Block]:
    """The fenced blocks of ``doc``, in order, each with its info string and first line."""
    text = (ROOT / doc).read_text()
    blocks: list[Block] = []
    for match in re.finditer(r"^```([^\n`]*)\n(.*?)^```[ \t]*$", text, flags=re.S | re.M):
        line = text.count("\n", 0, match.start()) + 1
        blocks.append(Block(doc, line, match.group(1).strip().lower(), match.group(2)))
    shell: Block | None = None
    for block in blocks:
        if block.lang in SHELL:
            shell = block
        elif block.lang == "text" and shell is not None and shell.output is None:
            shell.output, block.follows = block, shell
    return blocks


ALL = [b for doc in DOCS for b in read_blocks(doc)]


@dataclass
class Command:
    text: str  # as printed, without its comment
    exit: int  # the exit code its line states (0 by default)
    argv: list[str] = field(default_factory=list)


def commands(block: Block) -> list[Command]:
    """The commands of a shell block: one a line (``\\`` continues it), ``&&`` chains split;
    a trailing comment ``# exit N`` states the last command's exit code."""
    out: list[Command] = []
    for line in block.code.replace("\\\n", " ").splitlines():
        code, _, comment = line.partition("#")
        if not code.strip():
            continue
        stated = re.search(r"\bexit (\d+)\b", comment)
        parts = [p.strip() for p in code.split("&&")]
        for k, part in enumerate(parts):
            last = k == len(parts) - 1
            code_ = int(stated.group(1)) if stated and last else 0
            out.append(Command(" ".join(part.split()), code_, shlex.split(part)))
    return out


def classify(command: Command) -> str:
    """``run``, ``reduced`` or ``not run``; an unlisted command fails here, saying what to do."""
    if command.text in NOT_RUN:
        return "not run"
    if command.text in REDUCED:
        return "reduced"
    if command.argv[0] == "graspq-verify":
        for option in ("--n", "--sample"):
            if option in command.argv:
                n = int(command.argv[command.argv.index(option) + 1])
                assert n <= MOST_GRASPS, (
                    f"{command.text!r} draws {n} grasps: list it in REDUCED (tests/test_readme.py)"
                )
        return "run"
    raise AssertionError(
        f"{command.text!r} is neither a graspq-verify command nor listed: add it to REDUCED "
        "(run with smaller sizes) or NOT_RUN (with the reason) in tests/test_readme.py"
    )


def test_every_block_is_known() -> None:
    """Every block is of a kind this module runs, every text block follows a shell block, every
    shell command is classified, and every listed command still appears in a document."""
    assert "README.md" in DOCS and "examples/audit/README.md" in DOCS
    assert "docs/guide/getting-started.md" in DOCS
    seen: set[str] = set()
    for block in ALL:
        if block.lang.startswith("{"):
            continue  # a MyST directive: rendered by the docs build
        assert block.lang in SHELL | {"python", "text"}, f"{block.id}: unknown block {block.lang!r}"
        if block.lang == "text":
            assert block.follows is not None, f"{block.id}: a text block that follows no command"
        if block.lang in SHELL:
            for command in commands(block):
                classify(command)
                seen.add(command.text)
    assert set(REDUCED) <= seen and set(NOT_RUN) <= seen, (
        f"listed but in no document (remove it): {sorted((set(REDUCED) | set(NOT_RUN)) - seen)}"
    )


def _files(doc: str) -> set[Path]:
    """What a block could leave behind: the entries of the root and of the document's folder
    (not caches: ``__pycache__``, and dot-directories such as Hypothesis' ``.hypothesis``)."""
    folders = {ROOT, (ROOT / doc).parent}
    return {p for d in folders for p in d.iterdir() if not p.name.startswith(("__pycache__", "."))}


@pytest.fixture
def untouched(request: pytest.FixtureRequest) -> Iterator[None]:
    """The block under test leaves no file in the repository root or beside its document."""
    doc = request.node.callspec.params["block"].doc
    before = _files(doc)
    yield
    left = sorted(str(p.relative_to(ROOT)) for p in _files(doc) - before)
    assert not left, f"the block left {left} in the repository"


# --- python blocks ---------------------------------------------------------------------------


def _library(ns: dict[str, Any]) -> None:
    assert ns["verify_certificate"](ns["g"], ns["cert"])
    assert len(ns["result"].values) == len(ns["batch"])


def _objects(ns: dict[str, Any]) -> None:
    from graspq_verify import verify_min_friction

    g = ns["g"]
    assert g.meta["object"] and verify_min_friction(g, ns["min_friction"](g))


def _audit_snippet(ns: dict[str, Any]) -> None:
    from graspq_verify import verify_certificate
    from graspq_verify.audit import read_claims

    result, report, out = ns["result"], ns["report"], Path(ns["out"])
    assert result.counts["impossible"] > 0 and all(f.check() for f in result.findings)
    assert "sound on generic" in report.violated()
    for v in report.violations:
        if v.kind == "impossible":  # the grasp's certificate refutes the value returned
            assert v.certificates and all(verify_certificate(v.grasp, c) for c in v.certificates)
    assert (out / "audit" / "index.html").is_file()
    back = read_claims(out / "claims.csv")
    assert back.claimed_q is not None and np.array_equal(back.claimed_q, ns["claims"])
    assert np.array_equal(back.batch.contacts, ns["batch"].contacts)


#: Assertions on what a python block computes, by a line it contains (each must match a block).
PYTHON_CHECKS: dict[tuple[str, str], Callable[[dict[str, Any]], None]] = {
    ("README.md", 'g = Grasp.load("examples/three_finger_stable.json")'): _library,
    ("docs/guide/objects.md", 'obj = load_object("ycb:mustard_bottle")'): _objects,
    ("examples/audit/README.md", "from implementations import signed_magnitude"): _audit_snippet,
}


def _checks_of(block: Block) -> list[Callable[[dict[str, Any]], None]]:
    return [
        f for (doc, line), f in PYTHON_CHECKS.items() if doc == block.doc and line in block.code
    ]


def test_every_python_check_has_its_block() -> None:
    for (doc, line), _ in PYTHON_CHECKS.items():
        found = [b for b in ALL if b.lang == "python" and b.doc == doc and line in b.code]
        assert len(found) == 1, f"{doc}: {len(found)} python blocks contain {line!r}"


@pytest.mark.parametrize("block", [b for b in ALL if b.lang == "python"], ids=lambda b: b.id)
def test_python_block_runs(block: Block, monkeypatch: pytest.MonkeyPatch, untouched: None) -> None:
    """The block executes from the repository root, as a user runs it (``sys.path`` and the
    modules it imports from the examples are restored afterwards)."""
    for name, module in BLOCK_EXTRAS.items():
        if name in block.code:
            pytest.importorskip(module)
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(sys, "path", list(sys.path))
    modules = set(sys.modules)
    namespace: dict[str, Any] = {"__name__": "__readme__"}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # e.g. the mustard bottle is not watertight: it says so
            exec(compile(block.code, block.id, "exec"), namespace)
        for check in _checks_of(block):
            check(namespace)
    finally:  # a module the block imported from the examples is not left for other tests
        for name in set(sys.modules) - modules:
            if str(getattr(sys.modules[name], "__file__", "")).startswith(str(ROOT / "examples")):
                del sys.modules[name]


# --- shell blocks ----------------------------------------------------------------------------


def _with(argv: list[str], options: dict[str, str]) -> list[str]:
    argv = list(argv)
    for option, value in options.items():
        if option in argv:
            argv[argv.index(option) + 1] = value
        else:
            argv += [option, value]
    return argv


def _relocate(argv: list[str], tmp: Path, moved: dict[str, str]) -> list[str]:
    """``--out X`` written under ``tmp``; a later argument naming ``X`` follows it (``moved``)."""
    argv = list(argv)
    for k, arg in enumerate(argv):
        if k and argv[k - 1] == "--out":
            moved[arg] = str(tmp / re.sub(r"[^\w.-]", "_", arg.strip("/")))
            argv[k] = moved[arg]
        elif arg in moved:
            argv[k] = moved[arg]
    return argv


def _run(argv: list[str]) -> tuple[int, str]:
    """Run a command: ``graspq-verify`` in this process, ``python SCRIPT`` as a subprocess."""
    if argv[0] == "graspq-verify":
        from graspq_verify.cli import main

        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                code = main(argv[1:])
            except SystemExit as exc:  # argparse: a bad option
                code = int(exc.code or 0)
        return code, stdout.getvalue()
    assert argv[0] == "python", argv
    done = subprocess.run(
        [sys.executable, *argv[1:]], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert not done.stderr.count("Traceback"), done.stderr
    return done.returncode, done.stdout


#: What a reduced script must print to show it did its job.
SCRIPT_OUTPUT = {
    "python examples/audit/run_audit.py --out /tmp/audit-examples": (
        r"signed_magnitude: [1-9]\d* violation",
        r"project_quality: passed",
    )
}


@pytest.mark.parametrize("block", [b for b in ALL if b.lang in SHELL], ids=lambda b: b.id)
def test_shell_block_runs(
    block: Block, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, untouched: None
) -> None:
    """Each command of the block runs with the exit code its line states (or is listed as not
    run, its files present); a following text block is what the last command prints."""
    monkeypatch.chdir(ROOT)
    moved: dict[str, str] = {}
    output: str | None = None
    ci_steps = re.split(r";|&&|\n", (ROOT / ".ci" / "run").read_text())
    ci = {" ".join(step.split()) for step in ci_steps}
    for command in commands(block):
        kind = classify(command)
        if kind == "not run":
            if CI in NOT_RUN[command.text]:
                assert command.text in ci, f"{command.text!r} is not a step of .ci/run"
            for arg in command.argv:
                if arg in OUTPUTS:
                    continue
                if "/" in arg or arg.endswith((".py", ".json", ".csv")):
                    assert (ROOT / arg).exists(), f"{command.text!r}: {arg} does not exist"
            output = None
            continue
        argv = command.argv
        if kind == "reduced":
            argv = _with(argv, REDUCED[command.text][0])
        for word in argv:
            if word in COMMAND_EXTRAS:
                pytest.importorskip(COMMAND_EXTRAS[word])
        argv = _relocate(argv, tmp_path, moved)
        code, output = _run(argv)
        assert code == command.exit, (
            f"{command.text!r} exited {code}, not {command.exit}:\n{output}"
        )
        for pattern in SCRIPT_OUTPUT.get(command.text, ()):
            assert re.search(pattern, output), f"{command.text!r} printed\n{output}"
    if block.output is not None:
        assert output is not None, f"{block.output.id}: its command does not run here"
        for documented, actual in moved.items():
            output = output.replace(actual, documented)
        assert output.strip().splitlines() == block.output.code.strip().splitlines()


# --- the bundled claims file -----------------------------------------------------------------


def test_bundled_claims_file_is_small_and_what_its_script_writes(tmp_path: Path) -> None:
    """``examples/audit/claims.csv`` stays a small input (< 20 KB), and ``make_claims.py``
    writes the same grasps and claims again (to round-off: the claims come from Qhull)."""
    from graspq_verify.audit import read_claims

    bundled = ROOT / "examples" / "audit" / "claims.csv"
    assert bundled.stat().st_size < 20_000
    done = subprocess.run(
        [sys.executable, "examples/audit/make_claims.py", "--out", str(tmp_path / "c.csv")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    a, b = read_claims(bundled), read_claims(tmp_path / "c.csv")
    assert a.ids == b.ids and len(a) == 30
    assert np.array_equal(a.batch.contacts, b.batch.contacts)
    assert np.array_equal(a.batch.normals, b.batch.normals)
    assert a.claimed_q is not None and b.claimed_q is not None
    assert np.allclose(a.claimed_q, b.claimed_q, rtol=1e-9, atol=1e-12)
