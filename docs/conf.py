"""Sphinx configuration of the graspq-verify documentation.

Build (warnings are errors, as in ``.ci/run``)::

    pip install -e ".[docs]" && sphinx-build -W -b html docs docs/_build/html

Generated, never committed (``.gitignore``): ``docs/_build`` (the site), ``docs/auto_examples``
(the gallery, executed from ``docs/gallery``) and ``docs/api/generated`` (autosummary's stubs,
one page per public name).
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the checkout's package, also when it is not installed

import sphinxarg.ext  # noqa: E402
from docutils import nodes  # noqa: E402

import graspq_verify  # noqa: E402

project = "graspq-verify"
author = "graspq-verify contributors"
copyright = "graspq-verify contributors, MIT licence"
version = release = graspq_verify.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "sphinxarg.ext",
    "sphinx-mathjax-offline",  # MathJax copied into the site: the maths renders offline too
]

root_doc = "index"
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
templates_path = ["_templates"]
exclude_patterns = [
    "_build",
    "gallery/README.rst",  # sphinx-gallery renders it as auto_examples/index
    "gallery/*.py",
    "**/GALLERY_HEADER.rst",
    "auto_examples/*.ipynb",
    "auto_examples/*.py",
    "auto_examples/*.zip",
    "auto_examples/*.codeobj.json",
    "auto_examples/*.md5",
    "sg_execution_times.rst",
]

# --- Markdown pages (the user guide, docs/theory.md) -----------------------------------------
myst_enable_extensions = ["dollarmath", "deflist"]
myst_heading_anchors = 3
# The guide's Markdown links point at the source files (docs/guide/*.md, ../README.md), so that
# they work on a repository host as well; MyST resolves the .md ones to the built pages.

# --- API reference ---------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True  # the public names are re-exported by the packages
autosummary_ignore_module_all = False  # a module's page lists exactly its __all__
autodoc_default_options = {"members": False}
autodoc_typehints = "none"  # numpydoc's Parameters section states the types and shapes
autodoc_member_order = "bysource"
numpydoc_show_class_members = False  # the class template lists the methods itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# A name re-exported by two public packages gets one page each; the second is not indexed
# (one object, one target for cross-references).
# The subpackages graspq_verify re-exports (socp, audit) have pages of their own.
autosummary_context = {
    "not_indexed": ["graspq_verify.audit.MissingExtraError"],
    "skip_members": ["socp", "audit", "__version__"],
}


def _no_type_docstring(
    app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    """A constant without a doc comment shows its value only, not its type's docstring
    (``tuple``'s "Built-in immutable sequence" on ``METRICS``)."""
    doc = getattr(type(obj), "__doc__", None)
    if what in ("data", "attribute") and doc and "\n".join(lines).strip() == doc.strip():
        lines.clear()


def setup(app: Any) -> None:
    app.connect("autodoc-process-docstring", _no_type_docstring, priority=100)


# --- gallery ---------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "gallery",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",  # every plot_*.py executes at build time
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "default_thumb_file": None,
    "show_memory": False,
    "min_reported_time": 1,
}
os.environ.setdefault("MPLBACKEND", "Agg")

# --- CLI reference (sphinx-argparse) --------------------------------------------------------
# argparse help is plain text (the same strings ``--help`` prints), but sphinx-argparse parses it
# as reStructuredText, where ``|q|`` is a substitution and ``*`` starts emphasis.  Render each
# paragraph of help as the text it is.


def _plain(text: str) -> list[nodes.paragraph]:
    out = []
    for p in text.split("\n\n"):
        default = re.fullmatch(r"Default: ``(.*)``", p.strip(), flags=re.S)
        if default:  # sphinx-argparse's own line: the default value as code
            out.append(nodes.paragraph("", "Default: ", nodes.literal(p, default.group(1))))
        elif p.strip():
            out.append(nodes.paragraph(p, p))
    return out


def _render_list(items: list[Any], markdown_help: bool, settings: Any = None) -> list[Any]:
    out: list[Any] = []
    for item in items:
        out += _plain(item) if isinstance(item, str) else [item]
    return out


sphinxarg.ext.render_list = _render_list
sphinxarg.ext.ArgParseDirective._nested_parse_paragraph = lambda self, text: nodes.container(
    "", *_plain(text)
)

# --- HTML ------------------------------------------------------------------------------------
smartquotes_action = "qe"  # quotes and ellipses; "--option" keeps its two hyphens
html_theme = "furo"
html_title = f"graspq-verify {release}"
html_static_path: list[str] = []
html_show_sourcelink = True
