"""The paper's figures redrawn from this run's measurements (PNG files beside the report).

Each function draws one figure from the report data and returns its file name and caption.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import LogFormatter, MaxNLocator  # noqa: E402

from ..bounds import error_bound  # noqa: E402
from ..cones import friction_edges  # noqa: E402
from .claims import exact_arrays, naive_values, objects_run  # noqa: E402
from .compare import PAPER, speedups  # noqa: E402
from .experiments import (  # noqa: E402
    ROBUST_LABELS,
    ROBUST_QUALITY_NAMES,
    friction_arrays,
    robust_arrays,
)

DPI = 110
#: Fig. 2b draws a worst observed ``Q - Q_l^-`` of 0 at this height of its log axis: a plotted
#: value, not a tolerance (no decision depends on it; tests/test_tolerances.py allow-lists it).
LOG_FLOOR = 1e-12
#: Axis labels shared by several figures (matplotlib mathtext: ``$...$`` is typeset).
EDGES_L = "edges $l$"
PER_10K = "seconds per 10 000 grasps"


class _PlainLog(LogFormatter):
    """Matplotlib's choice of which log-axis ticks to label, as plain numbers (``0.3``, ``2``):
    over about a decade the default minor labels (``3 x 10^-1``, ``4 x 10^-1``) overlap."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        return f"{x:g}" if super().__call__(x, pos) else ""


def _save(fig: Figure, out: Path, name: str) -> str:
    fig.tight_layout()
    fig.savefig(out / name, dpi=DPI)
    plt.close(fig)
    return name


def fig1(data: dict[str, Any], out: Path) -> tuple[str, str]:
    """Friction cone and its 3-, 8- and 20-edge approximations, mu = 1 (top) and 1/2 (bottom)."""
    fig = plt.figure(figsize=(10, 5))
    up = np.array([[[0.0, 0.0, 1.0]]])
    for row, mu in enumerate((1.0, 0.5)):
        for col, l in enumerate((None, 3, 8, 20)):
            ax = fig.add_subplot(2, 4, 4 * row + col + 1, projection="3d")
            edges = friction_edges(up, np.array([mu]), l or 200)[0, 0]
            ring = np.vstack([edges, edges[:1]])
            ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color="tab:blue")
            if l is not None:
                for e in edges:
                    ax.plot([0, e[0]], [0, e[1]], [0, e[2]], color="tab:blue", lw=0.8)
            else:
                for e in edges[::25]:
                    ax.plot([0, e[0]], [0, e[1]], [0, e[2]], color="tab:gray", lw=0.5)
            shape = "circle" if l is None else f"$l = {l}$"
            ax.set_title(rf"{shape}, $\mu = {mu:g}$", fontsize=9)
            ax.set_xlim(-1, 1), ax.set_ylim(-1, 1), ax.set_zlim(0, 1)
            ax.set_xticks([]), ax.set_yticks([]), ax.set_zticks([])
    return (
        _save(fig, out, "fig1.png"),
        "Fig. 1: the friction cone F(0, 0, 1) and its uniform l-edge approximations "
        "(edges from friction_edges).",
    )


def fig2a(data: dict[str, Any], out: Path) -> tuple[str, str]:
    t = data["timing"]
    edges = sorted(int(l) for l in t["per_edges"])
    per = 1e4 / t["n"]
    naive = [t["per_edges"][str(l)]["naive_s"] * per for l in edges]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.semilogy(edges, naive, "o-", label=r"naive $Q_l^-$ (Qhull, thread pool)")
    ax.set_xlabel(EDGES_L), ax.set_ylabel(PER_10K), ax.legend(fontsize=8)
    ax.set_title(r"Fig. 2(a): time of $Q_l^-$, $\mu = 1$", fontsize=10)
    return _save(
        fig, out, "fig2a.png"
    ), f"Fig. 2(a): time of naive Q_l^- on {t['n']} grasps of D(2), scaled to 10 000."


