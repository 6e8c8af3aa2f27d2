"""The paper's published figures beside ours, with a plain verdict and, where they differ, why.

``PAPER`` quotes the paper (numbers and where they are printed); everything on our side is
computed from the measurements.  A fraction "agrees" when it lies within three standard errors
of the published value (the spread of the difference if both samples had the paper's rate);
speed-ups depend on the machine and are reported as higher / lower, not as pass or fail.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..bounds import error_bound
from ..tolerances import tol
from .claims import exact_arrays, naive_values, nearest_edges, sci

#: Published figures: value, where printed, and the sample size behind it (None: not a sample).
PAPER: dict[str, dict[str, Any]] = {
    "stable_mu1": {
        "value": 0.178,
        "where": "Sec. IV (Figs. 8-10 text): 17.8% stable under Q_20^-, mu = 1",
        "n": 100000,
    },
    "stable_mu02": {
        "value": 0.0009,
        "where": "Sec. IV: 0.09% stable under Q_20^-, mu = 0.2",
        "n": 100000,
    },
    "err_2_20": {"value": 0.037, "where": "Sec. III, Fig. 2(b): Err(2, 20) = 0.037", "n": None},
    "err_2_40": {"value": 0.0092, "where": "Sec. IV: Err(2, 40) = 0.0092", "n": None},
    "rejected": {"value": 0.97, "where": "Fig. 7: 97% of U' rejected by Algorithm 1", "n": 10000},
    "speedup_q8_uprime": {
        "value": 140.0,
        "where": "Fig. 7: Algorithm 1 about 140x faster than Q_8 on U'",
        "n": None,
    },
    "speedup_mu1": {
        "value": 5.0,
        "where": "Figs. 8-9: pipeline about 5x faster than Q_l for l >= 8, mu = 1",
        "n": None,
    },
    "speedup_mu02_q3": {"value": 15.0, "where": "Fig. 10: 15x vs Q_3, mu = 0.2", "n": None},
    "speedup_mu02_q8": {"value": 241.0, "where": "Fig. 10: 241x vs Q_8, mu = 0.2", "n": None},
    "speedup_mu02_q20": {"value": 600.0, "where": "Fig. 10: 600x vs Q_20, mu = 0.2", "n": None},
    "q8_seconds_uprime": {
        "value": 12.0,
        "where": "Fig. 7 caption: naive Q_8 on 10 000 unstable grasps about 12 s",
        "n": None,
    },
    "pipeline_mu02_seconds": {
        "value": {3: 0.037, 8: 0.056, 20: 0.397},
        "where": "Sec. IV: pipeline Q_3, Q_8, Q_20 in 0.037, 0.056, 0.397 s per 10 000 grasps, "
        "mu = 0.2",
        "n": None,
    },
}

SIGMAS = 3.0


def _se(p: float, n: int) -> float:
    return float(np.sqrt(max(p * (1 - p), 0.0) / max(n, 1)))


def _null_sigma(paper: Mapping[str, Any], n: int) -> float:
    """Standard error of our fraction minus the paper's if both sampled the paper's rate.

    (The null hypothesis of the comparison.)
    """
    p = paper["value"]
    return float(np.hypot(_se(p, n), _se(p, paper["n"]) if paper["n"] else 0.0))


def fraction_row(key: str, label: str, hits: int, n: int) -> dict[str, Any]:
    """Our fraction ``hits / n`` against the paper's, with both sampling errors and the verdict."""
    paper = PAPER[key]
    ours = hits / n if n else float("nan")
    se = _se(ours, n)
    sigma = _null_sigma(paper, n)
    z = abs(ours - paper["value"]) / sigma if sigma > 0 else float("inf")
    verdict = "agrees" if z <= SIGMAS else f"differs ({z:.1f} standard errors)"
    return {
        "quantity": label,
        "paper": paper["value"],
        "where": paper["where"],
        "ours": ours,
        "se": se,
        "n": n,
        "z": z,
        "verdict": verdict,
        "kind": "fraction",
    }


