"""``build_report``: run the experiments, check the claims, draw the figures, write the documents.

Writes ``index.html`` (figures as PNG files beside it), ``report.md`` and ``data.json`` into the
output directory; finished pieces of work are kept under ``parts/`` so that an interrupted run
resumes where it stopped.
"""

from __future__ import annotations

import json
import os
import platform
import time
from datetime import datetime, timezone
from functools import partial
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Protocol, TypeVar

import numpy as np

from ..errors import InvalidArgumentError
from ..jsonable import jsonable
from ..pipeline import DECIDED_BY
from . import experiments as ex
from .claims import MODEL_CLAIMS, MODEL_PART, Claim, all_claims, cross_check
from .compare import PAPER, comparisons, rejection_breakdown, speedups, stable_breakdown
from .figures import draw_all, error_series
from .profiles import PROFILES, ProfileName
from .render import Block, markdown, to_html
from .store import Store

TITLE = "graspq-verify: Pokorny & Kragic (2013) re-verified"
PACKAGES = ("graspq-verify", "numpy", "scipy", "cvxpy", "clarabel", "matplotlib", "tqdm")

T = TypeVar("T")


class _Bar(Protocol):
    """What ``measure`` uses of a progress bar."""

    def update(self, k: int = 1) -> object: ...

    def close(self) -> None: ...


class _Bars:
    """tqdm progress bars, or nothing when ``enabled`` is False."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled

    def __call__(self, total: int, desc: str) -> _Bar:
        if not self.enabled or total <= 0:
            return _Quiet()
        from tqdm import tqdm

        return tqdm(
            total=total, desc=desc, unit="grasp", leave=False, dynamic_ncols=True, disable=None
        )


class _Quiet:
    def update(self, k: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def environment(seed: int, profile: str, seconds: float, reused: int) -> dict[str, Any]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "profile": profile,
        "seed": seed,
        "wall_seconds": seconds,
        "reused_pieces": reused,
        "finished": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        **versions,
    }


def _survey_summary(s: dict[str, Any]) -> dict[str, Any]:
    values = np.asarray(s["values"], dtype=float)
    decided = np.asarray(s["decided"], dtype=object)
    return {
        "mu": s["mu"],
        "n": s["n"],
        "edges": s["edges"],
        "seconds": s["seconds"],
        "stable": int(np.sum(values > 0)),
        "raw_positive": int(np.sum(s["raw_positive"])),
        "pinch": int(np.sum(decided == "pinch")),
        "raw_positive_or_pinch": int(
            np.sum(np.asarray(s["raw_positive"], dtype=bool) | (decided == "pinch"))
        ),
        "decided": {name: int(np.sum(decided == name)) for name in DECIDED_BY},
    }


def _check_profile(profile: object) -> None:
    if profile not in PROFILES:
        raise InvalidArgumentError("profile", f"must be one of {sorted(PROFILES)}, got {profile!r}")


def measure(
    profile: ProfileName = "quick",
    seed: int = 0,
    out: Path | None = None,
    fresh: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Every measurement of the report (``experiments``), resumable from pieces in ``out/parts``."""
    _check_profile(profile)
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise InvalidArgumentError("seed", f"must be a non-negative integer, got {seed!r}")
    p = PROFILES[profile]
    store = Store(
        out,
        {"profile": p.to_dict(), "seed": int(seed), "version": metadata.version("graspq-verify")},
        fresh,
    )
    bars = _Bars(progress)
    data: dict[str, Any] = {}

    def stage(name: str, total: int, run: Callable[[Callable[[int], object]], T]) -> T:
        bar = bars(total, name)
        try:
            return run(bar.update)
        finally:
            bar.close()

    surveys = {}
    for mu in (1.0, 0.2):
        n = p.survey if mu == 1.0 else p.survey_low_mu
        surveys[mu] = stage(f"survey mu={mu:g}", n, partial(ex.survey, store, p, seed, mu))
    data["survey"] = {f"{mu:g}": _survey_summary(s) for mu, s in surveys.items()}
    data["timing"] = stage(
        "timing mu=1", p.timing * len(p.edges), lambda t: ex.timing(store, p, seed, 1.0, t)
    )
    data["timing_low_mu"] = stage(
        "timing mu=0.2", p.timing * len(p.edges), lambda t: ex.timing(store, p, seed, 0.2, t)
    )
    data["exact"] = stage("exact layer", p.exact, lambda t: ex.exact(store, p, seed, t))
    data["upper"] = stage("Algorithm 2", 0, lambda t: ex.upper_bounds(store, p, seed))
    data["reference"] = stage(
        f"Q_{p.reference_edges}",
        0,
        lambda t: ex.reference(store, p, seed, data["exact"]["rejected_minnorm"]),
    )
    data["rejection"] = stage(
        "Fig. 7 on U'", 0, lambda t: ex.rejection(store, p, seed, surveys[1.0])
    )
    data["variants"] = stage("sampling variants", 0, lambda t: ex.variants(store, p, seed))
    data["fig3"] = ex.fig3(store)
    data["lemma35"] = ex.lemma35(store, p, seed)
    data["continuity"] = ex.continuity(store, p, seed)
    data["lipschitz"] = stage(
        "Theorem 3.6", 0, lambda t: ex.lipschitz(store, p, seed, data["exact"])
    )
    data["models"] = stage(
        "contact models", p.models * len(ex.MODEL_CASES), lambda t: ex.models(store, p, seed, t)
    )
    data["reused_pieces"] = store.reused
    return data