def fig2b(data: dict[str, Any], out: Path) -> tuple[str, str]:
    ex = exact_arrays(data["exact"])
    q = naive_values(data["timing"], len(ex["lower"]))
    l = np.arange(3, 41)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    bound = [error_bound(2.0, int(k), 1.0) for k in l]
    ax.semilogy(l, bound, "-", label=r"$\mathrm{Err}(2, l)$ bound (Lemma 3.2)")
    edges = sorted(q)
    worst = [float(np.max(ex["Q_upper"] - q[k])) for k in edges]
    ax.semilogy(
        edges,
        np.maximum(worst, LOG_FLOOR),
        "s",
        label=r"worst observed $Q - Q_l^-$ (certified $Q$)",
    )
    ax.axhline(PAPER["err_2_20"]["value"], color="gray", ls=":", lw=0.8)
    ax.annotate(
        r"paper: $\mathrm{Err}(2, 20) = 0.037$",
        (20, PAPER["err_2_20"]["value"]),
        fontsize=7,
        xytext=(22, PAPER["err_2_20"]["value"] * 1.6),
    )
    ax.set_xlabel(EDGES_L), ax.set_ylabel("error"), ax.legend(fontsize=8)
    ax.set_title(r"Fig. 2(b): error bound, $\mu = 1$, $r = 2$", fontsize=10)
    return _save(
        fig, out, "fig2b.png"
    ), "Fig. 2(b): the bound Err(2, l) and the worst error measured on the exact subset."


def fig3(data: dict[str, Any], out: Path) -> tuple[str, str]:
    f = data["fig3"]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    styles = {"-3pi/4": ("tab:red", "-"), "pi/2": ("black", "--"), "3pi/4": ("tab:blue", "-")}
    for name, values in f["curves"].items():
        color, ls = styles.get(name, ("gray", "-"))
        angle = name.replace("pi", r"\pi")
        ax.plot(f["eps"], values, ls, color=color, label=rf"$\theta = {angle}$")
    ax.plot([0], [f["at_pole"]], "ko", ms=4, label=r"$\varepsilon = 0$")
    ax.set_xlabel(r"$\varepsilon$"), ax.set_ylabel(r"$Q_3(g(\varepsilon, \theta))$")
    ax.xaxis.set_major_locator(MaxNLocator(5))  # the eps ticks' labels are long
    ax.legend(fontsize=8)
    ax.set_title(r"Fig. 3: discontinuity of $Q_3$ at the pole", fontsize=10)
    return _save(
        fig, out, "fig3.png"
    ), "Fig. 3: Q_3 of the paper's three-contact grasp as c_3 passes the north pole."


def error_series(data: dict[str, Any]) -> dict[str, Any]:
    """Errors of Q_l^- and Q^+ against the certified Q (converged brackets), and their times.

    The times are seconds per 10 000 grasps.
    """
    ex = exact_arrays(data["exact"])
    ok = ex["converged"]
    q_true = np.maximum(0.5 * (ex["lower"] + ex["upper"]), 0.0)
    q = naive_values(data["timing"], len(ok))
    t = data["timing"]
    lower = [
        (1e4 * t["per_edges"][str(l)]["naive_s"] / t["n"], q[l][ok] - q_true[ok]) for l in sorted(q)
    ]
    up = data["upper"]
    k = up["n"]
    upper = [
        (
            1e4 * r["seconds"] / k,
            np.maximum(np.asarray(r["q_upper"], float), 0)[ok[:k]] - q_true[:k][ok[:k]],
        )
        for m, r in sorted(up["per_restarts"].items(), key=lambda kv: int(kv[0]))
    ]
    return {
        "lower": lower,
        "upper": upper,
        "edges": sorted(q),
        "restarts": sorted(int(m) for m in up["per_restarts"]),
    }


