"""``graspq-verify bench``: the benchmark suite's tables (``graspq_verify.benchmark``)."""

from __future__ import annotations

import argparse

from .common import EXIT_OK, _Parser


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "bench",
        help="run the benchmark suite and print its tables",
        description="Pipeline vs naive Q_l^- (Figs. 8-10), errors against the certified Q "
        "(Figs. 5-6), growth with size; every ratio measured in this run.",
    )
    parser.add_argument("--quick", action="store_true", help="small sizes (about a minute)")
    parser.add_argument("--seed", type=int, default=0)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from .. import benchmark

    n = 400 if args.quick else 2000
    edges = (3, 8, 20) if args.quick else (3, 4, 5, 6, 8, 10, 12, 16, 20)
    print(f"(a) pipeline vs naive Q_l^- on {n} grasps of D(2), same thread pool (Figs. 8-10)")
    rows = benchmark.pipeline_table(n=n, edges=edges, seed=args.seed)
    print(
        benchmark.format_rows(
            rows,
            [
                "mu",
                "edges",
                "naive_s",
                "pipeline_s",
                "speedup",
                "equal",
                "stable_pct",
                "witness",
                "pinch",
                "polytope",
                "qhull",
            ],
        )
    )
    errors = benchmark.error_table(
        n=60 if args.quick else 400,
        seed=args.seed,
        edges=(3, 8, 20) if args.quick else range(3, 21),
        restarts=(5,) if args.quick else (5, 10, 20),
    )
    print(
        f"\n(b) errors against the certified Q on {errors['grasps']} grasps "
        f"({errors['not_closed']} brackets not closed, left out) (Figs. 5-6)"
    )
    print(benchmark.format_rows(errors["lower"], ["edges", "mean", "std", "worst", "seconds"]))
    print(benchmark.format_rows(errors["upper"], ["restarts", "mean", "std", "worst", "seconds"]))
    sizes = (1000, 4000) if args.quick else (1000, 10000, 100000)
    print("\n(c) growth with the batch size and the number of contacts (pipeline, l = 8)")
    print(
        benchmark.format_rows(
            benchmark.scaling_table(
                sizes=sizes, contacts=(3, 5) if args.quick else (3, 4, 6, 8), seed=args.seed
            ),
            [
                "grasps",
                "contacts",
                "seconds",
                "us_per_grasp",
                "peak_MB",
                "witness",
                "pinch",
                "polytope",
                "qhull",
            ],
        )
    )
    return EXIT_OK
