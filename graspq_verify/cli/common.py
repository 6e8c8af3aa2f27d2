"""What every sub-command shares: exit codes, the parser class, the option sets, their meaning.

The option sets (``_model_options`` for the model, ``_object_options``, ``_batch_options``)
give an option one meaning in every command that takes it; ``_physics`` and ``_model`` read
them back.  ``model_line`` and the small formatters print what a command answered for.
Exit codes: 0 success (or a stable verdict), 1 not stable / failure, 2 bad input.
"""

from __future__ import annotations

import argparse
from typing import Any, NoReturn

import numpy as np

from ..conventions import TORQUE_CONVENTIONS
from ..errors import InvalidArgumentError
from ..model import METRICS, Model, check_metric

EXIT_OK, EXIT_NOT_STABLE, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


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


def _object_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--object",
        default=None,
        metavar="SOURCE",
        help="a mesh file trimesh reads, or ycb:<name> (needs the objects extra)",
    )


def _batch_options(
    parser: argparse.ArgumentParser, file_help: str, optional: bool = False, objects: bool = False
) -> None:
    parser.add_argument("file", nargs="?" if optional else None, help=file_help)
    parser.add_argument(
        "--edges", type=int, default=8, help="edges per friction cone, l >= 3 (default 8)"
    )
    _model_options(parser, objects=objects)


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
