"""``graspq-verify certify``: one grasp's verdict, ``q`` bracket, certified radius and evidence;
the grasp of a file, of a batch or dataset (``--index``), or of finger rays on an object
(``--object``, ``--rays``).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..certify import certify, check_certificate
from ..errors import InvalidArgumentError
from ..grasp import Grasp
from ..tolerances import tol
from .common import (
    EXIT_NOT_STABLE,
    EXIT_OK,
    _model,
    _model_options,
    _object_options,
    _Parser,
    _physics,
    model_line,
)
from .inputs import _load_object, _read_batch


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "certify",
        help="certify one grasp: verdict, q bracket, certified radius, evidence",
        description="Bracket the signed quality q to --tol, gather evidence that re-checks "
        "without a solver, and print the verdict: what the bracket proves (stable when its "
        "lower end exceeds --tol, unstable when its upper end is below -tol, marginal within "
        "[-tol, tol]), and separately its width and whether it reached --tol. Exit 0 stable "
        "(whether or not the bracket reached --tol), 1 unstable, marginal or undecided, "
        "2 bad input.",
    )
    parser.add_argument(
        "file",
        nargs="?",
        help="grasp JSON with keys contacts, normals, mu, center_of_mass; or, with --index, a "
        "batch (.npz/.json) or a chunked dataset directory",
    )
    parser.add_argument(
        "--index",
        type=int,
        default=None,
        help="certify grasp K of a batch or dataset: the same bracket and verdict as row K of "
        "evaluate --certified",
    )
    parser.add_argument(
        "--tol",
        type=float,
        default=tol.bracket,
        help="width of the q bracket (default %(default)g)",
    )
    _object_options(parser)
    parser.add_argument(
        "--rays",
        default=None,
        help="with --object: JSON of finger origins and directions (optional mu, torsion; "
        "--mu and --torsion override them)",
    )
    parser.add_argument("--json", action="store_true", help="print the certificate as JSON")
    _model_options(parser, objects=True)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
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
    cert = certify(g, tol=args.tol, model=model)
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


def _rays_grasp(args: argparse.Namespace) -> tuple[Any, Grasp]:
    """The grasp of ``--object`` and ``--rays`` (JSON: ``origins``, ``directions`` ``(m, 3)``,
    optional ``mu`` and ``torsion``): the first hits of the finger rays."""
    from ..objects import finger_rays

    if args.file is not None:
        raise InvalidArgumentError("object", "give a grasp file or --object with --rays, not both")
    if args.rays is None:
        raise InvalidArgumentError(
            "rays", "--object needs --rays FILE (finger origins, directions)"
        )
    from ..files import read_json

    rays = read_json(args.rays, "rays")
    if not isinstance(rays, dict) or not {"origins", "directions"} <= set(rays):
        raise InvalidArgumentError("rays", "must be a JSON object with origins and directions")
    from ..files import check_keys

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
        from ..dataset import open_dataset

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
