"""Command-line interface: parsing and printing only; every number comes from the library.

Exit codes: 0 success (or a stable verdict), 1 not stable / failure, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import __version__
from .bounds import contact_radius
from .certify import certify, check_certificate
from .conventions import TORQUE_CONVENTIONS
from .errors import GraspqError, HullError, InvalidArgumentError
from .grasp import Grasp, GraspBatch
from .hull import hull_quality
from .model import METRICS, Model, check_metric, error_bounds, lipschitz_constants
from .tolerances import tol

EXIT_OK, EXIT_NOT_STABLE, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _check_file(file: str, command: str) -> Path:
    """A grasp or batch file named on the command line (a directory is a dataset, which only
    ``certify --index`` and ``evaluate`` read)."""
    path = Path(file)
    if path.is_dir():
        raise InvalidArgumentError(
            "file",
            f"{path} is a directory: {command} reads a grasp or batch file (.json, .npz, .csv); "
            "a dataset directory is read by certify --index and evaluate",
        )
    return path


def _read_batch(file: str, command: str) -> GraspBatch:
    """The batch in ``file`` (JSON, NPZ, or CSV with the claims format's grasp columns: its
    claims are the audit's to read, which a note on stderr says)."""
    path = _check_file(file, command)
    if path.suffix.lower() != ".csv":
        return GraspBatch.load(path)
    from .audit.files import CLAIM_COLUMNS
    from .files import read_csv
    from .grasp import batch_from_table

    table = read_csv(path)
    if "Q_lower" in table and "c0_x" not in table:
        raise InvalidArgumentError(
            "file",
            f"{path} holds the results of evaluate (Q_lower, ..), not grasps: give the grasp "
            "file they were computed from",
        )
    batch = batch_from_table(table, ignore=CLAIM_COLUMNS)
    claims = [c for c in CLAIM_COLUMNS if c in table]
    if claims:
        print(
            f"graspq-verify: note: {path.name} is a claims file; {command} reads its grasps, not "
            f"its {', '.join(claims)} (graspq-verify audit reads those)",
            file=sys.stderr,
        )
    return batch


def _physics(g: Any, args: argparse.Namespace) -> Any:
    """``g`` (a ``Grasp`` or ``GraspBatch``) with ``--mu`` and ``--torsion`` applied to every
    contact where given: the command line overrides the file."""
    if args.mu is None and args.torsion is None:
        return g
    mu = g.mu if args.mu is None else args.mu
    torsion = g.torsion if args.torsion is None else args.torsion
    return type(g)(g.contacts, g.normals, mu, g.center_of_mass, torsion, meta=g.meta)


def _model_options(
    parser: argparse.ArgumentParser, physics: bool = True, objects: bool = False
) -> None:
    """The model options every command that evaluates a grasp takes, with one meaning each:
    ``--mu`` and ``--torsion`` override the grasp's physics, ``--metric`` and
    ``--torque-scale`` choose how wrenches are measured.  ``physics=False`` (min-friction)
    hides the three that it refuses; ``objects``: the command also takes ``--object``."""
    with_object = {
        "mu": "; with --object the object's" if objects else "",
        "torsion": "; 0 with --object" if objects else "",
        "scale": "; with --object also graspit (1 / the largest vertex distance from the "
        "centre of mass) or dexnet (1 / median extent)"
        if objects
        else "; unit is 1",
    }

    def shown(text: str) -> str:
        return text if physics else argparse.SUPPRESS

    parser.add_argument(
        "--mu",
        type=float,
        default=None,
        help=shown(
            f"friction coefficient of every contact (default: the file's{with_object['mu']})"
        ),
    )
    parser.add_argument(
        "--torsion",
        type=float,
        default=None,
        metavar="GAMMA",
        help="soft fingers: torsional friction of every contact, 0 for hard contacts (default: "
        f"the file's{with_object['torsion']})",
    )
    parser.add_argument(
        "--metric",
        type=_metric_value,
        default="L1",
        metavar="{" + ",".join(METRICS) + "}",
        help=shown(
            "wrench-space metric (default L1: sum of normal forces <= 1; Linf: each normal "
            "force <= 1)"
        ),
    )
    parser.add_argument(
        "--torque-scale",
        type=_torque_scale_value,
        default=1.0,
        metavar="LAMBDA",
        help=shown(
            "multiply torques by this lambda > 0 (default 1: torques in the contacts' units)"
            + with_object["scale"]
        ),
    )


def _metric_value(text: str) -> str:
    """``--metric``: L1 or Linf (``model.check_metric``'s spellings)."""
    try:
        return check_metric(text)
    except InvalidArgumentError:
        raise argparse.ArgumentTypeError(
            f"must be one of {', '.join(METRICS)}, got {text!r}"
        ) from None


def _torque_scale_value(text: str) -> float | str:
    """``--torque-scale``: a number, or an object's convention (``TORQUE_CONVENTIONS``)."""
    if text.strip().lower() in TORQUE_CONVENTIONS:
        return text.strip().lower()
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a number or one of {', '.join(TORQUE_CONVENTIONS)}, got {text!r}"
        ) from None


