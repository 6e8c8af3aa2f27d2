"""Errors raised by graspq-verify (one module, so callers catch one family)."""

from __future__ import annotations


class InvalidGraspError(ValueError):
    """Bad input: names the offending field (``err.field``) in its message."""

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        super().__init__(f"{field}: {message}")


class HullError(RuntimeError):
    """Qhull failed on full-rank input under every option set that was tried."""