def value_row(key: str, label: str, ours: float) -> dict[str, Any]:
    """A closed-form figure (no sampling): agrees when it rounds to the paper's printed digits."""
    paper = PAPER[key]
    digits = len(f"{paper['value']:.10g}".split(".")[-1])
    verdict = "agrees" if round(ours, digits) == paper["value"] else "differs"
    return {
        "quantity": label,
        "paper": paper["value"],
        "where": paper["where"],
        "ours": ours,
        "se": 0.0,
        "n": None,
        "z": None,
        "verdict": verdict,
        "kind": "value",
    }


def speed_row(key: str, label: str, ours: float) -> dict[str, Any]:
    paper = PAPER[key]
    verdict = "higher on this machine" if ours >= paper["value"] else "lower on this machine"
    return {
        "quantity": label,
        "paper": paper["value"],
        "where": paper["where"],
        "ours": ours,
        "se": None,
        "n": None,
        "z": None,
        "verdict": verdict,
        "kind": "speed-up",
    }


def speedups(timing: Mapping[str, Any]) -> dict[int, float]:
    """Naive seconds over pipeline seconds per ``l``."""
    return {
        int(l): r["naive_s"] / r["pipeline_s"]
        for l, r in timing["per_edges"].items()
        if r["pipeline_s"] > 0
    }