def _model(args: argparse.Namespace, obj: Any = None) -> Model:
    """The model of ``--metric`` and ``--torque-scale`` (the library checks both); a named
    torque convention is the object's number (``GraspObject.torque_scale``)."""
    scale = args.torque_scale
    if isinstance(scale, str):
        if scale == "unit":
            scale = 1.0
        elif obj is None:
            raise InvalidArgumentError(
                "torque_scale",
                f"{scale!r} is an object's convention: give a number, or --object SOURCE "
                "(certify and evaluate take it)",
            )
        else:
            scale = obj.torque_scale(scale)
    return Model(args.metric, scale)


def _values(values: np.ndarray) -> str:
    """Per-contact values in one phrase: one number when all agree, else their range."""
    low, high = float(np.min(values)), float(np.max(values))
    return f"{low:g}" if low == high else f"{low:g} to {high:g} (per contact)"


def model_line(g: Any, model: Model, args: argparse.Namespace | None = None) -> str:
    """What a command answered for: friction, contact kind, metric and torque scale."""
    contacts = _contact_kind(g)
    named = args is not None and isinstance(args.torque_scale, str) and args.torque_scale
    scale = f"{model.torque_scale:.6g}" + (f" ({named})" if named else "")
    mu = _values(np.asarray(g.contact_mu))
    return f"model: mu {mu}, {contacts}, metric {model.metric}, torque scale {scale}"


def _contact_kind(g: Any) -> str:
    torsion = np.asarray(g.contact_torsion)
    if not np.any(torsion > 0):
        return "hard contacts"
    return f"soft fingers, torsion {_values(torsion)}"


def _grasps(n: int) -> str:
    return f"{n} grasp" + ("" if n == 1 else "s")


def _object_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--object",
        default=None,
        metavar="SOURCE",
        help="a mesh file trimesh reads, or ycb:<name> (needs the objects extra)",
    )


def _load_object(source: str) -> Any:
    """``objects.load_object``, its warnings (e.g. the centre of mass of a mesh that is not
    watertight) printed as one line each on stderr."""
    import warnings

    from .objects import load_object

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        obj = load_object(source)
    for w in caught:
        print(f"graspq-verify: warning: {w.message}", file=sys.stderr)
    return obj


def _object_grasps(args: argparse.Namespace) -> tuple[Any, GraspBatch]:
    """The object of ``--object`` and the grasps sampled on it (``--sample``, ``--jaw`` or
    ``--contacts``, ``--mu``, ``--seed``, ``--torsion``)."""
    from .objects import sample_antipodal, sample_surface_grasps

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


def _batch_options(
    parser: argparse.ArgumentParser, file_help: str, optional: bool = False, objects: bool = False
) -> None:
    parser.add_argument("file", nargs="?" if optional else None, help=file_help)
    parser.add_argument(
        "--edges", type=int, default=8, help="edges per friction cone, l >= 3 (default 8)"
    )
    _model_options(parser, objects=objects)


