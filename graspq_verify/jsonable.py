"""Plain JSON values from numpy data: the one conversion certificates and reports share."""

from __future__ import annotations

import math
from typing import Any, overload

import numpy as np


@overload
def jsonable(value: dict[Any, Any]) -> dict[str, Any]: ...


@overload
def jsonable(value: list[Any] | tuple[Any, ...]) -> list[Any]: ...


@overload
def jsonable(value: object) -> Any: ...


def jsonable(value: object) -> Any:
    """``value`` as JSON-ready Python: arrays to lists, numpy scalars to Python types.

    Non-finite floats become None: JSON has no infinity or NaN; readers map None back where a
    bound may be infinite.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    return value
