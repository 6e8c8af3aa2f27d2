"""Argument checks shared by the public functions.

Each raises an ``InvalidArgumentError`` naming the offending field: an ``InvalidGraspError``
when the field is part of a grasp (``GRASP_FIELDS``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import InvalidArgumentError, InvalidGraspError
from .tolerances import tol

#: Fields that belong to a grasp: errors in them are ``InvalidGraspError``.
GRASP_FIELDS = frozenset(
    {"contacts", "normals", "mu", "torsion", "center_of_mass", "grasp", "file"}
)


def error(field: str, message: str, index: tuple[int, ...] | None = None) -> InvalidArgumentError:
    """The error for a bad ``field``: ``InvalidGraspError`` for a grasp's own fields; ``index``
    says where in the field's array the first bad value is."""
    kind = InvalidGraspError if field in GRASP_FIELDS else InvalidArgumentError
    return kind(field, message, index)


def paper_model(caller: str, batch: Any) -> None:
    """Refuse a batch outside the paper's model (one ``mu`` per grasp, hard contacts) for a
    closed form that holds only there: ``InvalidGraspError`` naming ``mu`` or ``torsion``."""
    if np.ndim(batch.mu) > 1:
        raise error("mu", f"{caller} is the paper's model: one mu per grasp, not per contact")
    if batch.has_torsion:
        raise error(
            "torsion",
            f"{caller} is the paper's model (hard contacts): a soft finger's support point "
            "is not on the friction circle",
        )


def first(bad: np.ndarray) -> tuple[int, ...] | None:
    """The index of the first true entry of ``bad`` (None for a 0-d array)."""
    if bad.ndim == 0:
        return None
    return tuple(int(k) for k in np.argwhere(bad)[0])


def integer(field: str, value: Any, least: int = 1) -> int:
    """An integer ``>= least`` (bools, floats and strings are refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
        raise error(field, f"must be an integer >= {least}, got {value!r}")
    return int(value)


def workers(value: Any) -> int | None:
    """A thread count: None (one per core) or an integer >= 1."""
    return None if value is None else integer("workers", value)


def flag(field: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise error(field, f"must be True or False, got {value!r}")
    return bool(value)


#: Largest magnitude accepted anywhere: beyond it, products of squared lengths overflow double
#: precision.
MAX_MAGNITUDE = 1e100


def number(field: str, value: Any, positive: bool = False, nonnegative: bool = False) -> np.ndarray:
    """A finite number or array of numbers up to ``MAX_MAGNITUDE``, optionally ``> 0`` or ``>= 0``
    (bools are refused)."""
    if isinstance(value, (bool, np.bool_)) or value is None:
        raise error(field, f"must be a number, got {value!r}")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raw = None  # ragged: the conversion below says so
    if raw is not None and raw.dtype.kind in "bUSc":  # text, booleans, complex: not read as
        kind = {"b": "booleans", "U": "text", "S": "text", "c": "complex numbers"}[raw.dtype.kind]
        raise error(field, f"must be real numbers, got {kind}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(field, f"must be a number, got {value!r}") from None
    finite = np.isfinite(arr)
    if not np.all(finite):
        raise error(field, "contains NaN or infinity", first(~finite))
    if arr.size and np.max(np.abs(arr)) > MAX_MAGNITUDE:
        raise error(
            field,
            f"has a value beyond {MAX_MAGNITUDE:g} (overflows double precision)",
            first(np.abs(arr) > MAX_MAGNITUDE),
        )
    if positive and np.any(arr <= 0):
        bad = arr <= 0
        shown = value if arr.ndim == 0 else float(arr[bad].flat[0])
        raise error(field, f"must be > 0, got {shown!r}", first(bad))
    if nonnegative and np.any(arr < 0):
        bad = arr < 0
        shown = value if arr.ndim == 0 else float(arr[bad].flat[0])
        raise error(field, f"must be >= 0, got {shown!r}", first(bad))
    return arr


def vectors(field: str, value: Any, length: int = 3, unit: bool = False) -> np.ndarray:
    """A finite array whose last axis has ``length`` entries; ``unit``: of length 1 within 1e-6."""
    arr = number(field, value)
    if arr.ndim == 0 or arr.shape[-1] != length:
        raise error(field, f"must have a last axis of length {length}, got shape {arr.shape}")
    if unit:
        norms = np.linalg.norm(arr, axis=-1)
        bad = np.abs(norms - 1.0) > tol.unit
        if np.any(bad):
            raise error(field, f"must be unit vectors (within {tol.unit:g})", first(bad))
    return arr
