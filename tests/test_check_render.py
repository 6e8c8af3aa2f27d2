"""The built documentation renders in a real browser: ``docs/check_render.py`` on the landing
page, one API page and one gallery page (screenshots non-blank, maths typeset by MathJax,
images present).  It needs headless Chromium and a build (``sphinx-build -W -b html docs
docs/_build/html``); without either it skips, saying which (CI builds the docs after the tests,
and has no Chromium)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
BUILT = ROOT / "docs" / "_build" / "html"


def test_built_pages_render_in_chromium(tmp_path: Path) -> None:
    if not CHROMIUM.exists():
        pytest.skip(f"no {CHROMIUM}: the render check needs headless Chromium")
    if not (BUILT / "index.html").is_file() or not (BUILT / "auto_examples").is_dir():
        pytest.skip(f"the docs are not built in {BUILT.relative_to(ROOT)}: run sphinx-build first")
    done = subprocess.run(
        [sys.executable, str(ROOT / "docs" / "check_render.py"), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "api.png",
        "gallery.png",
        "landing.png",
    ]
