"""Grasp data: contacts, inward unit normals, centre of mass, friction and torsion.

A grasp ``g = (c_1..c_m, n_1..n_m, z, mu)`` as in Eq. (1) of the paper.  ``Grasp`` holds one
grasp with ``(m, 3)`` arrays; ``GraspBatch`` holds ``n`` grasps of ``m`` contacts each with
``(n, m, 3)`` arrays.  Both validate on construction and load/save JSON (batches also NPZ)
with the keys ``contacts``, ``normals``, ``mu``, ``center_of_mass`` and ``torsion``.

The physics of the contacts lives here; the measuring choices (metric, torque scale) are
arguments of the quality functions (``model/``):

- ``mu`` is one friction coefficient for the grasp or one per contact (``(m,)``; for a batch
  ``(n,)`` per grasp or ``(n, m)`` per contact);
- ``torsion`` ``gamma_i >= 0`` (same shapes, default 0) makes contact ``i`` a soft finger: it
  transmits a moment ``tau`` about ``n_i`` with ``|f_t|^2 / mu_i^2 + tau^2 / gamma_i^2 <= f_n^2``.
  ``gamma_i = 0`` is the hard point contact of the paper.

``contact_mu`` and ``contact_torsion`` give both per contact, whatever was stored.

Both also carry ``meta``, a dict of metadata (which object, which gripper pose, which finger)
that no computation reads and equality ignores.  A grasp's values are plain JSON; a batch's
entries are either per grasp (a numpy array whose first dimension is ``len(batch)``: ``subset``
and ``batch[i]`` slice it) or shared (plain JSON).  Files carry ``"meta"`` only when it is
non-empty, so files without it read and write exactly as before.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union, overload

import numpy as np
import numpy.typing as npt

from . import files
from .errors import InvalidArgumentError, InvalidGraspError
from .jsonable import jsonable
from .tolerances import tol
from .validate import MAX_MAGNITUDE, first, number

#: Normals whose length is within this of 1 are normalised; others are rejected.
UNIT_TOLERANCE = tol.unit

KEYS = ("contacts", "normals", "mu", "center_of_mass", "torsion")
#: Every key a grasp or batch file may hold: ``KEYS`` and ``meta``.  There are no aliases (one
#: spelling per key keeps files comparable): ``centre_of_mass`` is refused, suggesting
#: ``center_of_mass``.
FILE_KEYS = (*KEYS, "meta")


def _unit_normals(normals: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(normals, axis=-1)
    bad = np.abs(norms - 1.0) > UNIT_TOLERANCE
    if np.any(bad):
        worst = float(norms[bad].flat[0])
        raise InvalidGraspError(
            "normals",
            f"must be unit vectors (within {UNIT_TOLERANCE:g}); found length {worst:.6g}",
            first(bad),
        )
    return normals / norms[..., None]


def _same_shape(contacts: np.ndarray, normals: np.ndarray) -> None:
    """One normal per contact; a mismatch names the array with fewer entries (the one more
    likely cut short) and gives both shapes."""
    if normals.shape == contacts.shape:
        return
    short = "contacts" if contacts.size < normals.size else "normals"
    raise InvalidGraspError(
        short,
        f"contacts have shape {contacts.shape} and normals {normals.shape}: each contact needs "
        "one normal",
    )


def _per_contact(
    field: str, value: npt.ArrayLike, shapes: tuple[tuple[int, ...], ...]
) -> np.ndarray:
    """A number or an array of one of ``shapes`` (per grasp, per contact)."""
    arr = number(field, value)
    if arr.shape not in ((),) + shapes:
        expected = " or ".join(str(s) for s in shapes)
        raise InvalidGraspError(
            field, f"must be a number or have shape {expected}, got {arr.shape}"
        )
    return arr


def _positive_mu(mu: npt.ArrayLike, *shapes: tuple[int, ...]) -> np.ndarray:
    arr = _per_contact("mu", mu, shapes)
    if np.any(arr <= 0):
        raise InvalidGraspError("mu", "friction coefficient must be > 0", first(arr <= 0))
    return arr


def _torsion(torsion: npt.ArrayLike, *shapes: tuple[int, ...]) -> np.ndarray:
    arr = _per_contact("torsion", torsion, shapes)
    if np.any(arr < 0):
        raise InvalidGraspError("torsion", "torsional friction must be >= 0", first(arr < 0))
    return arr


def _largest_per_grasp(values: np.ndarray, batch: bool) -> np.ndarray:
    """The largest value per grasp of a per-grasp or per-contact array."""
    per_contact = values.ndim == (2 if batch else 1)
    return values.max(axis=-1) if per_contact else values


#: Largest wrench scale ``(1 + mu)(1 + r)`` accepted, ``r`` the contacts' largest distance from
#: the centre of mass: Theorem 3.6's Lipschitz constant, which bounds every wrench's length and
#: ``|h_S(u)| / |u|``.  Beyond it, squared wrench lengths overflow double precision (a
#: support function of ``inf``), so such grasps are refused.
MAX_WRENCH_SCALE = 1e150


def _check_wrench_scale(offsets: np.ndarray, mu: np.ndarray, torsion: np.ndarray) -> None:
    """Contacts within ``MAX_MAGNITUDE`` of the centre of mass (``r`` is an argument of the
    bounds, which accept no more) and a wrench scale up to ``MAX_WRENCH_SCALE``.

    ``mu`` and ``torsion`` are the largest per grasp; with torsion the scale is
    ``(1 + mu)(1 + r) + gamma`` (the soft finger's moment adds ``gamma`` to a wrench's length).
    """
    r = np.sqrt(np.max(np.einsum("...ij,...ij->...i", offsets, offsets), axis=-1))
    if np.any(r > MAX_MAGNITUDE):
        raise InvalidGraspError(
            "contacts",
            f"a contact lies {float(np.max(r)):.17g} from the centre of mass, beyond "
            f"{MAX_MAGNITUDE:g}",
        )
    scale = (1.0 + mu) * (1.0 + r)
    if np.any(torsion > 0):
        scale = scale + torsion
    if np.any(scale > MAX_WRENCH_SCALE):
        k = int(np.argmax(scale)) if scale.ndim else 0
        worst_mu, worst_r = float(np.ravel(mu * np.ones_like(r))[k]), float(np.ravel(r)[k])
        raise InvalidGraspError(
            "mu",
            f"(1 + mu)(1 + r) = {float(np.max(scale)):.3g} (mu = {worst_mu:.3g}, contacts up to "
            f"r = {worst_r:.3g} from the centre of mass) is beyond {MAX_WRENCH_SCALE:g}: wrench "
            "lengths would overflow when squared",
        )


def _read_mapping(source: str | Path | dict[str, Any]) -> dict[str, Any]:
    """A grasp or batch document: the JSON object of a file, or a dict; its keys are checked
    (``FILE_KEYS``: an unknown or misspelt key is refused, never read as its default)."""
    if isinstance(source, dict):
        data, where = source, "the grasp"
    elif not isinstance(source, (str, Path)):
        raise InvalidGraspError("file", f"expected a path or a dict, got {type(source).__name__}")
    else:
        data, where = files.read_json(source), str(source)
    if not isinstance(data, dict):
        raise InvalidGraspError(
            "file", f"{where}: the JSON document must be an object with keys " + ", ".join(KEYS)
        )
    files.check_keys(data, FILE_KEYS, where, kind=InvalidGraspError)
    for key in ("contacts", "normals", "mu"):
        if key not in data:
            raise InvalidGraspError(key, f"missing key in {where}")
    return data


def _stored(arr: np.ndarray) -> float | np.ndarray:
    """A float for a number, a read-only array otherwise."""
    if arr.ndim == 0:
        return float(arr)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def _listed(value: float | np.ndarray) -> float | list[Any]:
    return value.tolist() if isinstance(value, np.ndarray) else value


#: The NPZ entry that holds a batch's shared metadata as one JSON string; per-grasp arrays are
#: stored beside it as ``meta.<key>``.
META_JSON = "meta.json"

#: Kinds of numpy arrays a batch keeps as per-grasp metadata: they save to NPZ without pickling
#: and convert to JSON (bool, signed and unsigned integers, floats, unicode strings).
META_KINDS = "biufU"


def _meta_mapping(meta: Any) -> Mapping[str, Any]:
    if meta is None:
        return {}
    if not isinstance(meta, Mapping):
        raise InvalidGraspError("meta", f"must be a dict, got {type(meta).__name__}")
    for key in meta:
        if not isinstance(key, str):
            raise InvalidGraspError("meta", f"keys must be strings, got {key!r}")
    return meta


def _plain_meta(key: str, value: Any) -> Any:
    """``value`` as plain JSON (numpy data converted, non-finite floats to None, as in files)."""
    plain = jsonable(value)
    try:
        json.dumps(plain, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise InvalidGraspError(
            "meta", f"entry {key!r} is not JSON-able ({type(exc).__name__}: {exc})"
        ) from None
    return plain


def _grasp_meta(meta: Any) -> dict[str, Any]:
    """A grasp's metadata: a copy with plain JSON values."""
    return {key: _plain_meta(key, value) for key, value in _meta_mapping(meta).items()}


