"""Benchmark tables (the paper's Figs. 8-10, 5-6 and growth with size), measured in one run.

Used by ``graspq-verify bench`` and by the scripts under ``benchmarks/``.  Every speed-up is a
ratio of two times measured here on the same grasps: this machine is shared and noisy.
"""

from __future__ import annotations

import time
import tracemalloc
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .bracket import exact_bracket
from .classical import quality_lower
from .pipeline import evaluate
from .sampling import sample_grasps
from .upper_bound import upper_bound


def pipeline_table(
    n: int = 2000,
    mus: Iterable[float] = (1.0, 0.2),
    edges: Iterable[int] = range(3, 21),
    seed: int = 0,
) -> list[dict[str, Any]]:
    """Pipeline against naive ``Q_l^-`` per ``mu`` and ``l`` (same thread pool, grasps of D(2))."""
    rows = []
    for mu in mus:
        batch = sample_grasps(n, mu=mu, seed=seed)
        for l in edges:
            naive = evaluate(batch, l, method="naive")
            fast = evaluate(batch, l)
            rows.append(
                {
                    "mu": mu,
                    "edges": l,
                    "naive_s": naive.timings["total"],
                    "pipeline_s": fast.timings["total"],
                    "speedup": naive.timings["total"] / fast.timings["total"],
                    "equal": bool(np.array_equal(naive.values, fast.values)),
                    "stable_pct": 100.0 * float(np.mean(naive.values > 0)),
                    **fast.counts,
                }
            )
    return rows


def error_table(
    n: int = 200,
    seed: int = 0,
    edges: Iterable[int] = range(3, 21),
    restarts: Iterable[int] = (5, 10, 20),
) -> dict[str, Any]:
    """Errors of ``Q_l^-`` and ``Q^+`` (Algorithm 2, ``N = 1000``) against the certified ``Q``.

    The data of Figs. 5-6.  Grasps whose bracket did not close are left out (and counted).
    """
    batch = sample_grasps(n, seed=seed)
    brackets = [exact_bracket(g) for g in batch]
    ok = np.array([b.converged for b in brackets])
    q = np.array([max(0.0, 0.5 * (b.lower + b.upper)) for b in brackets])[ok]
    sub = batch.subset(np.flatnonzero(ok))
    lower_rows, upper_rows = [], []
    for l in edges:
        start = time.perf_counter()
        d = quality_lower(sub, l) - q
        lower_rows.append(
            {
                "edges": l,
                "mean": float(d.mean()),
                "std": float(d.std()),
                "worst": float(d.min()),
                "seconds": time.perf_counter() - start,
            }
        )
    for m in restarts:
        start = time.perf_counter()
        d = upper_bound(sub, restarts=m, iters=1000, seed=seed).Q_upper - q
        upper_rows.append(
            {
                "restarts": m,
                "mean": float(d.mean()),
                "std": float(d.std()),
                "worst": float(d.max()),
                "seconds": time.perf_counter() - start,
            }
        )
    return {
        "grasps": int(ok.sum()),
        "not_closed": int((~ok).sum()),
        "lower": lower_rows,
        "upper": upper_rows,
    }


def scaling_table(
    sizes: Iterable[int] = (1000, 10000),
    contacts: Iterable[int] = (3, 4, 6, 8),
    edges: int = 8,
    seed: int = 0,
) -> list[dict[str, Any]]:
    """Pipeline time and peak traced memory against batch size (m = 3) and number of contacts."""
    rows = []
    cases = [(size, 3) for size in sizes] + [(min(sizes), m) for m in contacts if m != 3]
    for size, m in cases:
        batch = sample_grasps(size, m=m, seed=seed)
        tracemalloc.start()
        start = time.perf_counter()
        result = evaluate(batch, edges)
        seconds = time.perf_counter() - start
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        rows.append(
            {
                "grasps": size,
                "contacts": m,
                "seconds": seconds,
                "us_per_grasp": 1e6 * seconds / size,
                "peak_MB": peak / 2**20,
                **result.counts,
            }
        )
    return rows


def format_rows(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A plain text table of ``rows`` (dicts) in the given columns."""

    def cell(value: object) -> str:
        if isinstance(value, float):
            return f"{value:.4g}"
        return str(value)

    widths = [max(len(c), *(len(cell(r.get(c, ""))) for r in rows)) for c in columns]
    lines = ["  ".join(c.rjust(w) for c, w in zip(columns, widths))]
    lines += ["  ".join(cell(r.get(c, "")).rjust(w) for c, w in zip(columns, widths)) for r in rows]
    return "\n".join(lines)
