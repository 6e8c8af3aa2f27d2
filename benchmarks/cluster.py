"""The pipeline on Dask: scaling with workers, the per-chunk overhead, and a large run.

    python benchmarks/cluster.py [--n 100000] [--chunk 10000] [--large 1000000]

(a) the same ``n`` grasps of D(2) (mu = 1, l = 8) with 1 and with 2 local worker processes: wall
time and the speed-up; (b) one chunk through a Dask task against the plain pipeline on the same
chunk in this process (the overhead per chunk); (c) with ``--large N``: ``sample`` then
``evaluate --jobs 2`` of N grasps end to end with results written per chunk, the wall time, the
peak memory of every process, the per-stage counts, and 10^7 estimated from the measured rate.
Every ratio is measured in this run (the machine is shared: compare ratios, not seconds).
"""

from __future__ import annotations

import argparse
import resource
import shutil
import tempfile
import time
from pathlib import Path

from graspq_verify import evaluate, evaluate_dataset
from graspq_verify.dataset import sample_dataset


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _cluster(workers: int):  # type: ignore[no-untyped-def]
    import distributed

    cluster = distributed.LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    return cluster, distributed.Client(cluster)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000)
    parser.add_argument("--chunk", type=int, default=10_000)
    parser.add_argument("--large", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="graspq-dask-"))
    try:
        data = sample_dataset(work / "d", args.n, chunk=args.chunk, seed=args.seed)
        print(f"(a) {args.n} grasps of D(2), mu = 1, l = 8, chunks of {args.chunk}")
        walls = {}
        for workers in (1, 2):
            cluster, client = _cluster(workers)
            try:
                evaluate_dataset(
                    data, 8, client=client, out=work / f"warm{workers}"
                )  # start-up paid
                shutil.rmtree(work / f"warm{workers}")
                start = time.perf_counter()
                result = evaluate_dataset(data, 8, client=client, out=work / f"r{workers}")
                walls[workers] = time.perf_counter() - start
            finally:
                client.close()
                cluster.close()
            print(
                f"  {workers} worker(s): {walls[workers]:.2f} s, "
                f"{1e6 * walls[workers] / args.n:.1f} us/grasp, stages {result.counts}"
            )
        print(f"  speed-up 2 workers / 1 worker: {walls[1] / walls[2]:.2f}")
        print("(b) one chunk: Dask task against the plain pipeline in this process")
        _, chunk = data.read(0)
        start = time.perf_counter()
        evaluate(chunk, 8, workers=1)
        plain = time.perf_counter() - start
        cluster, client = _cluster(1)
        try:
            one = sample_dataset(work / "one", len(chunk), chunk=len(chunk), seed=args.seed)
            evaluate_dataset(one, 8, client=client)  # warm
            start = time.perf_counter()
            evaluate_dataset(one, 8, client=client)
            dask = time.perf_counter() - start
        finally:
            client.close()
            cluster.close()
        print(
            f"  plain {plain:.3f} s, as a Dask task {dask:.3f} s: overhead {dask - plain:.3f} s "
            f"per chunk of {len(chunk)} (ratio {dask / plain:.2f})"
        )
        if args.large:
            print(f"(c) {args.large} grasps end to end: sample, then evaluate --jobs 2 --out")
            start = time.perf_counter()
            big = sample_dataset(work / "big", args.large, chunk=20_000, seed=args.seed)
            sampled = time.perf_counter() - start
            cluster, client = _cluster(2)
            try:
                start = time.perf_counter()
                summary = evaluate_dataset(big, 8, client=client, out=work / "bigr")
                wall = time.perf_counter() - start
                peaks = client.run(_peak_mb)
            finally:
                client.close()
                cluster.close()
            rate = 1e6 * wall / args.large
            print(f"  sample {sampled:.1f} s; evaluate {wall:.1f} s ({rate:.1f} us/grasp)")
            print(f"  stages {summary.counts}, stable {summary.stable}")
            print(
                "  peak memory (MB): client "
                f"{_peak_mb():.0f}, workers " + ", ".join(f"{v:.0f}" for v in peaks.values())
            )
            print(f"  10^7 estimated at this rate: {1e7 * wall / args.large / 60:.1f} min")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
