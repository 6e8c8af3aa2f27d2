"""Verification reports: the paper's claims checked and its figures redrawn from fresh measurements.

``build_report(profile, out, seed)`` writes ``index.html``, ``report.md`` and ``data.json``;
the profiles are in ``PROFILES`` (``tiny`` for tests, ``quick`` <= 3 minutes, ``full`` the
paper's sizes).  ``build_report(..., jobs=N)`` (or ``scheduler=``, ``client=``) computes the
saved pieces as Dask tasks, to the same values.
"""

from .build import build_report, measure
from .profiles import PROFILES, Profile

__all__ = ["build_report", "measure", "PROFILES", "Profile"]
