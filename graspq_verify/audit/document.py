"""The audit report: ``index.html``, ``report.md``, ``audit.json``, a plot and the certificates.

``write_report(result, out)`` writes into the directory ``out``:

* ``report.md`` and ``index.html`` (the same blocks, ``report.render``): the model and
  convention, counts per kind, the impossible claims per rule, the worst cases and the plot;
* ``audit.json``: ``Audit.to_dict()`` (the summary, every finding and one record per grasp);
* ``claimed_vs_certified.png``: each claim against the certified ``Q`` (bracket midpoints with
  their bracket as error bars; ``Q = 0`` where a witness proves ``q < 0``; the triage lower bound
  where no certificate was needed), coloured by kind;
* ``certificates/grasp-<index>.json``: one certificate per impossible claim, as
  ``Certificate.to_json`` writes it (it holds the grasp), so that anyone can re-check it:
  ``verify_certificate(Grasp.from_dict(c.grasp), c)`` with ``c = Certificate.from_json(text)``.
  Its ``quality_lower`` is mostly ``null`` (no claim: ``audit`` certifies with
  ``classical=False``); ``certify`` on its grasp adds the classical values, with the same bracket.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from ..jsonable import jsonable  # noqa: E402
from ..report.render import Block, markdown, to_html  # noqa: E402
from .referee import KINDS, RULES, Audit  # noqa: E402

PLOT = "claimed_vs_certified.png"
COLOURS = {
    "impossible": "#c00000",
    "inconsistent": "#e08000",
    "undetermined": "#808080",
    "consistent": "#2060c0",
}
MEANING = {
    "impossible": "no sound implementation of the stated model could return it (certified)",
    "inconsistent": "differs by more than tol from the stated discretisation's Q_l^-",
    "undetermined": "the certificate's bracket did not close enough to decide",
    "consistent": "allowed by everything proven",
}


def certificate_name(index: int) -> str:
    return f"certificates/grasp-{index:05d}.json"


def estimate(result: Audit) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per grasp, the certified ``Q`` to plot against (midpoint of a finite bracket, else its
    finite end) and the bracket's ends, for the plot."""
    lo, hi = result.Q_lower, result.Q_upper
    mid = np.where(np.isfinite(hi), 0.5 * (lo + hi), lo)
    return mid, lo, np.where(np.isfinite(hi), hi, lo)


def _mathtext_number(x: float) -> str:
    """``x`` in mathtext: ``1e-06`` as ``10^{-6}``, ``2.5e-09`` as ``2.5 \\cdot 10^{-9}``."""
    text = f"{x:g}"
    if "e" not in text:
        return text
    mantissa, exponent = text.split("e")
    power = f"10^{{{int(exponent)}}}"
    return power if mantissa == "1" else rf"{mantissa} \cdot {power}"


