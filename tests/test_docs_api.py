"""The API reference lists every public name (the docs build, ``docs/api/``, has one page each).

The modules with an ``__all__`` (``graspq_verify``, ``socp``, ``objects``, ``audit``,
``report``) are listed from it by autosummary's module template, so they cannot fall behind.
Three pages list their names by hand, and are checked here against the code: the robustness
package (whose name the top-level function ``robustness`` shadows, so it cannot be a module
entry) with its names not re-exported at the top level, and ``distributed`` and ``dataset``
(no ``__all__``) with every public function and class they define.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

import pytest

import graspq_verify

API = Path(__file__).resolve().parents[1] / "docs" / "api"


def listed(page: str, module: str) -> set[str]:
    """The names of the autosummary blocks under ``.. currentmodule:: module`` in ``page``."""
    text = (API / page).read_text()
    names: set[str] = set()
    for section in re.split(r"^\.\. currentmodule:: ", text, flags=re.M)[1:]:
        if section.split()[0] != module:
            continue
        for block in re.findall(r"^\.\. autosummary::\n((?:[ \t]+.*\n|\n)+)", section, re.M):
            names |= {line.strip() for line in block.splitlines() if line.strip()}
    return {n for n in names if not n.startswith(":")}


def test_module_pages_come_from_all() -> None:
    text = (API / "index.rst").read_text()
    for module in ("graspq_verify", "socp", "objects", "audit", "report"):
        name = module if module == "graspq_verify" else f"graspq_verify.{module}"
        assert re.search(rf"^   {re.escape(name)}$", text, re.M), name
        assert importlib.import_module(name).__all__


def test_robustness_page_lists_the_names_not_at_the_top_level() -> None:
    package = sys.modules["graspq_verify.robustness"]
    others = {n for n in package.__all__ if n not in graspq_verify.__all__}
    assert listed("robustness.rst", "graspq_verify.robustness") == others


@pytest.mark.parametrize("module", ["graspq_verify.distributed", "graspq_verify.dataset"])
def test_distributed_page_lists_every_public_definition(module: str) -> None:
    pytest.importorskip("pyarrow")
    mod = importlib.import_module(module)
    defined = {
        name
        for name, value in vars(mod).items()
        if not name.startswith("_")
        and (inspect.isfunction(value) or inspect.isclass(value))
        and value.__module__ == module
        and name not in graspq_verify.__all__  # e.g. ChunkSummary: on the top-level page
    }
    shown = listed("distributed.rst", module) - set(graspq_verify.__all__)
    assert shown == defined
