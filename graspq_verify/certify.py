"""Certificates for one grasp: the sign of ``q`` with evidence that re-checks without a solver.

``certify(g)`` brackets ``q`` (``exact_bracket``), gathers the evidence, recomputes every number
it will state from that evidence with the functions ``check_certificate`` uses — closed forms
and Qhull only — and issues the verdict the bracket proves, whatever its width:

* ``stable``: ``q >= q_lower > tol`` (inner points on the friction circles, or the inscribed
  ``l``-edge pyramids, whose hull holds ``B(0, q_lower)``; internal forces strictly inside the
  cones with ``G F = 0``);
* ``unstable``: ``q <= q_upper < -tol`` (a witness ``u`` with ``h_S(u) < 0``, Lemma 3.7);
* ``marginal``: ``-tol <= q_lower <= q_upper <= tol`` (``Q`` is 0 to within ``tol``);
* ``undecided``: a solver failed, the bracket straddles ``tol`` or ``-tol``, or a check did not
  pass (``reason`` says which).

``width`` and ``converged`` say whether the bracket reached ``tol``.  A claim whose evidence
does not re-check is dropped before the certificate is returned, so ``certify`` never returns
a certificate that ``verify_certificate`` rejects.

The certified radius is ``|q|`` bound over the Lipschitz constant (Theorem 3.6): every grasp
``g'`` with ``d(g, g') < radius`` keeps the sign of ``q(g)``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from importlib import metadata
from typing import Any, Literal

import numpy as np

from . import socp, validate
from .bounds import contact_radius, error_bound, lipschitz_constant
from .bracket import TOLERANCE, Bracket, exact_bracket, supporting_facets
from .errors import CertificateError, HullError, InvalidArgumentError, InvalidGraspError
from .grasp import Grasp
from .hull import polytope_wrenches, quality_lower
from .jsonable import jsonable
from .subgradient import witness_threshold
from .tolerances import tol
from .wrench import circle_wrenches, contact_frames, grasp_matrix, support_function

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


@dataclass
class Certificate:
    """The verdict, the brackets, the classical values and the evidence for one grasp.

    The verdict says what is proven (``verdict_for``); ``width = q_upper - q_lower`` and
    ``converged`` (``width <= tolerance``) say separately whether the bracket reached the
    tolerance.  A ``quality_lower`` value of NaN (``null`` in JSON) is no claim: Qhull failed.

    ``evidence`` holds plain lists: ``upper_direction`` (``h_S`` of it is ``q_upper``),
    ``witness`` (``h_S < 0``, unstable grasps) and one lower-bound evidence: ``inner_contact`` /
    ``inner_angle`` (points ``w_i(n_i + mu (cos a t1_i + sin a t2_i))`` of an inner polytope
    whose facets hold ``B(0, q_lower)``), ``lower_edges`` (an edge count ``l``: the inscribed
    ``l``-edge pyramids' polytope ``S_l^- ⊂ S`` holds it, Lemma 3.1) or ``lower_forces`` (forces
    in the cones with ``sum <F_i, n_i> = 1`` and ``q_lower = -|G F|``); and ``internal_forces``
    (``G F ~ 0`` strictly inside the cones: force closure, for ``stable``).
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

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(jsonable(asdict(self)), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> Certificate:
        if not isinstance(text, (str, bytes, bytearray)):
            raise InvalidArgumentError(
                "certificate", f"expected JSON text, got {type(text).__name__}"
            )
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InvalidArgumentError("certificate", f"not valid JSON ({exc.msg})") from None
        if not isinstance(data, dict):
            raise InvalidArgumentError("certificate", "must be a JSON object")
        names = set(cls.__dataclass_fields__)
        missing = names - set(data) - {"versions", "width", "converged"}
        if missing:
            raise InvalidArgumentError("certificate", f"missing keys: {', '.join(sorted(missing))}")
        data = {k: v for k, v in data.items() if k in names}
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
        ):
            if key in data and not isinstance(data[key], kind):
                raise InvalidArgumentError(
                    key, f"must be a JSON {'string' if kind is str else 'object'}"
                )
        if data["verdict"] not in VERDICTS:
            raise InvalidArgumentError(
                "verdict", f"must be one of {VERDICTS}, got {data['verdict']!r}"
            )
        return cls(**data)