def _batch_meta(meta: Any, n: int) -> dict[str, Any]:
    """A batch's metadata: numpy arrays with ``n`` rows are per grasp (read-only copies),
    everything else is shared (plain JSON)."""
    out: dict[str, Any] = {}
    for key, value in _meta_mapping(meta).items():
        if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == n:
            if value.dtype.kind not in META_KINDS:
                raise InvalidGraspError(
                    "meta",
                    f"per-grasp entry {key!r} has dtype {value.dtype}; expected numbers, bools "
                    "or strings",
                )
            if f"meta.{key}" == META_JSON:
                raise InvalidGraspError(
                    "meta", f"a per-grasp entry cannot be named {key!r} (reserved in NPZ files)"
                )
            out[key] = _stored(value)
        else:
            out[key] = _plain_meta(key, value)
    return out


def _meta_rows(meta: dict[str, Any], index: Any) -> dict[str, Any]:
    """``meta`` with its per-grasp arrays sliced by ``index`` (shared entries kept)."""
    return {k: _stored(v[index]) if isinstance(v, np.ndarray) else v for k, v in meta.items()}


def _meta_row(meta: dict[str, Any], i: int | np.integer) -> dict[str, Any]:
    """The metadata of grasp ``i``: its row of every per-grasp array as Python values."""
    return {k: v[i].tolist() if isinstance(v, np.ndarray) else v for k, v in meta.items()}