def build_report(
    profile: ProfileName = "quick",
    out: str | Path | None = None,
    seed: int = 0,
    fresh: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Measure, check and write the report; returns what ``data.json`` holds.

    ``out`` defaults to ``reports/<profile>``.  The claims, comparisons and cross-checks are in
    the returned dict under ``claims``, ``comparisons`` and ``cross_check``.
    """
    start = time.perf_counter()
    _check_profile(profile)  # before a directory is made for it
    out = Path(out if out is not None else Path("reports") / str(profile))
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidArgumentError("out", f"cannot create {out}: {exc.strerror}") from None
    data = measure(profile, seed, out, fresh, progress)
    result: dict[str, Any] = {
        "claims": all_claims(data),
        "cross_check": cross_check(data),
        "comparisons": comparisons(data),
        "breakdown": stable_breakdown(data),
        "rejection_breakdown": rejection_breakdown(data),
        "model_timing": model_timing(data["models"]),
    }
    result["figures"] = [{"file": f, "caption": c} for f, c in draw_all(data, out)]
    result["environment"] = environment(
        int(seed), profile, time.perf_counter() - start, data["reused_pieces"]
    )
    result["data"] = _slim(data)
    blocks = document(result)
    (out / "report.md").write_text(markdown(blocks))
    (out / "index.html").write_text(to_html(blocks, TITLE))
    (out / "data.json").write_text(json.dumps(jsonable(result), indent=1))
    return result


def _slim(data: dict[str, Any]) -> dict[str, Any]:
    """The data for ``data.json``: per-grasp arrays beyond the exact subset stay in ``parts/``."""
    slim = dict(data)
    n = len(data["exact"]["lower"])
    slim["timing"] = {
        **data["timing"],
        "per_edges": {
            l: {**r, "naive_values": r["naive_values"][:n]}
            for l, r in data["timing"]["per_edges"].items()
        },
    }
    slim["timing_low_mu"] = {
        **data["timing_low_mu"],
        "per_edges": {
            l: {k: v for k, v in r.items() if k != "naive_values"}
            for l, r in data["timing_low_mu"]["per_edges"].items()
        },
    }
    return slim


def model_timing(models: dict[str, Any]) -> list[dict[str, Any]]:
    """Seconds per grasp of ``evaluate`` and ``exact_bracket`` per timed model, same grasps."""
    n = int(models["n"])
    rows = []
    for name in models["timing_models"]:
        row = models["cases"][name]
        rows.append(
            {
                "model": name,
                "grasps": n,
                "force closure": int(np.sum(np.asarray(row["lower"], dtype=float) > 0)),
                "evaluate s/grasp": row["evaluate_s"] / n,
                "exact_bracket s/grasp": float(np.sum(row["bracket_s"])) / n,
            }
        )
    first = rows[0] if rows else {}
    for r in rows:
        for key in ("evaluate", "exact_bracket"):
            r[f"{key} / {first['model']}"] = r[f"{key} s/grasp"] / first[f"{key} s/grasp"]
    return rows


def _worst(claim: Claim) -> float:
    return min((c["worst_slack"] for c in claim["checks"]), default=float("nan"))


def document(result: dict[str, Any]) -> list[Block]:
    """The report's blocks (see ``render``), from the checked results only."""
    env, claims, comps = result["environment"], result["claims"], result["comparisons"]
    passed = sum(c["passed"] for c in claims)
    paper = [c for c in claims if c["claim"] not in MODEL_CLAIMS]
    beyond = [c for c in claims if c["claim"] in MODEL_CLAIMS]
    fractions = [
        r for r in comps if r["kind"] in ("fraction", "value") and not r["verdict"].startswith("(")
    ]
    agree = sum(r["verdict"] == "agrees" for r in fractions)
    blocks: list[Block] = [
        ("h1", TITLE),
        (
            "p",
            f"Profile {env['profile']}, seed {env['seed']}, finished {env['finished']} in "
            f"{env['wall_seconds']:.0f} s on {env['cores']} cores ({env['cpu']}). "
            f"{passed} of {len(claims)} claims pass ({sum(c['passed'] for c in paper)} of the "
            f"paper's {len(paper)}, {sum(c['passed'] for c in beyond)} of {len(beyond)} on the "
            f"other contact models); {agree} of {len(fractions)} published figures agree with "
            "ours within their sampling error.",
        ),
        ("h2", "Claims"),
        (
            "table",
            ["claim", "grasps", "worst slack", "passed"],
            [
                {
                    "claim": c["claim"],
                    "grasps": c["grasps"],
                    "worst slack": _worst(c),
                    "passed": c["passed"],
                }
                for c in claims
            ],
        ),
    ]
    blocks += [block for c in paper for block in claim_section(c)]
    if beyond:
        blocks += model_section(beyond, result)
    blocks += [
        ("h2", "Published figures beside ours"),
        (
            "p",
            "A fraction agrees when it is within 3 standard errors of the paper's (the spread of "
            "the difference if both samples had the paper's rate); a closed form when it rounds to "
            "the printed digits; speed-ups depend on the machine and are only compared.",
        ),
        ("table", ["quantity", "paper", "ours", "se", "n", "verdict", "where"], comps),
    ]
    stable_row = next(r for r in comps if r["quantity"].startswith("stable under Q_20^-, mu = 1"))
    blocks += stable_section(result["breakdown"], stable_row)
    blocks += rejection_section(result["rejection_breakdown"])
    blocks += [
        ("h2", "Cross-check: Qhull, SOCP, subgradient and certified bracket"),
        (
            "p",
            "Each row compares two independent methods on the same grasps; a violation breaks an "
            "inequality the paper proves, an allowed disagreement does not.",
        ),
        ("table", ["comparison", "grasps", "agree", "violations", "note"], result["cross_check"]),
    ]
    blocks += [("h2", "Figures")]
    notes = figure_notes(result)
    for fig in result["figures"]:
        blocks.append(("img", fig["file"], fig["caption"]))
        if fig["file"] in notes:
            blocks.append(("p", notes[fig["file"]]))
    blocks += [
        ("h2", "Environment"),
        ("table", ["item", "value"], [{"item": k, "value": v} for k, v in env.items()]),
    ]
    return blocks


def claim_section(c: Claim) -> list[Block]:
    """One claim: its statement, how it was tested, and its checks."""
    return [
        ("h3", f"{c['claim']} — {'passed' if c['passed'] else 'FAILED'}"),
        ("p", "Statement: " + c["statement"]),
        ("p", "How it was tested: " + c["method"]),
        ("table", ["inequality", "n", "worst_slack", "tolerance", "passed"], c["checks"]),
    ]


def model_section(claims: list[Claim], result: dict[str, Any]) -> list[Block]:
    """The part beyond the paper: the contact models' claims, then their timings."""
    models = result["data"]["models"]
    timing = result.get("model_timing") or model_timing(models)
    blocks: list[Block] = [
        ("h2", MODEL_PART),
        (
            "p",
            "The paper's model is hard point contacts with one mu, the L1 metric and torques in "
            "the contacts' units. The library's other models (graspq_verify/model.py: "
            "per-contact friction, soft fingers, a torque scale lambda, the Linf metric) come "
            "with their own error bound and Lipschitz constant; they are checked here like the "
            f"paper's claims, on {models['n']} fresh grasps of D(2) (the report's seed), each "
            "under every model. These claims are in the table above and in the pass/fail "
            "count.",
        ),
    ]
    blocks += [block for c in claims for block in claim_section(c)]
    columns = list(timing[0]) if timing else []
    blocks += [
        ("h3", "Time per grasp under each model"),
        (
            "p",
            f"The same {models['n']} grasps, measured in this run: the pipeline (evaluate, "
            f"l = {models['timing_edges']}, all grasps at once on the thread pool) and the "
            "certified bracket (exact_bracket, one grasp at a time, closed to 1e-6); the last "
            f"two columns are ratios to {timing[0]['model'] if timing else '-'} (the machine is "
            "shared: compare ratios, not seconds). Stable grasps cost most; force closure counts "
            "the grasps whose certified lower bound is positive.",
        ),
        ("table", columns, timing),
    ]
    return blocks


def stable_section(breakdown: dict[str, Any], row: dict[str, Any]) -> list[Block]:
    """The mu = 1 stable fraction: the comparison in words, its parts, the sampling variants."""
    ours, raw = breakdown["rows"][0], breakdown["rows"][1]
    with_raw = (ours["count"] + raw["count"]) / ours["n"]
    with_all = (ours["count"] + breakdown["raw_positive_or_pinch"]) / ours["n"]
    text = (
        f"Ours: {100 * row['ours']:.2f}% ± {100 * row['se']:.2f}% of {row['n']} grasps have Q_20^- "
        f"> 0 at mu = 1; the paper: {100 * row['paper']:.1f}% — {row['verdict']}. "
    )
    if row["verdict"] != "agrees":
        text += (
            f"Counting Qhull's round-off positives as stable would give {100 * with_raw:.2f}%, and "
            f"counting every exact pinch (q = 0) as well {100 * with_all:.2f}%. "
        )
        best = min(breakdown["variants"], key=lambda v: v["z_vs_paper"])
        near = [v["sampling"] for v in breakdown["variants"] if v["z_vs_paper"] <= 2.0]
        text += (
            "Of the other readings of the sampling tried, the closest to the paper is "
            f'"{best["sampling"]}" ({100 * best["fraction"]:.2f}% ± {100 * best["se"]:.2f}%, '
            f"{best['z_vs_paper']:.1f} standard errors away); within 2 standard errors of it at "
            f"{best['n']} grasps each: "
            + (", ".join(f'"{v}"' for v in near) if near else "none")
            + ". The claim is not reproduced as printed; the tables show what the difference is "
            "made of."
        )
    return [
        ("h2", "What the mu = 1 stable fraction is made of"),
        ("p", text),
        ("table", ["part", "count", "n", "fraction", "se"], breakdown["rows"]),
        (
            "table",
            ["sampling", "stable", "n", "fraction", "se", "z_vs_paper"],
            breakdown["variants"],
        ),
    ]


def rejection_section(breakdown: dict[str, Any]) -> list[Block]:
    """What U' is made of, and how much of it any sound method may reject."""
    rows = breakdown["rows"]
    strict = rows[0]
    text = (
        f"U' ({strict['n']} grasps with Q_20^- = 0) holds {100 * strict['fraction']:.2f}% grasps "
        "with q < -1e-6 (SOCP distance). The rest have q >= -1e-6: pinches (q = 0), q > 0 with "
        "Q_20^- = 0, or q barely below zero; those with q >= 0 may never be rejected, so a sound "
        "method rejects little more than the strict share. The paper's 97% is "
        + (
            "within that share."
            if breakdown["paper"] <= strict["fraction"] + 3 * strict["se"]
            else "above that share on our sample."
        )
    )
    return [
        ("h2", "What U' is made of (Fig. 7)"),
        ("p", text),
        ("table", ["part", "count", "n", "fraction", "se"], rows),
    ]


def figure_notes(result: dict[str, Any]) -> dict[str, str]:
    """The paper's published numbers quoted beside each redrawn figure, with ours."""
    data = result["data"]
    comps = {r["quantity"]: r for r in result["comparisons"]}
    notes = {"fig1.png": "Paper: Fig. 1 draws the same cones (mu = 1 and 1/2; l = 3, 8, 20)."}
    t = data["timing"]
    if "8" in t["per_edges"]:
        ours = 1e4 * t["per_edges"]["8"]["naive_s"] / t["n"]
        notes["fig2a.png"] = (
            f"Paper: naive Q_8 takes about {PAPER['q8_seconds_uprime']['value']:g} s per 10 000 "
            f"grasps ({PAPER['q8_seconds_uprime']['where']}). Ours: {ours:.3g} s (thread pool)."
        )
    err = next(r for q, r in comps.items() if q.startswith("Err(2, 20)"))
    notes["fig2b.png"] = (
        f"Paper: Err(2, 20) = {err['paper']}. Ours: {err['ours']:.4f} ({err['verdict']})."
    )
    f3 = data["fig3"]
    limits = ", ".join(f"theta = {k}: {np.mean(v):.5f}" for k, v in f3["limits"].items())
    notes["fig3.png"] = (
        "Paper: the limit of Q_3 as eps -> 0 depends on theta. Ours: "
        + limits
        + f"; at eps = 0: {f3['at_pole']:.5f}."
    )
    series = error_series(data)
    if (
        series["lower"]
        and series["upper"]
        and series["lower"][-1][1].size
        and series["upper"][-1][1].size
    ):
        low, up = series["lower"][-1][1], series["upper"][-1][1]
        l_max, m_max = series["edges"][-1], series["restarts"][-1]
        notes["fig5.png"] = (
            "Paper: Q_l^- and Q^+ converge quickly towards Q (no values printed; its reference is "
            f"Q_40^-, ours the certified Q). Ours: mean Q_{l_max}^- - Q = {low.mean():.3g}, "
            f"mean Q^+ - Q = {up.mean():.3g} at M = {m_max}."
        )
        notes["fig6.png"] = (
            f"Paper: worst-case errors shrink with l and M (no values printed). Ours: worst "
            f"Q_{l_max}^- - Q = {low.min():.3g}; worst Q^+ - Q = {up.max():.3g} at M = {m_max}."
        )
    rej = [r for q, r in comps.items() if q.startswith("U' rejected") or "vs naive Q_8 on U'" in q]
    notes["fig7.png"] = (
        "; ".join(
            f"{r['quantity']}: paper {r['paper']:g}, ours {r['ours']:.3g} ({r['verdict']})"
            for r in rej
        )
        + "."
    )
    up1 = speedups(data["timing"])
    notes["fig9.png"] = (
        f"Paper: about {PAPER['speedup_mu1']['value']:g}x for l >= 8. Ours: "
        + ", ".join(f"l = {l}: {v:.1f}x" for l, v in sorted(up1.items()))
        + "."
    )
    low = data["timing_low_mu"]
    up02 = speedups(low)
    quoted = PAPER["pipeline_mu02_seconds"]["value"]
    notes["fig10.png"] = (
        "Paper: 15x (Q_3), 241x (Q_8), 600x (Q_20); pipeline "
        + ", ".join(f"Q_{l} {s:g} s" for l, s in quoted.items())
        + " per 10 000 grasps. Ours: "
        + ", ".join(
            f"l = {l}: {up02[l]:.0f}x, "
            f"{1e4 * low['per_edges'][str(l)]['pipeline_s'] / low['n']:.3g} s"
            for l in sorted(up02)
            if l in quoted
        )
        + "."
    )
    notes["fig8.png"] = notes["fig10.png"]
    return notes
