"""How other implementations state ``Q``: the adapters an audit reads a claim through.

A claimed number means something only under its implementation's conventions, which
``graspq_verify.conventions`` defines (one definition each, with where each peer states its
own; the conventions table of ``docs/guide/conventions.md``, each row shown in
``tests/test_model_layers.py``).  A ``Convention`` names the four that differ between peers:

* ``normals``: ``"inward"`` (this project, GraspIt!, Simox) or ``"outward"`` (Dex-Net's
  ``contacts.py``): outward normals are flipped before anything is computed;
* ``negative``: what a negative value means: ``"not_fc"`` (any negative value is a sentinel for
  "not force closure", read as the claim ``Q = 0``: GraspIt's ``-1``, or this project's signed
  values), ``"invalid"`` (the implementation never returns one: Dex-Net returns ``0`` for not force
  closure, so a negative value is bad input) or ``"signed"`` (the value is the signed ``q``,
  negative outside: ``-dist(0, S)``, audited against the certified bracket on ``q``);
* ``torque_scale``: ``None`` (the audit's argument, default 1: torques in the contacts' units), a
  number, ``"graspit"`` (the object's GraspIt! scale, ``1 / maxRadius`` with ``maxRadius`` the
  largest distance of a *mesh vertex* from the centre of mass: it must be passed, as
  ``torque_scale=obj.torque_scale("graspit")``, since a grasp does not know its object) or the
  rule ``"contact_radius"`` (``1 / r`` per grasp, ``r`` the largest centre-of-mass-to-*contact*
  distance: not GraspIt's number, which is smaller, ``r <= maxRadius``);
* ``metric``: ``"L1"`` or ``"Linf"`` (GraspIt's ``QualEpsilon`` has both).

The presets are ``CONVENTIONS``: ``graspq`` (this project), ``signed``, ``dexnet`` and
``graspit``.  ``graspit`` refuses to audit without a ``torque_scale`` (an
``InvalidArgumentError`` naming it): a scale guessed from the contacts would be larger than
GraspIt's and could call honest claims impossible.  Dex-Net's own torque scaling
(``torque_scaling``: 0.01 in its configs, else one over the object's median bounding-box extent)
depends on the object too; the ``dexnet`` preset reads torques unscaled unless it is passed as
``torque_scale`` (one number or one per grasp).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any, Union

import numpy as np

from ..bounds import contact_radius
from ..conventions import (
    NEGATIVES,
    NORMALS,
    OBJECT_CONVENTIONS,
    PEERS,
    TORQUE_CONVENTIONS,
    Negative,
    Normals,
    object_scale_message,
)
from ..errors import InvalidArgumentError
from ..grasp import GraspBatch
from ..model import Metric, check_metric, check_torque_scale

#: A torque scale: one number, one per grasp, a rule (``TORQUE_RULES``) or a convention's name.
TorqueScale = Union[float, np.ndarray, str]

#: Rules computed from each grasp: ``"contact_radius"`` is ``1 / r`` with ``r`` the largest
#: distance of a contact from the centre of mass (not GraspIt!'s ``maxRadius``, a vertex's).
TORQUE_RULES = ("contact_radius",)
#: Former names of the rules, refused with what to write instead.
RENAMED = {
    "max_radius": "'max_radius' (1 / the largest centre-of-mass-to-contact distance) was not "
    "GraspIt!'s maxRadius (the largest distance of a mesh vertex): write 'contact_radius' for "
    "that rule, or pass GraspIt!'s number, torque_scale=obj.torque_scale('graspit')"
}


def _rule_name(value: str) -> str:
    """The rule or convention a torque-scale string names (``InvalidArgumentError`` naming
    ``torque_scale`` for another string, and for ``"max_radius"`` with what to write)."""
    name = value.strip().lower()
    if name in RENAMED:
        raise InvalidArgumentError("torque_scale", RENAMED[name])
    if name in TORQUE_RULES or name in TORQUE_CONVENTIONS:
        return name
    raise InvalidArgumentError(
        "torque_scale",
        "must be a number, one per grasp, or one of "
        f"{', '.join(TORQUE_CONVENTIONS + TORQUE_RULES)}, got {value!r}",
    )


@dataclass(frozen=True)
class Convention:
    """How a claimant states ``Q`` (module doc); ``CONVENTIONS`` holds the peers' presets.

    Parameters
    ----------
    name : str
        A label.
    normals : {"inward", "outward"}, optional
        The claimant's normals (outward ones are flipped before anything is computed).
    negative : {"not_fc", "invalid", "signed"}, optional
        What a negative claim means.
    torque_scale : float, str or None, optional
        ``None`` (the audit's argument), a number ``> 0``, ``"unit"``, ``"graspit"`` or
        ``"contact_radius"``.
    metric : {"L1", "Linf"}, optional
        The claimant's metric.
    description : str, optional
        In words.

    Raises
    ------
    InvalidArgumentError
        An unknown ``normals``, ``negative``, ``metric`` or torque-scale name, or a scale that
        is not a number ``> 0``.

    Examples
    --------
    >>> from graspq_verify import audit
    >>> mine = audit.Convention("mine", normals="outward", negative="signed")
    >>> mine.signed, mine.metric, mine.torque_scale
    (True, 'L1', None)
    """

    name: str
    normals: Normals = "inward"
    negative: Negative = "not_fc"
    torque_scale: str | float | None = None
    metric: Metric = "L1"
    description: str = ""

    def __post_init__(self) -> None:
        if self.normals not in NORMALS:
            raise InvalidArgumentError(
                "normals", f"must be one of {', '.join(NORMALS)}, got {self.normals!r}"
            )
        if self.negative not in NEGATIVES:
            raise InvalidArgumentError(
                "negative", f"must be one of {', '.join(NEGATIVES)}, got {self.negative!r}"
            )
        object.__setattr__(self, "metric", check_metric(self.metric))
        if isinstance(self.torque_scale, str):
            name = _rule_name(self.torque_scale)
            object.__setattr__(self, "torque_scale", 1.0 if name == "unit" else name)
        elif self.torque_scale is not None:
            object.__setattr__(self, "torque_scale", check_torque_scale(self.torque_scale))

    @property
    def signed(self) -> bool:
        """Whether claimed values are the signed ``q`` (else ``Q = max(0, q)``)."""
        return self.negative == "signed"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


#: The peers' conventions by name: ``graspq``, ``signed``, ``dexnet``, ``graspit``.
CONVENTIONS: dict[str, Convention] = {
    "graspq": Convention(
        "graspq",
        normals=PEERS["graspq"].normals,
        negative=PEERS["graspq"].negative,
        description="this project: Q >= 0 (quality_lower, certify's Q), inward normals; a "
        "negative value (a signed Q_l^-) is read as 'not force closure'",
    ),
    "signed": Convention(
        "signed",
        negative="signed",
        description="the signed q: positive inside, -dist(0, S) outside, inward normals (a "
        "signed facet margin such as quality_lower(signed=True) is not -dist: audit it under "
        "graspq, which reads a negative value as 'not force closure')",
    ),
    "dexnet": Convention(
        "dexnet",
        normals=PEERS["dexnet"].normals,
        negative=PEERS["dexnet"].negative,
        description="Dex-Net ferrari_canny_L1: outward normals, 0 for not force closure (never "
        "negative); pass its torque_scaling as torque_scale",
    ),
    "graspit": Convention(
        "graspit",
        normals=PEERS["graspit"].normals,
        negative=PEERS["graspit"].negative,
        torque_scale=PEERS["graspit"].torque_scale,
        description="GraspIt! QualEpsilon: inward normals, -1 for not force closure, torques "
        "divided by the object's maxRadius (the largest vertex distance from the centre of "
        "mass): pass torque_scale=obj.torque_scale('graspit'); L1 or Linf",
    ),
}


def convention_of(value: str | Convention, normals: str | None = None) -> Convention:
    """The ``Convention`` of a preset name or of a ``Convention``; ``normals`` overrides its
    normals.

    Parameters
    ----------
    value : str or Convention
        A preset name of ``CONVENTIONS`` (case-insensitive) or a ``Convention``.
    normals : {"inward", "outward"}, optional
        Overrides the convention's normals.

    Returns
    -------
    Convention
        The convention.

    Raises
    ------
    InvalidArgumentError
        An unknown name or ``normals``.

    Examples
    --------
    >>> from graspq_verify import audit
    >>> dexnet = audit.convention_of("dexnet")
    >>> dexnet.normals, dexnet.negative
    ('outward', 'invalid')
    >>> audit.convention_of("dexnet", normals="inward").normals
    'inward'
    """
    if isinstance(value, Convention):
        conv = value
    elif isinstance(value, str) and value.strip().lower() in CONVENTIONS:
        conv = CONVENTIONS[value.strip().lower()]
    else:
        raise InvalidArgumentError(
            "convention", f"must be one of {', '.join(CONVENTIONS)} or a Convention, got {value!r}"
        )
    if normals is not None:
        if normals not in NORMALS:
            raise InvalidArgumentError(
                "normals", f"must be one of {', '.join(NORMALS)}, got {normals!r}"
            )
        conv = replace(conv, normals="outward" if normals == "outward" else "inward")
    return conv


def inward(batch: GraspBatch, conv: Convention) -> GraspBatch:
    """The batch with this project's inward normals (outward ones flipped)."""
    if conv.normals == "inward":
        return batch
    return GraspBatch(batch.contacts, -batch.normals, batch.mu, batch.center_of_mass, batch.torsion)


def as_claimant(normals: np.ndarray, conv: Convention) -> np.ndarray:
    """Inward normals as the claimant states them (the inverse of ``inward``)."""
    return -normals if conv.normals == "outward" else normals


def check_torque_source(conv: Convention, torque_scale: Any = None) -> None:
    """Refuse, before any grasp is read, a torque scale that only an object can give: the
    convention's (``graspit``) when no ``torque_scale`` is passed, or ``"graspit"`` /
    ``"dexnet"`` passed by name (``InvalidArgumentError`` naming ``torque_scale``, saying to pass
    ``obj.torque_scale(name)``)."""
    value = conv.torque_scale if torque_scale is None else torque_scale
    if not isinstance(value, str):
        return
    name = _rule_name(value)
    if name in OBJECT_CONVENTIONS:
        if torque_scale is None:
            raise InvalidArgumentError(
                "torque_scale",
                f"convention {conv.name!r} needs the torque scale of the object the grasps are "
                f"on: {object_scale_message(name)}",
            )
        raise InvalidArgumentError("torque_scale", object_scale_message(name))


def torque_scales(batch: GraspBatch, conv: Convention, torque_scale: Any = None) -> np.ndarray:
    """The torque scale of every grasp, ``(n,)``: the argument if given, else the convention's,
    else 1.  ``"contact_radius"`` is ``1 / r`` per grasp (``r`` the largest contact distance from
    the centre of mass); an object's convention (``"graspit"``, ``"dexnet"``) is refused
    (``check_torque_source``)."""
    check_torque_source(conv, torque_scale)
    value = conv.torque_scale if torque_scale is None else torque_scale
    n = len(batch)
    if value is None:
        return np.ones(n)
    if isinstance(value, str) and _rule_name(value) == "unit":
        return np.ones(n)
    if isinstance(value, str):  # contact_radius, the one rule
        r = np.asarray(contact_radius(batch), dtype=float)
        if np.any(r <= 0):
            k = int(np.flatnonzero(r <= 0)[0])
            raise InvalidArgumentError(
                "torque_scale",
                f"contact_radius: grasp {k} has every contact at its centre of mass",
            )
        return 1.0 / r
    if isinstance(value, (bool, np.bool_)):
        raise InvalidArgumentError("torque_scale", f"must be a number, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgumentError("torque_scale", f"must be a number, got {value!r}") from None
    if arr.ndim == 0:
        return np.full(n, check_torque_scale(float(arr)))
    if arr.shape != (n,):
        raise InvalidArgumentError(
            "torque_scale", f"must be one number or one per grasp ({n},), got shape {arr.shape}"
        )
    for k, s in enumerate(arr):
        if not (np.isfinite(s) and s > 0):
            raise InvalidArgumentError("torque_scale", f"row {k} is {float(s)!r}: must be > 0")
    return arr.copy()


def claimed_values(value: Any, n: int, conv: Convention, field: str = "claimed_q") -> np.ndarray:
    """The claimed numbers as audited, ``(n,)``: ``max(0, c)`` (a negative value is the sentinel
    "not force closure"), or ``c`` itself under a signed convention.  NaN, infinity, a wrong
    length and (Dex-Net) negative values are refused, naming ``field`` and the row."""
    arr = claim_numbers(field, value, n)
    if conv.negative == "invalid" and np.any(arr < 0):
        k = int(np.flatnonzero(arr < 0)[0])
        raise InvalidArgumentError(
            field,
            f"row {k} is {float(arr[k])!r}, but convention {conv.name!r} never returns a "
            "negative value (0 is its 'not force closure'); use convention 'graspit' for "
            f"{PEERS['graspit'].not_fc:g} sentinels or 'signed' for signed values",
        )
    return arr if conv.signed else np.maximum(arr, 0.0)


def claimed_flags(value: Any, n: int, field: str = "claimed_fc") -> np.ndarray:
    """Claimed force closure, ``(n,)`` booleans (``True``/``False`` or 1/0)."""
    if isinstance(value, (np.ndarray, list, tuple)) and np.asarray(value).dtype.kind == "b":
        arr = np.asarray(value, dtype=bool)
        if arr.shape != (n,):
            raise InvalidArgumentError(field, _length_message(arr, n))
        return arr
    num = claim_numbers(field, value, n)
    bad = (num != 0) & (num != 1)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise InvalidArgumentError(
            field, f"row {k} is {float(num[k])!r}: must be true/false or 1/0"
        )
    return num == 1


def claim_numbers(field: str, value: Any, n: int, lines: Sequence[int] | None = None) -> np.ndarray:
    """``n`` finite numbers for the column ``field`` (an error naming it and the first bad row
    otherwise: grasp ``k``, or the file's line ``lines[k]`` for a CSV): the one reader of
    claimed values, for arguments and claims files alike."""
    if isinstance(value, (bool, np.bool_)):
        raise InvalidArgumentError(field, f"must be numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgumentError(field, "must be numbers") from None
    if arr.ndim == 0 and n == 1:
        arr = arr.reshape(1)
    if arr.shape != (n,):
        raise InvalidArgumentError(field, _length_message(arr, n))
    bad = ~np.isfinite(arr)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        row = f"grasp {k}" if lines is None else f"line {lines[k]}"
        raise InvalidArgumentError(
            field, f"{row} is {float(arr[k])!r}: a claim must be a finite number"
        )
    return arr


def _length_message(arr: np.ndarray, n: int) -> str:
    if arr.ndim == 1:
        return f"has {arr.shape[0]} values for {n} grasps"
    return f"must have one value per grasp ({n},), got shape {arr.shape}"
