"""Cost of a certified bracket at tol = 1e-6 against naive Q_40^- (the paper's "ground truth").

    python benchmarks/bracket.py [--n 30] [--seed 0]

On grasps of D(2) (mu = 1) with Q_8^- > 0, on as many unstable ones and on ``3 n`` grasps as drawn
(about 14% stable), prints the mean and median time per grasp of ``exact_bracket`` and of one
``Q_40^-`` Qhull call, measured in the same run, their ratio, how many brackets closed, and the
widths reached.  The issue's goal is a bracket at 1/100 of the time of ``Q_40^-``.

For the stable grasps it also times one Qhull build of each final inner polytope alone (the
evidence that ``verify_certificate`` re-checks): a floor under any cutting-plane bracket
whose lower bound comes from a Qhull hull of exact circle points.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from graspq_verify import exact_bracket, quality_lower, sample_grasps
from graspq_verify.bracket import supporting_facets
from graspq_verify.wrench import circle_wrenches, contact_frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    pool = sample_grasps(40 * args.n, seed=args.seed)
    q8 = quality_lower(pool, 8)
    groups = {
        "stable (Q_8^- > 0)": np.flatnonzero(q8 > 0)[: args.n],
        "unstable (Q_8^- = 0)": np.flatnonzero(q8 == 0)[: args.n],
        "as drawn from D(2)": np.arange(3 * args.n),
    }
    print(f"D(2), m = 3, mu = 1, seed {args.seed}; times per grasp, measured in this run")
    print(
        f"{'grasps':>22} {'n':>4} {'bracket ms':>11} {'median':>8} {'Q_40 ms':>9} {'ratio':>7} "
        f"{'closed':>7} {'max width':>10}"
    )
    for name, idx in groups.items():
        grasps = [pool[int(i)] for i in idx]
        times, widths, closed, finals, floors = [], [], 0, [], []
        stable = name.startswith("stable")
        for g in grasps:
            start = time.perf_counter()
            b = exact_bracket(g, 1e-6)
            times.append(time.perf_counter() - start)
            widths.append(b.width)
            closed += b.converged
            if stable and b.lower > 0 and b.inner_angle is not None:
                frames = contact_frames(g.offsets[None], g.normals[None])[0]
                finals.append(circle_wrenches(frames, g.mu, b.inner_contact, b.inner_angle))
        for points in finals:
            start = time.perf_counter()
            supporting_facets(points)
            floors.append((time.perf_counter() - start, len(points)))
        start = time.perf_counter()
        for g in grasps[: max(1, len(grasps) // 3)]:
            quality_lower(g, 40)
        t40 = (time.perf_counter() - start) / max(1, len(grasps) // 3)
        print(
            f"{name:>22} {len(grasps):>4} {1e3 * np.mean(times):>11.2f} "
            f"{1e3 * np.median(times):>8.2f} {1e3 * t40:>9.1f} {t40 / np.mean(times):>7.1f} "
            f"{closed:>7} {max(widths):>10.2e}"
        )
        if floors:
            floor = np.mean([f[0] for f in floors])
            print(
                f"{'final hull alone':>22} {len(floors):>4} {1e3 * floor:>11.2f} {'':>8} "
                f"{1e3 * t40:>9.1f} {t40 / floor:>7.1f}   (one Qhull build of the final inner "
                f"polytope, {np.mean([f[1] for f in floors]):.0f} points on average)"
            )


if __name__ == "__main__":
    main()