def _meta_to_file(meta: dict[str, Any]) -> dict[str, Any]:
    """A batch's metadata for JSON: ``{"per_grasp": {..}, "shared": {..}}``, empty parts left
    out."""
    per_grasp = {k: jsonable(v) for k, v in meta.items() if isinstance(v, np.ndarray)}
    shared = {k: v for k, v in meta.items() if not isinstance(v, np.ndarray)}
    return {name: part for name, part in (("per_grasp", per_grasp), ("shared", shared)) if part}


def _meta_from_file(data: Any, n: int) -> dict[str, Any]:
    """The inverse of ``_meta_to_file``: per-grasp lists become arrays of ``n`` rows."""
    if data is None:
        return {}
    if not isinstance(data, dict) or not set(data) <= {"per_grasp", "shared"}:
        raise InvalidGraspError(
            "meta", 'a batch\'s "meta" must be an object with keys "per_grasp" and "shared"'
        )
    shared, per_grasp = data.get("shared", {}), data.get("per_grasp", {})
    if not isinstance(shared, dict) or not isinstance(per_grasp, dict):
        raise InvalidGraspError("meta", '"per_grasp" and "shared" must be objects')
    out = dict(shared)
    for key, value in per_grasp.items():
        try:
            arr = np.asarray(value)
            if arr.dtype.kind == "O":  # None for a non-finite float (as JSON writes it)
                arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidGraspError(
                "meta", f"per-grasp entry {key!r} is not a rectangular array"
            ) from None
        if arr.ndim == 0 or arr.shape[0] != n:
            raise InvalidGraspError(
                "meta", f"per-grasp entry {key!r} must have {n} rows, got shape {arr.shape}"
            )
        out[key] = arr
    return out


