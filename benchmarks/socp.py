"""Cost of one second-order-cone program: the fast path against a cvxpy model rebuilt per grasp.

    python benchmarks/socp.py [--n 200] [--m 3] [--seed 0]

For the distance, force-closure margin and support-function programs on grasps of D(2),
prints the mean milliseconds per program of ``path="fast"`` (conic data assembled by numpy,
Clarabel's own API) and of ``path="cvxpy"`` (the readable reference, rebuilt each time),
measured in the same run, with their ratio and the largest disagreement of the two values.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from graspq_verify import sample_grasps, socp


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--m", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    grasps = list(sample_grasps(args.n, m=args.m, seed=args.seed))
    u = np.random.default_rng(args.seed).standard_normal(6)
    programs = {
        "distance_to_wrench_set": lambda g, p: socp.distance_to_wrench_set(g, path=p),
        "force_closure_margin": lambda g, p: socp.force_closure_margin(g, path=p),
        "support_function": lambda g, p: socp.support_function(g, u, path=p),
    }
    ref_n = max(1, args.n // 4)
    print(f"{args.n} grasps of D(2), m = {args.m}; cvxpy timed on the first {ref_n}")
    print(
        f"{'program':>24} {'fast ms':>9} {'cvxpy ms':>9} {'ratio':>7} {'max |diff|':>11} "
        f"{'not solved':>11}"
    )
    for name, run in programs.items():
        run(grasps[0], "fast")
        start = time.perf_counter()
        fast = [run(g, "fast") for g in grasps]
        t_fast = (time.perf_counter() - start) / len(grasps)
        start = time.perf_counter()
        ref = [run(g, "cvxpy") for g in grasps[:ref_n]]
        t_ref = (time.perf_counter() - start) / ref_n
        diffs = [abs(a.value - b.value) for a, b in zip(fast, ref) if a.optimal and b.optimal]
        failed = sum(not r.optimal for r in fast)
        print(
            f"{name:>24} {1e3 * t_fast:>9.3f} {1e3 * t_ref:>9.2f} {t_ref / t_fast:>7.0f} "
            f"{max(diffs):>11.2e} {failed:>11d}"
        )


if __name__ == "__main__":
    main()
