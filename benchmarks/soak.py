"""Soak test (not in CI): random grasps through certify and verify_certificate, counting trouble.

    python benchmarks/soak.py [--n 100000] [--mus 0.2 0.5 1.0] [--seed 0]

For each friction coefficient, ``n`` grasps of D(2) are certified and the certificates checked
without a solver.  Counted: crashes (any exception), undecided verdicts, certificates that do not
verify, and disagreements with the other methods beyond their proven bounds — a stable verdict
with a rejection witness or a negative force-closure sign, an unstable verdict with
``Q_20^- > 0`` or a positive sign, ``Q_20^- > Q_upper``.  The goal is 0 crashes and 0
disagreements.
"""

from __future__ import annotations

import argparse
import time
import traceback
from collections import Counter


from graspq_verify import certify, quality_lower, reject_unstable, sample_grasps, socp, verify_certificate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100000)
    parser.add_argument("--mus", type=float, nargs="*", default=[0.2, 0.5, 1.0])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for mu in args.mus:
        batch = sample_grasps(args.n, mu=mu, seed=args.seed)
        q20 = quality_lower(batch, 20)
        rejected = reject_unstable(batch).unstable
        counts: Counter = Counter()
        start = time.perf_counter()
        for k in range(len(batch)):
            g = batch[k]
            try:
                cert = certify(g)
                counts[cert.verdict] += 1
                if not verify_certificate(g, cert):
                    counts["does not verify"] += 1
                sign = socp.force_closure_margin(g).extra["sign"]
                if cert.verdict == "stable" and (rejected[k] or sign == "negative"):
                    counts["disagreement"] += 1
                if cert.verdict == "unstable" and (q20[k] > 0 or sign == "positive"):
                    counts["disagreement"] += 1
                if q20[k] > cert.Q_upper + 1e-9:
                    counts["disagreement"] += 1
            except Exception:                                   # the soak counts, never stops
                counts["crash"] += 1
                traceback.print_exc()
        seconds = time.perf_counter() - start
        print(f"mu = {mu}: {args.n} grasps in {seconds:.1f} s: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))


if __name__ == "__main__":
    main()
