"""``graspq-verify evaluate``: ``Q_l^-`` of a batch file, of grasps sampled on an object
(``--object``, ``--sample``) or of a chunked dataset directory, in process or on Dask, with
``--certified`` brackets and verdicts and ``--out`` files of per-grasp results.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any

import numpy as np

from ..errors import InvalidArgumentError
from ..grasp import GraspBatch
from .common import (
    EXIT_OK,
    _batch_options,
    _grasps,
    _model,
    _object_options,
    _Parser,
    _physics,
    model_line,
)
from .inputs import _load_object, _read_batch


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="Q_l^- of a batch, rejecting provably zero grasps first",
        description="The pipeline: witnesses on the circular cones, separation of the edge "
        "polytope, Qhull on the rest; values equal the naive Q_l^-.",
    )
    _batch_options(
        parser,
        "batch .npz, .csv or .json with keys contacts, normals, mu, center_of_mass; or a "
        "dataset directory",
        optional=True,
        objects=True,
    )
    _object_options(parser)
    parser.add_argument("--sample", type=int, default=None, help="with --object: grasps to sample")
    kind = parser.add_mutually_exclusive_group()
    kind.add_argument(
        "--jaw", action="store_true", help="with --object: antipodal parallel-jaw grasps"
    )
    kind.add_argument(
        "--contacts",
        type=int,
        default=None,
        help="with --object: contacts per surface grasp (default 3)",
    )
    parser.add_argument(
        "--seed", type=int, default=None, help="with --object: seed of the sampling (default 0)"
    )
    parser.add_argument(
        "--jobs", type=int, default=None, help="run on Dask: this many local worker processes"
    )
    parser.add_argument(
        "--scheduler", default=None, help="run on Dask: a scheduler's address (tcp://HOST:8786)"
    )
    parser.add_argument(
        "--chunk",
        type=int,
        default=None,
        help="with --jobs or --scheduler and a batch file: grasps per Dask task (default 20000)",
    )
    parser.add_argument(
        "--certified",
        action="store_true",
        help="also certify every grasp: q bracket and verdict (~15 ms a grasp on D(2))",
    )
    parser.add_argument("--out", default=None, help="write per-grasp results to .npz or .csv")
    parser.add_argument("--json", action="store_true", help="machine-readable summary")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..pipeline import evaluate

    if args.file is not None and os.path.isdir(args.file):
        return _evaluate_dataset(args)
    dask = args.jobs is not None or args.scheduler is not None
    if args.chunk is not None and not dask:
        raise InvalidArgumentError("chunk", "--chunk goes with --jobs or --scheduler")
    obj = None
    if args.out is not None and not args.out.endswith((".npz", ".csv")):
        raise InvalidArgumentError("out", f"must end in .npz or .csv, got {args.out!r}")
    if args.object is not None:
        obj, batch = _object_grasps(args)
    elif args.file is None:
        raise InvalidArgumentError("file", "give a grasp file or --object SOURCE --sample N")
    else:
        _object_only(args)
        batch = _physics(_read_batch(args.file, "evaluate"), args)
    bar = None
    if len(batch) >= 2000 or args.certified:
        from tqdm import tqdm

        bar = tqdm(
            total=len(batch) * (2 if args.certified and not dask else 1),
            unit="grasp",
            desc="evaluate",
            file=sys.stderr,
            leave=False,
            disable=args.quiet,
        )
    model = _model(args, obj)
    options: dict[str, Any] = {
        "certified": args.certified,
        "progress": None if bar is None else bar.update,
        "metric": model.metric,
        "torque_scale": model.torque_scale,
    }
    if dask:  # the batch runs in chunks of --chunk grasps as Dask tasks: the same values
        from ..distributed import evaluate_dataset

        cluster = {"jobs": args.jobs, "scheduler": args.scheduler, "chunk": args.chunk}
        result = evaluate_dataset(batch, args.edges, **options, **cluster)
    else:
        result = evaluate(batch, args.edges, **options)
    if bar is not None:
        bar.close()
    columns: dict[str, Any] = {
        "index": np.arange(len(batch)),
        "Q_lower": result.values,
        "decided_by": result.decided_by.astype(str),
    }
    if args.certified:
        columns.update(
            q_lower=result.lower,
            q_upper=result.upper,
            converged=result.converged,
            verdict=np.asarray(result.verdict, dtype=str),
        )
    if args.out is not None:
        if args.out.endswith(".npz"):
            np.savez(args.out, edges=args.edges, **columns)
        else:
            _write_results_csv(args.out, columns, len(batch))
    summary = {
        "grasps": len(batch),
        "edges": args.edges,
        "stable": int(np.sum(result.values > 0)),
        "decided_by": result.counts,
        "seconds": {k: round(v, 4) for k, v in result.timings.items()},
    }
    if args.certified:
        assert result.converged is not None and result.verdict is not None  # certified=True
        summary["brackets_closed"] = int(np.sum(result.converged))
        summary["verdicts"] = _verdict_counts(result.verdict)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(model_line(batch, model, args))
        print(f"{_grasps(len(batch))}, Q_{args.edges}^- > 0 for {summary['stable']}")
        ids = batch.meta.get("id")  # labels only from a per-grasp array (meta of n rows)
        ids = ids if isinstance(ids, np.ndarray) and ids.shape == (len(batch),) else None
        for line in _value_lines(result.values, args.edges, ids):
            print(line)
        print("decided by: " + ", ".join(f"{k} {v}" for k, v in result.counts.items()))
        print("seconds: " + ", ".join(f"{k} {v:.3f}" for k, v in result.timings.items()))
        if args.certified:
            print(f"certified brackets closed: {summary['brackets_closed']} of {len(batch)}")
            print("verdicts: " + _verdict_line(summary["verdicts"]))
        if args.out is not None:
            print(f"wrote {args.out}")
    return EXIT_OK


def _evaluate_dataset(args: argparse.Namespace) -> int:
    """``evaluate DIR``: the chunked dataset on Dask (``--jobs`` local processes or
    ``--scheduler`` an address), results per chunk in ``--out`` (a directory) if given."""
    from tqdm import tqdm

    from ..dataset import open_dataset
    from ..distributed import evaluate_dataset

    if args.object is not None:
        raise InvalidArgumentError("object", "give a dataset directory or --object, not both")
    _object_only(args)
    for name in ("mu", "torsion"):
        if getattr(args, name) is not None:
            raise InvalidArgumentError(
                name,
                f"--{name} does not apply to a dataset directory: its chunks hold each grasp's "
                f"{name} (sample --mu writes them; evaluate a batch file to override)",
            )
    if args.chunk is not None:
        raise InvalidArgumentError(
            "chunk", "a dataset's chunks are its files (sample --chunk, dataset.write_batch)"
        )
    if args.out is not None and args.out.endswith((".npz", ".csv")):
        raise InvalidArgumentError("out", "a dataset's results go to a directory (Parquet)")
    if args.jobs is not None and args.scheduler is not None:
        raise InvalidArgumentError("jobs", "give --jobs or --scheduler, not both")
    data = open_dataset(args.file)
    model = _model(args)
    with tqdm(
        total=data.n,
        unit="grasp",
        desc="evaluate",
        file=sys.stderr,
        leave=False,
        disable=args.quiet,
    ) as bar:
        options: dict[str, Any] = {
            "certified": args.certified,
            "progress": bar.update,
            "metric": model.metric,
            "torque_scale": model.torque_scale,
            "scheduler": args.scheduler,
            "jobs": args.jobs,
        }
        if args.out is None:
            result = evaluate_dataset(data, args.edges, **options)
        else:
            written = evaluate_dataset(data, args.edges, out=args.out, **options)
    if args.out is None:
        summary: dict[str, Any] = {
            "grasps": len(result.values),
            "edges": args.edges,
            "stable": int(np.sum(result.values > 0)),
            "decided_by": result.counts,
            "seconds": round(result.timings["total"], 3),
        }
        if args.certified:
            assert result.verdict is not None  # evaluate(certified=True) fills it
            summary["verdicts"] = _verdict_counts(result.verdict)
    else:
        summary = {
            "grasps": written.grasps,
            "edges": args.edges,
            "stable": written.stable,
            "decided_by": written.counts,
            "chunks": {"computed": written.computed, "skipped": written.skipped},
            "seconds": round(written.seconds, 3),
            "task_seconds": round(written.task_seconds, 3),
            "out": str(written.out),
        }
        if args.certified:
            summary["verdicts"] = written.verdicts
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            "model: mu and torsion of each grasp as its chunk holds them, "
            f"metric {model.metric}, torque scale {model.torque_scale:.6g}"
        )
        print(f"{_grasps(summary['grasps'])}, Q_{args.edges}^- > 0 for {summary['stable']}")
        if args.out is None:
            for line in _value_lines(result.values, args.edges):
                print(line)
        print("decided by: " + ", ".join(f"{k} {v}" for k, v in summary["decided_by"].items()))
        if args.certified:
            print("verdicts: " + _verdict_line(summary["verdicts"]))
        if args.out is not None:
            chunks = summary["chunks"]
            print(
                f"chunks: {chunks['computed']} computed, {chunks['skipped']} done before; "
                f"{summary['seconds']} s ({summary['task_seconds']} s in tasks); "
                f"wrote {summary['out']}"
            )
        else:
            print(f"seconds: {summary['seconds']}")
    return EXIT_OK


def _object_grasps(args: argparse.Namespace) -> tuple[Any, GraspBatch]:
    """The object of ``--object`` and the grasps sampled on it (``--sample``, ``--jaw`` or
    ``--contacts``, ``--mu``, ``--seed``, ``--torsion``)."""
    from ..objects import sample_antipodal, sample_surface_grasps

    if args.sample is None:
        raise InvalidArgumentError("sample", "--object needs --sample N (grasps to sample)")
    if args.file is not None:
        raise InvalidArgumentError("object", "give a grasp file or --object, not both")
    obj = _load_object(args.object)
    mu = obj.mu if args.mu is None else args.mu
    torsion = 0.0 if args.torsion is None else args.torsion
    contacts = 3 if args.contacts is None else args.contacts
    seed = 0 if args.seed is None else args.seed
    if seed < 0:
        raise InvalidArgumentError("seed", f"must be a non-negative integer, got {seed}")
    if args.jaw:
        if torsion == 0.0:
            print(
                "graspq-verify: note: two hard contacts are never force closure (Q = 0 for every "
                "jaw grasp); pass --torsion for soft fingers",
                file=sys.stderr,
            )
        batch = sample_antipodal(obj, args.sample, mu=mu, seed=seed, torsion=torsion)
    else:
        batch = sample_surface_grasps(
            obj, args.sample, m=contacts, mu=mu, seed=seed, torsion=torsion
        )
    return obj, batch


def _object_only(args: argparse.Namespace) -> None:
    """Refuse the sampling options when no ``--object`` is sampled."""
    for name, option in (
        ("sample", "--sample"),
        ("jaw", "--jaw"),
        ("contacts", "--contacts"),
        ("seed", "--seed"),
    ):
        if getattr(args, name) not in (None, False):
            raise InvalidArgumentError(
                name, f"{option} goes with --object (it samples grasps on the object)"
            )


def _value_lines(values: np.ndarray, edges: int, ids: Any = None) -> list[str]:
    """The values ``evaluate`` computed: each one for up to 20 grasps, else their spread (all
    of them go to ``--out``)."""
    name = f"Q_{edges}^-"
    if len(values) <= 20:
        labels = [str(k) if ids is None else str(ids[k]) for k in range(len(values))]
        return [f"  grasp {label}: {name} = {v:.9g}" for label, v in zip(labels, values)]
    low, mid, high = np.quantile(values, [0.0, 0.5, 1.0])
    return [
        f"{name}: min {low:.6g}, median {mid:.6g}, max {high:.6g} "
        f"(every value: --out FILE.csv or .npz)"
    ]


def _verdict_counts(verdict: np.ndarray) -> dict[str, int]:
    from ..certify import verdict_counts

    return {k: v for k, v in verdict_counts(verdict).items() if v}


def _verdict_line(counts: dict[str, int]) -> str:
    return ", ".join(f"{k} {v}" for k, v in counts.items()) or "none"


def _write_results_csv(path: str, columns: dict[str, Any], n: int) -> None:
    """``evaluate --out FILE.csv``: a header and one row per grasp, floats exact (``repr``),
    ``converged`` as true/false, ``index`` the grasp's row in the input."""

    def cell(name: str, k: int) -> str:
        value = columns[name][k]
        if name == "index":
            return str(int(value))
        if name == "converged":
            return "true" if value else "false"
        if name in ("decided_by", "verdict"):
            return str(value)
        return repr(float(value))

    names = list(columns)
    with open(path, "w") as fh:
        fh.write(",".join(names) + "\n")
        for k in range(n):
            fh.write(",".join(cell(c, k) for c in names) + "\n")