@dataclass(frozen=True, init=False)
class Grasp:
    """One grasp with ``m >= 1`` contacts (arrays of shape ``(m, 3)``).

    The grasp ``g = (c_1..c_m, n_1..n_m, z, mu)`` of Eq. (1) of the paper, validated on
    construction; its arrays are read-only.

    Parameters
    ----------
    contacts : array_like, shape (m, 3)
        Contact points ``c_i`` (metres for meshes of ``graspq_verify.objects``; any length
        unit, torques are then in force times that unit).
    normals : array_like, shape (m, 3)
        Inward unit normals ``n_i`` (pointing into the object); lengths within
        ``UNIT_TOLERANCE`` (1e-6) of 1 are normalised, others refused.
    mu : float or array_like, shape (m,)
        Coulomb friction coefficient, one for the grasp or one per contact, each ``> 0``.
    center_of_mass : array_like, shape (3,), optional
        The centre of mass ``z`` (torques are taken about it); default the origin.
    torsion : float or array_like, shape (m,), optional
        Torsional friction ``gamma_i >= 0`` (a soft finger, moment ``tau`` about ``n_i`` with
        ``|f_t|^2 / mu_i^2 + tau^2 / gamma_i^2 <= f_n^2``); default 0, the paper's hard point
        contact.
    meta : dict, optional
        Keyword only: JSON-able metadata (which object, pose, finger), kept as a copy with numpy
        values converted.  No computation reads it.

    Attributes
    ----------
    contacts, normals : numpy.ndarray, shape (m, 3)
        As given (normals normalised), read-only.
    mu, torsion : float or numpy.ndarray, shape (m,)
        Kept as given: a float, or a read-only array.
    center_of_mass : numpy.ndarray, shape (3,)
        As given, read-only.
    meta : dict
        Plain JSON values.

    Raises
    ------
    InvalidGraspError
        A field of the wrong shape, a non-finite or too large number, a normal that is not a
        unit vector, ``mu <= 0``, ``torsion < 0``, a contact farther than ``1e100`` from the
        centre of mass or a wrench scale ``(1 + mu)(1 + r)`` beyond ``MAX_WRENCH_SCALE``, or
        ``meta`` that is not a dict of JSON-able values.  ``err.field`` names the field and
        ``err.index`` the first bad entry.

    See Also
    --------
    GraspBatch : ``n`` grasps of ``m`` contacts each, as ``(n, m, 3)`` arrays.

    Notes
    -----
    ``contact_mu`` and ``contact_torsion`` give ``mu`` and ``torsion`` per contact, ``(m,)``,
    whatever was stored; ``offsets`` is ``c_i - z``.  ``to_dict`` / ``from_dict`` and ``save`` /
    ``load`` use JSON with the keys ``contacts``, ``normals``, ``mu``, ``center_of_mass``,
    ``torsion`` (written only when nonzero) and ``meta`` (only when non-empty); an unknown key
    is refused.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    Two opposite contacts on the unit sphere and one on its top, friction 0.5:

    >>> import graspq_verify as gv
    >>> g = gv.Grasp(
    ...     contacts=[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    ...     normals=[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    ...     mu=0.5,
    ... )
    >>> g.m, g.contact_mu.tolist(), g.has_torsion
    (3, [0.5, 0.5, 0.5], False)
    >>> again = gv.Grasp.from_dict(g.to_dict())
    >>> bool((again.contacts == g.contacts).all() and again.mu == g.mu)
    True
    >>> soft = gv.Grasp(g.contacts, g.normals, mu=[0.5, 0.5, 0.8], torsion=0.01)
    >>> soft.contact_torsion.tolist(), soft.has_torsion
    ([0.01, 0.01, 0.01], True)
    """

    contacts: np.ndarray
    normals: np.ndarray
    mu: float | np.ndarray
    center_of_mass: np.ndarray
    torsion: float | np.ndarray
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __init__(
        self,
        contacts: npt.ArrayLike,
        normals: npt.ArrayLike,
        mu: npt.ArrayLike,
        center_of_mass: npt.ArrayLike = (0.0, 0.0, 0.0),
        torsion: npt.ArrayLike = 0.0,
        *,
        meta: Mapping[str, Any] | None = None,
    ) -> None:
        c = number("contacts", contacts)
        if c.ndim != 2 or c.shape[1] != 3 or c.shape[0] < 1:
            raise InvalidGraspError(
                "contacts", f"must have shape (m, 3) with m >= 1, got {c.shape}"
            )
        n = number("normals", normals)
        _same_shape(c, n)
        z = number("center_of_mass", center_of_mass)
        if z.shape != (3,):
            raise InvalidGraspError("center_of_mass", f"must have shape (3,), got {z.shape}")
        m = _positive_mu(mu, c.shape[:1])
        t = _torsion(torsion, c.shape[:1])
        _check_wrench_scale(
            c - z, _largest_per_grasp(m, batch=False), _largest_per_grasp(t, batch=False)
        )
        object.__setattr__(self, "contacts", c)
        object.__setattr__(self, "normals", _unit_normals(n))
        object.__setattr__(self, "mu", _stored(m))
        object.__setattr__(self, "center_of_mass", z)
        object.__setattr__(self, "torsion", _stored(t))
        object.__setattr__(self, "meta", _grasp_meta(meta))
        for arr in (self.contacts, self.normals, self.center_of_mass):
            arr.setflags(write=False)

    @property
    def m(self) -> int:
        """Number of contacts."""
        return self.contacts.shape[0]

    @property
    def offsets(self) -> np.ndarray:
        """Contact positions relative to the centre of mass, ``c_i - z``, shape ``(m, 3)``."""
        return self.contacts - self.center_of_mass

    @property
    def contact_mu(self) -> np.ndarray:
        """The friction coefficient of each contact, shape ``(m,)``."""
        return np.broadcast_to(np.asarray(self.mu, dtype=float), (self.m,))

    @property
    def contact_torsion(self) -> np.ndarray:
        """The torsional friction ``gamma_i`` of each contact, shape ``(m,)`` (0: hard contact)."""
        return np.broadcast_to(np.asarray(self.torsion, dtype=float), (self.m,))

    @property
    def has_torsion(self) -> bool:
        """Whether some contact is a soft finger (``gamma_i > 0``)."""
        return bool(np.any(np.asarray(self.torsion) > 0))

    def as_batch(self) -> GraspBatch:
        """This grasp as a batch of one (its arrays are valid already: no second check; its
        ``meta`` is not carried over)."""
        return GraspBatch._trusted(
            self.contacts[None],
            self.normals[None],
            np.asarray(self.mu, dtype=float)[None].copy(),
            self.center_of_mass[None],
            np.asarray(self.torsion, dtype=float)[None].copy(),
        )

    @classmethod
    def _trusted(
        cls,
        contacts: np.ndarray,
        normals: np.ndarray,
        mu: float | np.ndarray,
        center_of_mass: np.ndarray,
        torsion: float | np.ndarray = 0.0,
        meta: dict[str, Any] | None = None,
    ) -> Grasp:
        """A grasp from arrays taken out of a validated grasp or batch (read-only views); ``meta``
        is trusted as plain already."""
        g = object.__new__(cls)
        for name, value in (
            ("contacts", contacts),
            ("normals", normals),
            ("center_of_mass", center_of_mass),
        ):
            value.setflags(write=False)
            object.__setattr__(g, name, value)
        object.__setattr__(g, "mu", _stored(np.asarray(mu, dtype=float)))
        object.__setattr__(g, "torsion", _stored(np.asarray(torsion, dtype=float)))
        object.__setattr__(g, "meta", {} if meta is None else meta)
        return g

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "contacts": self.contacts.tolist(),
            "normals": self.normals.tolist(),
            "mu": _listed(self.mu),
            "center_of_mass": self.center_of_mass.tolist(),
        }
        if self.has_torsion:
            data["torsion"] = _listed(self.torsion)
        if self.meta:
            data["meta"] = jsonable(self.meta)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Grasp:
        data = _read_mapping(data)
        return cls(
            data["contacts"],
            data["normals"],
            data["mu"],
            data.get("center_of_mass", (0.0, 0.0, 0.0)),
            data.get("torsion", 0.0),
            meta=data.get("meta"),
        )

    def to_json(self) -> str:
        return json.dumps(self.to_dict())

    def save(self, path: str | Path) -> None:
        """Write the grasp as JSON."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> Grasp:
        """Read a grasp from a JSON file."""
        return cls.from_dict(_read_mapping(path))


@dataclass(frozen=True, init=False)
class GraspBatch:
    """``n >= 1`` grasps of ``m >= 1`` contacts each: arrays of shape ``(n, m, 3)``.

    The vectorised form of ``Grasp`` that the batch functions (``evaluate``, ``hull_quality``,
    ``reject_unstable``) take; validated on construction, with read-only arrays.

    Parameters
    ----------
    contacts : array_like, shape (n, m, 3)
        Contact points ``c_i`` of every grasp (metres for ``graspq_verify.objects``).
    normals : array_like, shape (n, m, 3)
        Inward unit normals (lengths within 1e-6 of 1 are normalised, others refused).
    mu : float or array_like, shape (n,) or (n, m)
        Friction coefficients ``> 0``: one number, one per grasp or one per contact.
    center_of_mass : array_like, shape (3,) or (n, 3), optional
        The centre of mass of every grasp (one shared or one per grasp); default the origin.
    torsion : float or array_like, shape (n,) or (n, m), optional
        Torsional friction ``gamma_i >= 0`` (soft fingers); default 0, hard contacts.
    meta : dict, optional
        Keyword only.  An entry whose value is a numpy array with ``n`` rows (numbers, bools or
        strings) is per grasp: kept as a read-only copy, sliced by ``subset`` and
        ``batch[i]``.  Any other entry is shared (plain JSON).  No computation reads it.

    Attributes
    ----------
    contacts, normals : numpy.ndarray, shape (n, m, 3)
        As given (normals normalised).
    mu, torsion : numpy.ndarray, shape (n,) or (n, m)
        Per grasp (a number is broadcast to ``(n,)``) or per contact.
    center_of_mass : numpy.ndarray, shape (n, 3)
        Broadcast to one row per grasp.
    meta : dict
        Per-grasp arrays and shared plain values.

    Raises
    ------
    InvalidGraspError
        An empty batch, or any of the refusals of ``Grasp`` (shapes, non-finite numbers, normals
        that are not unit vectors, ``mu <= 0``, ``torsion < 0``, a wrench scale beyond
        ``MAX_WRENCH_SCALE``, bad ``meta``); ``err.index`` starts with the grasp's row.
    InvalidArgumentError
        From ``batch[i]`` or ``subset``: an index that is not an integer, mask, index array or
        slice, is out of range, or selects no grasp.

    See Also
    --------
    Grasp : One grasp; ``Grasp.as_batch`` is a batch of one.

    Notes
    -----
    ``len(batch)`` is ``n``; ``batch[i]`` is a ``Grasp`` (with its row of ``meta``),
    ``batch[a:b]`` and ``subset(index)`` are batches, iteration yields grasps.
    ``contact_mu`` and ``contact_torsion`` are ``(n, m)`` either way.  ``save`` / ``load`` read
    and write ``.npz`` and JSON (``load`` also reads the CSV of ``batch_from_table``), by
    extension.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> rng = np.random.default_rng(0)
    >>> points = rng.normal(size=(4, 3, 3))
    >>> points /= np.linalg.norm(points, axis=-1, keepdims=True)
    >>> batch = gv.GraspBatch(points, -points, mu=[0.3, 0.5, 0.7, 1.0],
    ...                       meta={"id": np.array(["a", "b", "c", "d"])})
    >>> len(batch), batch.m, batch.contact_mu.shape
    (4, 3, (4, 3))
    >>> g = batch[2]
    >>> type(g).__name__, g.mu, g.meta
    ('Grasp', 0.7, {'id': 'c'})
    >>> batch.subset(batch.mu > 0.4).meta["id"].tolist()
    ['b', 'c', 'd']
    >>> again = gv.GraspBatch.from_grasps(list(batch))
    >>> bool((again.contacts == batch.contacts).all()), again.meta
    (True, {})
    """

    contacts: np.ndarray
    normals: np.ndarray
    mu: np.ndarray
    center_of_mass: np.ndarray
    torsion: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __init__(
        self,
        contacts: npt.ArrayLike,
        normals: npt.ArrayLike,
        mu: npt.ArrayLike,
        center_of_mass: npt.ArrayLike = (0.0, 0.0, 0.0),
        torsion: npt.ArrayLike = 0.0,
        *,
        meta: Mapping[str, Any] | None = None,
    ) -> None:
        c = number("contacts", contacts)
        if c.ndim != 3 or c.shape[2] != 3 or c.shape[1] < 1:
            raise InvalidGraspError(
                "contacts", f"must have shape (n, m, 3) with m >= 1, got {c.shape}"
            )
        if c.shape[0] < 1:
            raise InvalidGraspError("contacts", "the batch is empty")
        n_grasps = c.shape[0]
        n = number("normals", normals)
        _same_shape(c, n)
        z = number("center_of_mass", center_of_mass)
        if z.shape == (3,):
            z = np.broadcast_to(z, (n_grasps, 3)).copy()
        if z.shape != (n_grasps, 3):
            raise InvalidGraspError(
                "center_of_mass", f"must have shape (3,) or ({n_grasps}, 3), got {z.shape}"
            )
        m = _positive_mu(mu, (n_grasps,), c.shape[:2])
        t = _torsion(torsion, (n_grasps,), c.shape[:2])
        _check_wrench_scale(
            c - z[:, None, :], _largest_per_grasp(m, batch=True), _largest_per_grasp(t, batch=True)
        )
        object.__setattr__(self, "contacts", c)
        object.__setattr__(self, "normals", _unit_normals(n))
        object.__setattr__(
            self, "mu", m.copy() if m.ndim == 2 else np.broadcast_to(m, (n_grasps,)).copy()
        )
        object.__setattr__(self, "center_of_mass", z)
        object.__setattr__(
            self, "torsion", t.copy() if t.ndim == 2 else np.broadcast_to(t, (n_grasps,)).copy()
        )
        object.__setattr__(self, "meta", _batch_meta(meta, n_grasps))
        for arr in (self.contacts, self.normals, self.mu, self.center_of_mass, self.torsion):
            arr.setflags(write=False)

    def __len__(self) -> int:
        return self.contacts.shape[0]

    @overload
    def __getitem__(self, index: int | np.integer) -> Grasp: ...

    @overload
    def __getitem__(self, index: slice) -> GraspBatch: ...

    def __getitem__(self, index: int | np.integer | slice) -> Grasp | GraspBatch:
        if isinstance(index, slice):
            return self.subset(index)
        if not isinstance(index, (int, np.integer)) or isinstance(index, bool):
            raise InvalidArgumentError("index", f"must be an integer or a slice, got {index!r}")
        if not -len(self) <= index < len(self):
            raise InvalidArgumentError(
                "index", f"{index} is out of range for a batch of {len(self)}"
            )
        return Grasp._trusted(
            self.contacts[index],
            self.normals[index],
            self.mu[index],
            self.center_of_mass[index],
            self.torsion[index],
            _meta_row(self.meta, index),
        )

    def __iter__(self) -> Iterator[Grasp]:
        return (self[i] for i in range(len(self)))

    @property
    def m(self) -> int:
        """Number of contacts per grasp."""
        return self.contacts.shape[1]

    @property
    def offsets(self) -> np.ndarray:
        """``c_i - z`` for every grasp, shape ``(n, m, 3)``."""
        return self.contacts - self.center_of_mass[:, None, :]

    @property
    def contact_mu(self) -> np.ndarray:
        """The friction coefficient of every contact, shape ``(n, m)``."""
        mu = self.mu if self.mu.ndim == 2 else self.mu[:, None]
        return np.broadcast_to(mu, self.contacts.shape[:2])

    @property
    def contact_torsion(self) -> np.ndarray:
        """The torsional friction of every contact, shape ``(n, m)`` (0: hard contacts)."""
        t = self.torsion if self.torsion.ndim == 2 else self.torsion[:, None]
        return np.broadcast_to(t, self.contacts.shape[:2])

    @property
    def has_torsion(self) -> bool:
        """Whether some contact of some grasp is a soft finger (``gamma_i > 0``)."""
        return bool(np.any(self.torsion > 0))

    def subset(self, index: Any) -> GraspBatch:
        """The grasps selected by a mask, an index array or a slice (at least one)."""
        try:
            parts = [
                a[index]
                for a in (self.contacts, self.normals, self.mu, self.center_of_mass, self.torsion)
            ]
        except (IndexError, TypeError, ValueError) as exc:
            raise InvalidArgumentError(
                "index", f"cannot select grasps with {index!r} ({exc})"
            ) from None
        if parts[0].ndim != 3 or len(parts[0]) == 0:
            raise InvalidArgumentError(
                "index", "must select at least one grasp (as a mask, index array or slice)"
            )
        contacts, normals, mu, center_of_mass, torsion = parts
        return GraspBatch._trusted(
            contacts, normals, mu, center_of_mass, torsion, meta=_meta_rows(self.meta, index)
        )

    @classmethod
    def _trusted(
        cls,
        contacts: np.ndarray,
        normals: np.ndarray,
        mu: np.ndarray,
        center_of_mass: np.ndarray,
        torsion: np.ndarray | None = None,
        meta: dict[str, Any] | None = None,
    ) -> GraspBatch:
        """A batch from arrays taken out of validated grasps (no second check); ``meta`` is
        trusted as checked already."""
        b = object.__new__(cls)
        if torsion is None:
            torsion = np.zeros(len(contacts))
        for name, value in (
            ("contacts", contacts),
            ("normals", normals),
            ("mu", mu),
            ("center_of_mass", center_of_mass),
            ("torsion", torsion),
        ):
            value.setflags(write=False)
            object.__setattr__(b, name, value)
        object.__setattr__(b, "meta", {} if meta is None else meta)
        return b

    @classmethod
    def from_grasps(cls, grasps: Sequence[Grasp]) -> GraspBatch:
        """The batch of ``grasps`` (same number of contacts each); their ``meta`` is dropped."""
        if not grasps:
            raise InvalidGraspError("contacts", "the batch is empty")
        if len({g.m for g in grasps}) != 1:
            raise InvalidGraspError(
                "contacts", "every grasp of a batch needs the same number of contacts"
            )

        def stacked(values: list[float | np.ndarray], per_contact: list[np.ndarray]) -> np.ndarray:
            if all(not isinstance(v, np.ndarray) for v in values):
                return np.array(values, dtype=float)
            return np.stack(per_contact)

        return cls(
            np.stack([g.contacts for g in grasps]),
            np.stack([g.normals for g in grasps]),
            stacked([g.mu for g in grasps], [g.contact_mu for g in grasps]),
            np.stack([g.center_of_mass for g in grasps]),
            stacked([g.torsion for g in grasps], [g.contact_torsion for g in grasps]),
        )

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "contacts": self.contacts.tolist(),
            "normals": self.normals.tolist(),
            "mu": self.mu.tolist(),
            "center_of_mass": self.center_of_mass.tolist(),
        }
        if self.has_torsion:
            data["torsion"] = self.torsion.tolist()
        if self.meta:
            data["meta"] = _meta_to_file(self.meta)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GraspBatch:
        """A batch from ``to_dict``'s mapping (``meta`` as ``{"per_grasp": .., "shared": ..}``)."""
        data = _read_mapping(data)
        meta = data.get("meta")
        if meta is not None:
            meta = _meta_from_file(meta, int(np.shape(data["contacts"])[0]))
        return cls(
            data["contacts"],
            data["normals"],
            data["mu"],
            data.get("center_of_mass", (0.0, 0.0, 0.0)),
            data.get("torsion", 0.0),
            meta=meta,
        )

    def save(self, path: str | Path) -> None:
        """Write the batch as ``.npz`` (by extension) or JSON (``torsion`` only when nonzero).

        NPZ stores per-grasp metadata arrays as ``meta.<key>`` and the shared entries as one
        JSON string ``meta.json``; JSON stores ``"meta": {"per_grasp": .., "shared": ..}``.
        """
        path = Path(path)
        if path.suffix == ".npz":
            arrays = {
                "contacts": self.contacts,
                "normals": self.normals,
                "mu": self.mu,
                "center_of_mass": self.center_of_mass,
            }
            if self.has_torsion:
                arrays["torsion"] = self.torsion
            shared = {k: v for k, v in self.meta.items() if not isinstance(v, np.ndarray)}
            arrays.update(
                {f"meta.{k}": v for k, v in self.meta.items() if isinstance(v, np.ndarray)}
            )
            if shared:
                arrays[META_JSON] = np.array(json.dumps(shared))
            np.savez(path, **arrays)  # type: ignore[arg-type]
        else:
            path.write_text(json.dumps(self.to_dict()) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> GraspBatch:
        """Read a batch from ``.npz``, ``.csv`` (``batch_from_table``) or JSON, by extension; a
        single-grasp JSON file becomes a batch of one.  Unknown keys or columns are refused."""
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix == ".csv":
            return batch_from_table(files.read_csv(path))
        if suffix != ".npz":
            document = _read_mapping(path)
            try:
                batch_shaped = np.ndim(document["contacts"]) == 3
            except ValueError:  # ragged lists: the grasp's own checks say what is wrong
                batch_shaped = False
            if not batch_shaped:
                return Grasp.from_dict(document).as_batch()
            return cls.from_dict(document)
        data: dict[str, Any] = dict(files.read_npz(path))
        plain = [key for key in data if not key.startswith("meta.")]
        files.check_keys(plain, KEYS, str(path), kind=InvalidGraspError)
        per_grasp = {
            key[len("meta.") :]: data.pop(key)
            for key in list(data)
            if key.startswith("meta.") and key != META_JSON
        }
        shared: Any = {}
        if META_JSON in data:
            shared = files.parse_json(str(data.pop(META_JSON)), "meta", f"{path}: {META_JSON}")
        if per_grasp or shared:
            data["meta"] = {"per_grasp": per_grasp, "shared": shared}
        for key in ("contacts", "normals", "mu"):
            if key not in data:
                raise InvalidGraspError(key, f"missing key in {path} (it has {sorted(data)})")
        return cls.from_dict(data)


def table_columns(m: int) -> tuple[str, ...]:
    """The columns a CSV batch of ``m`` contacts may have (``batch_from_table``)."""
    names = [f"{p}{i}_{axis}" for i in range(m) for p in "cn" for axis in "xyz"]
    names += ["mu", *(f"mu{i}" for i in range(m)), "torsion", *(f"torsion{i}" for i in range(m))]
    return (*names, "com_x", "com_y", "com_z", "id")


def _contact_count(table: files.CsvTable) -> int:
    """The number of contacts of a CSV batch: of its ``c{i}_x`` columns, ``i = 0 .. m-1``."""
    where = table.path.name
    found = sorted(
        int(h[1:-2])
        for h in table.header
        if h.startswith("c") and h.endswith("_x") and h[1:-2].isdigit()
    )
    if not found:
        raise InvalidGraspError("c0_x", f"missing from {where}: no contact columns (c0_x, ..)")
    if found != list(range(len(found))):
        missing = min(set(range(len(found))) - set(found))
        raise InvalidGraspError(f"c{missing}_x", f"missing from {where}")
    return len(found)


def batch_from_table(table: files.CsvTable, ignore: Sequence[str] = ()) -> GraspBatch:
    """The batch of a CSV table, one row per grasp: ``c{i}_x, c{i}_y, c{i}_z`` and ``n{i}_x,
    n{i}_y, n{i}_z`` for contacts ``i = 0 .. m-1`` (``m`` the number of ``c{i}_x`` columns),
    ``mu`` (or ``mu{i}`` per contact), optional ``com_x, com_y, com_z``, ``torsion`` (or
    ``torsion{i}``) and ``id`` (kept as ``meta["id"]``).  Another column is refused unless it is
    in ``ignore`` (a format built on this one, e.g. the audit's claims, reads those itself).
    A bad value names its column and the file's line."""
    where = table.path.name
    m = _contact_count(table)
    files.check_keys(table.header, (*table_columns(m), *ignore), where, kind=InvalidGraspError)

    def triple(prefix: str) -> np.ndarray:
        return np.stack([table.numbers(f"{prefix}_{axis}") for axis in "xyz"], axis=-1)

    def per_contact(name: str, default: Any) -> Any:
        names = [f"{name}{i}" for i in range(m)]
        given = [k for k in names if k in table]
        if name in table:
            if given:
                raise InvalidGraspError(name, f"{where} has both {name} and {given[0]}")
            return table.numbers(name)
        if given:
            lacking = [k for k in names if k not in table]
            if lacking:
                raise InvalidGraspError(
                    lacking[0], f"missing from {where} (give {name} or {name}0 .. {name}{m - 1})"
                )
            return np.stack([table.numbers(k) for k in names], axis=1)
        if default is None:
            raise InvalidGraspError(name, f"missing from {where} (or {name}0 .. {name}{m - 1})")
        return default

    contacts = np.stack([triple(f"c{i}") for i in range(m)], axis=1)
    normals = np.stack([triple(f"n{i}") for i in range(m)], axis=1)
    mu = per_contact("mu", None)
    given = [f"com_{axis}" for axis in "xyz" if f"com_{axis}" in table]
    if given and len(given) < 3:
        lacking = next(f"com_{axis}" for axis in "xyz" if f"com_{axis}" not in table)
        raise InvalidGraspError(lacking, f"missing from {where} (give com_x, com_y and com_z)")
    com = triple("com") if given else np.zeros((len(table), 3))
    torsion = per_contact("torsion", 0.0)
    meta = {"id": np.asarray(table.text("id"), dtype=str)} if "id" in table else None
    try:
        return GraspBatch(contacts, normals, mu, com, torsion, meta=meta)
    except InvalidGraspError as exc:
        if exc.index is None:
            raise InvalidGraspError(exc.field, f"{where}: {exc.detail}") from None
        line = table.line(exc.index[0])
        raise InvalidGraspError(exc.field, f"{where} {line}: {exc.detail}") from None


AnyGrasp = Union[Grasp, GraspBatch]


def as_batch(g: AnyGrasp) -> GraspBatch:
    """A ``GraspBatch`` view of a grasp or a batch."""
    if isinstance(g, GraspBatch):
        return g
    if isinstance(g, Grasp):
        return g.as_batch()
    raise InvalidGraspError("grasp", f"expected a Grasp or GraspBatch, got {type(g).__name__}")
