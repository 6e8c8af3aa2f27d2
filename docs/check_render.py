"""Open the built documentation in headless Chromium and check that its pages render.

Run after the build (``sphinx-build -W -b html docs docs/_build/html``)::

    python docs/check_render.py [--html docs/_build/html] [--out docs/_build/screenshots]

Four pages are checked: the landing page, one API page, one gallery page (the first
``plot_*.html``, or the one given with ``--gallery``) and the Theory page (``docs/theory.md``,
the page with the most maths).  For each, Chromium takes a screenshot (``<out>/<name>.png``,
the Theory page's ``<out>/theory/theory.png``, to look at) and dumps the page's DOM after its
scripts ran, and the page passes when

* the screenshot is not blank: more than a few distinct colours, and dark text pixels on at
  least 0.2% of it;
* every maths element Sphinx wrote (``class="math"``) was typeset by MathJax (an
  ``mjx-container`` each) and no raw TeX delimiter is left in the text;
* every image the page shows exists, is a PNG or SVG that opens, and is not blank;
* the page has its content: the landing page its guide links, the API page a numpydoc
  *Parameters* section, the gallery page at least one figure, the Theory page at least
  ``THEORY_MIN_MATHS`` maths elements, no ``$`` that MyST left unparsed and no formula written
  as inline code (a literal holding ``<=``, ``>=`` or ``sqrt(``).

Prints one line a page and exits 0 when all pass, 1 when one fails, 2 when Chromium or the
build is missing.  ``tests/test_check_render.py`` runs it where ``/usr/bin/chromium`` and a
build exist and skips otherwise.
"""

from __future__ import annotations

import argparse
import html
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]
#: Milliseconds of page time Chromium grants the scripts (MathJax typesets in well under 1 s).
BUDGET_MS = 15_000
#: The window each page is shot in: the gallery page tall enough to show its first figure.
WINDOWS = {
    "landing": (1280, 1600),
    "api": (1280, 1600),
    "gallery": (1280, 3600),
    "theory": (1280, 3000),
}
#: The API page: a function whose page has Parameters, Returns and Examples sections.
API_PAGE = "api/generated/graspq_verify.certify.html"
#: The Theory page (``docs/theory.md``) and the fewest maths elements it may have: its formulas
#: are MyST ``$...$`` / ``$$...$$`` maths (about 970 elements); a page back to formulas as inline
#: code would have a handful.
THEORY_PAGE = "theory.html"
THEORY_MIN_MATHS = 500


