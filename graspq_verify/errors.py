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

    Catch this one class to handle every refusal of the package (bad input, a Qhull failure,
    a certificate that could not be issued, a missing optional extra).

    Notes
    -----
    Every subclass pickles (``__reduce__``), whatever its constructor's arguments, so that an
    error raised in a Dask task reaches the client as itself, with its message and fields.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> try:
    ...     gv.Grasp([[0.0, 0.0, 1.0]], [[0.0, 0.0, -1.0]], mu=-0.5)
    ... except gv.GraspqError as err:
    ...     print(type(err).__name__, "-", err)
    InvalidGraspError - mu: friction coefficient must be > 0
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
    """Bad input: names the offending field (``err.field``) at the start of its message.

    Also a ``ValueError``, so code that catches ``ValueError`` keeps working.

    Parameters
    ----------
    field : str
        The argument, key or column that is wrong (``"tol"``, ``"normals"``, ``"c0_x"``).
    message : str
        What is wrong with it, without the field's name.
    index : tuple of int, optional
        Where in the field's array the first bad value is; ``None`` for the field as a whole.

    Attributes
    ----------
    field : str
        As given.
    index : tuple of int or None
        As given; the message ends with it (``(at index [1])``).
    detail : str
        The message without the field and the index.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> err = gv.InvalidArgumentError("tol", "must be > 0, got -1")
    >>> print(err)
    tol: must be > 0, got -1
    >>> err.field, isinstance(err, ValueError)
    ('tol', True)
    """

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
    """A bad grasp: contacts, normals, ``mu``, ``center_of_mass``, a grasp file or batch.

    The same fields as ``InvalidArgumentError`` (of which it is a subclass): ``field``,
    ``index`` and ``detail``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> try:
    ...     gv.Grasp([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], [[0.0, 0.0, -1.0], [0.0, 0.0, 2.0]], 0.5)
    ... except gv.InvalidGraspError as err:
    ...     print(err.field, err.index)
    normals (1,)
    """


class HullError(GraspqError, RuntimeError):
    """Qhull failed on full-rank input under every option set that was tried.

    Raised by the hull-based values (``quality_lower``, ``hull_quality``) when every Qhull
    option set fails, or when a facet Qhull returns misses one of the input points by more
    than the hull check allows (the hull is then not trusted).  Also a ``RuntimeError``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> issubclass(gv.HullError, gv.GraspqError), issubclass(gv.HullError, RuntimeError)
    (True, True)
    """


class CertificateError(GraspqError, RuntimeError):
    """``certify`` could not build a certificate that re-checks.

    ``certify`` drops every claim whose evidence fails its check and checks again; this error
    is raised when even that weakened certificate fails (never seen), rather than returning a
    certificate that ``verify_certificate`` would reject.  Also a ``RuntimeError``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> issubclass(gv.CertificateError, gv.GraspqError)
    True
    """


class MissingExtraError(GraspqError, ImportError):
    """An optional dependency is not installed: names it and the extra that brings it.

    Also an ``ImportError``.

    Parameters
    ----------
    extra : str
        The extra of the package that installs it (``"objects"``, ``"distributed"``).
    module : str
        The module that could not be imported.

    Attributes
    ----------
    extra : str
        As given.
    name : str
        The missing module (``ImportError.name``).

    Examples
    --------
    >>> from graspq_verify.errors import MissingExtraError
    >>> err = MissingExtraError("objects", "trimesh")
    >>> print(err)  # doctest: +ELLIPSIS
    trimesh is not installed; it comes with the 'objects' extra: pip install "graspq-verify[...]"
    >>> err.name, err.extra
    ('trimesh', 'objects')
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
