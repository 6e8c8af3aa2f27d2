"""One section per claim of the paper: the inequalities checked, on how many grasps, worst slack.

A check's slack is ``right-hand side - left-hand side`` of its inequality (or minus the number of
violations for a counting check); it passes when ``slack >= -tolerance``.  A claim passes when
all its checks do.  Everything is computed from the measurements in ``experiments``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt

from ..bounds import error_bound
from ..certify import HULL_ATOL


class Check(TypedDict):
    """One checked inequality (a row of a claim's table)."""

    inequality: str
    n: int
    worst_slack: float
    tolerance: float
    passed: bool


class Claim(TypedDict):
    """One claim of the paper with its checks."""

    claim: str
    statement: str
    method: str
    checks: list[Check]
    grasps: int
    passed: bool


def check(inequality: str, slack: float, n: int, tolerance: float = 0.0) -> Check:
    """One checked inequality: ``passed`` when its worst ``slack >= -tolerance`` (nan fails)."""
    slack = float(slack) + 0.0  # no "-0" in the tables
    return {
        "inequality": inequality,
        "n": int(n),
        "worst_slack": slack,
        "tolerance": float(tolerance),
        "passed": bool(np.isfinite(slack) and slack >= -tolerance),
    }


def _count(inequality: str, violations: int, n: int) -> Check:
    return check(inequality + " (violations counted)", 0.0 - violations, n)


def _claim(key: str, statement: str, method: str, checks: list[Check]) -> Claim:
    return {
        "claim": key,
        "statement": statement,
        "method": method,
        "checks": checks,
        "grasps": max((c["n"] for c in checks), default=0),
        "passed": all(c["passed"] for c in checks),
    }


def _min(values: npt.ArrayLike) -> float:
    values = np.asarray(values, dtype=float)
    return float(values.min()) if values.size else float("nan")


def exact_arrays(exact: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The exact layer's per-grasp data as arrays; ``Q`` bounds from the certified ``q`` bracket."""
    lower = np.asarray(exact["lower"], dtype=float)
    upper = np.asarray(exact["upper"], dtype=float)
    return {
        "lower": lower,
        "upper": upper,
        "Q_lower": np.maximum(lower, 0.0),
        "Q_upper": np.maximum(upper, 0.0),
        "converged": np.asarray(exact["converged"], dtype=bool),
        "radius": np.asarray(exact["radius"], float),
        "sign": np.asarray(exact["sign"], dtype=object),
        "distance": np.array([np.nan if d is None else d for d in exact["distance"]], dtype=float),
        "minnorm": np.asarray(exact["rejected_minnorm"], dtype=bool),
        "paper": np.asarray(exact["rejected_paper"], dtype=bool),
        "outer8": np.asarray(exact["outer8"], dtype=float),
    }


def naive_values(timing: Mapping[str, Any], n: int) -> dict[int, np.ndarray]:
    """``Q_l^-`` per ``l`` (naive Qhull) on the first ``n`` timed grasps."""
    return {
        int(l): np.asarray(row["naive_values"], dtype=float)[:n]
        for l, row in timing["per_edges"].items()
    }


def nearest_edges(q: Mapping[int, object], l: int) -> int:
    """The measured edge count closest to ``l`` (the profiles may not include ``l`` itself)."""
    return min(q, key=lambda k: abs(k - l))


def lemma_3_1(data: Mapping[str, Any]) -> Claim:
    ex = exact_arrays(data["exact"])
    n = len(ex["lower"])
    q = naive_values(data["timing"], n)
    edges = sorted(q)
    nested = [(a, b) for a in edges for b in edges if b > a and b % a == 0]
    upper = data["upper"]
    k = upper["n"]
    plus = {
        int(m): np.maximum(np.asarray(r["q_upper"], dtype=float), 0.0)
        for m, r in upper["per_restarts"].items()
    }
    worst = {l: float((ex["Q_upper"] - q[l]).max()) for l in edges}
    checks = [
        check(
            f"convergence: max_g (Q - Q_l^-) at l = {edges[-1]} <= at l = {edges[0]}",
            worst[edges[0]] - worst[edges[-1]],
            n * 2,
        ),
        check(
            "Q_l^-(g) <= Q(g) <= max(0, certified upper bound on q), every l",
            _min([(ex["Q_upper"] - q[l]).min() for l in edges]),
            n * len(edges),
            HULL_ATOL,
        ),
        check(
            "Q_l^-(g) <= Q_kl^-(g) for nested edge sets (l divides kl): "
            + ", ".join(f"{a}|{b}" for a, b in nested),
            _min([(q[b] - q[a]).min() for a, b in nested]) if nested else float("nan"),
            n * len(nested),
            HULL_ATOL,
        ),
        check(
            "Q(g) <= Q_8^+(g) (Qhull on the circumscribed 8-edge cones): max(0, certified lower) "
            "<= Q_8^+",
            _min(ex["outer8"] - ex["Q_lower"]),
            n,
            HULL_ATOL,
        ),
        check(
            "Q(g) <= Q^+(g) (Algorithm 2, every M): max(0, certified lower bound on q) <= Q^+",
            _min([(p - ex["Q_lower"][:k]).min() for p in plus.values()]),
            k * len(plus),
            HULL_ATOL,
        ),
    ]
    return _claim(
        "Lemma 3.1",
        "0 <= Q_l^-(g) <= Q(g), and Q_l^- -> Q as l grows (uniform edges); with Algorithm 2, "
        "Q_l^- <= Q <= Q^+.",
        f"Naive Qhull Q_l^- for l in {edges} against the certified bracket on q (exact_bracket, "
        "closed to 1e-6) on the same grasps of D(2), mu = 1; nested edge sets compared directly.",
        checks,
    )


def lemma_3_2(data: Mapping[str, Any]) -> Claim:
    ex = exact_arrays(data["exact"])
    n = len(ex["lower"])
    q = naive_values(data["timing"], n)
    slack = [(error_bound(ex["radius"], l, 1.0) - (ex["Q_upper"] - q[l])).min() for l in sorted(q)]
    ref = data["reference"]
    idx = np.asarray(ref["index"], dtype=int)
    ref_values = np.asarray(ref["values"], dtype=float)
    l_ref = int(ref["edges"])
    ref_slack = (
        (error_bound(ex["radius"][idx], l_ref, 1.0) - (ex["Q_upper"][idx] - ref_values)).min()
        if idx.size
        else float("nan")
    )
    checks = [
        check(
            "Q(g) - Q_l^-(g) <= Err(r_g, l) = mu (1 + r_g)(1 - cos(pi/l)), r_g = max ||c_i - z||, "
            "every l",
            _min(slack),
            n * len(q),
            HULL_ATOL,
        ),
        check(
            f"Q(g) - Q_{l_ref}^-(g) <= Err(r_g, {l_ref}) (the paper's ground truth)",
            ref_slack,
            idx.size,
            HULL_ATOL,
        ),
    ]
    return _claim(
        "Lemma 3.2",
        "Err(r, l) = max |Q_l^-(g) - Q(g)| over grasps with ||c_i - z|| <= r is at most "
        "mu (1 + r)(1 - cos(pi / l)).",
        "Per grasp, the certified upper bound on Q minus Q_l^- against the bound at that grasp's "
        "own radius.",
        checks,
    )


def theorem_3_3(data: Mapping[str, Any]) -> Claim:
    co, f3 = data["continuity"], data["fig3"]
    jump, move = co["edge_jump"][-1], co["edge_move"][-1]
    limits = {k: np.asarray(v, dtype=float) for k, v in f3["limits"].items()}
    spread = max(float(v.max() - v.min()) for v in limits.values()) + 1e-12
    means = np.array([v.mean() for v in limits.values()])
    gaps = np.abs(means[:, None] - means[None, :])[np.triu_indices(len(means), 1)]
    checks = [
        check(
            f"the first edge approaching -e3 from theta = {co['theta'][0]:.3f} and "
            f"{co['theta'][1]:.3f} stays apart: jump at eps = {co['eps'][-1]:g} >= half the "
            f"predicted {co['predicted_jump']:.4f}",
            jump - 0.5 * co["predicted_jump"],
            len(co["eps"]),
        ),
        check(
            "along one approach the edge settles: |f(eps) - f(eps/10)| <= 1e-6 at the smallest eps",
            1e-6 - move,
            len(co["eps"]),
        ),
        check(
            "Fig. 3: the limits of Q_3 along the three approaches differ by more than 100x their "
            "spread",
            float(gaps.min()) - 100 * spread,
            len(limits) * len(f3["near_zero"]),
        ),
    ]
    return _claim(
        "Theorem 3.3",
        "No continuous edge assignment f(n) in C(n) exists on the whole sphere (hairy ball); "
        "so every implementation of Q_l^- has a discontinuity somewhere.",
        "The assignment R(n) in use is discontinuous at -e3: its edges approached along two "
        "directions converge to different limits, and Q_3 of the Fig. 3 grasp has "
        "direction-dependent limits.",
        checks,
    )


def lemma_3_4(data: Mapping[str, Any]) -> Claim:
    co, f3 = data["continuity"], data["fig3"]
    rel = np.asarray(co["quotient_rel_diff"], dtype=float)
    limits = {k: np.asarray(v, dtype=float) for k, v in f3["limits"].items()}
    spread = max(float(v.max() - v.min()) for v in limits.values()) + 1e-12
    checks = [
        check(
            "away from -e3 (n_z >= -0.9): |dq(1e-5) - dq(1e-7)| <= 1e-3 dq, dq(s) = ||R(n') - "
            "R(n)|| / s",
            1e-3 - rel.max(),
            rel.size,
        ),
        check(
            "at -e3, R(-e3) = diag(1, -1, -1) is the theta = pi/2 limit: |Q_3(eps = 0) - lim| <= "
            "spread",
            spread - abs(f3["at_pole"] - limits["pi/2"].mean()),
            len(limits["pi/2"]),
        ),
    ]
    return _claim(
        "Lemma 3.4",
        "n -> F_l(n) is continuous on the sphere punctured at (0, 0, -1) and discontinuous there.",
        "Difference quotients of R(n) at two step sizes on random normals; the pole's value "
        "against the limits of Fig. 3.",
        checks,
    )


def lemma_3_5(data: Mapping[str, Any]) -> Claim:
    d = data["lemma35"]
    diff = np.asarray(d["closed_minus_sampled"], dtype=float)
    sag = np.asarray(d["sag"], dtype=float)
    socp_diff = np.array([np.nan if x is None else x for x in d["socp_diff"]], dtype=float)
    checks = [
        check(
            "closed form >= every sampled circle point: h - max_k <w(f_k), u> >= 0",
            diff.min(),
            diff.size,
            1e-12,
        ),
        check(
            "closed form <= sampled maximum + chord sag mu |n x v| (1 - cos(pi/K)), K = 4096",
            (sag - diff).min(),
            diff.size,
            1e-12,
        ),
        check(
            "|closed form - SOCP max <u, G F>| <= 1e-7", 1e-7 - np.max(socp_diff), socp_diff.size
        ),
    ]
    return _claim(
        "Lemma 3.5",
        "sup over C(n) of <x, w> = <n, w> + mu ||n x w||; hence h_Wi(a, b) = <n_i, v> + "
        "mu ||n_i x v||, v = a + b x (c_i - z).",
        "Random grasps of D(2) and unit directions: closed form against 4096 points per circle and "
        "against the exact SOCP (Clarabel).",
        checks,
    )


def theorem_3_6(data: Mapping[str, Any]) -> Claim:
    lip = data["lipschitz"]
    pairs = lip["pairs"]
    slack = [p["L"] * p["d"] - p["gap"] for p in pairs]
    tr, fw = lip["translation"], lip["forward"]
    ex = exact_arrays(data["exact"])
    contradictions = int(
        np.sum((ex["lower"] > 0) & (ex["sign"] == "negative"))
        + np.sum((ex["upper"] < 0) & (ex["sign"] == "positive"))
    )
    checks = [
        check(
            "|q(g) - q(g')| <= L d(g, g'), L = (1 + mu)(1 + r): max(up - lo', up' - lo) <= L d",
            _min(slack),
            len(pairs),
            HULL_ATOL,
        ),
        check(
            "translation invariance: |Q_8^-(g + t) - Q_8^-(g)| <= 1e-9",
            1e-9 - tr["q8_diff"],
            tr["n"],
        ),
        check(
            "translation invariance: |h_S(g + t)(u) - h_S(g)(u)| <= 1e-9",
            1e-9 - tr["h_diff"],
            tr["n"],
        ),
        _count(
            "q = min over |u| = 1 of h_S(u): the sign of the certified bracket agrees with the "
            "SOCP force-closure margin",
            contradictions,
            len(ex["lower"]),
        ),
        _count(
            "grasps within the certified radius lower/L of a stable certificate keep a positive "
            "margin",
            fw["neighbours"] - fw["kept_positive"] + fw["unverified"],
            fw["neighbours"],
        ),
    ]
    return _claim(
        "Theorem 3.6",
        "q(g) = min over |u| = 1 of max_i h_Wi(g)(u); q is translation invariant and "
        "Lipschitz: |q(g) - q(g')| <= (1 + mu)(1 + r) d(g, g').",
        "Nearby pairs (steps 1e-3, 1e-2, 1e-1) with certified brackets on both; common "
        "translations; neighbours of certified stable grasps checked by the SOCP margin.",
        checks,
    )


def lemma_3_7(data: Mapping[str, Any]) -> Claim:
    ex = exact_arrays(data["exact"])
    n = len(ex["lower"])
    q = naive_values(data["timing"], n)
    rej = data["rejection"]
    last = {m: rows[-1] for m, rows in rej["curves"].items()}
    l8 = nearest_edges(q, 8)
    checks: list[Check] = []
    for method in ("paper", "minnorm"):
        r = ex[method]
        checks += [
            check(
                f"{method}: rejected (h_S(u) < 0) => Q_l^-(g) = 0 for every l: max Q_l^- over "
                "rejected",
                -max((float(q[l][r].max()) if r.any() else 0.0) for l in q),
                int(r.sum()),
            ),
            _count(
                f"{method}: rejected => dist(0, S) > 0 (SOCP)",
                int(np.sum(r & ~(ex["distance"] > 0))),
                int(r.sum()),
            ),
            _count(
                f"{method}: Q_{l8}^- > 1e-6 => not rejected", int(np.sum(r & (q[l8] > 1e-6))), n
            ),
            _count(
                f"{method} on U': rejected => dist(0, S) > 0 (SOCP)",
                sum(row["rejected_not_separated"] for row in rej["curves"][method]),
                rej["n"],
            ),
        ]
    checks.append(
        _count(
            f"min-norm on U' at N = {last['minnorm']['N']}: every grasp with q < -1e-6 has a "
            "witness",
            rej["strict"] - last["minnorm"]["rejected_strict"],
            rej["strict"],
        )
    )
    return _claim(
        "Lemma 3.7",
        "q(g) >= 0 iff min over |u| <= 1 of h_S(g)(u) = 0; so h_S(u) < 0 proves q < 0 "
        "(Algorithm 1 rejects on it).",
        "Both rejection methods (the paper's Algorithm 1 with N = 400, the min-norm point) against "
        "Qhull and the SOCP distance; on U' the min-norm method must find every strictly unstable "
        "grasp.",
        checks,
    )


def all_claims(data: Mapping[str, Any]) -> list[Claim]:
    """The report's claims in the paper's order."""
    return [
        lemma_3_1(data),
        lemma_3_2(data),
        theorem_3_3(data),
        lemma_3_4(data),
        lemma_3_5(data),
        theorem_3_6(data),
        lemma_3_7(data),
    ]


def cross_check(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Rows ``method A vs method B``: grasps compared, agreements, violations of a proven bound."""
    ex = exact_arrays(data["exact"])
    n = len(ex["lower"])
    q = naive_values(data["timing"], n)
    l8 = nearest_edges(q, 8)
    positive = ex["sign"] == "positive"
    negative = ex["sign"] == "negative"
    rows: list[dict[str, Any]] = []

    def row(
        name: str, compared: np.ndarray, agree: np.ndarray, violate: np.ndarray, note: str
    ) -> None:
        rows.append(
            {
                "comparison": name,
                "grasps": int(compared.sum()),
                "agree": int((agree & compared).sum()),
                "violations": int((violate & compared).sum()),
                "note": note,
            }
        )

    everyone = np.ones(n, dtype=bool)
    row(
        f"Qhull Q_{l8}^- > 1e-6 vs SOCP force-closure sign",
        everyone,
        (q[l8] > 1e-6) == positive,
        (q[l8] > 1e-6) & ~positive,
        "Q_l^- > 0 needs q > 0 (Lemma 3.1); q > 0 with Q_l^- = 0 is allowed",
    )
    for method in ("paper", "minnorm"):
        row(
            f"subgradient ({method}) rejection vs SOCP sign",
            everyone,
            ex[method] == negative,
            ex[method] & ~negative,
            "a witness needs q < 0 (Lemma 3.7); unrejected q < 0 is allowed",
        )
    row(
        "certified bracket vs SOCP sign",
        ex["converged"],
        ((ex["lower"] > 0) & positive)
        | ((ex["upper"] < 0) & negative)
        | ((ex["lower"] <= 0) & (ex["upper"] >= 0)),
        ((ex["lower"] > 0) & negative) | ((ex["upper"] < 0) & positive),
        "contradicting signs are violations",
    )
    worst = np.max([q[l] - ex["Q_upper"] for l in q], axis=0)
    row(
        "certified bracket vs Qhull Q_l^- (every l)",
        everyone,
        worst <= HULL_ATOL,
        worst > HULL_ATOL,
        "Q_l^- <= Q (Lemma 3.1)",
    )
    row(
        "certified bracket vs Qhull Q_8^+ (circumscribed cones)",
        everyone,
        ex["outer8"] >= ex["Q_lower"] - HULL_ATOL,
        ex["outer8"] < ex["Q_lower"] - HULL_ATOL,
        "Q <= Q_l^+",
    )
    upper = data["upper"]
    k = upper["n"]
    plus = np.min(
        [np.maximum(np.asarray(r["q_upper"], float), 0) for r in upper["per_restarts"].values()],
        axis=0,
    )
    row(
        "certified bracket vs Algorithm 2 Q^+",
        np.ones(k, dtype=bool),
        plus >= ex["Q_lower"][:k] - HULL_ATOL,
        plus < ex["Q_lower"][:k] - HULL_ATOL,
        "Q <= Q^+",
    )
    dist_q = -ex["distance"]
    unstable = ex["upper"] < 0
    row(
        "certified bracket vs SOCP distance (q < 0)",
        unstable,
        (dist_q >= ex["lower"] - 1e-7) & (dist_q <= ex["upper"] + 1e-7),
        (dist_q < ex["lower"] - 1e-7) | (dist_q > ex["upper"] + 1e-7),
        "q = -dist(0, S) where q < 0",
    )
    timing = data["timing"]["per_edges"]
    unequal = sum(r["unequal"] for r in timing.values())
    total = data["timing"]["n"] * len(timing)
    rows.append(
        {
            "comparison": "pipeline vs naive Q_l^- (every l)",
            "grasps": total,
            "agree": total - unequal,
            "violations": unequal,
            "note": "values must be equal",
        }
    )
    return rows
