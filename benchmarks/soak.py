"""Soak test (not in CI): random grasps through certify and verify_certificate, counting trouble.

    python benchmarks/soak.py [--n 100000] [--mus 0.2 0.5 1.0] [--seed 0] [--workers 2]
                              [--chunk 1000]

For each friction coefficient, ``n`` grasps of D(2) are certified and the certificates checked
without a solver, in chunks spread over worker processes.  Counted: crashes (any exception),
each verdict (``undecided`` among them), certificates that do not verify, and disagreements with
the other methods beyond their proven bounds — a stable verdict with a rejection witness or a
negative force-closure sign, an unstable verdict with ``Q_20^- > 0`` or a positive sign.  Each
undecided verdict is also counted under its reason (numbers replaced by ``#``).  The
certificate's own ``Q_l^-`` values are the ones ``verify_certificate`` recomputes.  The goal is
0 crashes and 0 disagreements.
"""

from __future__ import annotations

import argparse
import re
import time
import traceback
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

from tqdm import tqdm

from graspq_verify import certify, reject_unstable, sample_grasps, socp, verify_certificate


def soak_chunk(mu: float, n: int, seed: int, start: int, stop: int) -> Counter:
    """Counts for grasps ``start..stop`` of the ``n`` grasps drawn with ``seed``."""
    batch = sample_grasps(n, mu=mu, seed=seed).subset(slice(start, stop))
    rejected = reject_unstable(batch).unstable
    counts: Counter = Counter()
    for k in range(len(batch)):
        g = batch[k]
        try:
            cert = certify(g)
            counts[cert.verdict] += 1
            if cert.verdict == "undecided":  # why, with the numbers taken out
                counts[
                    "undecided: " + re.sub(r"[-+]?\d[\d.]*(?:e[-+]?\d+)?", "#", cert.reason)[:100]
                ] += 1
            if not verify_certificate(g, cert):
                counts["does not verify"] += 1
            sign = socp.force_closure_margin(g).extra["sign"]
            q20 = cert.quality_lower[20]
            if cert.verdict == "stable" and (rejected[k] or sign == "negative"):
                counts["disagreement"] += 1
            if cert.verdict == "unstable" and (q20 > 0 or sign == "positive"):
                counts["disagreement"] += 1
            if q20 > cert.Q_upper + 1e-9 or (
                rejected[k] and cert.verdict in ("stable", "marginal")
            ):
                counts["disagreement"] += 1
        except Exception:  # the soak counts, never stops
            counts["crash"] += 1
            traceback.print_exc()
    return counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100000)
    parser.add_argument("--mus", type=float, nargs="*", default=[0.2, 0.5, 1.0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--chunk", type=int, default=1000)
    args = parser.parse_args()
    for mu in args.mus:
        start = time.perf_counter()
        total: Counter = Counter()
        spans = [(a, min(a + args.chunk, args.n)) for a in range(0, args.n, args.chunk)]
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            futures = [pool.submit(soak_chunk, mu, args.n, args.seed, a, b) for a, b in spans]
            for done, future in enumerate(tqdm(futures, desc=f"mu = {mu}", unit="chunk"), start=1):
                total.update(future.result())
                if done % 10 == 0 and done < len(
                    futures
                ):  # running counts, in case the soak is stopped
                    print(
                        f"mu = {mu}: first {spans[done - 1][1]} grasps: "
                        + ", ".join(f"{k} {v}" for k, v in sorted(total.items())),
                        flush=True,
                    )
        seconds = time.perf_counter() - start
        print(
            f"mu = {mu}: {args.n} grasps in {seconds:.0f} s: "
            + ", ".join(f"{k} {v}" for k, v in sorted(total.items())),
            flush=True,
        )


if __name__ == "__main__":
    main()
