"""The stability radius bracketed: ``upper / lower`` of ``robustness(g)`` and its time against
``certify(g)``, on the stable grasps of D(2).

    python benchmarks/robustness.py [--quick] [--n 40] [--seed 0] [--box]
                                    [--position 0.08] [--normal-deg 5] [--friction 0.2]

For mu = 1 and mu = 0.5, the grasps are the first ``--n`` (8 with ``--quick``) of
``sample_grasps(POOL, m=3, r=2.0, mu=MU, seed=S)`` whose ``certify(g).verdict`` is ``"stable"``
(screened in chunks with ``evaluate(certified=True)``, which gives certify's verdicts; the timed
``certify(g)`` confirms each).  Indices below are into that pool, so ``sample_grasps(POOL, ...,
seed=S)[index]`` is the grasp.  The draw does not depend on ``mu``: the grasps of mu = 0.5 are
geometries that are also drawn (and stable) at mu = 1.

(a) the distribution of ``upper / lower`` (``result.ratio``) with the issue's goal (median <= 2,
    at most 4 on 95% of the grasps), and, for comparison, of ``upper / global_radius`` (Theorem
    3.6's ``|q| / L``, today's certified radius) and ``lower / global_radius`` (how much larger
    the new certified radius is); a failed attack (``upper = inf``) is counted, not ranked;
(b) the time of one ``robustness(g)`` against one ``certify(g)`` on the same grasp, alternating in
    the same run (the machine is shared and noisy: compare ratios, not seconds); goal within 10x;
(c) with ``--box``, ``robustness(g, position, normal, friction)`` (the box is in D(2)'s units:
    reading the ball of radius 2 as an object 10 cm across, 1 unit = 25 mm, so the default
    ``--position 0.08`` is 2 mm; normals within 5 degrees; friction down to ``0.8 mu``): holds,
    the largest provable scale of the box, and its time against ``certify(g)``;
(d) the grasps with the worst ratios (index, lower, upper), to study;
(e) checks: every certificate and counterexample certificate re-checked by
    ``verify_certificate``, counterexamples ``unstable`` or ``marginal`` at distance ``upper``,
    ``lower <= upper``, and no box both proven to hold and refuted.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from dataclasses import dataclass

import numpy as np

from graspq_verify import (
    Grasp,
    GraspBatch,
    certify,
    evaluate,
    robustness,
    sample_grasps,
    verify_certificate,
)
from graspq_verify.bounds import grasp_distance
from graspq_verify.robustness import Robustness

MUS = (1.0, 0.5)
#: Grasps drawn per mu (at most; screened in chunks until ``--n`` stable ones are found).
POOL, CHUNK = 20_000, 400
#: Worst grasps listed per mu.
WORST, WORST_QUICK = 6, 3


@dataclass
class Row:
    index: int
    certify_s: float
    robust_s: float
    result: Robustness
    box_s: float = np.nan
    box: Robustness | None = None


def stable_indices(pool: GraspBatch, n: int) -> tuple[list[int], int]:
    """The first ``n`` indices of ``pool`` certified stable, and how many grasps were screened."""
    found: list[int] = []
    start = 0
    while len(found) < n and start < POOL:
        verdict = evaluate(pool[start : start + CHUNK], 8, certified=True).verdict
        assert verdict is not None
        found.extend(start + int(k) for k in np.flatnonzero(verdict == "stable"))
        start += CHUNK
    found = found[:n]
    return found, (found[-1] + 1 if len(found) == n else start)


def measure(g: Grasp, index: int, seed: int, box: dict[str, float] | None) -> Row | None:
    """``certify(g)`` then ``robustness(g)`` (then the box), each timed; None if not stable."""
    start = time.perf_counter()
    cert = certify(g)
    certify_s = time.perf_counter() - start
    if cert.verdict != "stable":
        return None
    start = time.perf_counter()
    result = robustness(g, seed=seed)
    row = Row(index, certify_s, time.perf_counter() - start, result)
    if box is not None:
        start = time.perf_counter()
        row.box = robustness(g, box["position"], box["normal"], box["friction"], seed=seed)
        row.box_s = time.perf_counter() - start
    return row


def spread(label: str, x: np.ndarray) -> None:
    finite = x[np.isfinite(x)]
    if len(finite) == 0:
        print(f"  {label:<24} {'-':>8} {'-':>8} {'-':>8} {'-':>8} {0:>4}/{len(x)}")
        return
    med, p90, p95 = np.percentile(finite, [50, 90, 95])
    print(
        f"  {label:<24} {med:>8.2f} {p90:>8.2f} {p95:>8.2f} {finite.max():>8.2f} "
        f"{len(finite):>4}/{len(x)}"
    )


def ratio_rows(rows: list[Row]) -> None:
    lower = np.array([r.result.lower for r in rows])
    upper = np.array([r.result.upper for r in rows])
    glob = np.array([r.result.global_radius for r in rows])
    ratio = np.array([r.result.ratio for r in rows])
    print(f"  {'':<24} {'median':>8} {'p90':>8} {'p95':>8} {'max':>8} {'finite':>9}")
    spread("upper / lower", ratio)
    spread("upper / global |q|/L", upper / glob)
    spread("lower / global |q|/L", lower / glob)
    med = np.median(ratio)  # a failed attack counts as inf here
    within4 = float(np.mean(ratio <= 4))
    print(
        f"  goal: median upper/lower {med:.2f} <= 2: {'yes' if med <= 2 else 'NO'}; "
        f"share <= 2: {100 * np.mean(ratio <= 2):.0f}%, share <= 4: {100 * within4:.0f}% "
        f"(goal >= 95%: {'yes' if within4 >= 0.95 else 'NO'})"
    )
    print(f"  radius lower: min {lower.min():.3g}, median {np.median(lower):.3g}, max "
          f"{lower.max():.3g}; upper: median {np.median(upper):.3g}")  # fmt: skip


def time_row(label: str, seconds: np.ndarray, base: np.ndarray) -> None:
    med, mean = np.median(seconds), np.mean(seconds)
    print(
        f"  {label:<32} {1e3 * med:>9.0f} {1e3 * mean:>9.0f} {med / np.median(base):>9.1f} "
        f"{np.sum(seconds) / np.sum(base):>9.1f}"
    )


def time_rows(rows: list[Row], box: bool) -> None:
    base = np.array([r.certify_s for r in rows])
    robust = np.array([r.robust_s for r in rows])
    print(f"  {'':<32} {'median ms':>9} {'mean ms':>9} {'x median':>9} {'x total':>9}")
    time_row("certify(g) (baseline)", base, base)
    time_row("robustness(g)", robust, base)
    if box:
        time_row("robustness(g, box)", np.array([r.box_s for r in rows]), base)
    ok = np.sum(robust) / np.sum(base) <= 10
    print(f"  goal: robustness within 10x of certify (totals): {'yes' if ok else 'NO'}")


def box_rows(rows: list[Row], sizes: dict[str, float]) -> None:
    boxes = [r.box for r in rows if r.box is not None]
    holds = Counter(str(b.holds) for b in boxes)
    scale = np.array([b.scale for b in boxes if b.scale is not None])
    worst = np.array([b.q_worst_lower for b in boxes if b.q_worst_lower is not None])
    verdicts = Counter(b.box_certificate.verdict for b in boxes if b.box_certificate is not None)
    print(
        f"  box: position {sizes['position']:g}, normal {np.degrees(sizes['normal']):g} deg, "
        f"friction {sizes['friction']:g}"
    )
    print(
        f"  holds: True {holds['True']}, False {holds['False']}, None {holds['None']}; "
        f"the attack's grasp in the box certifies {dict(verdicts)}"
    )
    if len(scale):
        print(
            f"  largest provable scale of the box: median {np.median(scale):.3g}, "
            f"p10 {np.percentile(scale, 10):.3g}, max {scale.max():.3g} "
            f"(position {sizes['position'] * np.median(scale):.3g} at the median)"
        )
    if len(worst):
        print(f"  certified worst-case q over the box: {len(worst)} grasps, "
              f"median {np.median(worst):.3g}")  # fmt: skip


def worst_rows(rows: list[Row], k: int) -> None:
    order = sorted(rows, key=lambda r: -r.result.ratio)[:k]
    print(f"  {'index':>6} {'lower':>10} {'upper':>10} {'ratio':>8} {'|q|/L':>10} {'q_lower':>9}  "
          "reason")  # fmt: skip
    for r in order:
        res = r.result
        print(
            f"  {r.index:>6} {res.lower:>10.4g} {res.upper:>10.4g} {res.ratio:>8.2f} "
            f"{res.global_radius:>10.4g} {res.certificate.q_lower:>9.3g}  {res.reason}"
        )


def checks(rows: list[Row], pool: list[Grasp]) -> list[str]:
    notes: list[str] = []
    for r, g in zip(rows, pool):
        res = r.result
        if not verify_certificate(g, res.certificate):
            notes.append(f"{r.index}: its certificate (with the robustness evidence) is refused")
        if not res.lower <= res.upper:
            notes.append(f"{r.index}: lower {res.lower:.6g} > upper {res.upper:.6g}")
        if res.counterexample is None:
            verdict = res.counterexample_certificate
            notes.append(
                f"{r.index}: no counterexample ({res.reason}"
                f"{'' if verdict is None else f'; its grasp: {verdict.verdict}'})"
            )
        else:
            cc = res.counterexample_certificate
            assert cc is not None
            if cc.verdict not in ("unstable", "marginal"):
                notes.append(f"{r.index}: counterexample certifies {cc.verdict}")
            if not verify_certificate(res.counterexample, cc):
                notes.append(f"{r.index}: the counterexample's certificate is refused")
            d = float(grasp_distance(g, res.counterexample))
            if not d <= res.upper * (1 + 1e-12):
                notes.append(f"{r.index}: counterexample at {d:.6g} > upper {res.upper:.6g}")
        b = r.box
        if b is not None:
            if b.holds is False and b.q_worst_lower is not None and b.q_worst_lower > 0:
                notes.append(f"{r.index}: box proven (q >= {b.q_worst_lower:.3g}) and refuted")
            if (
                b.q_worst_lower is not None
                and b.q_worst_upper is not None
                and b.q_worst_lower > b.q_worst_upper
            ):
                notes.append(
                    f"{r.index}: box q_worst_lower {b.q_worst_lower:.4g} > "
                    f"q_worst_upper {b.q_worst_upper:.4g}"
                )
            if not verify_certificate(g, b.certificate):
                notes.append(f"{r.index}: the box's certificate is refused")
    return notes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="8 stable grasps per mu, not 40")
    parser.add_argument("--n", type=int, default=None, help="stable grasps per mu")
    parser.add_argument("--seed", type=int, default=0, help="the draw and the attack")
    parser.add_argument("--box", action="store_true", help="also time robustness with a box")
    parser.add_argument("--position", type=float, default=0.08, help="D(2) units (0.08 = 2 mm)")
    parser.add_argument("--normal-deg", type=float, default=5.0)
    parser.add_argument("--friction", type=float, default=0.2)
    args = parser.parse_args()
    n = args.n if args.n is not None else (8 if args.quick else 40)
    sizes = {
        "position": args.position,
        "normal": float(np.radians(args.normal_deg)),
        "friction": args.friction,
    }
    box = sizes if args.box else None
    print(
        f"robustness(g) on the stable grasps of D(2) (m = 3, r = 2), {n} per mu, seed "
        f"{args.seed}, pool sample_grasps({POOL}, ...)"
    )
    clock = time.perf_counter()
    warm = False
    for mu in MUS:
        pool = sample_grasps(POOL, m=3, r=2.0, mu=mu, seed=args.seed)
        found, screened = stable_indices(pool, n)
        if not warm and found:  # imports and first solver set-ups outside the clock
            measure(pool[found[0]], found[0], args.seed, box)
            warm = True
        rows: list[Row] = []
        refused = []
        for k in found:
            row = measure(pool[k], k, args.seed, box)
            if row is None:
                refused.append(k)
            else:
                rows.append(row)
        print(
            f"\nmu = {mu:g}: {len(rows)} stable grasps of the first {screened} "
            f"({100 * len(found) / max(screened, 1):.1f}% stable)"
            + (f"; certify(g) not stable on {refused}" if refused else "")
        )
        if not rows:
            continue
        print("(a) ratios")
        ratio_rows(rows)
        print("(b) time per grasp, alternating on the same grasps")
        time_rows(rows, box is not None)
        if box is not None:
            print("(c) the box")
            box_rows(rows, sizes)
        print(f"(d) worst ratios (index into the pool of seed {args.seed})")
        worst_rows(rows, WORST_QUICK if args.quick else WORST)
        reasons = Counter(r.result.reason for r in rows)
        verdicts = Counter(
            r.result.counterexample_certificate.verdict
            for r in rows
            if r.result.counterexample_certificate is not None
        )
        print(f"(e) reasons {dict(reasons)}; counterexample certificates {dict(verdicts)}")
        notes = checks(rows, [pool[r.index] for r in rows])
        print(f"  checks: {'all passed' if not notes else f'{len(notes)} findings'}")
        for line in notes:
            print(f"    {line}")
    print(f"\ntotal {time.perf_counter() - clock:.0f} s")


if __name__ == "__main__":
    main()
