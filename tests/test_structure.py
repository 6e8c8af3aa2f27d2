"""The package's structure: its import graph, read from the source, has no cycle.

Every ``import`` counts, at module level or inside a function (a lazy import is still a
dependency: it only hides the cycle until the call), so the layers run one way down.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "graspq_verify"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """``module -> the package modules it imports`` (relative and absolute imports resolved;
    ``from . import x`` names the submodule ``x`` when there is one)."""
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    stem = ".".join(base + ([node.module] if node.module else []))
                else:
                    stem = node.module or ""
                targets = [stem] + [f"{stem}.{alias.name}" for alias in node.names]
            for target in targets:
                if target in modules and target != name:
                    graph[name].add(target)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_import_graph_has_no_cycle() -> None:
    """No set of modules imports one another in a circle; a package's ``__init__`` may gather
    its submodules (the edges into a package from its own submodules are the only ones left
    out: ``from . import x`` inside the package names ``x``, not the package)."""
    graph = import_graph()
    for name in graph:  # a submodule importing a sibling goes through the package name
        graph[name] = {t for t in graph[name] if not name.startswith(t + ".")}
    assert len(graph) > 40
    assert not cycles(graph), cycles(graph)


def test_the_cycle_finder_finds_a_planted_cycle() -> None:
    """The test above can fail: a graph with a cycle through three modules is reported."""
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]
    real = import_graph()
    real["graspq_verify.grasp"].add("graspq_verify.pipeline")  # grasp <- ... <- pipeline
    assert any("graspq_verify.pipeline" in c for c in cycles(real))


def test_every_qhull_call_goes_through_the_one_wrapper() -> None:
    """``scipy.spatial`` (Qhull) is imported by ``qhull.py`` only: one retry policy, one place
    that knows Qhull's options."""
    found = []
    for path in PACKAGE.rglob("*.py"):
        if path.name == "qhull.py" and path.parent == PACKAGE:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            found += [f"{path.name}: {n}" for n in names if n.startswith("scipy.spatial")]
    assert not found, found


# --- the contact model has one home ---------------------------------------------------------------

#: The computational modules that must not ask which model is in use: they call the model's
#: operations (``graspq_verify.model``: ``MetricRule``, ``Frames``, the cones' forces, the
#: evidence atoms) and its predicates (``is_paper``, ``wide_faces``, ``flat_by_count``), which
#: say what a body is like, not which model made it.
COMPUTATIONAL = (
    "socp/programs.py",
    "socp/program.py",
    "socp/fast.py",
    "socp/cvxpy_model.py",
    "socp/setup.py",
    "bracket.py",
    "certify/certificate.py",
    "certify/evidence.py",
    "certify/checks.py",
    "certify/issue.py",
    "minimum_friction.py",
    "wrench.py",
    "rejection.py",
    "upper_bound.py",
    "pinch.py",
    "classical.py",
    "threads.py",
    "pipeline.py",
)
#: Names whose presence in a test reads the metric or the contact kind: the metric's name, the
#: default-model shortcut, the soft fingers' flags and moment rows.
MODEL_NAMES = {"metric", "is_default", "has_torsion", "twist", "soft"}
#: The soft fingers' per-contact torsion: comparing it with 0 asks whether a contact is soft.
KIND_NUMBERS = {"torsion", "gamma", "contact_torsion"}
#: ``(file, line text)`` of the conditionals allowed, each with its reason (none today).
ALLOWED: dict[tuple[str, str], str] = {}


def _names(node: ast.AST) -> set[str]:
    found = set()
    for sub in ast.walk(node):
        if isinstance(sub, ast.Name):
            found.add(sub.id)
        elif isinstance(sub, ast.Attribute):
            found.add(sub.attr)
    return found


def _asks_the_model(test: ast.AST) -> str | None:
    """What in a condition reads the metric or the contact kind, or None."""
    hit = _names(test) & MODEL_NAMES
    if hit:
        return sorted(hit)[0]
    for sub in ast.walk(test):
        if isinstance(sub, ast.Constant) and sub.value in ("L1", "Linf"):
            return repr(sub.value)
        if isinstance(sub, ast.Compare):
            operands = [sub.left, *sub.comparators]
            zero = any(isinstance(o, ast.Constant) and o.value == 0 for o in operands)
            if zero and _names(sub) & KIND_NUMBERS:
                return "torsion compared with 0"
            none = any(isinstance(o, ast.Constant) and o.value is None for o in operands)
            if none and _names(sub) & {"y3", "twist"}:
                return "soft-finger coordinates tested for None"
    return None


