"""Command-line interface: parsing and printing only; every number comes from the library.

Exit codes: 0 success (or a stable verdict), 1 not stable / failure, 2 bad input.

``build_parser`` assembles the sub-commands; each one's module holds its parser
(``add_parser``) beside its handler (``run``): ``quality``, ``certify``, ``robust``,
``evaluate``, ``min_friction``, ``sample``, ``bench``, ``report``, ``audit`` and ``verify``.
``common`` holds what they share (exit codes, the parser class, the option sets, the output
helpers) and ``inputs`` reads the files and objects named on the command line.  ``main`` runs a
command and turns its errors into one line on stderr and an exit code.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import GraspqError, HullError, InvalidArgumentError
from . import (
    audit,
    bench,
    certify,
    evaluate,
    min_friction,
    quality,
    report,
    robust,
    sample,
    verify,
)
from .common import EXIT_BAD_INPUT, EXIT_NOT_STABLE, EXIT_OK, _Parser, model_line

__all__ = ["EXIT_BAD_INPUT", "EXIT_NOT_STABLE", "EXIT_OK", "build_parser", "main", "model_line"]

#: The sub-commands, in the order ``--help`` lists them.
COMMANDS = (quality, certify, robust, evaluate, min_friction, sample, bench, report, audit, verify)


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
    for command in COMMANDS:
        command.add_parser(sub)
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
