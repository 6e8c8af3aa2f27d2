"""``graspq-verify sample``: a chunked Parquet dataset of the paper's ``D(r)``."""

from __future__ import annotations

import argparse
import sys

from .common import EXIT_OK, _Parser


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "sample",
        help="write a chunked dataset of the paper's D(r) (Parquet, chunk-reproducible)",
        description="Draw N grasps of D(r) in chunks of --chunk, chunk c from the seed sequence "
        "(seed, c), as Parquet files in --out; an interrupted run resumes. Needs the "
        "distributed extra.",
    )
    parser.add_argument("--n", type=int, required=True, help="number of grasps")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--chunk", type=int, default=20000, help="grasps per chunk (default 20000)")
    parser.add_argument("--m", type=int, default=3, help="contacts per grasp (default 3)")
    parser.add_argument("--r", type=float, default=2.0, help="radius of D(r) (default 2)")
    parser.add_argument("--mu", type=float, default=1.0, help="friction (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from ..dataset import sample_dataset

    with tqdm(
        total=args.n, unit="grasp", desc="sample", file=sys.stderr, leave=False, disable=args.quiet
    ) as bar:
        data = sample_dataset(
            args.out,
            args.n,
            m=args.m,
            r=args.r,
            mu=args.mu,
            seed=args.seed,
            chunk=args.chunk,
            progress=bar.update,
        )
    print(f"wrote {data.n} grasps of D({args.r:g}) in {data.chunks} chunks to {data.root}")
    return EXIT_OK
