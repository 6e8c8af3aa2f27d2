"""Deprecated alias of ``graspq_verify.minimum_friction`` (the minimum-friction search).

Renamed after 0.2.0.  Importing this module still works for one release and warns
(``DeprecationWarning``): import ``graspq_verify.minimum_friction`` instead.
"""

from __future__ import annotations

import warnings

from .minimum_friction import *  # noqa: F403

warnings.warn(
    "graspq_verify.friction is deprecated: import graspq_verify.minimum_friction",
    DeprecationWarning,
    stacklevel=2,
)