def _json_number(field: str, value: Any, none: float | None = None) -> float:
    """A number read from JSON (not a bool, a string or a list); ``null`` is ``none`` if given."""
    if value is None and none is not None:
        return none
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidArgumentError(field, f"must be a number, got {value!r}")
    return float(value)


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


def _versions() -> dict[str, str]:
    return dict(_cached_versions())


def verdict_for(q_lower: float, q_upper: float, tol: float) -> Verdict:
    """The verdict a bracket proves, whatever its width: ``stable`` when ``q_lower > tol``,
    ``unstable`` when ``q_upper < -tol``, ``marginal`` when ``[q_lower, q_upper]`` lies within
    ``[-tol, tol]`` (``Q`` is 0 to within ``tol``), ``undecided`` otherwise."""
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


# --- the checks (no solver: closed forms and Qhull only) ----------------------------------------
#
# Each kind of evidence has one function that turns it into the number it proves; ``certify``
# stores exactly that number and ``check_certificate`` recomputes it with the same function.


def _slack(value: float) -> float:
    """Round-off allowed when a stored number is recomputed: ``CHECK_ATOL`` relative to its size."""
    return CHECK_ATOL * max(1.0, abs(value)) if np.isfinite(value) else 0.0


def _array(value: Any, shape: tuple[int, ...]) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ValueError(f"evidence of shape {arr.shape}, expected {shape}")
    return arr


def unit_direction(u: np.ndarray) -> np.ndarray | None:
    """``u / |u|``, scaled by its largest entry first so that ``|u|`` neither overflows (entries
    beyond 1e154) nor loses precision in subnormals (below 1e-154); None for a zero vector."""
    big = float(np.max(np.abs(u)))
    if not (np.isfinite(big) and big > 0):
        return None
    v = u / big
    return v / np.linalg.norm(v)


def upper_from_direction(g: Grasp, u: np.ndarray) -> float:
    """``h_S(u / |u|)``: an upper bound on ``q = min_{|u|=1} h_S(u)`` (Theorem 3.6, Lemma 3.5);
    ``inf`` (no bound) for a zero direction."""
    v = unit_direction(u)
    return np.inf if v is None else float(support_function(g, v))


def lower_from_points(points: np.ndarray) -> float:
    """``min_k lambda_k`` of ``conv(points)``, every facet checked to support it: a lower bound
    on ``q`` when the points lie in ``S`` and ``min_k lambda_k > 0`` (the origin inside, so the
    ball ``B(0, min_k lambda_k)`` is too); otherwise ``-inf`` (no bound: with the origin outside
    ``P`` the facet distances say nothing about ``dist(0, P)``), also when flat or Qhull fails."""
    try:
        facets = supporting_facets(points)
    except HullError:
        return -np.inf
    if facets is None or not float(np.min(facets[0])) > 0:
        return -np.inf
    return float(np.min(facets[0]))