def _quality(args: argparse.Namespace) -> int:
    batch = _physics(_read_batch(args.file, "quality"), args)
    model = _model(args)
    metric, scale = model.metric, model.torque_scale
    lower = hull_quality(batch, args.edges, metric=metric, torque_scale=scale)
    outer = hull_quality(batch, args.edges, circumscribed=True, metric=metric, torque_scale=scale)
    r = contact_radius(batch)
    err, lip = error_bounds(batch, model, args.edges), lipschitz_constants(batch, model)
    rows = [
        {
            "Q_lower": float(lower.value[i]),
            "Q_outer": float(outer.value[i]),
            "error_bound": float(err[i]),
            "lipschitz_constant": float(lip[i]),
            "radius": float(r[i]),
            "mu": batch.mu[i].tolist(),
            **({} if not batch.has_torsion else {"torsion": batch.torsion[i].tolist()}),
            **({} if model.is_default else model.to_dict()),
            "edges": args.edges,
            "wrench_rank": int(lower.rank[i]),
            "method": str(lower.method[i]),
        }
        for i in range(len(batch))
    ]
    if args.json:
        print(json.dumps(rows[0] if len(rows) == 1 else rows, indent=2))
        return EXIT_OK
    print(model_line(batch, model, args))
    for i, row in enumerate(rows):
        prefix = f"grasp {i}: " if len(rows) > 1 else ""
        note = (
            ""
            if row["wrench_rank"] == 6
            else f" (wrench set of affine rank {row['wrench_rank']} < 6: no interior)"
        )
        print(f"{prefix}Q_{args.edges}^- = {row['Q_lower']:.9g}{note}")
        print(
            f"{prefix}Q_{args.edges}^+ = {row['Q_outer']:.9g}  "
            "(circumscribed cones, an upper bound on Q)"
        )
        print(
            f"{prefix}Err(r={row['radius']:.4g}, l={args.edges}) = {row['error_bound']:.6g}  "
            "(Lemma 3.2)"
        )
        print(f"{prefix}Lipschitz constant L = {row['lipschitz_constant']:.6g}  (Theorem 3.6)")
    if len(rows) > 1:
        print(f"{int(np.sum(lower.value > 0))} of {len(rows)} grasps have Q_{args.edges}^- > 0")
    return EXIT_OK


def _rays_grasp(args: argparse.Namespace) -> tuple[Any, Grasp]:
    """The grasp of ``--object`` and ``--rays`` (JSON: ``origins``, ``directions`` ``(m, 3)``,
    optional ``mu`` and ``torsion``): the first hits of the finger rays."""
    from .objects import finger_rays

    if args.file is not None:
        raise InvalidArgumentError("object", "give a grasp file or --object with --rays, not both")
    if args.rays is None:
        raise InvalidArgumentError(
            "rays", "--object needs --rays FILE (finger origins, directions)"
        )
    from .files import read_json

    rays = read_json(args.rays, "rays")
    if not isinstance(rays, dict) or not {"origins", "directions"} <= set(rays):
        raise InvalidArgumentError("rays", "must be a JSON object with origins and directions")
    from .files import check_keys

    check_keys(rays, ("origins", "directions", "mu", "torsion"), str(args.rays), field="rays")
    obj = _load_object(args.object)
    # the command line overrides the rays file, which overrides the object's friction
    mu = args.mu if args.mu is not None else rays.get("mu", obj.mu)
    torsion = args.torsion if args.torsion is not None else rays.get("torsion", 0.0)
    g = finger_rays(obj, rays["origins"], rays["directions"], mu=mu, torsion=torsion)
    if not isinstance(g, Grasp):
        raise InvalidArgumentError("rays", "origins and directions must have shape (m, 3)")
    return obj, g


