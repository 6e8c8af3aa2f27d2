"""Claims files: the grasps and what an implementation claimed about them, as NPZ or CSV.

**NPZ** (``numpy.savez``), one row per grasp along the first axis:

========================  =============================  ==========================================
key                       shape                          meaning
========================  =============================  ==========================================
``contacts``              ``(n, m, 3)``                  contact points
``normals``               ``(n, m, 3)``                  unit normals, in the claimant's direction
``mu``                    ``()``, ``(n,)`` or ``(n, m)`` friction coefficients
``center_of_mass``        ``(3,)`` or ``(n, 3)``         optional, default the origin
``torsion``               ``()``, ``(n,)`` or ``(n, m)`` optional soft-finger ``gamma_i``
``claimed_q``             ``(n,)``                       the claimed quality (sentinels allowed)
``claimed_fc``            ``(n,)``                       optional claimed force closure (bool/0-1)
``torque_scale``          ``()`` or ``(n,)``             optional torque scale ``lambda``
``edges``                 ``()`` integer                 optional: the claimant's edges ``l``
``edge_forces``           ``(m, l, 3)``/``(n, m, l, 3)`` optional: the claimant's own edge forces
``convention``            ``()`` string                  optional: a preset of ``CONVENTIONS``
``id``                    ``(n,)`` strings               optional grasp labels for the report
========================  =============================  ==========================================

At least one of ``claimed_q`` and ``claimed_fc`` is required.

**CSV**, a header and one row per grasp (``#`` lines are comments; an unknown column is refused):
``c{i}_x, c{i}_y, c{i}_z`` and ``n{i}_x, n{i}_y, n{i}_z`` for contacts ``i = 0 .. m-1``
(``m`` is the number of ``c{i}_x`` columns), ``mu`` (or ``mu{i}`` per contact), optional
``com_x, com_y, com_z``, ``torsion`` (or ``torsion{i}``), ``torque_scale``, ``id``, and the
claims ``claimed_q`` and/or ``claimed_fc`` (``true``/``false``, ``yes``/``no`` or ``1``/``0``).
The CSV format has no place for ``edges`` or a convention: give them on the command line.

A missing column or key, an empty or non-numeric cell, a NaN or infinite claim, or arrays of the
wrong length raise ``InvalidArgumentError`` naming the column (``err.field``) and the row: the
file's line number for CSV, the index along the first axis for NPZ.  An unknown key or column
is refused with the nearest known name (a misspelt column would otherwise be dropped).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import files, validate
from ..errors import InvalidArgumentError
from ..grasp import KEYS, GraspBatch, batch_from_table
from .conventions import claim_numbers, claimed_flags


@dataclass(frozen=True)
class Claims:
    """A claims file as read: the batch (normals as the file states them) and the claims.

    Parameters
    ----------
    batch : GraspBatch
        The ``n`` grasps.
    claimed_q : numpy.ndarray of shape (n,), or None
        The claimed qualities.
    claimed_fc : numpy.ndarray of bool, shape (n,), optional
        The claimed force closure.
    torque_scale : numpy.ndarray of shape (n,), optional
        Per-grasp torque scales.
    edges : int or numpy.ndarray, optional
        The claimant's edges ``l`` or edge forces (NPZ only).
    convention : str, optional
        A preset of ``CONVENTIONS`` (NPZ only).
    ids : list of str, optional
        Grasp labels.

    Examples
    --------
    What ``read_claims`` returns, made by hand: two grasps and the qualities claimed for them.

    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> claims = audit.Claims(gv.sample_grasps(2, seed=0), np.array([0.0, 0.1]))
    >>> len(claims), claims.claimed_q.tolist(), claims.ids is None
    (2, [0.0, 0.1], True)
    """

    batch: GraspBatch
    claimed_q: np.ndarray | None
    claimed_fc: np.ndarray | None = None
    torque_scale: np.ndarray | None = None
    edges: int | np.ndarray | None = None
    convention: str | None = None
    ids: list[str] | None = None

    def __len__(self) -> int:
        return len(self.batch)


_TRUE, _FALSE = {"true", "yes", "1", "1.0", "t", "y"}, {"false", "no", "0", "0.0", "f", "n"}


def read_claims(path: str | Path) -> Claims:
    """Read a claims file (``.npz`` or ``.csv``, by extension; module doc for the format).

    Parameters
    ----------
    path : str or path
        The file.

    Returns
    -------
    Claims
        The batch and the claims, for ``audit``.

    Raises
    ------
    InvalidArgumentError
        Another extension, a missing, unknown or bad column or key (naming it and the row).

    Examples
    --------
    >>> import os, tempfile
    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> batch = gv.sample_grasps(3, seed=0)
    >>> path = os.path.join(tempfile.mkdtemp(), "claims.csv")
    >>> audit.write_claims(path, batch, claimed_q=[0.0, 0.1, 0.0], ids=["a", "b", "c"])
    >>> claims = audit.read_claims(path)
    >>> len(claims), claims.claimed_q.tolist(), claims.ids
    (3, [0.0, 0.1, 0.0], ['a', 'b', 'c'])
    """
    path = Path(path)
    if path.suffix.lower() == ".npz":
        return _read_npz(path)
    if path.suffix.lower() == ".csv":
        return _read_csv(path)
    raise validate.error("file", f"{path}: a claims file must end in .npz or .csv")


def write_claims(
    path: str | Path,
    batch: GraspBatch,
    claimed_q: Any = None,
    claimed_fc: Any = None,
    torque_scale: Any = None,
    ids: list[str] | None = None,
    edges: int | None = None,
    convention: str | None = None,
) -> None:
    """Write a claims file (``.npz`` or ``.csv``); normals are written as given.

    Parameters
    ----------
    path : str or path
        The file to write (by extension).
    batch : GraspBatch
        The ``n`` grasps.
    claimed_q : array_like, shape (n,), optional
        The claimed qualities.
    claimed_fc : array_like of bool, shape (n,), optional
        The claimed force closure.
    torque_scale : float or array_like, shape (n,), optional
        Torque scales.
    ids : list of str, optional
        Grasp labels.
    edges : int, optional
        The claimant's edges (NPZ only).
    convention : str, optional
        A preset name (NPZ only).

    Raises
    ------
    InvalidArgumentError
        Neither claim given, another extension, or ``edges`` / ``convention`` for a CSV file.

    Examples
    --------
    >>> import os, tempfile
    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> path = os.path.join(tempfile.mkdtemp(), "claims.npz")
    >>> audit.write_claims(path, gv.sample_grasps(2, seed=0), claimed_fc=[False, True], edges=8)
    >>> claims = audit.read_claims(path)
    >>> claims.claimed_fc.tolist(), claims.edges
    ([False, True], 8)
    """
    path = Path(path)
    n = len(batch)
    if claimed_q is None and claimed_fc is None:
        raise InvalidArgumentError("claimed_q", "give claimed_q, claimed_fc or both")
    columns: dict[str, np.ndarray] = {}
    if claimed_q is not None:
        columns["claimed_q"] = np.asarray(claimed_q, dtype=float).reshape(n)
    if claimed_fc is not None:
        columns["claimed_fc"] = claimed_flags(claimed_fc, n)
    if torque_scale is not None:
        columns["torque_scale"] = np.broadcast_to(np.asarray(torque_scale, dtype=float), (n,))
    if path.suffix.lower() == ".npz":
        arrays: dict[str, Any] = {
            "contacts": batch.contacts,
            "normals": batch.normals,
            "mu": batch.mu,
            "center_of_mass": batch.center_of_mass,
            **columns,
        }
        if batch.has_torsion:
            arrays["torsion"] = batch.torsion
        if ids is not None:
            arrays["id"] = np.asarray(ids, dtype=str)
        if edges is not None:
            arrays["edges"] = np.asarray(edges)
        if convention is not None:
            arrays["convention"] = np.asarray(convention)
        np.savez(path, **arrays)
        return
    if path.suffix.lower() != ".csv":
        raise InvalidArgumentError("out", f"{path}: a claims file must end in .npz or .csv")
    if edges is not None or convention is not None:
        raise InvalidArgumentError("edges", "a CSV claims file has no edges or convention")
    m = batch.m
    table: dict[str, np.ndarray] = {}
    if ids is not None:
        table["id"] = np.asarray(ids, dtype=object)
    for i in range(m):
        for k, axis in enumerate("xyz"):
            table[f"c{i}_{axis}"] = batch.contacts[:, i, k]
        for k, axis in enumerate("xyz"):
            table[f"n{i}_{axis}"] = batch.normals[:, i, k]
    if batch.mu.ndim == 2:
        for i in range(m):
            table[f"mu{i}"] = batch.mu[:, i]
    else:
        table["mu"] = batch.mu
    for k, axis in enumerate("xyz"):
        table[f"com_{axis}"] = batch.center_of_mass[:, k]
    if batch.has_torsion:
        if batch.torsion.ndim == 2:
            for i in range(m):
                table[f"torsion{i}"] = batch.torsion[:, i]
        else:
            table["torsion"] = batch.torsion
    table.update(columns)
    names = list(table)
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        for r in range(n):
            writer.writerow([_cell(table[c][r]) for c in names])


def _cell(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


# --- NPZ -------------------------------------------------------------------------------------


#: The keys of a claims NPZ beside the grasp's (``grasp.KEYS``).
CLAIM_KEYS = ("claimed_q", "claimed_fc", "torque_scale", "edges", "edge_forces", "convention", "id")
#: The columns of a claims CSV beside the grasp's (``grasp.table_columns``).
CLAIM_COLUMNS = ("claimed_q", "claimed_fc", "torque_scale")


def _read_npz(path: Path) -> Claims:
    data = files.read_npz(path)
    files.check_keys(data, (*KEYS, *CLAIM_KEYS), str(path))
    for key in ("contacts", "normals", "mu"):
        if key not in data:
            raise InvalidArgumentError(key, f"missing from {path.name} (keys: {sorted(data)})")
    if "claimed_q" not in data and "claimed_fc" not in data:
        raise InvalidArgumentError(
            "claimed_q", f"missing from {path.name}: give claimed_q, claimed_fc or both"
        )
    batch = GraspBatch(
        data["contacts"],
        data["normals"],
        data["mu"],
        data.get("center_of_mass", (0.0, 0.0, 0.0)),
        data.get("torsion", 0.0),
    )
    n = len(batch)
    claimed_q = None
    if "claimed_q" in data:
        claimed_q = claim_numbers("claimed_q", data["claimed_q"], n)
    claimed_fc = None if "claimed_fc" not in data else claimed_flags(data["claimed_fc"], n)
    scale = None
    if "torque_scale" in data:
        scale = np.broadcast_to(
            validate.number("torque_scale", data["torque_scale"], positive=True), (n,)
        ).copy()
    edges: int | np.ndarray | None = None
    if "edges" in data:
        value = data["edges"]
        if value.ndim != 0 or value.dtype.kind not in "iu":
            raise InvalidArgumentError("edges", f"must be one integer, got {value!r}")
        edges = int(value)
    if "edge_forces" in data:
        if edges is not None:
            raise InvalidArgumentError("edge_forces", "give edges or edge_forces, not both")
        edges = np.asarray(data["edge_forces"], dtype=float)
    convention = None
    if "convention" in data:
        if data["convention"].ndim != 0 or data["convention"].dtype.kind != "U":
            raise InvalidArgumentError("convention", "must be one string")
        convention = str(data["convention"])
    ids = None
    if "id" in data:
        if data["id"].shape != (n,):
            raise InvalidArgumentError("id", f"has shape {data['id'].shape} for {n} grasps")
        ids = [str(v) for v in data["id"]]
    return Claims(batch, claimed_q, claimed_fc, scale, edges, convention, ids)


# --- CSV -------------------------------------------------------------------------------------


def _read_csv(path: Path) -> Claims:
    table = files.read_csv(path)
    batch = batch_from_table(table, ignore=CLAIM_COLUMNS)
    body = table.rows
    where = {name: k for k, name in enumerate(table.header)}
    column = table.numbers
    if "claimed_q" not in where and "claimed_fc" not in where:
        raise InvalidArgumentError(
            "claimed_q", f"missing from {path.name}: give claimed_q, claimed_fc or both"
        )
    claimed_q = (
        claim_numbers("claimed_q", column("claimed_q"), len(body), table.lines)
        if ("claimed_q" in where)
        else None
    )
    claimed_fc = None
    if "claimed_fc" in where:
        k = where["claimed_fc"]
        flags = np.empty(len(body), dtype=bool)
        for r, row in enumerate(body):
            text = row[k].strip().lower()
            if text not in _TRUE | _FALSE:
                what = "empty" if not text else repr(row[k].strip())
                raise InvalidArgumentError(
                    "claimed_fc",
                    f"{path.name} {table.line(r)} is {what}: must be true/false, yes/no or 1/0",
                )
            flags[r] = text in _TRUE
        claimed_fc = flags
    scale = None
    if "torque_scale" in where:
        scale = validate.number("torque_scale", column("torque_scale"), positive=True)
    ids = table.text("id") if "id" in table else None
    return Claims(batch, claimed_q, claimed_fc, scale, None, None, ids)
