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

from .. import model as contact_model
from ..bounds import error_bound
from ..certify import HULL_ATOL
from ..tolerances import tol
from .experiments import friction_arrays, model_batch
from .profiles import QUOTIENT_STEPS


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


def sci(x: float) -> str:
    """``x`` as the tables write a power of ten: ``1e-7`` (Python's ``repr`` says ``1e-07``)."""
    mantissa, exponent = f"{x:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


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
    spread = max(float(v.max() - v.min()) for v in limits.values()) + tol.report_spread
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
            "along one approach the edge settles: |f(eps) - f(eps/10)| <= "
            f"{sci(tol.report_settle)} at the smallest eps",
            tol.report_settle - move,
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
    spread = max(float(v.max() - v.min()) for v in limits.values()) + tol.report_spread
    checks = [
        check(
            f"away from -e3 (n_z >= -0.9): |dq({sci(QUOTIENT_STEPS[0])}) - "
            f"dq({sci(QUOTIENT_STEPS[1])})| <= {sci(tol.report_quotient)} dq, dq(s) = ||R(n') - "
            "R(n)|| / s",
            tol.report_quotient - rel.max(),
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
            tol.report_roundoff,
        ),
        check(
            "closed form <= sampled maximum + chord sag mu |n x v| (1 - cos(pi/K)), K = 4096",
            (sag - diff).min(),
            diff.size,
            tol.report_roundoff,
        ),
        check(
            f"|closed form - SOCP max <u, G F>| <= {sci(tol.report_socp)}",
            tol.report_socp - np.max(socp_diff),
            socp_diff.size,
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
            f"translation invariance: |Q_8^-(g + t) - Q_8^-(g)| <= {sci(tol.report_translation)}",
            tol.report_translation - tr["q8_diff"],
            tr["n"],
        ),
        check(
            f"translation invariance: |h_S(g + t)(u) - h_S(g)(u)| <= {sci(tol.report_translation)}",
            tol.report_translation - tr["h_diff"],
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
                f"{method}: Q_{l8}^- > {sci(tol.bracket)} => not rejected",
                int(np.sum(r & (q[l8] > tol.bracket))),
                n,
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


def paper_claims(data: Mapping[str, Any]) -> list[Claim]:
    """The paper's claims in its order."""
    return [
        lemma_3_1(data),
        lemma_3_2(data),
        theorem_3_3(data),
        lemma_3_4(data),
        lemma_3_5(data),
        theorem_3_6(data),
        lemma_3_7(data),
    ]


# --- beyond the paper: contact models and metrics -------------------------------------------------

#: The title of the report's part on the other contact models, and the names of its claims.
MODEL_PART = "Beyond the paper: contact models and metrics"
MODEL_CLAIMS = ("Error bound per model", "Lipschitz constant per model", "Relations between models")


def _case_model(case: Mapping[str, Any]) -> contact_model.Model:
    return contact_model.Model(case["metric"], float(case["torque_scale"]))


def _brackets(row: Mapping[str, Any], near: bool = False) -> tuple[np.ndarray, np.ndarray]:
    key = "_near" if near else ""
    return (
        np.asarray(row["lower" + key], dtype=float),
        np.asarray(row["upper" + key], dtype=float),
    )


def _max(values: npt.ArrayLike) -> float:
    values = np.asarray(values, dtype=float)
    return float(values.max()) if values.size else float("nan")


def _batches(d: Mapping[str, Any]) -> dict[str, Any]:
    """The stored grasps under each model case's physics."""
    contacts = np.asarray(d["contacts"], dtype=float)
    normals = np.asarray(d["normals"], dtype=float)
    return {name: model_batch(contacts, normals, case) for name, case in d["spec"].items()}


def error_shares(data: Mapping[str, Any]) -> dict[str, float]:
    """Per model, the largest ``(Q_upper - Q_l^-) / Err`` over its grasps and ``l``: how much of
    the bound the measurements use (a bound tighter by a factor above this would fail)."""
    d = data["models"]
    batches = _batches(d)
    shares = {}
    for name, case in d["spec"].items():
        q_up = np.maximum(_brackets(d["cases"][name])[1], 0.0)
        ratios = []
        for l in case["edges"]:
            err = contact_model.error_bounds(batches[name], _case_model(case), int(l))
            gap = q_up - np.asarray(d["cases"][name]["q_lower"][str(l)], dtype=float)
            ratios.append(_max(gap / err))
        shares[name] = max(ratios)
    return shares


def error_bound_per_model(data: Mapping[str, Any]) -> Claim:
    """Lemma 3.2's analogue for every model: ``0 <= Q - Q_l^- <= Err`` (``model.error_bounds``)."""
    d = data["models"]
    n = int(d["n"])
    batches = _batches(d)
    checks: list[Check] = []
    inscribed: list[float] = []
    count = 0
    for name, case in d["spec"].items():
        row = d["cases"][name]
        q_up = np.maximum(_brackets(row)[1], 0.0)
        edges = [int(l) for l in case["edges"]]
        slack = []
        for l in edges:
            q_l = np.asarray(row["q_lower"][str(l)], dtype=float)
            err = contact_model.error_bounds(batches[name], _case_model(case), l)
            slack.append(_min(err - (q_up - q_l)))
            inscribed.append(_min(q_up - q_l))
        count += n * len(edges)
        checks.append(
            check(
                f"{name}: Q - Q_l^- <= Err, l in {edges}: max(0, certified upper on q) - Q_l^- "
                "<= Err",
                _min(slack),
                n * len(edges),
                HULL_ATOL,
            )
        )
    checks.append(
        check(
            "every model: Q_l^- <= Q: Q_l^- <= max(0, certified upper on q), every l",
            _min(inscribed),
            count,
            HULL_ATOL,
        )
    )
    shares = error_shares(data)
    worst = max(shares, key=lambda k: shares[k])
    return _claim(
        MODEL_CLAIMS[0],
        "For every contact model, 0 <= Q(g) - Q_l^-(g) <= Err(g, l) = max_i (1 - rho_i)(mu_i "
        "(1 + lambda r_i) + gamma_i lambda) (L1; Linf: the sum over i), r_i = ||c_i - z||, "
        "rho_i the inradius of contact i's samples (cos(pi / l) in a grasp of hard contacts, "
        "the sampled ball's in a grasp with soft fingers; model.error_bounds).",
        f"{n} grasps of D(2) under each model ("
        + "; ".join(_case_text(k, c) for k, c in d["spec"].items())
        + "): Qhull Q_l^- against the upper end of the certified bracket on the model's q "
        "(exact_bracket, closed to 1e-6), so Q - Q_l^- <= Q_upper - Q_l^- <= Err is checked, "
        f"which is stricter than the claim. The largest measured Q_upper - Q_l^- is "
        f"{100 * shares[worst]:.0f}% of Err ({worst}); per model: "
        + ", ".join(f"{k} {100 * v:.0f}%" for k, v in shares.items())
        + ". So the check catches a bound wrong by more than that factor, not one a little too "
        "tight.",
        checks,
    )


def _case_text(name: str, case: Mapping[str, Any]) -> str:
    edges = ", ".join(str(l) for l in case["edges"])
    mu = np.atleast_1d(np.asarray(case["mu"], dtype=float))
    mu_text = f"{mu[0]:g}" if mu.size == 1 else "(" + ", ".join(f"{x:g}" for x in mu) + ")"
    return (
        f"{name}: metric {case['metric']}, mu {mu_text}, gamma {case['torsion']:g}, "
        f"lambda {case['torque_scale']:g}, l = {edges}"
    )


def lipschitz_shares(data: Mapping[str, Any]) -> dict[str, float]:
    """Per model, the largest ``max(up - lo', up' - lo) / (L d)`` over the pairs."""
    d = data["models"]
    batches = _batches(d)
    dist = np.asarray(d["distance"], dtype=float)
    out = {}
    for name, case in d["spec"].items():
        gap = _pair_gaps(d["cases"][name])
        lip = contact_model.lipschitz_constants(batches[name], _case_model(case))
        out[name] = _max(gap / (lip * dist))
    return out


def _pair_gaps(row: Mapping[str, Any]) -> np.ndarray:
    """``max(up - lo', up' - lo) >= |q - q'|`` per pair (``q ∈ [lo, up]``, ``q' ∈ [lo', up']``)."""
    lo, up = _brackets(row)
    lo2, up2 = _brackets(row, near=True)
    return np.asarray(np.maximum(up - lo2, up2 - lo))


def lipschitz_per_model(data: Mapping[str, Any]) -> Claim:
    """Theorem 3.6's analogue for every model (``model.lipschitz_constants``)."""
    d = data["models"]
    n = int(d["n"])
    batches = _batches(d)
    dist = np.asarray(d["distance"], dtype=float)
    checks: list[Check] = []
    converged = 0
    for name, case in d["spec"].items():
        row = d["cases"][name]
        lip = contact_model.lipschitz_constants(batches[name], _case_model(case))
        converged += int(
            np.sum(np.asarray(row["converged"], bool) & np.asarray(row["converged_near"], bool))
        )
        checks.append(
            check(
                f"{name}: |q(g) - q(g')| <= L d(g, g'): max(up - lo', up' - lo) <= L d",
                _min(lip * dist - _pair_gaps(row)),
                n,
                HULL_ATOL,
            )
        )
    shares = lipschitz_shares(data)
    worst = max(shares, key=lambda k: shares[k])
    steps = ", ".join(f"{s:g}" for s in d["steps"])
    return _claim(
        MODEL_CLAIMS[1],
        "For every contact model, the signed q is Lipschitz: |q(g) - q(g')| <= L d(g, g') with "
        "L = max_i max((1 + mu_i)(1 + lambda r_i) + gamma_i lambda, (1 + mu_i) lambda), r_i the "
        "contacts' distances of g (model.lipschitz_constants), d the paper's distance.",
        f"Each of the {n} grasps against a perturbed neighbour (steps {steps}, cycled; the same "
        "neighbour under every model), both bracketed by exact_bracket under the model, the "
        f"grasp to 1e-6 and its neighbour to {d['neighbour_tol']:g} ({converged} of "
        f"{n * len(d['spec'])} pairs closed on both sides). Since "
        "q ∈ [lo, up] and q' ∈ [lo', up'], |q - q'| <= max(up - lo', up' - lo) = |mid - mid'| + "
        "(w + w') / 2, and that upper bound is checked against L d (stricter than the claim). "
        f"The largest measured bound on |q - q'| is {100 * shares[worst]:.1f}% of L d "
        f"({worst}).",
        checks,
    )


def relations_between_models(data: Mapping[str, Any]) -> Claim:
    """``Q_1 <= Q_inf <= m Q_1``, ``q_soft >= q_hard``, force closure independent of the metric
    and the torque scale, and the torque-scale identity of ``Q_l^-``."""
    d = data["models"]
    n = int(d["n"])
    m = int(np.shape(d["contacts"])[1])
    cases = d["cases"]
    lo1, up1 = _brackets(cases["L1 hard"])
    loi, upi = _brackets(cases["Linf hard"])
    los, ups = _brackets(cases["L1 soft gamma = 0.3"])
    same_physics = ("L1 hard", "L1 hard lambda = 0.3", "Linf hard")
    lows = np.array([_brackets(cases[k])[0] for k in same_physics])
    ups_ = np.array([_brackets(cases[k])[1] for k in same_physics])
    contradictions = int(np.sum((lows > HULL_ATOL).any(axis=0) & (ups_ < -HULL_ATOL).any(axis=0)))
    identity = d["identity"]
    diffs = [
        np.abs(np.asarray(r["scaled"], float) - np.asarray(r["moved"], float))
        for r in identity.values()
    ]
    lam = float(d["identity_scale"])
    q1_lo, q1_up = np.maximum(lo1, 0.0), np.maximum(up1, 0.0)
    qi_lo, qi_up = np.maximum(loi, 0.0), np.maximum(upi, 0.0)
    checks = [
        check(
            "Q_1 <= Q_inf (hard contacts): max(0, upper on q_inf) - max(0, lower on q_1) >= 0",
            _min(qi_up - q1_lo),
            n,
            HULL_ATOL,
        ),
        check(
            f"Q_inf <= m Q_1, m = {m}: m max(0, upper on q_1) - max(0, lower on q_inf) >= 0",
            _min(m * q1_up - qi_lo),
            n,
            HULL_ATOL,
        ),
        check(
            "soft fingers hold more: q_soft >= q_hard (signed, gamma = 0.3 vs 0, L1): upper on "
            "q_soft - lower on q_hard >= 0",
            _min(ups - lo1),
            n,
            HULL_ATOL,
        ),
        _count(
            "force closure does not depend on the metric or the torque scale: no grasp with a "
            "bracket above 0 under one of " + ", ".join(same_physics) + " and below 0 under "
            "another",
            contradictions,
            n,
        ),
        check(
            f"torque scale lambda = {lam:g} is the unscaled model on contacts z + lambda (c - z) "
            "(soft fingers: torsion lambda gamma): |signed Q_l^- difference| <= "
            f"{sci(tol.report_roundoff)} (" + "; ".join(identity) + ")",
            tol.report_roundoff - max(_max(x) for x in diffs),
            sum(x.size for x in diffs),
        ),
    ]
    return _claim(
        MODEL_CLAIMS[2],
        "S_1 ⊆ S_inf ⊆ m conv({0} ∪ S_1) gives Q_1 <= Q_inf <= m Q_1; a soft finger's wrench "
        "set contains the hard contact's, so q_soft >= q_hard; S_1 and S_inf span the same "
        "cone and the torque scale is an invertible linear map of wrench space, so force "
        "closure depends on neither; and scaling torques by lambda is moving the contacts to "
        "z + lambda (c - z) (soft fingers: with torsion lambda gamma).",
        f"The certified brackets of the first two claims' {n} grasps: a relation check fails "
        "only if the brackets prove the relation false, and the brackets are closed to 1e-6, "
        "so no violation larger than that can hide. A bracket's ends are floating-point "
        "numbers (Qhull facet distances, closed-form support values), off by about 1e-15 "
        "where q is 0, so the brackets prove a relation false, and a bracket proves a sign, "
        f"only beyond {HULL_ATOL:g} (tol.hull_check, as in the Lipschitz claim); the identity "
        "compares signed Qhull values (quality_lower with torque_scale against the moved "
        "contacts) at the l listed.",
        checks,
    )


def model_claims(data: Mapping[str, Any]) -> list[Claim]:
    """The claims of the part beyond the paper (``MODEL_CLAIMS``)."""
    return [
        error_bound_per_model(data),
        lipschitz_per_model(data),
        relations_between_models(data),
    ]


# --- beyond the paper: real objects (YCB) ---------------------------------------------------------

#: The title of the report's part on real objects, and the names of its claims.
OBJECT_PART = "Beyond the paper: real objects (YCB)"
OBJECT_CLAIMS = ("Torque conventions on objects", "Minimum friction on objects")


def objects_run(data: Mapping[str, Any]) -> bool:
    """Whether the real-objects section was measured (it needs the ``objects`` extra)."""
    return bool(data.get("objects", {}).get("run"))


def _object_rows(data: Mapping[str, Any], kind: str) -> list[tuple[str, Mapping[str, Any]]]:
    """``(object, its data)`` for every object of the section, and ``kind``'s row of each."""
    return [(name, row) for name, row in data["objects"]["objects"].items() if kind in row]


def _convention_slacks(row: Mapping[str, Any], scales: Mapping[str, float]) -> dict[str, Any]:
    """Per kind row: the worst slack of ``Q_b >= min(1, rho) Q_a`` and ``Q_b <= max(1, rho)
    Q_a`` (``rho = lambda_b / lambda_a``) over every pair of conventions, and how many grasps
    are stable under one convention of a pair and not the other."""
    names = list(row["values"])
    low, high, flips, n = [], [], 0, 0
    for x, a in enumerate(names):
        for b in names[x + 1 :]:
            qa = np.asarray(row["values"][a], dtype=float)
            qb = np.asarray(row["values"][b], dtype=float)
            rho = scales[b] / scales[a]
            some = (qa > 0) | (qb > 0)  # elsewhere both sides are 0
            low.append(_min(qb[some] - min(1.0, rho) * qa[some]) if some.any() else 0.0)
            high.append(_min(max(1.0, rho) * qa[some] - qb[some]) if some.any() else 0.0)
            flips += int(np.sum((qa > 0) != (qb > 0)))
            n += qa.size
    return {"low": _min(low), "high": _min(high), "flips": flips, "n": n}


def torque_conventions_on_objects(data: Mapping[str, Any]) -> Claim:
    """The torque scale is a linear map of wrench space: force closure is kept, ``Q`` scaled
    within the map's singular values."""
    d = data["objects"]
    checks: list[Check] = []
    counts = []
    for kind in d["kinds"]:
        parts = [
            _convention_slacks(row[kind], row["info"]["torque_scales"])
            for _, row in _object_rows(data, kind)
        ]
        n = sum(p["n"] for p in parts)
        counts.append(n)
        checks += [
            check(
                f"{kind}: Q_{d['edges']}^-(lambda_b) >= min(1, rho) Q_{d['edges']}^-(lambda_a), "
                "rho = lambda_b / lambda_a, every pair of conventions",
                _min([p["low"] for p in parts]),
                n,
                HULL_ATOL,
            ),
            check(
                f"{kind}: Q_{d['edges']}^-(lambda_b) <= max(1, rho) Q_{d['edges']}^-(lambda_a)",
                _min([p["high"] for p in parts]),
                n,
                HULL_ATOL,
            ),
            _count(
                f"{kind}: Q_{d['edges']}^- > 0 under one convention iff under every other",
                sum(p["flips"] for p in parts),
                n,
            ),
        ]
    objects = list(d["objects"])
    return _claim(
        OBJECT_CLAIMS[0],
        "A torque scale lambda maps each wrench (f, tau) to (f, lambda tau): the linear map "
        "D = diag(I, lambda I), so the scaled wrench set and its inscribed polytope are D times "
        "the unscaled ones. Between two conventions lambda_a and lambda_b the map is "
        "diag(I, rho I), rho = lambda_b / lambda_a, with singular values 1 and rho: a grasp is "
        "stable (Q_l^- > 0) under both or neither, and min(1, rho) Q_l^-(lambda_a) <= "
        "Q_l^-(lambda_b) <= max(1, rho) Q_l^-(lambda_a). A change of convention can reorder "
        "grasps only through where in that interval each grasp's ratio falls.",
        f"The section's grasps on {len(objects)} YCB objects ({', '.join(objects)}): Q_"
        f"{d['edges']}^- by the pipeline (evaluate) under each of the conventions "
        f"{', '.join(d['conventions'])} (GraspObject.torque_scale: 1, 1 / max radius, 1 / median "
        "bounding-box extent), every pair compared grasp by grasp ("
        + ", ".join(f"{k} {n}" for k, n in zip(d["kinds"], counts))
        + " grasp-pairs; the worst slack of the bounds is over the grasps stable under either, "
        "elsewhere both sides are 0).",
        checks,
    )


def minimum_friction_on_objects(data: Mapping[str, Any]) -> Claim:
    """The certified minimum friction against its evidence, the force-closure SOCP and
    ``Q_8^-``."""
    d = data["objects"]
    mu, edges = float(d["mu"]), int(d["edges"])
    shrink = float(np.cos(np.pi / edges))
    unverified = total = 0
    above_bad = below_bad = socp_n = above_open = below_open = 0
    positive_bad = positive_n = 0
    hard_bad = hard_n = 0
    for kind in d["kinds"]:
        for _, row in _object_rows(data, kind):
            r = row[kind]
            f = friction_arrays(r["friction"])
            k = len(f["status"])
            q = np.asarray(r["values"][d["conventions"][0]], dtype=float)[:k]
            total += k
            unverified += int(np.sum(~f["verified"]))
            above = [a for a in r["friction"]["socp_above"] if a is not None]
            below = [b for b in r["friction"]["socp_below"] if b is not None]
            socp_n += len(above)
            above_bad += sum(a == "negative" for a in above)
            below_bad += sum(b == "positive" for b in below)
            above_open += sum(a == "undecided" for a in above)
            below_open += sum(b == "undecided" for b in below)
            positive_n += k
            positive_bad += int(np.sum((q > 0) & ~(f["lower"] < mu)))
            if kind == "surface":
                hard_n += k
                hard_bad += int(np.sum((f["upper"] < mu * shrink) & ~(q > 0)))
    checks = [
        _count(
            "every bracket re-checks without a solver (verify_min_friction: the witness exactly, "
            "the internal forces with their round-off charge)",
            unverified,
            total,
        ),
        _count(
            "force closure just above: the SOCP margin is not negative at upper + 2 tol "
            f"(positive on {socp_n - above_bad - above_open}, within MARGIN_TOL of 0 on "
            f"{above_open})",
            above_bad,
            socp_n,
        ),
        _count(
            "not force closure just below: the SOCP margin is not positive at lower - 2 tol "
            f"(negative on {socp_n - below_bad - below_open}, within MARGIN_TOL of 0 on "
            f"{below_open})",
            below_bad,
            socp_n,
        ),
        _count(
            f"Q_{edges}^- > 0 at mu = {mu:g} => mu* < mu: lower < mu",
            positive_bad,
            positive_n,
        ),
        _count(
            f"hard contacts (surface grasps): mu* < mu cos(pi/{edges}) => Q_{edges}^- > 0: "
            f"upper < {mu * shrink:.4f} => Q_{edges}^- > 0",
            hard_bad,
            hard_n,
        ),
    ]
    return _claim(
        OBJECT_CLAIMS[1],
        "min_friction(g) brackets the least friction for force closure, lower <= mu* < upper, "
        "with evidence at both ends (a separating witness at lower, internal forces strictly "
        "inside the cones at upper); force closure holds exactly for mu > mu*. Hence (Lemma "
        "3.1) Q_l^- > 0 at friction mu implies mu* < mu, and for hard contacts, whose inscribed "
        "l-gon of radius mu contains the cone of friction mu cos(pi / l), mu* < mu cos(pi / l) "
        "implies Q_l^- > 0.",
        f"The first grasps of each kind and object ({total} in all) bracketed to 1e-6 by "
        f"min_friction; each bracket re-checked by verify_min_friction; on {socp_n} of them "
        "(closed brackets with lower >= 4 tol) the force-closure SOCP (Clarabel, independent of "
        "the evidence) asked just beyond both ends; and each bracket set against the same "
        f"grasp's Q_{edges}^- at mu = {mu:g} (the unit convention; by the claim above the sign "
        "is the same under every convention).",
        checks,
    )


def object_claims(data: Mapping[str, Any]) -> list[Claim]:
    """The claims of the real-objects part (``OBJECT_CLAIMS``), none when it was not run."""
    if not objects_run(data):
        return []
    return [torque_conventions_on_objects(data), minimum_friction_on_objects(data)]


def all_claims(data: Mapping[str, Any]) -> list[Claim]:
    """The report's claims: the paper's in its order, then the parts on contact models and on
    real objects."""
    return paper_claims(data) + model_claims(data) + object_claims(data)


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
        f"Qhull Q_{l8}^- > {sci(tol.bracket)} vs SOCP force-closure sign",
        everyone,
        (q[l8] > tol.bracket) == positive,
        (q[l8] > tol.bracket) & ~positive,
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
        (dist_q >= ex["lower"] - tol.report_socp) & (dist_q <= ex["upper"] + tol.report_socp),
        (dist_q < ex["lower"] - tol.report_socp) | (dist_q > ex["upper"] + tol.report_socp),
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