def fig5(data: dict[str, Any], out: Path) -> tuple[str, str]:
    e = error_series(data)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for key, color, label in (
        ("lower", "tab:red", r"$Q_l^- - Q$, $l$ = {}".format(e["edges"])),
        ("upper", "tab:blue", r"$Q^+ - Q$, $M$ = {}".format(e["restarts"])),
    ):
        x = [s for s, _ in e[key]]
        mean = [float(d.mean()) if d.size else np.nan for _, d in e[key]]
        std = [float(d.std()) if d.size else np.nan for _, d in e[key]]
        ax.errorbar(x, mean, yerr=std, fmt="o-", color=color, ms=3, capsize=2, label=label)
    ax.axhline(0, color="gray", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel(PER_10K), ax.set_ylabel("mean error (± std)")
    ax.legend(fontsize=6)
    ax.set_title("Fig. 5: mean errors against the certified $Q$", fontsize=10)
    return (
        _save(fig, out, "fig5.png"),
        "Fig. 5: mean and standard deviation of Q_l^- - Q and Q^+ - Q (Algorithm 2, "
        "N as in the profile) against time; Q is the certified bracket, not Q_40^-.",
    )


def fig6(data: dict[str, Any], out: Path) -> tuple[str, str]:
    e = error_series(data)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(
        [s for s, _ in e["lower"]],
        [float(d.min()) if d.size else np.nan for _, d in e["lower"]],
        "o-",
        color="tab:red",
        ms=3,
        label=r"$\min\,(Q_l^- - Q)$",
    )
    ax.plot(
        [s for s, _ in e["upper"]],
        [float(d.max()) if d.size else np.nan for _, d in e["upper"]],
        "o-",
        color="tab:blue",
        ms=3,
        label=r"$\max\,(Q^+ - Q)$",
    )
    ax.axhline(0, color="gray", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel(PER_10K), ax.set_ylabel("worst error")
    ax.legend(fontsize=8), ax.set_title("Fig. 6: worst-case errors", fontsize=10)
    return _save(
        fig, out, "fig6.png"
    ), "Fig. 6: worst-case errors of Q_l^- and Q^+ against the certified Q."


def fig7(data: dict[str, Any], out: Path) -> tuple[str, str]:
    rej = data["rejection"]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for method, color in (("paper", "tab:red"), ("minnorm", "tab:green")):
        rows = rej["curves"][method]
        ax.plot(
            [r["seconds"] * 1e4 / rej["n"] for r in rows],
            [100 * r["rejected"] / rej["n"] for r in rows],
            "o-",
            ms=3,
            color=color,
            label="Algorithm 1 (paper)" if method == "paper" else "min-norm point",
        )
    ax.axhline(100 * PAPER["rejected"]["value"], color="gray", ls=":", lw=0.8, label="paper: 97%")
    if rej["n"]:
        ax.axhline(
            100 * rej["strict"] / rej["n"],
            color="black",
            ls="--",
            lw=0.6,
            label=r"$q < -10^{-6}$ (SOCP)",
        )
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(_PlainLog())
    ax.xaxis.set_minor_formatter(_PlainLog(labelOnlyBase=False))
    ax.set_xlabel(PER_10K), ax.set_ylabel("% of $U'$ rejected")
    ax.legend(fontsize=7), ax.set_title("Fig. 7: rejection of $U'$ against $N$", fontsize=10)
    return (
        _save(fig, out, "fig7.png"),
        f"Fig. 7: share of U' ({rej['n']} grasps with Q_20^- = 0) rejected for "
        "N = 50..1000, against time.",
    )


def fig8(data: dict[str, Any], out: Path) -> tuple[str, str]:
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for key, color, mu in (("timing", "tab:red", 1.0), ("timing_low_mu", "tab:blue", 0.2)):
        t = data[key]
        edges = sorted(int(l) for l in t["per_edges"])
        per = 1e4 / t["n"]
        ax.semilogy(
            edges,
            [t["per_edges"][str(l)]["naive_s"] * per for l in edges],
            "x--",
            color=color,
            label=rf"naive, $\mu = {mu:g}$",
        )
        ax.semilogy(
            edges,
            [t["per_edges"][str(l)]["pipeline_s"] * per for l in edges],
            "o-",
            color=color,
            label=rf"pipeline, $\mu = {mu:g}$",
        )
    ax.set_xlabel(EDGES_L), ax.set_ylabel(PER_10K), ax.legend(fontsize=7)
    ax.set_title(r"Fig. 8: pipeline vs naive $Q_l^-$", fontsize=10)
    return _save(
        fig, out, "fig8.png"
    ), "Fig. 8: time of the pipeline (rejection first) and of naive Q_l^-."


def _speedup_figure(
    data: dict[str, Any], out: Path, key: str, name: str, mu: float
) -> tuple[str, str]:
    up = speedups(data[key])
    edges = sorted(up)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(edges, [up[l] for l in edges], "o-")
    ax.set_xlabel(EDGES_L), ax.set_ylabel("naive / pipeline")
    ax.set_title(rf"{name}: speed-up, $\mu = {mu:g}$", fontsize=10)
    if mu < 1:
        ax.set_yscale("log")
    return _save(
        fig, out, f"{name.lower().replace('. ', '')}.png"
    ), f"{name}: speed-up of the pipeline over naive Q_l^- on the same grasps, mu = {mu:g}."


def fig9(data: dict[str, Any], out: Path) -> tuple[str, str]:
    return _speedup_figure(data, out, "timing", "Fig. 9", 1.0)


def fig10(data: dict[str, Any], out: Path) -> tuple[str, str]:
    return _speedup_figure(data, out, "timing_low_mu", "Fig. 10", 0.2)


FIGURES = (fig1, fig2a, fig2b, fig3, fig5, fig6, fig7, fig8, fig9, fig10)


# --- beyond the paper: real objects (YCB) ---------------------------------------------------------


def short_name(name: str) -> str:
    """``006_mustard_bottle`` -> ``mustard_bottle`` (the figures' labels)."""
    head, _, rest = name.partition("_")
    return rest if head[:3].isdigit() and rest else name


def _object_axis(ax: Any, labels: list[str]) -> None:
    ax.set_xticks(range(1, len(labels) + 1))
    ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)


def _boxes(ax: Any, series: list[np.ndarray]) -> None:
    """One box per object (an object without values gets an empty slot)."""
    ax.boxplot(
        [s if s.size else np.array([np.nan]) for s in series],
        widths=0.6,
        flierprops={"markersize": 2},
    )


def objects_quality(data: dict[str, Any], out: Path) -> tuple[str, str]:
    d = data["objects"]
    kinds, conventions, names = d["kinds"], d["conventions"], list(d["objects"])
    fig, axes = plt.subplots(len(kinds), len(conventions), figsize=(10, 6.4), squeeze=False)
    for r, kind in enumerate(kinds):
        for c, conv in enumerate(conventions):
            ax = axes[r][c]
            series, labels = [], []
            for name in names:
                q = np.asarray(d["objects"][name][kind]["values"][conv], dtype=float)
                series.append(q[q > 0])
                labels.append(f"{short_name(name)} {100 * np.mean(q > 0):.0f}%")
            _boxes(ax, series)
            ax.set_yscale("log")
            _object_axis(ax, labels)
            ax.set_title(f"{kind}, {conv} torques", fontsize=9)
            if c == 0:
                ax.set_ylabel(rf"$Q_{{{d['edges']}}}^-$ (stable grasps)", fontsize=8)
    return (
        _save(fig, out, "objects_quality.png"),
        f"Real objects: Q_{d['edges']}^- of the stable grasps per object (boxes: quartiles, "
        "whiskers 1.5 IQR), parallel jaw (top) and 3-contact surface grasps (bottom), under each "
        "torque convention; each label gives the stable share (Q > 0) of that object's grasps.",
    )


def objects_friction(data: dict[str, Any], out: Path) -> tuple[str, str]:
    d = data["objects"]
    kinds, names = d["kinds"], list(d["objects"])
    fig, axes = plt.subplots(1, len(kinds), figsize=(10, 3.8), squeeze=False)
    for c, kind in enumerate(kinds):
        ax = axes[0][c]
        series, labels = [], []
        for name in names:
            f = friction_arrays(d["objects"][name][kind]["friction"])
            closed = f["status"] == "bracketed"
            series.append(f["upper"][closed])
            inf = int(np.sum(f["status"] == "infinite"))
            und = int(np.sum(f["status"] == "undecided"))
            labels.append(f"{short_name(name)} ({int(closed.sum())}/{inf}/{und})")
        _boxes(ax, series)
        ax.axhline(
            d["mu"], color="tab:red", ls="--", lw=0.8, label=rf"the objects' $\mu = {d['mu']:g}$"
        )
        ax.set_yscale("log")
        _object_axis(ax, labels)
        ax.set_ylabel(r"certified minimum friction $\mu^*$", fontsize=8)
        ax.set_title(f"{kind} grasps", fontsize=9)
        ax.legend(fontsize=7)
    return (
        _save(fig, out, "objects_friction.png"),
        "Real objects: the certified minimum friction mu* (min_friction, bracketed to 1e-6) per "
        "object, parallel jaw (left) and 3-contact surface grasps (right); each label counts "
        "(bracketed / infinite / undecided); below the dashed line a grasp is force closure at "
        "the objects' friction.",
    )


def objects_rankings(data: dict[str, Any], out: Path) -> tuple[str, str]:
    d = data["objects"]
    kinds, names = d["kinds"], list(d["objects"])
    fig, axes = plt.subplots(2, len(kinds), figsize=(10, 5.6), squeeze=False)
    x = np.arange(1, len(names) + 1)
    markers = ("o", "s", "^", "v", "D", "x")
    for c, kind in enumerate(kinds):
        pairs = d["objects"][names[0]][kind]["summary"]["rankings"]
        for p, pair in enumerate(pairs):
            rows = [d["objects"][name][kind]["summary"]["rankings"][p] for name in names]
            rho = [r["spearman"] if r["spearman"] is not None else np.nan for r in rows]
            top = [r["top_overlap"] / r["top_k"] if r["top_k"] else np.nan for r in rows]
            style = {"marker": markers[p % len(markers)], "ls": "", "label": pair["pair"]}
            axes[0][c].plot(x + 0.15 * (p - 1), rho, **style)
            axes[1][c].plot(x + 0.15 * (p - 1), top, **style)
        axes[0][c].set_title(f"{kind} grasps: Spearman rank correlation of $Q$", fontsize=9)
        axes[1][c].set_title(f"{kind} grasps: top-{d['top_k']} overlap", fontsize=9)
        axes[1][c].set_ylim(-0.05, 1.05)
        for r in range(2):
            _object_axis(axes[r][c], [short_name(n) for n in names])
            axes[r][c].set_xlim(0.5, len(names) + 0.5)
            axes[r][c].legend(fontsize=6)
    return (
        _save(fig, out, "objects_rankings.png"),
        "Real objects: how the ranking of the same grasps by Q_8^- changes between torque "
        "conventions, per object: Spearman's rank correlation (scipy.stats.spearmanr) on the "
        "grasps stable under both, and the share of the top ten (fewer when fewer are stable) "
        "that the two conventions have in common.",
    )


OBJECT_FIGURES = (objects_quality, objects_friction, objects_rankings)


def draw_all(data: dict[str, Any], out: Path) -> list[tuple[str, str]]:
    """Every figure as ``(file name, caption)``; the real objects' only when that part ran, the
    robustness part's when it measured any grasp."""
    drawn = [draw(data, out) for draw in FIGURES]
    if objects_run(data):
        drawn += [draw(data, out) for draw in OBJECT_FIGURES]
    if robustness_run(data):
        drawn += [draw(data, out) for draw in ROBUST_FIGURES]
    return drawn


# --- beyond the paper: robustness (issue 28) ------------------------------------------------------

#: Marker and colour of each set of the robustness part.
ROBUST_STYLE = {"d2": ("o", "tab:blue"), "surface": ("s", "tab:orange"), "jaw": ("^", "tab:green")}


def _robust_sets(data: dict[str, Any]) -> list[tuple[str, str, dict[str, np.ndarray]]]:
    """``(key, label, arrays)`` of each set of the robustness part with grasps."""
    sets = data["robustness"]["sets"]
    return [
        (key, ROBUST_LABELS[key], robust_arrays(row["grasps"]))
        for key, row in sets.items()
        if row["summary"]["grasps"]
    ]


def robustness_ratio(data: dict[str, Any], out: Path) -> tuple[str, str]:
    d = data["robustness"]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for key, label, a in _robust_sets(data):
        ratio = np.sort(a["ratio"])
        n = ratio.size
        finite = ratio[np.isfinite(ratio)]
        marker, color = ROBUST_STYLE[key]
        share = np.arange(1, finite.size + 1) / n
        if finite.size:  # the empirical distribution rises from 0 at the least ratio
            steps = np.concatenate([finite[:1], finite]), np.concatenate([[0.0], share])
            ax.step(*steps, where="post", color=color, label=f"{label} ({n})")
        ax.plot(finite, share, marker, color=color, ms=3)
    goals = ((d["goal_median"], 0.5), (d["goal_p95"], 0.95))
    ax.plot(*zip(*goals), "k*", ms=9, label="goal: at or above")
    for x, y in goals:
        ax.plot([x, x], [0, y], color="gray", ls=":", lw=0.8)
        ax.plot([1, x], [y, y], color="gray", ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(_PlainLog())
    ax.xaxis.set_minor_formatter(_PlainLog(labelOnlyBase=False))
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("upper / lower (the radius bracket's ratio)")
    ax.set_ylabel("share of grasps at or below")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Robustness: how tight the certified radius is", fontsize=10)
    return (
        _save(fig, out, "robustness_ratio.png"),
        "Robustness: the empirical distribution of upper / lower (robustness(g): the attained "
        "counterexample's distance over the certified radius) on each set of stable grasps; the "
        f"stars are the goal of issue 28 (at least half at or below {d['goal_median']:g}, 95% "
        f"at or below {d['goal_p95']:g}), met where the curve passes at or above them. A curve "
        "that ends below 1 has grasps with no counterexample found (infinite ratio).",
    )


def robustness_radius(data: dict[str, Any], out: Path) -> tuple[str, str]:
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    ends = []
    for key, label, a in _robust_sets(data):
        marker, color = ROBUST_STYLE[key]
        ok = (a["global_radius"] > 0) & (a["lower"] > 0)
        ax.plot(a["global_radius"][ok], a["lower"][ok], marker, color=color, ms=4, label=label)
        ends += [a["global_radius"][ok], a["lower"][ok]]
    if ends and np.concatenate(ends).size:
        both = np.concatenate(ends)
        line = np.array([both.min() / 2, both.max() * 2])
        ax.plot(line, line, color="gray", lw=0.8, label="$y = x$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"Theorem 3.6's radius $|q| / L$ (global_radius)")
    ax.set_ylabel("certified radius (robustness: lower)")
    ax.legend(fontsize=7)
    ax.set_title("Robustness: certified radius against Theorem 3.6's", fontsize=10)
    return (
        _save(fig, out, "robustness_radius.png"),
        "Robustness: the certified stability radius (lower, R.2 of docs/theory.md) against "
        "Theorem 3.6's |q| / L of the same certificate, per grasp, both in the paper's distance "
        "d (D(2)'s lengths, metres on YCB); above the line the local bound is the larger.",
    )


def robustness_rankings(data: dict[str, Any], out: Path) -> tuple[str, str]:
    from scipy.stats import rankdata

    d = data["robustness"]
    nominal, others = d["qualities"][0], d["qualities"][1:]
    fig, axes = plt.subplots(1, len(others), figsize=(4 * len(others), 4.2), squeeze=False)
    for c, other in enumerate(others):
        ax = axes[0][c]
        for key, label, a in _robust_sets(data):
            n = a[nominal].size
            marker, color = ROBUST_STYLE[key]
            x, y = rankdata(-a[nominal]) / n, rankdata(-a[other]) / n
            row = next(
                r
                for r in d["sets"][key]["summary"]["rankings"]
                if r["pair"] == f"{nominal} vs {other}"
            )
            rho = row["spearman"]
            text = "nan" if rho is None or not np.isfinite(rho) else f"{rho:.2f}"
            ax.plot(x, y, marker, color=color, ms=4, label=f"{label}: Spearman {text}")
        ax.plot([0, 1], [0, 1], color="gray", lw=0.8)
        ax.set_xlim(0, 1.05), ax.set_ylim(0, 1.05)
        names = ROBUST_QUALITY_NAMES[nominal], ROBUST_QUALITY_NAMES[other]
        ax.set_xlabel(f"rank by {names[0]} / grasps (best first)", fontsize=8)
        ax.set_ylabel(f"rank by {names[1]} / grasps", fontsize=8)
        ax.legend(fontsize=6, loc="lower right")
        ax.set_title(f"{names[0]} vs {names[1]}", fontsize=9)
    return (
        _save(fig, out, "robustness_rankings.png"),
        "Robustness: each grasp's rank (best first, over the grasps of its set; ties share the "
        "mean rank) by its nominal Q (the certificate's max(0, q_lower)) against its rank by "
        "the certified worst-case Q over the box (max(0, q_worst_lower), 0 where not proven), "
        "by the Monte-Carlo robust Q (expected_quality: the mean of Q_8^- over draws with the "
        "box's sizes as sigmas) and by the largest scale t of the box that provably holds "
        "(robustness: scale); on the diagonal the ranking is unchanged.",
    )


ROBUST_FIGURES = (robustness_ratio, robustness_radius, robustness_rankings)


def robustness_run(data: dict[str, Any]) -> bool:
    """Whether the robustness part measured any grasp."""
    sets = data.get("robustness", {}).get("sets", {})
    return any(row["summary"]["grasps"] for row in sets.values())
