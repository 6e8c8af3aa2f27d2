"""Soak test (not in CI): random grasps through certify and verify_certificate, counting trouble.

    python benchmarks/soak.py [--n 100000] [--mus 0.2 0.5 1.0] [--seed 0] [--workers 2]
                              [--chunk 1000] [--jobs N | --scheduler ADDRESS] [--out DIR]

For each friction coefficient, ``n`` grasps of D(2) are certified and the certificates checked
without a solver, in chunks spread over worker processes.  Counted: crashes (any exception),
each verdict (``undecided`` among them), certificates that do not verify, and disagreements with
the other methods beyond their proven bounds — a stable verdict with a rejection witness or a
negative force-closure sign, an unstable verdict with ``Q_20^- > 0`` or a positive sign.  Each
undecided verdict is also counted under its reason (numbers replaced by ``#``).  The
certificate's own ``Q_l^-`` values are the ones ``verify_certificate`` recomputes.  The goal is
0 crashes and 0 disagreements.

By default the chunks run on a pool of ``--workers`` processes.  ``--jobs N`` runs each chunk as
a Dask task on a local cluster of ``N`` processes (one thread each), ``--scheduler ADDRESS`` on
a running cluster (the ``distributed`` extra).  ``--out DIR`` saves each chunk's counts as
``DIR/mu<mu>-n<n>-seed<seed>-<start>.json`` (written to a temporary file, then linked to its
name: a killed worker never leaves half a file) and a re-run skips the chunks saved.  The counts
are the same whichever process runs a chunk: a chunk draws its grasps from the seed and starts
from fresh persistent solvers.
"""

from __future__ import annotations

import argparse
import json
import re
import time
import traceback
from collections import Counter
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from tqdm import tqdm

from graspq_verify import certify, reject_unstable, sample_grasps, socp, verify_certificate


def soak_chunk(mu: float, n: int, seed: int, start: int, stop: int) -> Counter:
    """Counts for grasps ``start..stop`` of the ``n`` grasps drawn with ``seed``."""
    socp.reset_solvers()  # what this process solved before does not matter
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


def chunk_file(out: str, mu: float, n: int, seed: int, start: int) -> Path:
    """Where ``--out`` keeps a chunk's counts (the run's parameters in its name)."""
    return Path(out) / f"mu{mu:g}-n{n}-seed{seed}-{start:07d}.json"


def saved_chunk(
    mu: float, n: int, seed: int, start: int, stop: int, out: str
) -> tuple[Counter, float]:
    """One chunk with ``--out``: the saved counts, or ``soak_chunk`` saved atomically; and the
    seconds it took."""
    from graspq_verify.report.store import save

    began = time.perf_counter()
    path = chunk_file(out, mu, n, seed, start)
    if path.is_file():
        return Counter(json.loads(path.read_text())), time.perf_counter() - began
    counts = save(path, dict(soak_chunk(mu, n, seed, start, stop)))
    return Counter(counts), time.perf_counter() - began


def on_pool(args: argparse.Namespace, mu: float, spans: list[tuple[int, int]]) -> Iterator[Counter]:
    """The chunks' counts, in order, from a pool of ``--workers`` processes."""
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        if args.out is None:
            futures = [pool.submit(soak_chunk, mu, args.n, args.seed, a, b) for a, b in spans]
            for future in futures:
                yield future.result()
        else:
            saving = [
                pool.submit(saved_chunk, mu, args.n, args.seed, a, b, args.out) for a, b in spans
            ]
            for saved in saving:
                yield saved.result()[0]


def on_dask(
    client: Any, args: argparse.Namespace, mu: float, spans: list[tuple[int, int]]
) -> Iterator[Counter]:
    """The chunks' counts as their Dask tasks finish (any order), one task per chunk."""
    from graspq_verify.dataset import require

    as_completed = require("distributed").as_completed

    def task(a: int, b: int) -> tuple[Counter, float]:
        if args.out is not None:
            return saved_chunk(mu, args.n, args.seed, a, b, args.out)
        began = time.perf_counter()
        return soak_chunk(mu, args.n, args.seed, a, b), time.perf_counter() - began

    futures = [
        client.submit(task, a, b, key=f"soak-mu{mu:g}-{a}-{time.monotonic_ns()}", pure=False)
        for a, b in spans
    ]
    seconds = 0.0
    for future in as_completed(futures):
        counts, spent = future.result()
        seconds += spent
        yield counts
    print(
        f"mu = {mu}: {seconds:.1f} s in {len(spans)} tasks ({seconds / len(spans):.2f} s each)",
        flush=True,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100000)
    parser.add_argument("--mus", type=float, nargs="*", default=[0.2, 0.5, 1.0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2, help="processes without Dask")
    parser.add_argument("--chunk", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=None, help="Dask: a local cluster of N")
    parser.add_argument("--scheduler", default=None, help="Dask: a scheduler's address")
    parser.add_argument("--out", default=None, help="save each chunk's counts here; resume")
    args = parser.parse_args()
    if args.jobs is not None and args.scheduler is not None:
        parser.error("give --jobs or --scheduler, not both")
    if args.out is not None:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        args.out = str(Path(args.out).resolve())
    client: Any = None
    closers: list[Any] = []
    if args.jobs is not None or args.scheduler is not None:
        from graspq_verify.distributed import make_client

        client, closers = make_client(args.jobs, args.scheduler)
    try:
        for mu in args.mus:
            start = time.perf_counter()
            total: Counter = Counter()
            spans = [(a, min(a + args.chunk, args.n)) for a in range(0, args.n, args.chunk)]
            parts = on_pool(args, mu, spans) if client is None else on_dask(client, args, mu, spans)
            bar = tqdm(parts, total=len(spans), desc=f"mu = {mu}", unit="chunk")
            for done, counts in enumerate(bar, start=1):
                total.update(counts)
                if done % 10 == 0 and done < len(spans):  # running counts, in case it is stopped
                    so_far = (
                        f"first {spans[done - 1][1]} grasps"  # the pool's come in order
                        if client is None
                        else f"{done} of {len(spans)} chunks"
                    )
                    print(
                        f"mu = {mu}: {so_far}: "
                        + ", ".join(f"{k} {v}" for k, v in sorted(total.items())),
                        flush=True,
                    )
            seconds = time.perf_counter() - start
            print(
                f"mu = {mu}: {args.n} grasps in {seconds:.0f} s: "
                + ", ".join(f"{k} {v}" for k, v in sorted(total.items())),
                flush=True,
            )
    finally:
        for thing in closers:
            thing.close()


if __name__ == "__main__":
    main()