def comparisons(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Every published figure we re-measured, in the paper's order."""
    s1, s02 = data["survey"]["1"], data["survey"]["0.2"]
    rows = [
        fraction_row("stable_mu1", "stable under Q_20^-, mu = 1", s1["stable"], s1["n"]),
        fraction_row("stable_mu02", "stable under Q_20^-, mu = 0.2", s02["stable"], s02["n"]),
        value_row("err_2_20", "Err(2, 20), mu = 1 (Lemma 3.2)", float(error_bound(2.0, 20, 1.0))),
        value_row("err_2_40", "Err(2, 40), mu = 1", float(error_bound(2.0, 40, 1.0))),
    ]
    rej = data["rejection"]
    paper_rows = {r["N"]: r for r in rej["curves"]["paper"]}
    n_paper = nearest_edges(paper_rows, 400)
    row = paper_rows[n_paper]
    rows.append(
        fraction_row(
            "rejected", f"U' rejected by Algorithm 1 (N = {n_paper})", row["rejected"], rej["n"]
        )
    )
    best = rej["curves"]["minnorm"][-1]
    rows.append(
        {
            **fraction_row(
                "rejected",
                f"U' rejected by the min-norm method (N = {best['N']})",
                best["rejected"],
                rej["n"],
            ),
            "verdict": "(our method; the paper's is the row above)",
        }
    )
    naive = rej["naive_q8"]
    per_grasp = naive["seconds"] / max(naive["grasps"], 1)
    rows.append(
        speed_row(
            "speedup_q8_uprime",
            f"Algorithm 1 (N = {n_paper}) vs naive Q_8 on U'",
            per_grasp * rej["n"] / row["seconds"],
        )
    )
    rows.append(
        {
            **speed_row(
                "speedup_q8_uprime",
                f"min-norm (N = {best['N']}) vs naive Q_8 on U'",
                per_grasp * rej["n"] / best["seconds"],
            ),
            "verdict": "(our method)",
        }
    )
    up1, up02 = speedups(data["timing"]), speedups(data["timing_low_mu"])
    big = [l for l in up1 if l >= 8]
    if big:
        rows.append(
            speed_row(
                "speedup_mu1",
                f"pipeline vs naive, mu = 1, mean over l in {big}",
                float(np.mean([up1[l] for l in big])),
            )
        )
    for key, l in (("speedup_mu02_q3", 3), ("speedup_mu02_q8", 8), ("speedup_mu02_q20", 20)):
        if l in up02:
            rows.append(speed_row(key, f"pipeline vs naive Q_{l}, mu = 0.2", up02[l]))
    return rows


def stable_breakdown(data: Mapping[str, Any]) -> dict[str, Any]:
    """What our ``mu = 1`` stable fraction is made of, and what other readings of the sampling give.

    Counts on the survey: ``Q_20^- > 0``; raw-Qhull positives that the round-off rule sets to 0;
    exact pinches (``q = 0``).  On the exact subset: certified ``q > 1e-6`` and ``|q| <= 1e-6``.
    Variants: the fraction under other samplings of "uniform grasps with ||c_i|| <= 2".
    """
    s1 = data["survey"]["1"]
    n = s1["n"]
    ex = exact_arrays(data["exact"])
    m = len(ex["lower"])
    q = naive_values(data["timing"], m)
    l20 = nearest_edges(q, 20)
    certified = ex["lower"] > tol.bracket
    rows = [
        {"part": "Q_20^- > 0 (ours, as reported)", "count": s1["stable"], "n": n},
        {
            "part": "raw Qhull value > 0 where Q_20^- = 0 (round-off, |lambda| <= 1e-12 scale)",
            "count": s1["raw_positive"],
            "n": n,
        },
        {
            "part": "exact pinches q = 0 (closed form), all reported Q_20^- = 0",
            "count": s1["pinch"],
            "n": n,
        },
        {"part": f"Q_{l20}^- > 0 (exact subset)", "count": int((q[l20] > 0).sum()), "n": m},
        {
            "part": f"certified q > {sci(tol.bracket)} (exact subset)",
            "count": int(certified.sum()),
            "n": m,
        },
        {
            "part": f"certified q > {sci(tol.bracket)} but Q_{l20}^- = 0 (exact subset)",
            "count": int((certified & (q[l20] == 0)).sum()),
            "n": m,
        },
        {
            "part": f"certified |q| <= {sci(tol.bracket)}, marginal (exact subset)",
            "count": int(((ex["lower"] >= -tol.bracket) & (ex["upper"] <= tol.bracket)).sum()),
            "n": m,
        },
    ]
    for r in rows:
        r["fraction"] = r["count"] / r["n"] if r["n"] else float("nan")
        r["se"] = _se(r["fraction"], r["n"])
    variants = [
        {
            "sampling": name,
            "stable": v["stable"],
            "n": v["n"],
            "fraction": v["stable"] / v["n"],
            "se": _se(v["stable"] / v["n"], v["n"]),
            "z_vs_paper": abs(v["stable"] / v["n"] - PAPER["stable_mu1"]["value"])
            / _null_sigma(PAPER["stable_mu1"], v["n"]),
        }
        for name, v in data["variants"].items()
    ]
    return {
        "rows": rows,
        "variants": variants,
        "raw_positive_or_pinch": s1["raw_positive_or_pinch"],
    }


def rejection_breakdown(data: Mapping[str, Any]) -> dict[str, Any]:
    """U' by its exact class, and what each method rejected of the strictly unstable part."""
    rej = data["rejection"]
    n = rej["n"]
    rows = [
        {"part": "q < -1e-6 (SOCP distance > 1e-6)", "count": rej["strict"]},
        {
            "part": "q >= -1e-6 (pinches, q > 0, barely negative)",
            "count": n - rej["strict"] - rej["unsolved"],
        },
        {"part": "distance not solved", "count": rej["unsolved"]},
    ]
    for method in ("paper", "minnorm"):
        for row in rej["curves"][method]:
            if row is rej["curves"][method][-1] or row["N"] == 400:
                rows.append(
                    {
                        "part": f"{method} N = {row['N']}: rejected of q < -1e-6",
                        "count": row["rejected_strict"],
                        "n": rej["strict"],
                    }
                )
    for r in rows:
        r.setdefault("n", n)
        r["fraction"] = r["count"] / r["n"] if r["n"] else float("nan")
        r["se"] = _se(r["fraction"], r["n"])
    return {"rows": rows, "paper": PAPER["rejected"]["value"]}
