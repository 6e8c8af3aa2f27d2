"""``graspq-verify robust``: how far one grasp can be off and still hold: its stability radius
bracketed, whether a box of perturbations in the grasp's units provably holds, and (``--samples``)
the Monte-Carlo robust quality over Gaussian perturbations of the box's sizes.  The grasp is read
as ``certify`` reads it (a file, grasp ``--index`` of a batch or dataset, or ``--object`` with
``--rays``).
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from .. import validate
from ..errors import InvalidArgumentError
from ..grasp import Grasp
from ..jsonable import jsonable
from ..robustness import Box, ExpectedQuality, Robustness, expected_quality, robustness
from .certify import _indexed_grasp, _rays_grasp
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

#: The box options, by ``args`` attribute (the field an error names).
BOX = ("position", "normal_deg", "friction", "com")


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "robust",
        help="one grasp's stability radius, bracketed; whether a perturbation box holds",
        description="Bracket the stability radius of one grasp (the distance to the nearest "
        "grasp that is not force closure, in Theorem 3.6's distance): a certified lower end, "
        "an attained upper end (the distance of a counterexample grasp whose own certificate "
        "says so) and their ratio, beside Theorem 3.6's global radius |q| / L.  With a box "
        "(any of --position, --normal-deg, --friction, --com; an absent one is 0): whether every "
        "grasp in it is provably force closure, the worst-case q over it (certified and "
        "attained) and the largest scale of the box that provably holds.  Exit 0 when the box "
        "provably holds (without a box: when the grasp is stable with a certified radius > 0), "
        "1 when a counterexample is found or it is undecided (without a box: not stable), "
        "2 bad input.",
    )
    parser.add_argument(
        "file",
        nargs="?",
        help="grasp JSON with keys contacts, normals, mu, center_of_mass; or, with --index, a "
        "batch (.npz/.json/.csv) or a chunked dataset directory",
    )
    parser.add_argument(
        "--index",
        type=int,
        default=None,
        help="the grasp K of a batch or dataset (as certify --index reads it)",
    )
    parser.add_argument(
        "--position",
        type=float,
        default=None,
        metavar="M",
        help="box: every contact moved by at most M (the grasp's units); with --samples, the "
        "standard deviation of the contacts' Gaussian moves",
    )
    parser.add_argument(
        "--normal-deg",
        type=float,
        default=None,
        metavar="D",
        help="box: every normal turned by at most D degrees (0 <= D < 180); with --samples, the "
        "scale of the normals' half-normal turn",
    )
    parser.add_argument(
        "--friction",
        type=float,
        default=None,
        metavar="F",
        help="box: every mu down to (1 - F) mu (0 <= F < 1); with --samples, the standard "
        "deviation of the Gaussian factor 1 + N(0, F^2) on mu",
    )
    parser.add_argument(
        "--com",
        type=float,
        default=None,
        metavar="M",
        help="box: the centre of mass moved by at most M (the grasp's units); with --samples, the "
        "standard deviation of its Gaussian move",
    )
    parser.add_argument(
        "--samples",
        type=int,
        default=None,
        metavar="N",
        help="also the Monte-Carlo robust quality over N >= 1 perturbed draws, the box sizes "
        "used as the Gaussian standard deviations: the mean Q with its Student t interval and "
        "P(force closure) with its Wilson interval (95%%); needs a box size",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of the attack that finds the counterexamples and of the --samples draws "
        "(default 0)",
    )
    _object_options(parser)
    parser.add_argument(
        "--rays",
        default=None,
        help="with --object: JSON of finger origins and directions (optional mu, torsion; "
        "--mu and --torsion override them)",
    )
    parser.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: the model, the numbers, the counterexample grasp and the "
        "grasp's certificate (carrying the robustness evidence verify_certificate re-checks)",
    )
    _model_options(parser, objects=True)
    parser.set_defaults(run=run)


def _box(args: argparse.Namespace) -> tuple[Box, float] | None:
    """The box given (an absent size 0), each size checked naming its option, as ``robustness``
    takes it (the normal's angle in radians) and the angle in degrees; None: no box."""
    if all(getattr(args, name) is None for name in BOX):
        return None
    size = {
        name: 0.0
        if getattr(args, name) is None
        else float(validate.number(name, getattr(args, name), nonnegative=True))
        for name in BOX
    }
    if not size["normal_deg"] < 180.0:
        raise InvalidArgumentError("normal_deg", f"must be below 180, got {size['normal_deg']:g}")
    if not size["friction"] < 1.0:
        raise InvalidArgumentError("friction", f"must be below 1, got {size['friction']:g}")
    box = Box(size["position"], math.radians(size["normal_deg"]), size["friction"], size["com"])
    return box, size["normal_deg"]


def _checked(args: argparse.Namespace) -> tuple[Box, float] | None:
    """Every option checked before anything is computed (one line naming the first bad one)."""
    if args.seed < 0:
        raise InvalidArgumentError("seed", f"must be a non-negative integer, got {args.seed}")
    box = _box(args)
    if args.samples is not None:
        if args.samples < 1:
            raise InvalidArgumentError("samples", f"must be an integer >= 1, got {args.samples}")
        if box is None:
            raise InvalidArgumentError(
                "samples",
                "needs a box size (--position, --normal-deg, --friction or --com): they are the "
                "draws' standard deviations, and with none nothing would be perturbed",
            )
    return box


def _grasp(args: argparse.Namespace) -> tuple[Any, Grasp]:
    """The grasp, read as ``certify`` reads it, and the object it was cast on (or None)."""
    if args.object is not None:
        if args.file is not None:
            raise InvalidArgumentError("object", "give a grasp file or --object, not both")
        if args.index is not None:
            raise InvalidArgumentError("index", "picks a grasp of a batch or dataset file")
        return _rays_grasp(args)
    if args.rays is not None:
        raise InvalidArgumentError("rays", "--rays goes with --object (the mesh the rays hit)")
    if args.file is None:
        raise InvalidArgumentError("file", "give a grasp file or --object SOURCE --rays FILE")
    return None, _physics(_indexed_grasp(args.file, args.index), args)


def run(args: argparse.Namespace) -> int:
    given = _checked(args)
    obj, g = _grasp(args)
    model = _model(args, obj)
    expected = None
    if given is None:
        result = robustness(g, model=model, seed=args.seed)
    else:
        box = given[0]
        result = robustness(
            g, box.position, box.normal, box.friction, box.com, model=model, seed=args.seed
        )
        if args.samples is not None:
            expected = expected_quality(
                g,
                samples=args.samples,
                position_sigma=box.position,
                normal_sigma=box.normal,
                friction_sigma=box.friction,
                com_sigma=box.com,
                seed=args.seed,
                model=model,
            )
    if args.json:
        print(json.dumps(_record(result, expected, model.to_dict(), given, args.seed), indent=2))
    else:
        print(model_line(g, model, args))
        for line in _lines(result, expected, given):
            print(line)
    if given is not None:
        return EXIT_OK if result.holds is True else EXIT_NOT_STABLE
    stable = result.certificate.verdict == "stable" and result.lower > 0
    return EXIT_OK if stable else EXIT_NOT_STABLE


def _grasp_record(g: Grasp | None) -> dict[str, Any] | None:
    """A grasp's physics as JSON (its meta, the reading's provenance, left out)."""
    if g is None:
        return None
    data = g.to_dict()
    data.pop("meta", None)
    data.setdefault("torsion", 0.0)
    return data


def _record(
    r: Robustness,
    expected: ExpectedQuality | None,
    model: dict[str, Any],
    given: tuple[Box, float] | None,
    seed: int,
) -> dict[str, Any]:
    record: dict[str, Any] = {
        "model": model,
        "verdict": r.certificate.verdict,
        "lower": r.lower,
        "upper": r.upper,
        "ratio": r.ratio,
        "global_radius": r.global_radius,
        "reason": r.reason,
        "seed": seed,
        "counterexample": _grasp_record(r.counterexample),
        "counterexample_verdict": (
            None if r.counterexample_certificate is None else r.counterexample_certificate.verdict
        ),
        # the box as the library and the certificate state it (radians), and the angle as given
        "box": None if given is None else dict(given[0].as_dict(), normal_deg=given[1]),
        "holds": r.holds,
        "q_worst_lower": r.q_worst_lower,
        "q_worst_upper": r.q_worst_upper,
        "scale": r.scale,
        "box_counterexample": _grasp_record(r.box_counterexample),
    }
    record["expected"] = (
        None
        if expected is None
        else {
            "samples": expected.samples,
            "mean_Q": expected.mean_Q,
            "mean_Q_interval": list(expected.mean_Q_interval),
            "std_Q": expected.std_Q,
            "mean_q": expected.mean_q,
            "mean_q_interval": list(expected.mean_q_interval),
            "p_force_closure": expected.p_force_closure,
            "p_interval": list(expected.p_interval),
            "confidence": expected.confidence,
            "edges": expected.edges,
            "method": expected.method,
        }
    )
    record = jsonable(record)  # inf (no counterexample found) as null, as certificates write it
    record["certificate"] = json.loads(r.certificate.to_json())
    return record


def _g(x: float | None) -> str:
    return "none" if x is None else f"{x:.6g}"


def _lines(
    r: Robustness, expected: ExpectedQuality | None, given: tuple[Box, float] | None
) -> list[str]:
    verdict = r.certificate.verdict
    lines = [f"verdict: {verdict}"]
    lines.append(
        f"stability radius: lower {_g(r.lower)} (certified), upper {_g(r.upper)} (attained), "
        f"ratio {_g(r.ratio)}"
    )
    # an unstable grasp's radius is the one it stays unstable within, its counterexample a grasp
    # certified stable; every other verdict's counterexample is not force closure
    keeps = "keeps force closure" if verdict == "stable" else "stays not force closure"
    other = "force closure" if verdict == "unstable" else "not force closure"
    if r.lower > 0:
        lines.append(f"  every grasp within {r.lower:.6g} of this one {keeps}")
    if r.counterexample is not None and r.counterexample_certificate is not None:
        lines.append(
            f"  a grasp at distance {r.upper:.6g} is {other}: its certificate says "
            f"{r.counterexample_certificate.verdict}"
        )
    if r.reason and (verdict != "stable" or r.counterexample is None):
        lines.append(f"  note: {r.reason}")
    lines.append(f"global radius: {r.global_radius:.6g} (Theorem 3.6, |q| / L, for comparison)")
    if given is not None:
        box, degrees = given
        lines.append(
            f"box: position {box.position:g}, normal {degrees:g} deg, friction {box.friction:g}, "
            f"com {box.com:g}"
        )
        holds = "yes" if r.holds is True else "no" if r.holds is False else "undecided"
        lines.append(f"holds: {holds}")
        lines.append(f"q_worst_lower: {_g(r.q_worst_lower)} (certified worst-case q over the box)")
        lines.append(f"q_worst_upper: {_g(r.q_worst_upper)} (attained: the attack's grasp in it)")
        lines.append(f"scale: {_g(r.scale)} (the largest scale of the box that provably holds)")
    if expected is not None:
        level = f"{100 * expected.confidence:g}%"
        lo, hi = expected.mean_Q_interval
        plo, phi = expected.p_interval
        lines.append(
            f"expected Q: {_g(float(expected.mean_Q))} in [{_g(float(lo))}, {_g(float(hi))}] "
            f"({expected.samples} draws, the box sizes as standard deviations; {level} "
            "Student t interval)"
        )
        lines.append(
            f"P(force closure): {_g(float(expected.p_force_closure))} in [{_g(float(plo))}, "
            f"{_g(float(phi))}] ({level} Wilson interval)"
        )
    return lines