def model_conditionals(path: Path) -> list[tuple[int, str, str]]:
    """``(line, source line, what)`` of every ``if``/``elif``/``while``/conditional expression/
    ``assert``, comprehension filter and ``np.where`` whose condition asks the model."""
    source = path.read_text()
    lines = source.splitlines()
    out = []
    for node in ast.walk(ast.parse(source)):
        tests: list[ast.AST] = []
        if isinstance(node, (ast.If, ast.While, ast.IfExp, ast.Assert)):
            tests = [node.test]
        elif isinstance(node, ast.comprehension):
            tests = list(node.ifs)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "where"
            and node.args
        ):
            tests = [node.args[0]]
        for test in tests:
            what = _asks_the_model(test)
            if what is not None:
                line = getattr(test, "lineno", 0)
                out.append((line, lines[line - 1].strip(), what))
    return out


def test_no_computational_module_asks_which_model_is_in_use() -> None:
    found = [
        f"{name}:{line}: {text}  ({what})"
        for name in COMPUTATIONAL
        for line, text, what in model_conditionals(PACKAGE / name)
        if (name, text) not in ALLOWED
    ]
    assert not found, "model conditionals outside graspq_verify/model:\n" + "\n".join(found)


def test_the_model_conditional_detector_finds_the_kinds_it_names() -> None:
    # the detector itself: each kind of condition it must catch, and what it must let through
    sample = PACKAGE.parent / "tests" / "_model_conditionals_sample.py"
    sample.write_text(
        "def f(model, g, frames, y3, gamma, tau, rule):\n"
        "    if model.metric == 'L1':\n        pass\n"
        "    a = 1 if g.has_torsion else 2\n"
        "    b = np.where(gamma > 0, 1, 2)\n"
        "    c = [i for i in range(3) if frames.twist is None]\n"
        "    while y3 is not None:\n        break\n"
        "    if tau is None or rule.grouped:\n        pass\n"
    )
    try:
        found = [what for _, _, what in model_conditionals(sample)]
    finally:
        sample.unlink()
    assert found.count("metric") == 1
    assert "has_torsion" in found and "torsion compared with 0" in found and "twist" in found
    assert "soft-finger coordinates tested for None" in found
    assert len(found) == 5  # the optional tau and the rule's capability are not the model's name


def test_the_layers_below_the_model_do_not_import_it() -> None:
    # wrench.py holds the closed forms the model is built on (Lemma 3.5, the grasp matrix)
    graph = import_graph()
    for low in ("graspq_verify.wrench", "graspq_verify.cones", "graspq_verify.grasp"):
        assert not any(t.startswith("graspq_verify.model") for t in graph[low]), low


# --- the old module names: one release of deprecation --------------------------------------------

#: old module -> (new module, a name it must still give)
RENAMED = {
    "friction": ("minimum_friction", "min_friction"),
    "hull": ("classical", "quality_lower"),
    "subgradient": ("rejection", "reject_unstable"),
}


def test_the_old_module_names_warn_and_give_the_same_objects() -> None:
    import importlib
    import sys
    import warnings

    for old, (new, name) in RENAMED.items():
        sys.modules.pop(f"graspq_verify.{old}", None)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            module = importlib.import_module(f"graspq_verify.{old}")
        assert any(issubclass(w.category, DeprecationWarning) for w in caught), old
        assert any(f"graspq_verify.{new}" in str(w.message) for w in caught), old
        assert getattr(module, name) is getattr(
            importlib.import_module(f"graspq_verify.{new}"), name
        )
    hull = importlib.import_module("graspq_verify.hull")
    assert hull.thread_map is importlib.import_module("graspq_verify.threads").thread_map
    sub = importlib.import_module("graspq_verify.subgradient")
    assert sub.upper_bound is importlib.import_module("graspq_verify.upper_bound").upper_bound
    assert sub.pinch_support is importlib.import_module("graspq_verify.pinch").pinch_support


def test_no_module_of_the_package_imports_an_old_name() -> None:
    graph = import_graph()
    old = {f"graspq_verify.{name}" for name in RENAMED}
    users = {module: sorted(targets & old) for module, targets in graph.items() if targets & old}
    assert not {m: t for m, t in users.items() if m not in old}, users