def _indexed_grasp(file: str, index: int | None) -> Grasp:
    """The grasp of ``file``: a grasp JSON, or grasp ``index`` of a batch (.npz/.json) or of a
    chunked dataset (a directory; ``index`` is the global index of its results)."""
    path = Path(file)
    if index is not None and (isinstance(index, bool) or index < 0):
        raise InvalidArgumentError("index", f"must be a non-negative integer, got {index!r}")
    if path.is_dir():
        from .dataset import open_dataset

        data = open_dataset(path)
        if index is None:
            raise InvalidArgumentError(
                "index", f"{path} is a dataset of {data.n} grasps: give --index K"
            )
        if index >= data.n:
            raise InvalidArgumentError("index", f"must be below {data.n} (the dataset's size)")
        chunk = index // data.chunk
        indices, batch = data.read(chunk)
        rows = np.flatnonzero(indices == index)
        if rows.size != 1:
            raise InvalidArgumentError("dataset", f"chunk {chunk} does not hold grasp {index}")
        return batch[int(rows[0])]
    batch = _read_batch(file, "certify")
    if index is None:
        if len(batch) != 1:
            raise InvalidArgumentError(
                "index", f"{path} is a batch of {len(batch)} grasps: give --index K"
            )
        index = 0
    if index >= len(batch):
        raise InvalidArgumentError("index", f"must be below {len(batch)} (the batch's size)")
    return batch[index]


def _certify(args: argparse.Namespace) -> int:
    obj = None
    if args.object is not None:
        if args.file is not None:
            raise InvalidArgumentError("object", "give a grasp file or --object, not both")
        if args.index is not None:
            raise InvalidArgumentError("index", "picks a grasp of a batch or dataset file")
        obj, g = _rays_grasp(args)
    elif args.rays is not None:
        raise InvalidArgumentError("rays", "--rays goes with --object (the mesh the rays hit)")
    elif args.file is None:
        raise InvalidArgumentError("file", "give a grasp file or --object SOURCE --rays FILE")
    else:
        g = _physics(_indexed_grasp(args.file, args.index), args)
    model = _model(args, obj)
    # the library checks tol (a positive finite number)
    cert = certify(g, tol=args.tol, metric=model.metric, torque_scale=model.torque_scale)
    checks = check_certificate(g, cert)
    if args.json:
        print(cert.to_json())
    else:
        print(model_line(g, model, args))
        print(f"verdict: {cert.verdict}" + (f"  ({cert.reason})" if cert.reason else ""))
        reached = "reached" if cert.converged else "not reached"
        print(
            f"q in [{cert.q_lower:.9g}, {cert.q_upper:.9g}]  "
            f"(width {cert.width:.2g}, tolerance {cert.tolerance:g} {reached}; "
            f"method {cert.method})"
        )
        print(f"Q in [{cert.Q_lower:.9g}, {cert.Q_upper:.9g}]")
        if cert.certified_radius > 0:
            kind = "force closure" if cert.verdict == "stable" else "q < 0"
            print(
                f"certified radius {cert.certified_radius:.6g}: every grasp g' with d(g, g') < it "
                f"keeps {kind} (Theorem 3.6, L = {cert.lipschitz_constant:.6g})"
            )
        print(
            "classical: "
            + ", ".join(
                f"Q_{l}^- = {v:.6g} (Err {cert.error_bound[l]:.3g})"
                for l, v in cert.quality_lower.items()
            )
        )
        print(f"checks without a solver: {sum(checks.values())}/{len(checks)} passed")
        for name, ok in checks.items():
            print(f"  [{'ok' if ok else 'FAILED'}] {name}")
    return EXIT_OK if cert.verdict == "stable" else EXIT_NOT_STABLE


