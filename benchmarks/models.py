"""Contact models and metrics beside the paper's: pipeline and bracket tables, and the
certified ``Q_inf`` against naive Qhull ``Q_inf,8``.

    python benchmarks/models.py [--n 200] [--seed 0]

On grasps of D(2) (m = 3, mu = 1), for hard contacts under L1 (the paper's model), soft fingers
(torsion 0.3) under L1, hard contacts under Linf and soft fingers under Linf:

(a) ``evaluate`` (pipeline) against ``evaluate(method="naive")`` at l = 8 (l = 4 for soft Linf:
    its Minkowski sums have ``(N + 1)^3`` points) on the same ``n`` grasps: times, ratio, equal
    values, stable fraction;
(b) ``exact_bracket`` at 1e-6 per grasp on the stable ones (certified ``Q_l^-(8) > 0``) and on
    the others: mean time, how many closed;
(c) certified ``Q_inf`` against a naive Qhull ``Q_inf,8`` that builds the 729-point Minkowski
    sum for every grasp (no L1 pre-check), on the same grasps: time per grasp, ratio, and
    ``Q_inf,8^- <= Q_inf``.

Every ratio is of two times measured in this run (the machine is shared and noisy).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from graspq_verify import GraspBatch, exact_bracket, sample_grasps
from graspq_verify.classical import facet_margins
from graspq_verify.model import Model, contact_points, minkowski_points
from graspq_verify.pipeline import evaluate

MODELS = (
    ("hard L1", "L1", 0.0, 8),
    ("soft L1", "L1", 0.3, 8),
    ("hard Linf", "Linf", 0.0, 8),
    ("soft Linf", "Linf", 0.3, 4),
)


def _batch(n: int, seed: int, torsion: float) -> GraspBatch:
    b = sample_grasps(n, 3, 2.0, 1.0, seed=seed)
    return GraspBatch(b.contacts, b.normals, b.mu, b.center_of_mass, torsion)


def pipeline_rows(n: int, seed: int) -> None:
    print(f"(a) pipeline vs naive on {n} grasps of D(2), m = 3, mu = 1 (same thread pool)")
    print(f"{'model':>10} {'l':>3} {'naive s':>8} {'pipeline s':>10} {'ratio':>6} {'equal':>6} "
          f"{'stable %':>8}  decided by")  # fmt: skip
    for name, metric, torsion, edges in MODELS:
        batch = _batch(n, seed, torsion)
        naive = evaluate(batch, edges, method="naive", metric=metric)
        fast = evaluate(batch, edges, metric=metric)
        t_naive, t_fast = naive.timings["total"], fast.timings["total"]
        print(
            f"{name:>10} {edges:>3} {t_naive:>8.2f} {t_fast:>10.2f} {t_naive / t_fast:>6.1f} "
            f"{str(bool(np.array_equal(naive.values, fast.values))):>6} "
            f"{100 * np.mean(naive.values > 0):>8.1f}  {fast.counts}"
        )


def bracket_rows(n: int, seed: int) -> None:
    print(f"\n(b) exact_bracket at 1e-6 per grasp ({n} stable, {n} not, as ranked by Q_8^-)")
    print(f"{'model':>10} {'group':>9} {'ms/grasp':>9} {'closed':>7} {'max width':>10}")
    for name, metric, torsion, _ in MODELS:
        pool = _batch(40 * n, seed, torsion)
        q8 = evaluate(pool, 4 if name == "soft Linf" else 8, metric=metric).values
        for group, idx in (
            ("stable", np.flatnonzero(q8 > 0)[:n]),
            ("other", np.flatnonzero(q8 == 0)[:n]),
        ):
            times, closed, widths = [], 0, []
            for k in idx:
                start = time.perf_counter()
                b = exact_bracket(pool[int(k)], metric=metric)
                times.append(time.perf_counter() - start)
                closed += b.converged
                widths.append(b.width)
            print(
                f"{name:>10} {group:>9} {1e3 * np.mean(times):>9.1f} {closed:>4}/{len(idx):<3}"
                f"{max(widths):>10.2e}"
            )


def linf_rows(n: int, seed: int) -> None:
    print("\n(c) certified Q_inf (1e-6) vs naive Qhull Q_inf,8 (729 Minkowski points per grasp)")
    pool = _batch(20 * n, seed, 0.0)
    q8 = evaluate(pool, 8).values
    idx = np.concatenate([np.flatnonzero(q8 > 0)[: n // 2], np.flatnonzero(q8 == 0)[: n // 2]])
    grasps = pool.subset(idx)
    points = contact_points(grasps, Model("Linf"), 8)
    start = time.perf_counter()
    naive = np.array([facet_margins(minkowski_points(p)[None], workers=1).value[0] for p in points])
    t_naive = (time.perf_counter() - start) / len(idx)
    start = time.perf_counter()
    brackets = [exact_bracket(grasps[k], metric="Linf") for k in range(len(idx))]
    t_bracket = (time.perf_counter() - start) / len(idx)
    lower = np.array([max(0.0, b.lower) for b in brackets])
    upper = np.array([max(0.0, b.upper) for b in brackets])
    closed = sum(b.converged for b in brackets)
    below = bool(np.all(naive <= upper + 1e-9))
    print(
        f"{len(idx)} grasps ({n // 2} with Q_8^- > 0): naive {1e3 * t_naive:.1f} ms/grasp, "
        f"certified {1e3 * t_bracket:.1f} ms/grasp, ratio {t_naive / t_bracket:.1f}; "
        f"{closed} brackets closed; Q_inf,8^- <= certified Q_inf everywhere: {below}; "
        f"mean Q_inf - Q_inf,8^- on the stable ones: {np.mean((lower - naive)[: n // 2]):.4f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    pipeline_rows(args.n, args.seed)
    bracket_rows(max(4, args.n // 20), args.seed)
    linf_rows(max(4, args.n // 10), args.seed)


if __name__ == "__main__":
    main()
