"""Deprecated alias of ``graspq_verify.rejection`` (rejection).

Renamed after 0.2.0.  Importing this module still works for one release and warns
(``DeprecationWarning``): import ``graspq_verify.rejection`` instead (Algorithm 2:
``graspq_verify.upper_bound``; the pinch test: ``graspq_verify.pinch``).
"""

from __future__ import annotations

import warnings

from .pinch import *  # noqa: F403
from .rejection import *  # noqa: F403
from .upper_bound import *  # noqa: F403

warnings.warn(
    "graspq_verify.subgradient is deprecated: import graspq_verify.rejection",
    DeprecationWarning,
    stacklevel=2,
)