def inner_points(g: Grasp, contact: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """The friction-circle points ``w_i(n_i + mu (cos a t1_i + sin a t2_i))`` (exactly in ``S``)."""
    return circle_wrenches(
        contact_frames(g.offsets[None], g.normals[None])[0], g.mu, contact, angle
    )


def lower_from_forces(g: Grasp, F: np.ndarray) -> float:
    """``-(|G F| + sum_i e_i (1 + |c_i - z|)) / s`` for forces with normal parts ``f_i >= 0``,
    ``s = sum_i f_i > 0``, and tangential excess ``e_i = max(0, |F_t,i| - mu f_i)`` over the cones:
    shrinking each tangential part into its cone moves ``F_i`` by ``e_i`` and ``G F`` by at most
    ``e_i (1 + |c_i - z|)``, giving forces ``F'`` in the cones, and ``G F' / s`` is a point of
    ``S``, so ``q >= -|G F'| / s`` (docs/theory.md, section 2).  ``-inf`` when no ``f_i > 0``."""
    fn = np.sum(F * g.normals, axis=1)
    total = float(np.sum(fn))
    if not (np.all(fn >= 0) and total > 0):
        return -np.inf
    ft = np.linalg.norm(F - fn[:, None] * g.normals, axis=1)
    excess = np.maximum(ft - g.mu * fn, 0.0)
    moved = float(np.sum(excess * (1.0 + np.linalg.norm(g.offsets, axis=1))))
    return 0.0 - (float(np.linalg.norm(grasp_matrix(g) @ F.ravel())) + moved) / total  # no -0.0


def _lower_evidence(g: Grasp, evidence: dict[str, Any]) -> tuple[str, float] | None:
    """The lower-bound evidence of a certificate, by name, and the bound it proves (or None)."""
    if evidence.get("lower_edges") is not None:
        edges = evidence["lower_edges"]
        if isinstance(edges, bool) or not isinstance(edges, int) or edges not in EDGES:
            raise ValueError(f"lower_edges must be one of {EDGES}, got {edges!r}")
        name = f"lower bound: the inscribed {edges}-edge pyramids hold B(0, q_lower)"
        return name, lower_from_points(polytope_wrenches(g, edges)[0])
    if evidence.get("inner_contact") is not None:
        contact = np.asarray(evidence["inner_contact"], dtype=int)
        angle = _array(evidence.get("inner_angle"), contact.shape)
        name = "lower bound: circle points hold B(0, q_lower)"
        if contact.ndim != 1 or contact.size < 7 or np.any((contact < 0) | (contact >= g.m)):
            return name, -np.inf
        if angle is None:  # "inner_angle": null is unreadable evidence
            raise TypeError("inner_angle is null")
        return name, lower_from_points(inner_points(g, contact, angle))
    F = _array(evidence.get("lower_forces"), (g.m, 3))
    if F is not None:
        return "lower bound: forces in the cones, q >= -|G F|", lower_from_forces(g, F)
    return None


def _check_witness(g: Grasp, cert: Certificate) -> bool:
    """``h_S(u) < -threshold |u|`` (Lemma 3.7), evaluated at the unit ``u / |u|`` (both sides are
    positively homogeneous; a tiny ``u`` would otherwise underflow to a frictionless ``h_S``)."""
    u = _array(cert.evidence.get("witness"), (6,))
    v = None if u is None else unit_direction(u)
    if v is None:
        return False
    return bool(support_function(g, v) < -witness_threshold(g.as_batch())[0])


def _check_internal_forces(g: Grasp, cert: Certificate) -> bool:
    """Force closure: ``rank G = 6`` and cone margins larger than ``|G F| / sigma_min`` can undo.

    ``F* = F - G^+ (G F)`` has ``G F* = 0`` and ``|F* - F| <= |G F| / sigma_min(G)``; if every
    ``F_i`` is farther than that from its cone's boundary, ``F*`` is strictly inside the cones.
    """
    F = _array(cert.evidence.get("internal_forces"), (g.m, 3))
    big = 0.0 if F is None else float(np.max(np.abs(F)))
    if F is None or not big > 0:
        return False
    F = F / big  # the test is positively homogeneous; tiny forces would underflow when squared
    G = grasp_matrix(g)
    sigma = np.linalg.svd(G, compute_uv=False)
    if sigma.size < 6 or sigma[5] <= 1e-12 * sigma[0]:
        return False
    fn = np.sum(F * g.normals, axis=1)
    ft = np.linalg.norm(F - fn[:, None] * g.normals, axis=1)
    margin = (g.mu * fn - ft) / np.sqrt(1.0 + g.mu**2)  # distance to the cone's boundary
    return bool(np.min(margin) > np.linalg.norm(G @ F.ravel()) / sigma[5])


def _same_grasp(g: Grasp, cert: Certificate) -> bool:
    try:
        stored = Grasp.from_dict(cert.grasp)
    except (InvalidArgumentError, TypeError, KeyError):
        return False
    # normals are normalised again on loading, which may move them by an ulp
    return bool(
        stored.m == g.m
        and np.array_equal(stored.contacts, g.contacts)
        and np.allclose(stored.normals, g.normals, rtol=0.0, atol=1e-14)
        and stored.mu == g.mu
        and np.array_equal(stored.center_of_mass, g.center_of_mass)
    )


def _classical_values(g: Grasp, cert: Certificate) -> bool:
    """``Q_l^-`` (unless NaN: no claim) and ``Err(r, l)`` recomputed."""
    if set(cert.quality_lower) != set(EDGES) or set(cert.error_bound) != set(EDGES):
        return False
    r = contact_radius(g)
    if any(abs(cert.error_bound[l] - float(error_bound(r, l, g.mu))) > CHECK_ATOL for l in EDGES):
        return False
    # a witness (q < 0: the origin is outside S ⊇ S_l^-) proves Q_l^- = 0 without Qhull
    proven_zero = cert.evidence.get("witness") is not None and _check_witness(g, cert)
    for l in EDGES:
        claimed = cert.quality_lower[l]
        if np.isnan(claimed):
            continue
        value = 0.0 if proven_zero else float(quality_lower(g, l))
        if not abs(claimed - value) <= HULL_ATOL:
            return False
    return True


def check_certificate(g: Grasp, cert: Certificate) -> dict[str, bool]:
    """Every check of ``cert`` against ``g``, by name -> passed.  No solver is called.

    Every number the certificate claims is recomputed from its evidence: a finite ``q_lower``
    needs lower-bound evidence and a finite ``q_upper`` a direction; ``stable`` also needs
    internal forces and ``unstable`` a witness (Lemma 3.7).
    """
    checks: dict[str, bool] = {"same grasp": _same_grasp(g, cert)}
    if not checks["same grasp"]:
        return checks
    try:
        # the bounds the evidence proves, recomputed; the verdict is judged on these, so that
        # the round-off slack allowed on the stored numbers can never flip a sign
        upper, lower = np.inf, -np.inf
        if np.isfinite(cert.q_upper):
            u = _array(cert.evidence.get("upper_direction"), (6,))
            upper = np.inf if u is None else upper_from_direction(g, u)
            checks["upper bound: h_S(direction) <= q_upper"] = bool(
                upper <= cert.q_upper + _slack(cert.q_upper)
            )
        if np.isfinite(cert.q_lower):
            found = _lower_evidence(g, cert.evidence)
            name, lower = found if found else ("lower bound: evidence given", -np.inf)
            checks[name] = bool(lower >= cert.q_lower - _slack(cert.q_lower))
        checks["verdict follows from the bracket"] = bool(
            cert.verdict in VERDICTS
            and cert.verdict in (verdict_for(lower, max(upper, lower), cert.tolerance), "undecided")
            and cert.Q_lower == max(0.0, cert.q_lower)
            and cert.Q_upper == max(0.0, cert.q_upper)
            and cert.q_lower <= cert.q_upper
        )
        width = cert.q_upper - cert.q_lower
        checks["bracket width and convergence recomputed"] = bool(
            (cert.width == width or abs(cert.width - width) <= _slack(width))
            and cert.converged == bool(width <= cert.tolerance)
        )
        checks["contact radius recomputed"] = bool(
            abs(cert.contact_radius - contact_radius(g)) <= CHECK_ATOL
        )
        L = float(lipschitz_constant(contact_radius(g), g.mu))
        radius = _radius(cert.verdict, cert.q_lower, cert.q_upper, L)
        checks["Lipschitz radius (Theorem 3.6)"] = bool(
            abs(cert.lipschitz_constant - L) <= CHECK_ATOL * L
            and abs(cert.certified_radius - radius) <= _slack(radius)
        )
        checks["Q_l^- and Err(r, l) recomputed"] = _classical_values(g, cert)
        if cert.verdict == "unstable":
            checks["witness: h_S(u) < 0 (Lemma 3.7)"] = _check_witness(g, cert)
        if cert.verdict == "stable":
            checks["force closure: internal forces inside the cones"] = _check_internal_forces(
                g, cert
            )
    except (
        ValueError,
        TypeError,
        KeyError,
        AttributeError,
        OverflowError,
        IndexError,
        HullError,
    ) as exc:
        checks[f"evidence readable ({type(exc).__name__})"] = False
    return checks


def verify_certificate(g: Grasp, cert: Certificate, tol: float | None = None) -> bool:
    """True when every check of ``check_certificate`` passes (closed forms and Qhull, no solver).

    A verdict holds at the certificate's own ``tolerance`` (``marginal`` says ``|q| <= tolerance``),
    which whoever issued it chose; with ``tol``, a certificate issued at a larger tolerance is
    refused too, so that a ``marginal`` at ``tolerance = 1e9`` cannot pass for one at 1e-6.
    """
    if not isinstance(g, Grasp) or not isinstance(cert, Certificate):
        raise InvalidArgumentError(
            "certificate", "verify_certificate takes a Grasp and a Certificate"
        )
    if tol is not None:
        tol = float(validate.number("tol", tol, positive=True))
        if cert.tolerance > tol:
            return False
    return all(check_certificate(g, cert).values())


# --- issuing ---------------------------------------------------------------------------------


def _bounds(g: Grasp, bracket: Bracket, values: dict[int, float]) -> tuple[float, float, dict]:
    """``q_lower``, ``q_upper`` and their evidence: the numbers the checks recompute from it.

    The bracket's own numbers are recomputed from its evidence (a bound is only as good as the
    evidence that re-checks it).  When a classical ``Q_l^-`` is above the bracket's lower end,
    the inscribed pyramids' polytope (exact points of ``S``, Lemma 3.1), with every facet
    checked, may give a better lower bound: it is used when it does.
    """
    evidence: dict[str, Any] = {
        "upper_direction": bracket.direction,
        "witness": bracket.witness,
        "inner_contact": None,
        "inner_angle": None,
        "lower_edges": None,
        "lower_forces": None,
        "internal_forces": None,
    }
    upper = np.inf
    if bracket.direction is not None and np.isfinite(bracket.upper):
        upper = upper_from_direction(g, np.asarray(bracket.direction))
    lower = -np.inf
    if bracket.lower > 0 and bracket.inner_contact is not None:
        evidence["inner_contact"], evidence["inner_angle"] = (
            bracket.inner_contact,
            bracket.inner_angle,
        )
    elif bracket.forces is not None and np.isfinite(bracket.lower):
        evidence["lower_forces"] = bracket.forces
    found = _lower_evidence(g, jsonable(evidence))
    if found is not None:
        lower = found[1]
    best = max((l for l in EDGES if np.isfinite(values[l])), key=values.__getitem__, default=None)
    if not bracket.converged and best is not None and values[best] > max(lower, 0.0):
        value = lower_from_points(polytope_wrenches(g, best)[0])
        if value > lower:
            lower = value
            evidence.update(inner_contact=None, inner_angle=None, lower_forces=None)
            evidence["lower_edges"] = best
    if not np.isfinite(lower):
        evidence.update(inner_contact=None, inner_angle=None, lower_forces=None, lower_edges=None)
    if not np.isfinite(upper):
        evidence["upper_direction"] = None
    # every upper bound h_S(u) is at least any lower bound (a ball or a point of S); equal
    # bounds computed in two ways may cross by round-off (a pinch: q = 0, h_S(u) = -1e-203)
    return lower, max(upper, lower), evidence


def _weakened(cert: Certificate, failed: list[str]) -> None:
    """Drop every claim whose check failed, so that what remains re-checks (``undecided``)."""
    cert.verdict = "undecided"
    if any(name.startswith("lower bound") for name in failed):
        cert.q_lower = -np.inf
        for key in ("inner_contact", "inner_angle", "lower_edges", "lower_forces"):
            cert.evidence[key] = None
    if any(name.startswith("upper bound") for name in failed):
        cert.q_upper, cert.evidence["upper_direction"] = np.inf, None
    if any(name.startswith("Q_l^-") for name in failed):
        cert.quality_lower = {l: float("nan") for l in EDGES}
    cert.Q_lower, cert.Q_upper = max(0.0, cert.q_lower), max(0.0, cert.q_upper)
    cert.width = cert.q_upper - cert.q_lower
    cert.converged = bool(cert.width <= cert.tolerance)
    cert.certified_radius = 0.0
    cert.reason = "; ".join(
        x for x in [cert.reason, "evidence did not re-check: " + ", ".join(failed)] if x
    )


def _reasons(
    g: Grasp, verdict: str, lower: float, upper: float, bracket: Bracket, tol: float
) -> list[str]:
    reasons: list[str] = []
    if g.m <= 2:
        axis = "any axis through the contact" if g.m == 1 else "the line through the contacts"
        reasons.append(
            f"{g.m} contact{'s' if g.m > 1 else ''}: no torque about {axis} can be resisted, "
            "so S has no interior and Q = 0"
        )
    if verdict == "stable":
        reasons.append(
            f"q >= {lower:.9g} > {tol:g} is proven: exact points of S hold the ball B(0, "
            f"{lower:.9g}), and internal forces inside the cones balance (force closure)"
        )
    elif verdict == "unstable" and g.m > 2:
        reasons.append(
            "a direction u with h_S(u) < 0 separates the origin from S (Lemma 3.7), so Q = 0"
        )
    elif verdict == "marginal" and g.m > 2:
        pinch = (
            " (two contacts pinch along their joining line)"
            if bracket.method.startswith("pinch")
            else ""
        )
        reasons.append(
            f"|q| <= {tol:g}: the origin lies on the boundary of S to within the tolerance, "
            f"so Q = 0 to within it{pinch}"
        )
    if upper - lower > tol:
        why = f" ({bracket.reason})" if bracket.reason else ""
        reasons.append(f"the bracket's width {upper - lower:.3g} did not reach {tol:g}{why}")
    return reasons


def certify(g: Grasp, tol: float = TOLERANCE) -> Certificate:
    """Bracket ``q`` to ``tol``, gather the evidence, re-check it, and issue a verdict.

    The verdict says what is proven, whether or not the bracket closed to ``tol`` (module doc,
    ``verdict_for``).  The certificate returned always re-checks (``verify_certificate``): a
    claim whose evidence does not is dropped and the verdict is then ``undecided``.
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    bracket = exact_bracket(g, tol)
    r = contact_radius(g)
    L = float(lipschitz_constant(r, g.mu))
    extra: list[str] = []
    # a witness (h_S(u) < 0) proves Q_l^- = 0 for every l: no Qhull call needed
    try:
        values = {
            l: 0.0 if bracket.witness is not None else float(quality_lower(g, l)) for l in EDGES
        }
    except HullError as exc:
        values = {l: float("nan") for l in EDGES}
        extra.append(f"Qhull failed on Q_l^- ({str(exc).splitlines()[0][:120]})")
    lower, upper, evidence = _bounds(g, bracket, values)
    verdict = verdict_for(lower, upper, tol)
    if verdict == "stable":
        margin = socp.force_closure_margin(g)
        if margin.extra["sign"] == "positive":
            evidence["internal_forces"] = margin.forces
        else:
            verdict = "undecided"
            extra.append(
                f"q >= {lower:.9g} is proven, but the force-closure SOCP gave "
                f"{margin.extra['sign']} ({margin.status}), so force closure is not confirmed"
            )
    if verdict == "unstable" and evidence["witness"] is None:
        # the upper direction itself separates the origin from S when h_S(u) is below the
        # rejection threshold (Lemma 3.7), e.g. a flat S that misses the origin
        threshold = float(witness_threshold(g.as_batch())[0])
        if upper < -threshold:
            evidence["witness"] = evidence["upper_direction"]
        else:
            verdict = "undecided"
            extra.append(f"q <= {upper:.9g} is proven, but no rejection witness was found")
    cert = Certificate(
        verdict=verdict,
        q_lower=lower,
        q_upper=upper,
        Q_lower=max(0.0, lower),
        Q_upper=max(0.0, upper),
        tolerance=float(tol),
        width=upper - lower,
        converged=bool(upper - lower <= tol),
        quality_lower=values,
        error_bound={l: float(error_bound(r, l, g.mu)) for l in EDGES},
        lipschitz_constant=L,
        contact_radius=float(r),
        certified_radius=_radius(verdict, lower, upper, L),
        reason="; ".join(x for x in _reasons(g, verdict, lower, upper, bracket, tol) + extra if x),
        method=bracket.method + ("+edges" if evidence["lower_edges"] else ""),
        evidence=jsonable(evidence),
        grasp=g.to_dict(),
        versions=_versions(),
    )
    checks = check_certificate(g, cert)
    if not all(checks.values()):
        _weakened(cert, [name for name, ok in checks.items() if not ok])
        checks = check_certificate(g, cert)
        if not all(checks.values()):
            failed = ", ".join(name for name, ok in checks.items() if not ok)
            raise CertificateError(f"no certificate of this grasp re-checks ({failed})")
    return cert
