"""Contact models and metrics beside the paper's: pipeline and bracket tables, and the
certified ``Q_inf`` against naive Qhull ``Q_inf,8``.

    python benchmarks/models.py [--n 200] [--seed 0]

On grasps of D(2) (m = 3, mu = 1), for hard contacts under L1 (the paper's model), soft fingers
(torsion 0.3) under L1, hard contacts under Linf and soft fingers under Linf:

(a) ``evaluate`` at l = 8 (l = 4 for soft Linf: its naive Minkowski sums have ``(N + 1)^3``
    points) on the same ``n`` grasps: ``method="naive"`` and the pipeline with every set handed to
    Qhull whole (``facet_search.ENABLED = False``: the path before the cutting-plane search), and
    today's pipeline; times per grasp, today against before and against L1 hard, equal values (to
    1e-12 relative: the searched sets' Qhull calls see fewer points), stable fraction;
(b) ``exact_bracket`` at 1e-6 per grasp on the stable ones (certified ``Q_l^-(8) > 0``) and on
    the others: mean time, how many closed;
(c) certified ``Q_inf`` and the searched ``Q_inf,8^-`` (``quality_lower``) against a naive Qhull
    ``Q_inf,8`` that builds the 729-point Minkowski sum for every grasp (no L1 pre-check), on the
    same grasps: time per grasp, ratios, equal values, and ``Q_inf,8^- <= Q_inf``.

(d) soft-finger parallel jaws on YCB objects (``sample_antipodal``; Dex-Net's case): ``evaluate``
    naive, before (Qhull) and now (the closed form of two soft fingers); ``certify`` and
    ``min_friction`` on ten, before (the bracket's Qhull inner polytope, no probe before the long
    rejection, every check's hull rebuilt: ``pair_facets.ENABLED``, ``bracket.PROBE_ROUNDS``,
    ``certify.evidence.REUSE_FACETS`` off) and now, with equal verdicts.

Every ratio is of two times measured in this run (the machine is shared and noisy).
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import numpy as np

from graspq_verify import (
    GraspBatch,
    exact_bracket,
    facet_search,
    pair_facets,
    quality_lower,
    sample_grasps,
)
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


def _search(on: bool) -> None:
    """The cutting-plane search and the two-finger closed form on (today) or off (Qhull on
    every set whole, as before them); ``_bracket_speedups`` switches the bracket's parts."""
    facet_search.ENABLED = on
    pair_facets.ENABLED = on


