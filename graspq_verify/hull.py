"""Deprecated alias of ``graspq_verify.classical`` (``Q_l^-`` by Qhull) and ``threads``.

Renamed after 0.2.0.  Importing this module still works for one release and warns
(``DeprecationWarning``): import ``graspq_verify.classical`` (``thread_map``:
``graspq_verify.threads``) instead.
"""

from __future__ import annotations

import warnings

from .classical import *  # noqa: F403
from .threads import *  # noqa: F403

warnings.warn(
    "graspq_verify.hull is deprecated: import graspq_verify.classical",
    DeprecationWarning,
    stacklevel=2,
)
