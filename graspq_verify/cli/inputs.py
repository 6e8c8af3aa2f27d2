"""The inputs named on the command line: grasp and batch files (``_read_batch``), objects
(``_load_object``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from ..errors import InvalidArgumentError
from ..grasp import GraspBatch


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
    from ..audit.files import CLAIM_COLUMNS
    from ..files import read_csv
    from ..grasp import batch_from_table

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


def _load_object(source: str) -> Any:
    """``objects.load_object``, its warnings (e.g. the centre of mass of a mesh that is not
    watertight) printed as one line each on stderr."""
    import warnings

    from ..objects import load_object

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        obj = load_object(source)
    for w in caught:
        print(f"graspq-verify: warning: {w.message}", file=sys.stderr)
    return obj