@dataclass
class Page:
    name: str
    path: Path
    #: Where under ``--out`` the screenshot goes: the Theory page's in ``theory/``, so that the
    #: top level holds the three pages ``tests/test_check_render.py`` expects.
    subdir: str = ""
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def chromium(binary: str, args: list[str], profile: Path, timeout: float = 120.0) -> str:
    """Run headless Chromium with a fresh profile directory; its standard output."""
    done = subprocess.run(
        [binary, *FLAGS, f"--user-data-dir={profile}", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if done.returncode != 0:
        raise RuntimeError(f"chromium exited {done.returncode}: {done.stderr.strip()[-500:]}")
    return done.stdout


def blank(png: Path) -> str | None:
    """Why the image at ``png`` looks blank, or None when it has content."""
    from PIL import Image  # matplotlib's dependency: installed with the package

    with Image.open(png) as image:
        grey = image.convert("L")
        colours = image.convert("RGB").getcolors(maxcolors=1 << 16)
        histogram = grey.histogram()
    pixels = sum(histogram)
    dark = sum(histogram[:128]) / pixels
    if colours is not None and len(colours) <= 4:
        return f"{len(colours)} distinct colours"
    if dark < 0.002:
        return f"only {dark:.2%} dark pixels"
    return None


def image_problem(path: Path) -> str | None:
    if not path.is_file() or path.stat().st_size == 0:
        return "missing or empty"
    if path.suffix.lower() == ".svg":
        return None if b"<svg" in path.read_bytes()[:4096] else "not an SVG"
    try:
        from PIL import Image

        with Image.open(path) as image:
            image.verify()
    except Exception as exc:  # any decoding failure is the finding
        return f"does not open ({exc})"
    if path.suffix.lower() == ".png" and (why := blank(path)):
        return why
    return None


def check(page: Page, binary: str, out: Path) -> None:
    url = page.path.resolve().as_uri()
    with tempfile.TemporaryDirectory() as profile:
        dom = chromium(
            binary, [f"--virtual-time-budget={BUDGET_MS}", "--dump-dom", url], Path(profile)
        )
    with tempfile.TemporaryDirectory() as profile:
        shot = out / page.subdir / f"{page.name}.png"
        shot.parent.mkdir(parents=True, exist_ok=True)
        chromium(
            binary,
            [
                f"--virtual-time-budget={BUDGET_MS}",
                "--window-size={},{}".format(*WINDOWS[page.name]),
                f"--screenshot={shot}",
                url,
            ],
            Path(profile),
        )
    if not shot.is_file():
        page.problems.append("no screenshot written")
    elif why := blank(shot):
        page.problems.append(f"screenshot looks blank: {why}")
    page.notes.append(f"screenshot {shot}")

    source = page.path.read_text(encoding="utf-8")
    maths = len(re.findall(r'class="math[ "]', source))
    typeset = dom.count("<mjx-container")
    if maths:
        page.notes.append(f"{typeset} of {maths} maths elements typeset")
        if typeset < maths:
            page.problems.append(f"MathJax typeset {typeset} of {maths} maths elements")
    text = html.unescape(re.sub(r"<(script|style)\b.*?</\1>|<[^>]+>", " ", dom, flags=re.S))
    if re.search(r"\\\(|\\\)|\$\$", text):
        page.problems.append("raw TeX delimiters left in the text")

    images = re.findall(r'<img\b[^>]*\bsrc="([^"]+)"', source)
    shown = [src for src in images if not src.startswith(("http:", "https:", "data:"))]
    for src in shown:
        why = image_problem((page.path.parent / html.unescape(src)).resolve())
        if why:
            page.problems.append(f"image {src}: {why}")
    page.notes.append(f"{len(shown)} images")

    if page.name == "landing" and "guide/getting-started.html" not in source:
        page.problems.append("no link to the getting-started guide")
    if page.name == "api" and ">Parameters<" not in source:
        page.problems.append("no numpydoc Parameters section")
    if page.name == "gallery" and not any("sphx_glr_" in src for src in shown):
        page.problems.append("no gallery figure")
    if page.name == "theory":
        if maths < THEORY_MIN_MATHS:
            page.problems.append(f"only {maths} maths elements (at least {THEORY_MIN_MATHS})")
        if "$" in text:
            page.problems.append("a '$' left in the text: maths MyST did not parse")
        literals = re.findall(r'<code class="docutils literal[^"]*">(.*?)</code>', source, re.S)
        formulas = [
            lit
            for lit in (html.unescape(re.sub(r"<[^>]+>", "", s)) for s in literals)
            if re.search(r"<=|>=|sqrt\(", lit)
        ]
        if formulas:
            page.problems.append(f"formulas as inline code: {formulas[:3]}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--html", type=Path, default=HERE / "_build" / "html")
    parser.add_argument("--out", type=Path, default=HERE / "_build" / "screenshots")
    parser.add_argument("--gallery", help="the gallery page, e.g. plot_ycb_antipodal.html")
    parser.add_argument("--chromium", default=CHROMIUM)
    args = parser.parse_args(argv)
    binary = shutil.which(args.chromium)
    if binary is None:
        print(f"check_render: no Chromium at {args.chromium}", file=sys.stderr)
        return 2
    root: Path = args.html
    gallery = root / "auto_examples"
    found = sorted(gallery.glob("plot_*.html"))
    pages = [
        Page("landing", root / "index.html"),
        Page("api", root / API_PAGE),
        Page("gallery", gallery / args.gallery if args.gallery else found[0] if found else gallery),
        Page("theory", root / THEORY_PAGE, subdir="theory"),
    ]
    missing = [str(p.path) for p in pages if not p.path.is_file()]
    if missing:
        print(f"check_render: not built: {', '.join(missing)}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    failed = 0
    for page in pages:
        check(page, binary, args.out)
        status = "ok" if not page.problems else "FAILED"
        print(f"[{status}] {page.name}: {page.path.relative_to(root)}; {'; '.join(page.notes)}")
        for problem in page.problems:
            print(f"    {problem}")
        failed += bool(page.problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
