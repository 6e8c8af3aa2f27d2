"""``graspq-verify min-friction``: the certified minimum friction for force closure of a grasp
or of each grasp of a batch.
"""

from __future__ import annotations

import argparse
import json

from ..errors import InvalidArgumentError
from ..tolerances import tol
from .common import EXIT_NOT_STABLE, EXIT_OK, _contact_kind, _model_options, _Parser, _physics
from .inputs import _read_batch


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "min-friction",
        help="the certified minimum friction for force closure of a grasp (or each of a batch)",
        description="Bracket the smallest mu (every contact's friction scaled together) at "
        "which the grasp is force closure, to --tol, with a separating witness at the lower "
        "end and internal forces at the upper end that re-check without a solver. Exit 0 when "
        "every bracket closed, 1 when one is infinite (one contact, two hard ones) or "
        "undecided, 2 bad input.",
    )
    parser.add_argument("file", help="grasp JSON, or a batch .json/.npz")
    parser.add_argument(
        "--tol", type=float, default=tol.bracket, help="width of the bracket (default %(default)g)"
    )
    parser.add_argument(
        "--rtol",
        type=float,
        default=0.0,
        help="or this fraction of the lower end where wider (default 0; 1e-6 closes mu* > ~50)",
    )
    parser.add_argument("--json", action="store_true", help="print the result(s) as JSON")
    _model_options(parser, physics=False)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..minimum_friction import check_min_friction, min_friction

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