def _min_friction(args: argparse.Namespace) -> int:
    from .friction import check_min_friction, min_friction

    for name, option, reason in (
        (
            "mu",
            "--mu",
            "it finds the friction (every contact's mu scaled together, in the "
            "ratios of the file's)",
        ),
        (
            "metric",
            "--metric",
            "force closure, and so the minimum friction, is the same under every metric",
        ),
        (
            "torque_scale",
            "--torque-scale",
            "force closure, and so the minimum friction, is the "
            "same under every torque scale (a linear change of wrench coordinates)",
        ),
    ):
        if getattr(args, name) != {"mu": None, "metric": "L1", "torque_scale": 1.0}[name]:
            raise InvalidArgumentError(name, f"{option} does not apply to min-friction: {reason}")
    batch = _physics(_read_batch(args.file, "min-friction"), args)
    grasps = [batch[k] for k in range(len(batch))]
    results = [min_friction(g, tol=args.tol, rtol=args.rtol) for g in grasps]
    checked = [all(check_min_friction(g, r).values()) for g, r in zip(grasps, results)]
    if args.json:
        items = [json.loads(r.to_json()) for r in results]
        print(json.dumps(items[0] if len(items) == 1 else items, indent=2))
    else:
        print(
            f"model: {_contact_kind(batch)}, every contact's mu scaled together (force closure "
            "is the same under every metric and torque scale)"
        )
    for k, (g, r) in enumerate(zip(grasps, results)):
        if args.json:
            break
        checks = check_min_friction(g, r)
        head = f"grasp {k}: " if len(results) > 1 else ""
        if r.status == "infinite":
            print(f"{head}minimum friction: inf ({r.reason})")
        else:
            print(
                f"{head}minimum friction in [{r.lower:.9g}, {r.upper:.9g}]  "
                f"(width {r.width:.2g}, tolerance {r.tolerance:g}, {r.status})"
            )
            if r.status != "bracketed":
                print(f"  {r.reason}")
        print(f"  checks without a solver: {sum(checks.values())}/{len(checks)} passed")
    closed = all(r.status == "bracketed" for r in results)
    return EXIT_OK if closed and all(checked) else EXIT_NOT_STABLE


def _evaluate_dataset(args: argparse.Namespace) -> int:
    """``evaluate DIR``: the chunked dataset on Dask (``--jobs`` local processes or
    ``--scheduler`` an address), results per chunk in ``--out`` (a directory) if given."""
    from tqdm import tqdm

    from .dataset import open_dataset
    from .distributed import evaluate_dataset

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
    from .certify import verdict_counts

    return {k: v for k, v in verdict_counts(verdict).items() if v}


def _verdict_line(counts: dict[str, int]) -> str:
    return ", ".join(f"{k} {v}" for k, v in counts.items()) or "none"


