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
