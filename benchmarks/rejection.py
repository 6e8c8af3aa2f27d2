"""Unstable-grasp rejection on U' (the paper's Fig. 7), against naive Q_8^- in the same run.

    python benchmarks/rejection.py [--n 10000] [--seed 0] [--repeats 3]

U' = grasps from D(2), m = 3, mu = 1 with Q_20^- = 0, drawn until ``--n`` are collected.
Membership is decided exactly and cheaply: a grasp that the min-norm method rejects has a
witness ``h_S(u) < 0``, so ``q < 0`` and ``Q_20^- <= Q = 0`` (Lemmas 3.7 and 3.1); Qhull's
``Q_20^-`` is computed only for the others.

For each method and budget ``N = 50, 100, ..., 1000`` the script prints the fraction of U'
rejected, the best-of-repeats time, and the speed-up over naive ``Q_8^-`` on the same grasps: on
the thread pool (both cores) and on one thread.  The rejection itself runs on one core, so the
one-thread column is the like-for-like ratio (the paper's Qhull was single-threaded too: it "is
... currently not thread-safe").  It also splits U' by what is known of ``q``: rejected
(``q < 0`` by witness), certified ``q >= -1e-9 * scale`` by the min-norm method (a point of S
that close to 0: the pinches and ``q >= 0``), and unknown; the coverage of ``q < -1e-6`` is at
least rejected / (rejected + unknown).
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import numpy as np

from graspq_verify import GraspBatch, quality_lower, reject_unstable, sample_grasps


def build_u_prime(n: int, seed: int) -> GraspBatch:
    parts, have, draw = [], 0, 0
    while have < n:
        batch = sample_grasps(int(1.3 * (n - have)) + 100, mu=1.0, seed=seed + draw)
        draw += 1
        rejected = reject_unstable(batch, max_iter=1000).unstable
        keep = rejected.copy()
        rest = np.flatnonzero(~rejected)
        keep[rest] = quality_lower(batch.subset(rest), 20) == 0.0
        parts.append(batch.subset(np.flatnonzero(keep)))
        have += int(keep.sum())
    contacts = np.concatenate([p.contacts for p in parts])[:n]
    normals = np.concatenate([p.normals for p in parts])[:n]
    return GraspBatch(contacts, normals, 1.0)


def best_time(fn, repeats: int) -> tuple:
    best, out = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--budgets", type=int, nargs="*", default=list(range(50, 1001, 50)))
    args = parser.parse_args()

    u_prime = build_u_prime(args.n, args.seed)
    t_q8, _ = best_time(lambda: quality_lower(u_prime, 8), 1)
    part = u_prime.subset(np.arange(min(2000, len(u_prime))))
    t_serial = best_time(lambda: quality_lower(part, 8, workers=1), 1)[0] * len(u_prime) / len(part)
    print(f"U': {len(u_prime)} grasps of D(2), m = 3, mu = 1 with Q_20^- = 0 (seed {args.seed})")
    print(
        f"naive Q_8^- on U' (thread pool): {t_q8:.2f} s  "
        f"({1e3 * t_q8 / len(u_prime):.3f} ms per grasp); "
        f"one thread: {t_serial:.2f} s (from {len(part)} grasps)"
    )
    print(
        "paper (Fig. 7): 97% of U' rejected in 0.086 s per 10 000 grasps, ~140x faster than Q_8^-\n"
    )

    reference = reject_unstable(u_prime, max_iter=1000, method="minnorm")
    rejected = reference.unstable
    near_zero = ~rejected & np.isfinite(reference.q_lower)
    unknown = ~rejected & ~near_zero
    print(
        f"U' by what is known of q (min-norm, N = 1000): rejected {100 * rejected.mean():.2f}%, "
        f"certified q >= -1e-9 scale {100 * near_zero.mean():.2f}%, "
        f"unknown {100 * unknown.mean():.2f}%"
    )
    coverage = rejected.sum() / max(1, rejected.sum() + unknown.sum())
    print(f"coverage of q < -1e-6 is at least {100 * coverage:.3f}%\n")

    print(
        f"{'method':>8} {'N':>5} {'rejected %':>11} {'time s':>9} {'x Q_8':>8} "
        f"{'x Q_8 1 thread':>15} {'mean iter':>10}"
    )
    best = {}
    for method in ("paper", "minnorm"):
        for budget in args.budgets:
            t, result = best_time(
                partial(reject_unstable, u_prime, max_iter=budget, method=method), args.repeats
            )
            print(
                f"{method:>8} {budget:>5} {100 * result.unstable.mean():>11.2f} {t:>9.4f} "
                f"{t_q8 / t:>8.0f} {t_serial / t:>15.0f} {result.iterations.mean():>10.1f}"
            )
            if method == "minnorm" and result.unstable.sum() == rejected.sum():
                best[budget] = t

    # Issue 3's goal: every strictly unstable grasp (>= 99.5% of q < -1e-6) at >= 300x naive Q_8^-.
    # The rejection runs on one core (numpy), so the like-for-like baseline is Qhull on one core;
    # the thread pool uses both cores of this machine.
    if best:
        budget = min(best, key=best.get)
        print(
            f"\ngoal: min-norm at N = {budget} rejects {100 * coverage:.3f}% of q < -1e-6 "
            "(>= 99.5%), "
            f"{t_serial / best[budget]:.0f}x naive Q_8^- on one core (>= 300x), "
            f"{t_q8 / best[budget]:.0f}x the two-thread pool"
        )


if __name__ == "__main__":
    main()