def _equal(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal to 1e-12 relative (both searches' Qhull calls see different points)."""
    return bool(np.all(np.abs(a - b) <= 1e-12 * np.abs(b)))


def pipeline_rows(n: int, seed: int) -> None:
    print(f"(a) evaluate on {n} grasps of D(2), m = 3, mu = 1 (same thread pool), ms per grasp:")
    print("    'naive' and 'before' hand every set to Qhull whole (facet_search.ENABLED False)")
    print(f"{'model':>10} {'l':>3} {'naive':>8} {'before':>8} {'now':>8} {'now/before':>10} "
          f"{'x L1 hard':>9} {'equal':>6} {'stable %':>8}  decided by")  # fmt: skip
    base = None
    for name, metric, torsion, edges in MODELS:
        batch = _batch(n, seed, torsion)
        _search(False)
        naive = evaluate(batch, edges, method="naive", metric=metric)
        before = evaluate(batch, edges, metric=metric)
        _search(True)
        now = evaluate(batch, edges, metric=metric)
        t = [1e3 * e.timings["total"] / n for e in (naive, before, now)]
        base = t[2] if base is None else base
        same = _equal(now.values, naive.values) and np.array_equal(before.values, naive.values)
        print(
            f"{name:>10} {edges:>3} {t[0]:>8.2f} {t[1]:>8.2f} {t[2]:>8.2f} {t[1] / t[2]:>10.1f} "
            f"{t[2] / base:>9.1f} {str(same):>6} {100 * np.mean(naive.values > 0):>8.1f}  "
            f"{now.counts}"
        )


def bracket_rows(n: int, seed: int) -> None:
    print(f"\n(b) exact_bracket at 1e-6 per grasp ({n} stable, {n} not, as ranked by Q_8^-);")
    print("    'before': no probe rounds before the long rejection (bracket.PROBE_ROUNDS = 0)")
    print(f"{'model':>10} {'group':>9} {'before':>9} {'now':>9} {'ratio':>6} {'closed':>7} "
          f"{'max width':>10}")  # fmt: skip
    for name, metric, torsion, _ in MODELS:
        pool = _batch(40 * n, seed, torsion)
        q8 = evaluate(pool, 4 if name == "soft Linf" else 8, metric=metric).values
        for group, idx in (
            ("stable", np.flatnonzero(q8 > 0)[:n]),
            ("other", np.flatnonzero(q8 == 0)[:n]),
        ):
            grasps = [pool[int(k)] for k in idx]
            _bracket_speedups(False)
            before, _ = _timed(partial(_exact, metric=metric), grasps)
            _bracket_speedups(True)
            now, brackets = _timed(partial(_exact, metric=metric), grasps)
            closed = sum(b.converged for b in brackets)
            print(
                f"{name:>10} {group:>9} {before:>9.1f} {now:>9.1f} {before / now:>6.1f} "
                f"{closed:>4}/{len(idx):<3}{max(b.width for b in brackets):>10.2e}"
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
    searched = np.array([quality_lower(grasps[k], 8, metric="Linf") for k in range(len(idx))])
    t_search = (time.perf_counter() - start) / len(idx)
    naive_q = np.maximum(naive, quality_lower(grasps, 8))  # hull_quality's max(own, L1)
    naive_q[quality_lower(grasps, 8) <= 0] = 0.0
    print(
        f"searched Q_inf,8^- (quality_lower): {1e3 * t_search:.1f} ms/grasp, "
        f"{t_naive / t_search:.1f}x the naive hull; equal to it (1e-12 relative): "
        f"{_equal(searched, naive_q)}"
    )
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


def _bracket_speedups(on: bool) -> None:
    """The bracket's closed form for two soft fingers, its probe before the long rejection and
    the certificate check's reused hulls on (today) or off (as before them)."""
    from graspq_verify import bracket
    from graspq_verify.certify import evidence

    pair_facets.ENABLED = on
    bracket.PROBE_ROUNDS = 8 if on else 0
    evidence.REUSE_FACETS = on


def _exact(g, metric: str):
    return exact_bracket(g, metric=metric)


def _timed(fn, grasps) -> tuple[float, list]:
    """Mean ms per grasp of ``fn`` over ``grasps`` and the results."""
    start = time.perf_counter()
    out = [fn(g) for g in grasps]
    return 1e3 * (time.perf_counter() - start) / max(1, len(grasps)), out


def jaw_rows(n: int, seed: int, objects: tuple[str, ...]) -> None:
    """(d) soft-finger parallel jaws (``sample_antipodal``, torsion 0.005, GraspIt!'s torque
    scale) on YCB objects: ``evaluate`` before and now; ``certify`` and ``min_friction`` before
    and now on ten."""
    try:
        from graspq_verify import certify, min_friction
        from graspq_verify.objects import load_object, sample_antipodal
    except ImportError:
        print("\n(d) skipped: the objects extra is not installed")
        return
    print(f"\n(d) soft-finger parallel jaws on YCB objects ({n} grasps each), ms per grasp:")
    print(f"{'object':>22} {'naive':>8} {'before':>8} {'now':>8} {'before/now':>10} {'equal':>6} "
          f"{'stable %':>8}  decided by")  # fmt: skip
    rows = []
    for name in objects:
        obj = load_object(name)
        scale = obj.torque_scale("graspit")
        jaws = sample_antipodal(obj, n, seed=seed, torsion=0.005)
        _search(False)
        naive = evaluate(jaws, 8, method="naive", torque_scale=scale)
        before = evaluate(jaws, 8, torque_scale=scale)
        _search(True)
        now = evaluate(jaws, 8, torque_scale=scale)
        t = [1e3 * e.timings["total"] / len(jaws) for e in (naive, before, now)]
        # C.2's tolerance: 1e-12 relative or 1e-15 of the points' largest norm
        points = contact_points(jaws, Model(torque_scale=scale), 8).reshape(len(jaws), -1, 6)
        unit = np.linalg.norm(points, axis=-1).max(axis=-1)
        bound = np.maximum(1e-12 * np.abs(naive.values), 1e-15 * unit)
        same = bool(np.all(np.abs(now.values - naive.values) <= bound))
        print(
            f"{name:>22} {t[0]:>8.2f} {t[1]:>8.2f} {t[2]:>8.2f} {t[1] / t[2]:>10.1f} "
            f"{str(same):>6} {100 * np.mean(now.values > 0):>8.1f}  {now.counts}"
        )
        few = [jaws[k] for k in range(min(10, len(jaws)))]
        timings = {}
        for on in (False, True):
            _bracket_speedups(on)
            timings[on] = (
                _timed(partial(certify, torque_scale=scale), few),
                _timed(min_friction, few),
            )
        _bracket_speedups(True)
        rows.append((name, timings, len(few)))
    print("\nms per grasp:")
    print(f"{'object':>22} {'certify before':>14} {'now':>7} {'ratio':>6} {'same':>5} "
          f"{'min_friction before':>19} {'now':>7} {'ratio':>6} {'same':>5}")  # fmt: skip
    for name, timings, k in rows:
        (cb, cert_b), (mb, mf_b) = timings[False]
        (cn, cert_n), (mn, mf_n) = timings[True]
        same_c = all(a.verdict == b.verdict for a, b in zip(cert_b, cert_n, strict=True))
        same_m = all(a.status == b.status for a, b in zip(mf_b, mf_n, strict=True))
        print(
            f"{name:>22} {cb:>14.0f} {cn:>7.0f} {cb / cn:>6.1f} {str(same_c):>5} "
            f"{mb:>19.0f} {mn:>7.0f} {mb / mn:>6.1f} {str(same_m):>5}  ({k} grasps)"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--objects",
        nargs="*",
        default=["ycb:006_mustard_bottle", "ycb:003_cracker_box", "ycb:011_banana"],
    )
    args = parser.parse_args()
    pipeline_rows(args.n, args.seed)
    bracket_rows(max(4, args.n // 20), args.seed)
    linf_rows(max(4, args.n // 10), args.seed)
    jaw_rows(args.n, args.seed, tuple(args.objects))


if __name__ == "__main__":
    main()