def _sample(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from .dataset import sample_dataset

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


def _evaluate(args: argparse.Namespace) -> int:
    from .pipeline import evaluate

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
        from .distributed import evaluate_dataset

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


def _bench(args: argparse.Namespace) -> int:
    from . import benchmark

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


def _report(args: argparse.Namespace) -> int:
    from .report import build_report
    from .report.store import default_store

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


def _audit(args: argparse.Namespace) -> int:
    from .audit import audit, convention_of, read_claims, write_report

    claims = read_claims(args.file)
    edges: Any = args.edges if args.edges is not None else claims.edges
    conv = convention_of(args.convention or claims.convention or "graspq", args.normals)
    scale: Any = claims.torque_scale
    if args.torque_scale is not None:
        try:
            scale = float(args.torque_scale)
        except ValueError:
            scale = args.torque_scale  # "contact_radius" or a name: the library checks it
    result = audit(
        claims.batch,
        claims.claimed_q,
        claims.claimed_fc,
        edges,
        metric=args.metric,
        torque_scale=scale,
        tol=args.tol,
        convention=conv,
        workers=args.workers,
    )
    source = Path(args.file)
    out = Path(args.out) if args.out is not None else source.with_name(source.stem + "-audit")
    write_report(result, out, claims.ids, source=source.name)
    counts = result.counts
    if args.json:
        print(json.dumps({**result.summary(), "out": str(out)}, indent=2))
    else:
        audited_scale = _values(np.asarray(result.torque_scale, dtype=float)).replace(
            "(per contact)", "(per grasp)"
        )
        print(
            f"model: convention {conv.name}, {conv.normals} normals as read, metric "
            f"{result.metric}, torque scale "
            f"{audited_scale}, edges {edges if edges is not None else 'not stated'}"
        )
        print(f"{len(result)} claims: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
        for i in result.worst(5):
            label = claims.ids[i] if claims.ids is not None else str(i)
            print(f"  grasp {label} ({result.kind[i]}): {result.reason[i]}")
        print(
            f"wrote {out}/index.html, report.md, audit.json and {len(result.findings)} "
            "certificate(s)"
        )
    return EXIT_NOT_STABLE if counts["impossible"] else EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="graspq-verify",
        description="Evaluate, bound and certify the classical L1 "
        "(Ferrari-Canny) grasp quality Q (Pokorny & Kragic 2013).",
    )
    parser.add_argument("--version", action="version", version=f"graspq-verify {__version__}")
    parser.add_argument(
        "-v", "--verbose", action="count", default=0, help="log more (-v info, -vv debug)"
    )
    parser.add_argument(
        "-q", "--quiet", action="store_true", help="log errors only, no progress bars"
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    q = sub.add_parser(
        "quality",
        help="classical Q_l^- (and the outer Q_l^+) of a grasp file",
        description="Q_l^- by Qhull on the l-edge cones, Q_l^+ on the circumscribed cones, "
        "Err(r, l) and the Lipschitz constant, for a grasp (.json) or batch (.json/.npz).",
    )
    _batch_options(
        q, "grasp JSON, or a batch .npz, .csv or .json (keys contacts, normals, mu, center_of_mass)"
    )
    q.add_argument("--json", action="store_true", help="machine-readable output")
    q.set_defaults(run=_quality)
    c = sub.add_parser(
        "certify",
        help="certify one grasp: verdict, q bracket, certified radius, evidence",
        description="Bracket the signed quality q to --tol, gather evidence that re-checks "
        "without a solver, and print the verdict: what the bracket proves (stable when its "
        "lower end exceeds --tol, unstable when its upper end is below -tol, marginal within "
        "[-tol, tol]), and separately its width and whether it reached --tol. Exit 0 stable "
        "(whether or not the bracket reached --tol), 1 unstable, marginal or undecided, "
        "2 bad input.",
    )
    c.add_argument(
        "file",
        nargs="?",
        help="grasp JSON with keys contacts, normals, mu, center_of_mass; or, with --index, a "
        "batch (.npz/.json) or a chunked dataset directory",
    )
    c.add_argument(
        "--index",
        type=int,
        default=None,
        help="certify grasp K of a batch or dataset: the same bracket and verdict as row K of "
        "evaluate --certified",
    )
    c.add_argument(
        "--tol",
        type=float,
        default=tol.bracket,
        help="width of the q bracket (default %(default)g)",
    )
    _object_options(c)
    c.add_argument(
        "--rays",
        default=None,
        help="with --object: JSON of finger origins and directions (optional mu, torsion; "
        "--mu and --torsion override them)",
    )
    c.add_argument("--json", action="store_true", help="print the certificate as JSON")
    _model_options(c, objects=True)
    c.set_defaults(run=_certify)
    e = sub.add_parser(
        "evaluate",
        help="Q_l^- of a batch, rejecting provably zero grasps first",
        description="The pipeline: witnesses on the circular cones, separation of the edge "
        "polytope, Qhull on the rest; values equal the naive Q_l^-.",
    )
    _batch_options(
        e,
        "batch .npz, .csv or .json with keys contacts, normals, mu, center_of_mass; or a "
        "dataset directory",
        optional=True,
        objects=True,
    )
    _object_options(e)
    e.add_argument("--sample", type=int, default=None, help="with --object: grasps to sample")
    kind = e.add_mutually_exclusive_group()
    kind.add_argument(
        "--jaw", action="store_true", help="with --object: antipodal parallel-jaw grasps"
    )
    kind.add_argument(
        "--contacts",
        type=int,
        default=None,
        help="with --object: contacts per surface grasp (default 3)",
    )
    e.add_argument(
        "--seed", type=int, default=None, help="with --object: seed of the sampling (default 0)"
    )
    e.add_argument(
        "--jobs", type=int, default=None, help="run on Dask: this many local worker processes"
    )
    e.add_argument(
        "--scheduler", default=None, help="run on Dask: a scheduler's address (tcp://HOST:8786)"
    )
    e.add_argument(
        "--chunk",
        type=int,
        default=None,
        help="with --jobs or --scheduler and a batch file: grasps per Dask task (default 20000)",
    )
    e.add_argument(
        "--certified",
        action="store_true",
        help="also certify every grasp: q bracket and verdict (~15 ms a grasp on D(2))",
    )
    e.add_argument("--out", default=None, help="write per-grasp results to .npz or .csv")
    e.add_argument("--json", action="store_true", help="machine-readable summary")
    e.set_defaults(run=_evaluate)
    f = sub.add_parser(
        "min-friction",
        help="the certified minimum friction for force closure of a grasp (or each of a batch)",
        description="Bracket the smallest mu (every contact's friction scaled together) at "
        "which the grasp is force closure, to --tol, with a separating witness at the lower "
        "end and internal forces at the upper end that re-check without a solver. Exit 0 when "
        "every bracket closed, 1 when one is infinite (one contact, two hard ones) or "
        "undecided, 2 bad input.",
    )
    f.add_argument("file", help="grasp JSON, or a batch .json/.npz")
    f.add_argument(
        "--tol", type=float, default=tol.bracket, help="width of the bracket (default %(default)g)"
    )
    f.add_argument(
        "--rtol",
        type=float,
        default=0.0,
        help="or this fraction of the lower end where wider (default 0; 1e-6 closes mu* > ~50)",
    )
    f.add_argument("--json", action="store_true", help="print the result(s) as JSON")
    _model_options(f, physics=False)
    f.set_defaults(run=_min_friction)
    sm = sub.add_parser(
        "sample",
        help="write a chunked dataset of the paper's D(r) (Parquet, chunk-reproducible)",
        description="Draw N grasps of D(r) in chunks of --chunk, chunk c from the seed sequence "
        "(seed, c), as Parquet files in --out; an interrupted run resumes. Needs the "
        "distributed extra.",
    )
    sm.add_argument("--n", type=int, required=True, help="number of grasps")
    sm.add_argument("--out", required=True, help="output directory")
    sm.add_argument("--chunk", type=int, default=20000, help="grasps per chunk (default 20000)")
    sm.add_argument("--m", type=int, default=3, help="contacts per grasp (default 3)")
    sm.add_argument("--r", type=float, default=2.0, help="radius of D(r) (default 2)")
    sm.add_argument("--mu", type=float, default=1.0, help="friction (default 1)")
    sm.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    sm.set_defaults(run=_sample)
    b = sub.add_parser(
        "bench",
        help="run the benchmark suite and print its tables",
        description="Pipeline vs naive Q_l^- (Figs. 8-10), errors against the certified Q "
        "(Figs. 5-6), growth with size; every ratio measured in this run.",
    )
    b.add_argument("--quick", action="store_true", help="small sizes (about a minute)")
    b.add_argument("--seed", type=int, default=0)
    b.set_defaults(run=_bench)
    r = sub.add_parser(
        "report",
        help="re-verify the paper: claims, figures and cross-checks as a document",
        description="Run the experiments of the paper on fresh grasps, check every claim (Lemmas "
        "3.1-3.7, Theorems 3.3 and 3.6), redraw the figures and write index.html, "
        "report.md and data.json. The finished pieces are saved in a store (--store; by "
        "default in the user's cache): a stopped run resumes from them, and a run that finds "
        "them all re-renders the report without computing. Exit 0 when every claim passes, 1 "
        "otherwise.",
    )
    r.add_argument(
        "--profile",
        choices=("tiny", "quick", "full"),
        default="quick",
        help="sizes: quick (about 3 minutes), full (the paper's 100 000 grasps; hours), "
        "tiny (seconds)",
    )
    r.add_argument("--out", default=None, help="output directory (default reports/<profile>)")
    r.add_argument("--seed", type=int, default=0, help="seed of every random draw (default 0)")
    r.add_argument(
        "--store",
        default=None,
        help="directory of the saved pieces (default $XDG_CACHE_HOME/graspq-verify/reports/"
        "<profile>-<seed>, else under ~/.cache)",
    )
    r.add_argument("--fresh", action="store_true", help="discard the pieces saved in --store first")
    r.add_argument("--no-progress", action="store_true", help="no progress bars")
    r.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="run the chunks as Dask tasks on a local cluster of this many processes (the "
        "distributed extra; the same values)",
    )
    r.add_argument(
        "--scheduler",
        default=None,
        help="run the chunks as Dask tasks on the cluster of this scheduler (tcp://HOST:8786; "
        "best with --store on a path its workers share)",
    )
    r.set_defaults(run=_report)
    a = sub.add_parser(
        "audit",
        help="audit another implementation's claimed qualities against certificates",
        description="Read a claims file (grasps and their claimed Q and/or force closure; "
        "graspq_verify.audit.files documents the NPZ and CSV formats), certify where a claim "
        "needs it, and classify each claim: impossible (a certificate that re-checks "
        "contradicts it by more than --tol), inconsistent with the stated --edges, "
        "undetermined, or consistent. Writes index.html, report.md, audit.json, a plot and one "
        "certificate per impossible claim into --out. Exit 0 when no claim is impossible, 1 "
        "otherwise, 2 bad input.",
    )
    a.add_argument("file", help="claims file: .npz or .csv")
    a.add_argument(
        "--edges",
        type=int,
        default=None,
        help="the claimant's edges per cone l (the paper's assignment): also seeks claims "
        "below Q - Err(r, l) and inconsistent with Q_l^-",
    )
    a.add_argument(
        "--convention",
        default=None,
        help="the claimant's conventions: graspq (default), signed, dexnet (outward normals, 0 "
        "for not force closure) or graspit (-1 for not force closure; needs --torque-scale: "
        "GraspIt's 1 / the object's largest vertex distance from the centre of mass)",
    )
    a.add_argument(
        "--normals", choices=("inward", "outward"), default=None, help="override the normals"
    )
    a.add_argument(
        "--metric",
        type=_metric_value,
        default=None,
        metavar="{" + ",".join(METRICS) + "}",
        help="the claimant's metric (default: the convention's, L1)",
    )
    a.add_argument(
        "--torque-scale",
        default=None,
        help="lambda > 0 or contact_radius (1 / each grasp's largest contact distance from the "
        "centre of mass, not GraspIt's) (default: the file's column, else 1; --convention graspit "
        "refuses without one)",
    )
    a.add_argument(
        "--tol", type=float, default=tol.bracket, help="the audit's resolution (%(default)g)"
    )
    a.add_argument("--out", default=None, help="output directory (default <claims>-audit)")
    a.add_argument("--workers", type=int, default=None, help="threads (default one per core)")
    a.add_argument("--json", action="store_true", help="print the summary as JSON")
    a.set_defaults(run=_audit)
    return parser


def _logging(args: argparse.Namespace) -> None:
    """Python logging for the run: warnings by default, ``-v`` info, ``-vv`` debug, ``-q``
    errors only (the library logs under ``graspq_verify``; Dask's own loggers stay quiet)."""
    import logging

    level = (
        logging.ERROR
        if args.quiet
        else (logging.WARNING, logging.INFO, logging.DEBUG)[min(args.verbose, 2)]
    )
    logger = logging.getLogger("graspq_verify")
    logger.setLevel(level)
    if not logger.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("graspq-verify: %(levelname)s: %(message)s"))
        logger.addHandler(handler)
    if level > logging.DEBUG:
        logging.getLogger("distributed").setLevel(max(level, logging.WARNING))
        # a task's error reaches the client, which reports it on one line: the worker's own
        # log of it (with the task's traceback) would say the same thing again
        logging.getLogger("distributed.worker").setLevel(logging.CRITICAL)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if getattr(args, "out", None) == "":
            parser.error("argument --out: must not be empty (it would write into '.')")
    except SystemExit as exc:  # a usage error (2, printed on one line), --help or --version (0)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    _logging(args)
    try:
        code = args.run(args)
        sys.stdout.flush()  # a closed pipe shows here, inside the handlers below
        return code
    except InvalidArgumentError as exc:
        print(f"graspq-verify: invalid input: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # the reader stopped early (``| head``): nothing to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_NOT_STABLE
    except OSError as exc:  # an output path that cannot be written
        print(
            f"graspq-verify: invalid input: out: cannot write {exc.filename}: {exc.strerror}",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except HullError as exc:
        print(f"graspq-verify: Qhull failed: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_NOT_STABLE
    except GraspqError as exc:  # e.g. a certificate that could not be made to re-check
        print(f"graspq-verify: {type(exc).__name__}: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_NOT_STABLE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
