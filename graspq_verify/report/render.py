"""The report as a list of blocks, written out twice: Markdown (``report.md``) and HTML
(``index.html``).

Blocks are ``("h1" | "h2" | "h3", text)``, ``("p", text)``, ``("table", columns, rows)`` and
``("img", file, caption)``; both writers read the same blocks, so the two documents agree.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

#: One block: ``(kind, ...)`` with the fields of its kind (see the module doc).
Block = tuple[Any, ...]

STYLE = (
    "body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}"
    "table{border-collapse:collapse;margin:0.5em 0}"
    "td,th{border:1px solid #bbb;padding:2px 6px;font-size:90%}"
    "th{background:#eee}.pass{color:#060}.fail{color:#b00;font-weight:bold}img{max-width:100%}"
    "figure{margin:1em 0}figcaption{font-size:90%;color:#444}"
)


def cell(value: Any) -> str:
    """A table cell: floats to 4 significant digits (exponent form when small), None as a dash."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "pass" if value else "FAIL"
    if isinstance(value, float):
        if value != value:
            return "nan"
        return f"{value:.4g}"
    return str(value)


def markdown(blocks: Sequence[Block]) -> str:
    lines: list[str] = []
    for block in blocks:
        kind = block[0]
        if kind in ("h1", "h2", "h3"):
            lines += ["#" * int(kind[1]) + " " + block[1], ""]
        elif kind == "p":
            lines += [block[1], ""]
        elif kind == "table":
            columns, rows = block[1], block[2]
            lines.append("| " + " | ".join(columns) + " |")
            lines.append("|" + "---|" * len(columns))
            lines += [
                "| " + " | ".join(cell(r.get(c)).replace("|", "\\|") for c in columns) + " |"
                for r in rows
            ]
            lines.append("")
        elif kind == "img":
            lines += [f"![{block[2]}]({block[1]})", "", f"*{block[2]}*", ""]
    return "\n".join(lines)


def _html_cell(value: Any) -> str:
    text = html.escape(cell(value))
    if isinstance(value, bool):
        return f'<td class="{"pass" if value else "fail"}">{text}</td>'
    return f"<td>{text}</td>"


def to_html(blocks: Sequence[Block], title: str) -> str:
    body: list[str] = []
    for block in blocks:
        kind = block[0]
        if kind in ("h1", "h2", "h3"):
            body.append(f"<{kind}>{html.escape(block[1])}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{html.escape(block[1])}</p>")
        elif kind == "table":
            columns, rows = block[1], block[2]
            head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
            lines = [
                "<tr>" + "".join(_html_cell(r.get(c)) for c in columns) + "</tr>" for r in rows
            ]
            body.append(f"<table><tr>{head}</tr>{''.join(lines)}</table>")
        elif kind == "img":
            body.append(
                f'<figure><img src="{html.escape(block[1])}" alt="{html.escape(block[2])}">'
                f"<figcaption>{html.escape(block[2])}</figcaption></figure>"
            )
    return (
        f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        f"<style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )
