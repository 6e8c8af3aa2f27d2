"""The certificate: its verdicts, its fields and its JSON (what a certificate states)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from importlib import metadata
from typing import Any, Literal

import numpy as np

from .. import files, validate
from ..errors import InvalidArgumentError
from ..jsonable import jsonable
from ..model import (
    DEFAULT,
    Model,
    check_metric,
)
from ..tolerances import tol

VERDICTS = ("stable", "unstable", "marginal", "undecided")

#: A certificate's verdict (``VERDICTS``).
Verdict = Literal["stable", "unstable", "marginal", "undecided"]

EDGES = (4, 8, 20)

#: Slack allowed when a check re-evaluates a stored number: round-off of the closed forms,
#: relative to the number's size (``_slack``) and never below this.  ``certify`` stores the
#: very numbers the checks recompute, so on the machine that issued it the slack is unused.
CHECK_ATOL = tol.check

#: Stored ``Q_l^-`` values must match Qhull's recomputation to this.
HULL_ATOL = tol.hull_check

#: With soft fingers or Linf, ``Q_l^-`` is stated for an edge count only when Qhull gets at most
#: this many points per grasp (a soft finger at l = 20 samples 182 points: 3 of them take Qhull
#: 15 s; the Linf Minkowski sums grow like ``(N + 1)^m``: 729 points, 0.4 s at l = 8); otherwise
#: it is NaN, no claim.
CLASSICAL_POINTS = {"L1": 300, "Linf": 1000}


@dataclass
class Certificate:
    """The verdict, the brackets, the classical values and the evidence for one grasp.

    The verdict says what is proven (``verdict_for``); ``width = q_upper - q_lower`` and
    ``converged`` (``width <= tolerance``) say separately whether the bracket reached the
    tolerance.  A ``quality_lower`` value of NaN (``null`` in JSON) is no claim: Qhull failed,
    the model's Qhull input is too large (``classical_edges``), or ``certify(classical=False)``.

    ``evidence`` holds plain lists: ``upper_direction`` (``h_S`` of it is ``q_upper``),
    ``witness`` (``h_S < 0``, unstable grasps) and one lower-bound evidence: ``inner_contact`` /
    ``inner_angle`` (points ``w_i(n_i + mu (cos a t1_i + sin a t2_i))`` of an inner polytope
    whose facets hold ``B(0, q_lower)``), ``lower_edges`` (an edge count ``l``: the inscribed
    ``l``-edge pyramids' polytope ``S_l^- ⊂ S`` holds it, Lemma 3.1) or ``lower_forces`` (forces
    in the cones with ``sum <F_i, n_i> = 1`` and ``q_lower = -|G F|``); and ``internal_forces``
    (``G F ~ 0`` strictly inside the cones: force closure, for ``stable``).  With soft fingers
    the points also have ``inner_elevation`` and the forces ``lower_moments`` /
    ``internal_moments``; for Linf the points are sums of atoms grouped by ``inner_group``.
    ``model`` is the metric and torque scale everything was computed under.

    Made by ``certify`` (or ``witness_certificate``); read back with ``from_json``; re-checked
    without a solver by ``check_certificate`` / ``verify_certificate``.  The fields below are
    its constructor's parameters and its attributes.

    Parameters
    ----------
    verdict : {"stable", "unstable", "marginal", "undecided"}
        What the bracket proves at ``tolerance`` (``verdict_for``).
    q_lower, q_upper : float
        The bracket ``q_lower <= q <= q_upper`` of the signed quality ``q = min_{|u|=1} h_S(u)``
        (``-inf`` / ``inf``: no claim; ``null`` in JSON).
    Q_lower, Q_upper : float
        ``max(0, q_lower)`` and ``max(0, q_upper)``: the bracket of ``Q``.
    tolerance : float
        The tolerance the verdict is stated at (``marginal`` means ``|q| <= tolerance``).
    width : float
        ``q_upper - q_lower``.
    converged : bool
        ``width <= tolerance``.
    quality_lower : dict of int to float
        The classical ``Q_l^-`` for ``l`` in ``EDGES`` = (4, 8, 20) (NaN: no claim).
    error_bound : dict of int to float
        ``Err(r, l)`` of Lemma 3.2 for the same ``l``: ``Q - Err <= Q_l^- <= Q``.
    lipschitz_constant : float
        ``L`` of Theorem 3.6 under the certificate's model.
    contact_radius : float
        ``r = max_i |c_i - z|`` (the grasp's length unit).
    certified_radius : float
        ``q_lower / L`` (stable) or ``-q_upper / L`` (unstable), else 0: every grasp within
        that distance ``d(g, g')`` keeps the sign of ``q``.
    reason : str
        Why this verdict, in words (and why not a stronger one).
    method : str
        How the bracket was found: ``exact_bracket``'s method (``"cutting-plane"``,
        ``"pinch"``, ``"flat"``, ``"socp-distance"``, ...; ``"+edges"`` appended when the lower
        end is the inscribed pyramids'), or ``"witness"`` (``witness_certificate``).
    evidence : dict
        Plain lists from which every number above is recomputed (described above).
    grasp : dict
        The grasp, as ``Grasp.to_dict``.
    versions : dict of str to str
        The versions of graspq-verify, numpy, scipy, clarabel and cvxpy that issued it.
    model : dict
        ``{"metric": .., "torque_scale": ..}``; ``contact_model`` is it as a ``Model``.

    Notes
    -----
    The evidence proves the bracket by the results in ``docs/theory.md``: ``q <= h_S(u)`` for
    the unit ``upper_direction`` (section 1); exact points of ``S`` whose hull holds
    ``B(0, q_lower)``, or forces with ``q >= -|G F|`` (section 2); a witness ``u`` with
    ``max_i h_i(u) < 0`` proves ``q < 0`` (Lemma 3.7 of the paper); internal forces strictly
    inside the cones with ``G F = 0`` prove force closure.  The certified radius is Theorem
    3.6's ``|q(g) - q(g')| <= L d(g, g')``.

    ``to_json`` writes the certificate (infinities as ``null``); ``from_json`` reads it back
    and raises ``InvalidArgumentError`` naming the first bad or missing key.

    Examples
    --------
    Three fingers on the unit sphere, normals pointing to its centre:

    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> cert = gv.certify(g, tol=0.05)
    >>> cert.verdict, cert.converged
    ('stable', True)
    >>> bool(cert.q_lower <= cert.q_upper <= cert.q_lower + cert.tolerance)
    True
    >>> again = gv.Certificate.from_json(cert.to_json())
    >>> gv.verify_certificate(g, again)
    True
    """

    verdict: Verdict
    q_lower: float
    q_upper: float
    Q_lower: float
    Q_upper: float
    tolerance: float
    width: float
    converged: bool
    quality_lower: dict[int, float]
    error_bound: dict[int, float]
    lipschitz_constant: float
    contact_radius: float
    certified_radius: float
    reason: str
    method: str
    evidence: dict[str, Any]
    grasp: dict[str, Any]
    versions: dict[str, str] = field(default_factory=dict)
    model: dict[str, Any] = field(default_factory=DEFAULT.to_dict)

    @property
    def contact_model(self) -> Model:
        """The ``Model`` the certificate was issued under (``InvalidArgumentError`` if bad)."""
        data = self.model
        if not isinstance(data, dict) or set(data) != {"metric", "torque_scale"}:
            raise InvalidArgumentError("model", "must map metric and torque_scale")
        if isinstance(data["torque_scale"], bool) or not isinstance(
            data["torque_scale"], (int, float)
        ):
            raise InvalidArgumentError("torque_scale", "must be a number")
        if not isinstance(data["metric"], str):
            raise InvalidArgumentError("metric", "must be a string")
        return Model(check_metric(data["metric"]), data["torque_scale"])

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(jsonable(asdict(self)), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> Certificate:
        names = set(cls.__dataclass_fields__)
        data = files.json_record(text, names, "certificate", "the certificate")
        missing = names - set(data) - {"versions", "width", "converged", "model"}
        if missing:
            raise InvalidArgumentError("certificate", f"missing keys: {', '.join(sorted(missing))}")
        missing_value = {"q_lower": -np.inf, "q_upper": np.inf, "Q_lower": 0.0, "Q_upper": np.inf}
        for key, default in missing_value.items():  # JSON has no infinity: None stands for it
            data[key] = default if data[key] is None else _json_number(key, data[key])
        for key in ("lipschitz_constant", "contact_radius", "certified_radius"):
            data[key] = _json_number(key, data[key])
        data["tolerance"] = float(
            validate.number(
                "tolerance", _json_number("tolerance", data["tolerance"]), positive=True
            )
        )
        for key in ("quality_lower", "error_bound"):
            if not isinstance(data[key], dict) or not all(str(k).isdigit() for k in data[key]):
                raise InvalidArgumentError(key, "must map edge counts to numbers")
            data[key] = {int(k): _json_number(key, v, none=np.nan) for k, v in data[key].items()}
        data.setdefault("width", data["q_upper"] - data["q_lower"])  # absent before 0.2.0
        data["width"] = _json_number("width", data["width"], none=np.inf)
        data.setdefault("converged", bool(data["width"] <= data["tolerance"]))
        if not isinstance(data["converged"], bool):
            raise InvalidArgumentError("converged", "must be true or false")
        for key, kind in (
            ("verdict", str),
            ("reason", str),
            ("method", str),
            ("evidence", dict),
            ("grasp", dict),
            ("versions", dict),
            ("model", dict),
        ):
            if key in data and not isinstance(data[key], kind):
                raise InvalidArgumentError(
                    key, f"must be a JSON {'string' if kind is str else 'object'}"
                )
        if data["verdict"] not in VERDICTS:
            raise InvalidArgumentError(
                "verdict", f"must be one of {VERDICTS}, got {data['verdict']!r}"
            )
        cert = cls(**data)
        cert.contact_model  # noqa: B018 -- validates the model (metric, torque_scale)
        return cert


def _json_number(field: str, value: Any, none: float | None = None) -> float:
    """A number read from JSON (not a bool, a string or a list); ``null`` is ``none`` if given."""
    if value is None and none is not None:
        return none
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidArgumentError(field, f"must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # a JSON integer beyond the floats
        raise InvalidArgumentError(field, f"out of range: {value!r}") from None


def json_number(field: str, value: Any, none: float | None = None) -> float:
    """A number read from JSON (``_json_number``): not a bool or a string, within the floats;
    ``null`` is ``none`` if given, else an error naming ``field``."""
    return _json_number(field, value, none)


@lru_cache(maxsize=1)
def _cached_versions() -> tuple[tuple[str, str], ...]:
    """Package versions, read once per process (importlib.metadata takes ~25 ms per call)."""
    out = []
    for name in ("graspq-verify", "numpy", "scipy", "clarabel", "cvxpy"):
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "unknown"))
    return tuple(out)


def package_versions() -> dict[str, str]:
    return dict(_cached_versions())


def verdict_counts(verdicts: Any) -> dict[str, int]:
    """How many of ``verdicts`` (an array of verdict names) are each of ``VERDICTS``.

    Parameters
    ----------
    verdicts : array_like of str
        Verdict names, e.g. ``Evaluation.verdict``.

    Returns
    -------
    dict of str to int
        One count per verdict of ``VERDICTS``, in that order (zeros included).

    Examples
    --------
    >>> from graspq_verify.certify import verdict_counts
    >>> verdict_counts(["stable", "unstable", "stable"])
    {'stable': 2, 'unstable': 1, 'marginal': 0, 'undecided': 0}
    """
    arr = np.asarray(verdicts, dtype=object)
    return {k: int(np.sum(arr == k)) for k in VERDICTS}


def verdict_for(q_lower: float, q_upper: float, tol: float) -> Verdict:
    """The verdict a bracket ``q_lower <= q <= q_upper`` proves, whatever its width.

    Parameters
    ----------
    q_lower, q_upper : float
        The bracket of the signed quality ``q`` (``-inf`` / ``inf`` for no bound).
    tol : float
        The tolerance, ``> 0``.

    Returns
    -------
    {"stable", "unstable", "marginal", "undecided"}
        ``stable`` when ``q_lower > tol``, ``unstable`` when ``q_upper < -tol``, ``marginal``
        when ``[q_lower, q_upper]`` lies within ``[-tol, tol]`` (``Q`` is 0 to within ``tol``),
        ``undecided`` otherwise (the bracket straddles ``tol`` or ``-tol``).

    Notes
    -----
    Section 4 of ``docs/theory.md``: with ``q_lower <= q <= q_upper`` each verdict is implied
    by the bracket alone, so a wide bracket can still decide.

    Examples
    --------
    >>> from graspq_verify.certify import verdict_for
    >>> verdict_for(0.2, 0.9, 1e-6), verdict_for(-0.5, -0.1, 1e-6)
    ('stable', 'unstable')
    >>> verdict_for(-1e-9, 1e-9, 1e-6), verdict_for(-0.1, 0.3, 1e-6)
    ('marginal', 'undecided')
    """
    if q_lower > tol:
        return "stable"
    if q_upper < -tol:
        return "unstable"
    if -tol <= q_lower and q_upper <= tol:
        return "marginal"
    return "undecided"


def _radius(verdict: str, q_lower: float, q_upper: float, L: float) -> float:
    if verdict == "stable":
        return q_lower / L
    if verdict == "unstable":
        return -q_upper / L
    return 0.0