def plot(result: Audit, path: Path, ids: list[str] | None = None) -> None:
    """Claimed against certified ``Q`` on symmetric-log axes (linear within ``tol``)."""
    mid, lo, hi = estimate(result)
    claimed = np.maximum(np.nan_to_num(result.claimed, nan=0.0), 0.0)
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    top = max(float(np.max(claimed, initial=0.0)), float(np.max(hi, initial=0.0)), 10 * result.tol)
    for kind in KINDS[::-1]:
        sel = result.kind == kind
        if not np.any(sel):
            continue
        certified = sel & (result.stage == "certificate")
        ax.errorbar(
            mid[certified],
            claimed[certified],
            xerr=[mid[certified] - lo[certified], hi[certified] - mid[certified]],
            fmt="o",
            ms=3,
            lw=0.6,
            color=COLOURS[kind],
            label=f"{kind} ({int(sel.sum())})",
        )
        rest = sel & ~certified
        ax.plot(mid[rest], claimed[rest], "^", ms=3, color=COLOURS[kind], alpha=0.5, mfc="none")
    ax.plot([0, top], [0, top], "k--", lw=0.8, label="claimed = certified")
    ax.set_xscale("symlog", linthresh=result.tol)
    ax.set_yscale("symlog", linthresh=result.tol)
    ax.set_xlabel("certified $Q$ (bracket; triangles: proven bound, no certificate needed)")
    ax.set_ylabel("claimed $Q$")
    ax.set_title(rf"{len(result)} claims, $\mathrm{{tol}} = {_mathtext_number(result.tol)}$")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def blocks(
    result: Audit, ids: list[str] | None = None, source: str = "", worst: int = 20
) -> list[Block]:
    """The report's blocks (``report.render``)."""
    summary = result.summary()
    label = (lambda i: ids[i]) if ids is not None else (lambda i: str(i))
    edges = result.edges
    stated = (
        "none stated (only impossible claims are sought)"
        if edges is None
        else ("explicit edge forces" if edges == "explicit" else f"l = {edges}, the paper's")
    )
    out: list[Block] = [
        ("h1", "graspq-verify audit" + (f": {source}" if source else "")),
        (
            "p",
            f"{len(result)} claims audited in {summary['seconds'].get('total', 0.0):.2f} s "
            f"({summary['us_per_claim']:.0f} us per claim); {len(result.certificates)} "
            f"certificates issued. Model: metric {result.metric}, torque scale "
            f"{summary['torque_scale']}; convention {result.convention.name} "
            f"({result.convention.description}); discretisation: {stated}; tol {result.tol:g}.",
        ),
        ("h2", "Claims per kind"),
        (
            "table",
            ["kind", "claims", "meaning"],
            [{"kind": k, "claims": result.counts[k], "meaning": MEANING[k]} for k in KINDS],
        ),
    ]
    rules = summary["rules"]
    if any(rules.values()):
        out += [
            ("h2", "Impossible claims by rule"),
            (
                "table",
                ["rule", "claims"],
                [{"rule": r, "claims": rules[r]} for r in RULES if rules[r]],
            ),
        ]
    top = result.worst(worst)
    if top:
        rows = []
        for i in top:
            rows.append(
                {
                    "grasp": label(i),
                    "kind": str(result.kind[i]),
                    "rule": str(result.rule[i]),
                    "claimed": float(result.claimed[i]),
                    "Q_lower": float(result.Q_lower[i]),
                    "Q_upper": float(result.Q_upper[i]),
                    "excess": float(result.excess[i]),
                    "certificate": certificate_name(i) if result.kind[i] == "impossible" else None,
                }
            )
        out += [
            ("h2", "Worst cases"),
            (
                "table",
                ["grasp", "kind", "rule", "claimed", "Q_lower", "Q_upper", "excess", "certificate"],
                rows,
            ),
            ("p", "Why: " + " ".join(f"[{label(i)}] {result.reason[i]}." for i in top[:5])),
        ]
    out += [
        ("h2", "Claimed against certified"),
        ("img", PLOT, "Each claim against the certified Q, coloured by kind."),
        ("h2", "Re-checking a finding"),
        (
            "p",
            "Every impossible claim has a certificate file that re-checks without a solver: "
            "c = Certificate.from_json(open(path).read()); verify_certificate(Grasp.from_dict("
            "c.grasp), c, tol) is True, and the claim lies beyond the certificate's Q_upper (or "
            "below Q_lower - Err(r, l)) by more than tol.",
        ),
    ]
    return out


def write_report(
    result: Audit,
    out: str | Path,
    ids: list[str] | None = None,
    source: str = "",
    worst: int = 20,
) -> dict[str, Path]:
    """Write the report into the directory ``out`` (module doc); returns the paths by name."""
    out = Path(out)
    (out / "certificates").mkdir(parents=True, exist_ok=True)
    if ids is not None and len(ids) != len(result):
        ids = None
    paths = {
        "html": out / "index.html",
        "markdown": out / "report.md",
        "json": out / "audit.json",
        "plot": out / PLOT,
    }
    plot(result, paths["plot"], ids)
    body = blocks(result, ids, source, worst)
    paths["markdown"].write_text(markdown(body))
    paths["html"].write_text(to_html(body, "graspq-verify audit"))
    data: dict[str, Any] = result.to_dict()
    data["source"] = source
    for record in data["grasps"]:
        if ids is not None:
            record["id"] = ids[record["index"]]
    for finding in data["findings"]:
        finding["certificate"] = certificate_name(finding["index"])
        if ids is not None:
            finding["id"] = ids[finding["index"]]
    paths["json"].write_text(json.dumps(jsonable(data), indent=1) + "\n")
    for finding in result.findings:
        path = out / certificate_name(finding.index)
        path.write_text(finding.certificate.to_json() + "\n")
        paths[f"certificate {finding.index}"] = path
    return paths
