"""Certified evaluation and audit: their certificates against a loop of full certificates.

    python benchmarks/certified.py [--n 300] [--edges 8] [--seed 0]

``--n`` grasps of D(2) (m = 3, r = 2, mu = 1).  The baseline certifies each grasp as
``graspq-verify certify`` does (``certify(g)``: the bracket on ``q``, the verdict and the
classical ``Q_l^-`` for l = 4, 8, 20, each recomputed by the checks); ``evaluate(certified=True)``
has ``Q_l^-`` from the pipeline already and certifies with ``classical=False`` (the same bracket
and verdict, without the Qhull calls of the stated values).  So does ``audit``: its certificate
stage is timed on claims ``Q_8^- + 0.01`` with ``certify_all=True`` (every grasp certified, none
from a witness alone).  All run on one thread in the same run, alternating, so that the ratios are
fair on a shared machine; the table gives milliseconds per grasp of each, the ratio to the
baseline, and checks that all give the same brackets and verdicts.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from graspq_verify import certify, evaluate, sample_grasps
from graspq_verify.audit import audit
from graspq_verify.certify import verdict_counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300)
    parser.add_argument("--edges", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    batch = sample_grasps(args.n, m=3, r=2.0, mu=1.0, seed=args.seed)
    certify(batch[0])  # imports and first solver set-up outside the clock
    claims = evaluate(batch, 8, workers=1).values + 0.01
    naive_s, lean_s, audit_s = [], [], []
    for _ in range(args.rounds):
        start = time.perf_counter()
        full = [certify(g) for g in batch]
        naive_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        result = evaluate(batch, args.edges, certified=True, workers=1)
        lean_s.append(time.perf_counter() - start)
        audited = audit(batch, claims, certify_all=True, workers=1)
        audit_s.append(audited.timings["certificate"])
    issued = [audited.certificates[k] for k in range(args.n)]
    same = bool(
        np.array_equal(result.lower, [c.q_lower for c in full])
        and np.array_equal(result.upper, [c.q_upper for c in full])
        and list(result.verdict) == [c.verdict for c in full]
        and [(c.q_lower, c.q_upper, c.verdict) for c in issued]
        == [(c.q_lower, c.q_upper, c.verdict) for c in full]
    )
    naive, lean, audited_s = min(naive_s), min(lean_s), min(audit_s)
    print(f"{args.n} grasps of D(2), best of {args.rounds} rounds, one thread")
    print(f"verdicts: {verdict_counts(result.verdict)}")
    print(f"{'method':<44} {'ms/grasp':>9} {'speed-up':>9}")
    print(f"{'certify(g) per grasp (baseline)':<44} {1e3 * naive / args.n:>9.1f} {1.0:>9.2f}")
    print(
        f"{f'evaluate(Q_{args.edges}^-, certified=True)':<44} {1e3 * lean / args.n:>9.1f} "
        f"{naive / lean:>9.2f}"
    )
    print(
        f"{'audit(Q_8^- + 0.01), certificate stage':<44} {1e3 * audited_s / args.n:>9.1f} "
        f"{naive / audited_s:>9.2f}"
    )
    print(f"same brackets and verdicts: {same}")


if __name__ == "__main__":
    main()
