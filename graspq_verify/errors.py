"""Errors raised by graspq-verify (one module, so callers catch one family: ``GraspqError``).

``InvalidArgumentError`` (a ``ValueError``) names the offending argument in ``err.field`` and
at the start of its message; ``InvalidGraspError`` is the kind for the grasp itself (contacts,
normals, ``mu``, centre of mass, a grasp file).  The CLI prints either on one line and exits
with code 2.  ``MissingExtraError`` (an ``ImportError``) says which optional extra to install.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any


class GraspqError(Exception):
    """Base of every error that graspq-verify raises on purpose.

    Every one pickles (``__reduce__``), whatever its constructor's arguments, so that an error
    raised in a Dask task reaches the client as itself, with its message and fields.
    """

    def __reduce__(self) -> tuple[Any, ...]:
        state = dict(self.__dict__)
        if isinstance(self, ImportError):
            state["name"] = self.name
        return (_restore, (type(self), str(self), state))


def _restore(cls: type[GraspqError], text: str, state: dict[str, Any]) -> GraspqError:
    """An error of class ``cls`` with message ``text`` and attributes ``state`` (unpickling)."""
    err = cls.__new__(cls)
    Exception.__init__(err, text)
    for key, value in state.items():
        setattr(err, key, value)
    return err


class InvalidArgumentError(GraspqError, ValueError):
    """Bad input: names the offending field (``err.field``) at the start of its message."""

    def __init__(self, field: str, message: str, index: tuple[int, ...] | None = None) -> None:
        self.field = field
        #: Where in the field's array the first bad value is (``None``: the field as a whole);
        #: the message says it too, and file readers turn its first entry into a row or line.
        self.index = index
        #: The message without the field and the index.
        self.detail = message
        where = "" if index is None else f" (at index {list(index)})"
        super().__init__(f"{field}: {message}{where}")


class InvalidGraspError(InvalidArgumentError):
    """A bad grasp: contacts, normals, ``mu``, ``center_of_mass``, a grasp file or batch."""


class HullError(GraspqError, RuntimeError):
    """Qhull failed on full-rank input under every option set that was tried."""


class CertificateError(GraspqError, RuntimeError):
    """``certify`` could not build a certificate that re-checks, even after dropping every claim
    whose evidence failed (never seen; raised rather than issuing one that does not)."""


class MissingExtraError(GraspqError, ImportError):
    """An optional dependency is not installed: names it and the extra that brings it.

    ``err.extra`` is the extra (``"objects"``), ``err.name`` the missing module; the message ends
    with the command that installs it, ``pip install "graspq-verify[objects]"``.
    """

    def __init__(self, extra: str, module: str) -> None:
        self.extra = extra
        super().__init__(
            f"{module} is not installed; it comes with the {extra!r} extra: "
            f'pip install "graspq-verify[{extra}]"',
            name=module,
        )


def require(module: str, extra: str) -> ModuleType:
    """``import module``, or ``MissingExtraError`` naming the ``extra`` that installs it (the
    one way the package imports an optional dependency)."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(extra, module) from None
