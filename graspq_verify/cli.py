"""Command-line interface: parsing and printing only; every number comes from the library.

Exit codes: 0 success (or a stable verdict), 1 not stable / failure, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Optional, Sequence

import numpy as np

from . import __version__
from .bounds import contact_radius, error_bound, lipschitz_constant
from .certify import certify, check_certificate
from .errors import InvalidGraspError
from .grasp import Grasp, GraspBatch
from .hull import hull_quality

EXIT_OK, EXIT_NOT_STABLE, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _quality(args: argparse.Namespace) -> int:
    batch = GraspBatch.load(args.file)
    if args.mu is not None:
        batch = GraspBatch(batch.contacts, batch.normals, args.mu, batch.center_of_mass)
    lower = hull_quality(batch, args.edges)
    outer = hull_quality(batch, args.edges, circumscribed=True)
    r = contact_radius(batch)
    rows = [{
        "Q_lower": float(lower.value[i]), "Q_outer": float(outer.value[i]),
        "error_bound": float(error_bound(r[i], args.edges, batch.mu[i])),
        "lipschitz_constant": float(lipschitz_constant(r[i], batch.mu[i])),
        "radius": float(r[i]), "mu": float(batch.mu[i]), "edges": args.edges,
        "wrench_rank": int(lower.rank[i]), "method": str(lower.method[i]),
    } for i in range(len(batch))]
    if args.json:
        print(json.dumps(rows[0] if len(rows) == 1 else rows, indent=2))
        return EXIT_OK
    for i, row in enumerate(rows):
        prefix = f"grasp {i}: " if len(rows) > 1 else ""
        note = "" if row["wrench_rank"] == 6 else f" (wrench set of affine rank {row['wrench_rank']} < 6: no interior)"
        print(f"{prefix}Q_{args.edges}^- = {row['Q_lower']:.9g}{note}")
        print(f"{prefix}Q_{args.edges}^+ = {row['Q_outer']:.9g}  (circumscribed cones, an upper bound on Q)")
        print(f"{prefix}Err(r={row['radius']:.4g}, l={args.edges}) = {row['error_bound']:.6g}  (Lemma 3.2)")
        print(f"{prefix}Lipschitz constant L = {row['lipschitz_constant']:.6g}  (Theorem 3.6)")
    if len(rows) > 1:
        print(f"{int(np.sum(lower.value > 0))} of {len(rows)} grasps have Q_{args.edges}^- > 0")
    return EXIT_OK


def _certify(args: argparse.Namespace) -> int:
    g = Grasp.load(args.file)
    if not (args.tol > 0):
        raise InvalidGraspError("tol", f"must be > 0, got {args.tol}")
    cert = certify(g, tol=args.tol)
    checks = check_certificate(g, cert)
    if args.json:
        print(cert.to_json())
    else:
        print(f"verdict: {cert.verdict}" + (f"  ({cert.reason})" if cert.reason else ""))
        print(f"q in [{cert.q_lower:.9g}, {cert.q_upper:.9g}]  (width {cert.q_upper - cert.q_lower:.2g}, "
              f"tolerance {cert.tolerance:g}; method {cert.method})")
        print(f"Q in [{cert.Q_lower:.9g}, {cert.Q_upper:.9g}]")
        if cert.certified_radius > 0:
            kind = "force closure" if cert.verdict == "stable" else "q < 0"
            print(f"certified radius {cert.certified_radius:.6g}: every grasp g' with d(g, g') < it keeps {kind} "
                  f"(Theorem 3.6, L = {cert.lipschitz_constant:.6g})")
        print("classical: " + ", ".join(f"Q_{l}^- = {v:.6g} (Err {cert.error_bound[l]:.3g})"
                                       for l, v in cert.quality_lower.items()))
        print(f"checks without a solver: {sum(checks.values())}/{len(checks)} passed")
        for name, ok in checks.items():
            print(f"  [{'ok' if ok else 'FAILED'}] {name}")
    return EXIT_OK if cert.verdict == "stable" else EXIT_NOT_STABLE


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="graspq-verify", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"graspq-verify {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    q = sub.add_parser("quality", help="classical Q_l^- (and the outer Q_l^+) of a grasp file",
                       description="Q_l^- by Qhull on the l-edge cones, Q_l^+ on the circumscribed cones, "
                                   "Err(r, l) and the Lipschitz constant, for a grasp (.json) or batch (.json/.npz).")
    q.add_argument("file", help="grasp JSON or batch NPZ with keys contacts, normals, mu, center_of_mass")
    q.add_argument("--edges", type=int, default=8, help="edges per friction cone, l >= 3 (default 8)")
    q.add_argument("--mu", type=float, default=None, help="override the friction coefficient")
    q.add_argument("--json", action="store_true", help="machine-readable output")
    q.set_defaults(run=_quality)
    c = sub.add_parser("certify", help="certify one grasp: verdict, q bracket, certified radius, evidence",
                       description="Bracket the signed quality q to --tol, gather evidence that re-checks without a "
                                   "solver, and print the verdict. Exit 0 stable, 1 not stable or undecided, "
                                   "2 bad input.")
    c.add_argument("file", help="grasp JSON with keys contacts, normals, mu, center_of_mass")
    c.add_argument("--tol", type=float, default=1e-6, help="width of the q bracket (default 1e-6)")
    c.add_argument("--json", action="store_true", help="print the certificate as JSON")
    c.set_defaults(run=_certify)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except InvalidGraspError as exc:
        print(f"graspq-verify: invalid input: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
