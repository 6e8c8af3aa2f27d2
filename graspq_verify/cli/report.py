"""``graspq-verify report``: the paper re-verified as a document (``graspq_verify.report``)."""

from __future__ import annotations

import argparse

from ..errors import InvalidArgumentError
from .common import EXIT_NOT_STABLE, EXIT_OK, _Parser


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "report",
        help="re-verify the paper: claims, figures and cross-checks as a document",
        description="Run the experiments of the paper on fresh grasps, check every claim (Lemmas "
        "3.1-3.7, Theorems 3.3 and 3.6), redraw the figures and write index.html, "
        "report.md and data.json. The finished pieces are saved in a store (--store; by "
        "default in the user's cache): a stopped run resumes from them, and a run that finds "
        "them all re-renders the report without computing. Exit 0 when every claim passes, 1 "
        "otherwise.",
    )
    parser.add_argument(
        "--profile",
        choices=("tiny", "quick", "full"),
        default="quick",
        help="sizes: quick (about 3 minutes), full (the paper's 100 000 grasps; hours), "
        "tiny (seconds)",
    )
    parser.add_argument("--out", default=None, help="output directory (default reports/<profile>)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random draw (default 0)")
    parser.add_argument(
        "--store",
        default=None,
        help="directory of the saved pieces (default $XDG_CACHE_HOME/graspq-verify/reports/"
        "<profile>-<seed>, else under ~/.cache)",
    )
    parser.add_argument(
        "--fresh", action="store_true", help="discard the pieces saved in --store first"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="run the chunks as Dask tasks on a local cluster of this many processes (the "
        "distributed extra; the same values)",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        help="run the chunks as Dask tasks on the cluster of this scheduler (tcp://HOST:8786; "
        "best with --store on a path its workers share)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..report import build_report
    from ..report.store import default_store

    if args.jobs is not None and args.scheduler is not None:
        raise InvalidArgumentError("jobs", "give --jobs or --scheduler, not both")
    store = args.store if args.store is not None else default_store(args.profile, args.seed)
    result = build_report(
        args.profile,
        args.out,
        args.seed,
        fresh=args.fresh,
        progress=not args.no_progress,
        jobs=args.jobs,
        scheduler=args.scheduler,
        store=store,
    )
    out = args.out if args.out is not None else f"reports/{args.profile}"
    claims = result["claims"]
    for claim in claims:
        print(f"{claim['claim']:<12} {'passed' if claim['passed'] else 'FAILED'}")
    for row in result["comparisons"]:
        print(
            f"{row['quantity']}: paper {row['paper']:g}, ours {row['ours']:.4g} — {row['verdict']}"
        )
    print(
        f"wrote {out}/index.html, {out}/report.md, {out}/data.json "
        f"({result['environment']['wall_seconds']:.0f} s; pieces in {store})"
    )
    return EXIT_OK if all(c["passed"] for c in claims) else EXIT_NOT_STABLE
