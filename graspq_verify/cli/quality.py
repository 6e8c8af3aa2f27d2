"""``graspq-verify quality``: the classical ``Q_l^-`` and ``Q_l^+`` of a grasp or batch file,
with ``Err(r, l)`` and the Lipschitz constant.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..bounds import contact_radius
from ..classical import hull_quality
from ..model import error_bounds, lipschitz_constants
from .common import EXIT_OK, _batch_options, _model, _Parser, _physics, model_line
from .inputs import _read_batch


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "quality",
        help="classical Q_l^- (and the outer Q_l^+) of a grasp file",
        description="Q_l^- by Qhull on the l-edge cones, Q_l^+ on the circumscribed cones, "
        "Err(r, l) and the Lipschitz constant, for a grasp (.json) or batch (.json/.npz).",
    )
    _batch_options(
        parser,
        "grasp JSON, or a batch .npz, .csv or .json (keys contacts, normals, mu, center_of_mass)",
    )
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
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
