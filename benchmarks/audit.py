"""Auditing claimed qualities of D(2): time per claim against the naive audit, in one run.

    python benchmarks/audit.py [--n 10000] [--naive 200] [--seed 0] [--workers W]

``--n`` grasps of D(2) (m = 3, r = 2, mu = 1) and four sets of claims about them:

* ``honest``: this project's ``Q_8^-`` (no discretisation stated);
* ``honest, edges=8``: the same claims with the paper's 8 edges stated;
* ``sentinel -1``: GraspIt-style, ``-1`` where ``Q_8^- = 0`` and ``Q_8^-`` elsewhere;
* ``|signed|``: the magnitude of the signed ``Q_8^-`` (a positive claim on every unstable grasp:
  most claims are impossible, and each gets its certificate, verified);
* ``fc yes/no``: a force-closure routine that says yes within 0.05 of closure (signed
  ``Q_8^- > -0.05``).

The audit triages (rejection witnesses, the pipeline's ``Q_8^-``) and certifies only where a claim
needs it; the naive audit certifies every grasp (``audit(certify_all=True)``), measured on the
first ``--naive`` grasps of the same batch in the same run.  Both use the same thread count.
The table gives the seconds per claim of each and their ratio (the machine is shared and noisy:
compare ratios, not seconds), and checks that both classify the naive subset the same way.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from graspq_verify import evaluate, quality_lower, sample_grasps
from graspq_verify.audit import audit


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10000)
    parser.add_argument("--naive", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    batch = sample_grasps(args.n, m=3, r=2.0, mu=1.0, seed=args.seed)
    start = time.perf_counter()
    q8 = evaluate(batch, 8).values
    signed = quality_lower(batch, 8, signed=True)
    print(
        f"{args.n} grasps of D(2), claims computed in {time.perf_counter() - start:.1f} s "
        f"({np.mean(q8 > 0):.1%} with Q_8^- > 0); naive audit on the first {args.naive}"
    )
    sources = {
        "honest": (q8, None, {}),
        "honest, edges=8": (q8, None, {"edges": 8}),
        "sentinel -1": (np.where(q8 > 0, q8, -1.0), None, {"convention": "graspit"}),
        "|signed|": (np.abs(signed), None, {}),
        "fc yes/no": (None, signed > -0.05, {}),
    }
    head = (
        f"{'claims':<16} {'impossible':>10} {'inconsist.':>10} {'undeterm.':>9} {'certs':>6} "
        f"{'s':>7} {'us/claim':>9} {'naive us/claim':>15} {'speed-up':>9} {'same':>5}"
    )
    print(head)
    print("-" * len(head))
    sub = np.arange(min(args.naive, args.n))
    for name, (claims, fc, options) in sources.items():
        if name == "sentinel -1":  # GraspIt divides torques by r_max: here the claims are unscaled
            options = {**options, "torque_scale": 1.0}
        result = audit(batch, claims, fc, workers=args.workers, **options)
        per_claim = result.timings["total"] / args.n
        part = batch.subset(sub)
        naive = audit(
            part,
            None if claims is None else claims[sub],
            None if fc is None else fc[sub],
            certify_all=True,
            workers=args.workers,
            **options,
        )
        naive_per_claim = naive.timings["total"] / len(sub)
        same = bool(np.array_equal(naive.kind, result.kind[sub]))
        c = result.counts
        print(
            f"{name:<16} {c['impossible']:>10} {c['inconsistent']:>10} {c['undetermined']:>9} "
            f"{len(result.certificates):>6} {result.timings['total']:>7.2f} "
            f"{1e6 * per_claim:>9.0f} {1e6 * naive_per_claim:>15.0f} "
            f"{naive_per_claim / per_claim:>8.1f}x {str(same):>5}"
        )


if __name__ == "__main__":
    main()
