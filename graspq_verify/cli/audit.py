"""``graspq-verify audit``: another implementation's claimed qualities checked against
certificates (``graspq_verify.audit``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from ..model import METRICS
from ..tolerances import tol
from .common import EXIT_NOT_STABLE, EXIT_OK, _metric_value, _Parser, _values


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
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
    parser.add_argument("file", help="claims file: .npz or .csv")
    parser.add_argument(
        "--edges",
        type=int,
        default=None,
        help="the claimant's edges per cone l (the paper's assignment): also seeks claims "
        "below Q - Err(r, l) and inconsistent with Q_l^-",
    )
    parser.add_argument(
        "--convention",
        default=None,
        help="the claimant's conventions: graspq (default), signed, dexnet (outward normals, 0 "
        "for not force closure) or graspit (-1 for not force closure; needs --torque-scale: "
        "GraspIt's 1 / the object's largest vertex distance from the centre of mass)",
    )
    parser.add_argument(
        "--normals", choices=("inward", "outward"), default=None, help="override the normals"
    )
    parser.add_argument(
        "--metric",
        type=_metric_value,
        default=None,
        metavar="{" + ",".join(METRICS) + "}",
        help="the claimant's metric (default: the convention's, L1)",
    )
    parser.add_argument(
        "--torque-scale",
        default=None,
        help="lambda > 0 or contact_radius (1 / each grasp's largest contact distance from the "
        "centre of mass, not GraspIt's) (default: the file's column, else 1; --convention graspit "
        "refuses without one)",
    )
    parser.add_argument(
        "--tol", type=float, default=tol.bracket, help="the audit's resolution (%(default)g)"
    )
    parser.add_argument("--out", default=None, help="output directory (default <claims>-audit)")
    parser.add_argument("--workers", type=int, default=None, help="threads (default one per core)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..audit import audit, convention_of, read_claims, write_report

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
