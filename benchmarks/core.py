"""Core benchmark: the share of stable grasps in D(2) and the cost of Q_l^- (the paper's Fig. 2a).

    python benchmarks/core.py [--n 10000] [--n-time 500] [--mu 1.0] [--seed 0]

Prints the fraction of grasps with ``Q_20^- > 0`` (the paper: 17.8% at mu = 1, 0.09% at
mu = 0.2) with its binomial standard error, and the mean time per grasp of ``Q_l^-`` for
``l = 3..20``, serial and on the thread pool, as ratios to ``Q_3^-`` measured in the same run.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from graspq_verify import hull_quality, sample_grasps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10000, help="grasps for the stable fraction")
    parser.add_argument("--n-time", type=int, default=500, help="grasps timed per edge count")
    parser.add_argument("--mu", type=float, default=1.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    batch = sample_grasps(args.n, m=3, r=2.0, mu=args.mu, seed=args.seed)
    start = time.perf_counter()
    result = hull_quality(batch, 20)
    elapsed = time.perf_counter() - start
    q = result.value
    p = float(np.mean(q > 0))
    se = np.sqrt(p * (1 - p) / len(q))
    print(f"D(2), m = 3, mu = {args.mu}, {args.n} grasps, seed {args.seed}")
    print(
        f"  Q_20^- > 0     : {100 * p:.2f}% +- {100 * se:.2f}% (1 s.e.)   paper: 17.8% (mu = 1), "
        "0.09% (mu = 0.2)"
    )
    print(f"  Q_20^- > 1e-9  : {100 * np.mean(q > 1e-9):.2f}%")
    print(
        f"  wrench rank < 6: {100 * np.mean(result.rank < 6):.2f}%   Qhull retries: "
        f"{int(np.sum([m not in ('qhull', 'flat') for m in result.method]))}"
    )
    print(f"  Q_20^- on {args.n} grasps: {elapsed:.1f} s on {os.cpu_count()} threads")

    timed = batch.subset(np.arange(min(args.n_time, args.n)))
    print(f"\nQ_l^- time per grasp on {len(timed)} grasps (Fig. 2a); ratios to Q_3^- in this run")
    print(
        f"{'l':>3} {'serial ms':>10} {'threads ms':>11} {'serial/Q_3':>11} {'thread speedup':>15}"
    )
    base = None
    for l in range(3, 21):
        t0 = time.perf_counter()
        hull_quality(timed, l, workers=1)
        t1 = time.perf_counter()
        hull_quality(timed, l)
        t2 = time.perf_counter()
        serial, threaded = (t1 - t0) / len(timed), (t2 - t1) / len(timed)
        base = base or serial
        print(
            f"{l:>3} {1e3 * serial:>10.3f} {1e3 * threaded:>11.3f} {serial / base:>11.1f} "
            f"{serial / threaded:>15.2f}"
        )


if __name__ == "__main__":
    main()
