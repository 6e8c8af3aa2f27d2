"""Certificates for one grasp: a verdict on the sign of ``q`` with evidence that re-checks without a solver.

``certify(g)`` brackets ``q`` (``exact_bracket``), gathers the evidence, re-checks it with
``check_certificate`` — closed forms and Qhull only — and only then issues a verdict:

* ``stable``: ``q >= q_lower > tol`` (inner points on the friction circles whose hull holds
  ``B(0, q_lower)``; internal forces strictly inside the cones with ``G F = 0``);
* ``unstable``: ``q <= q_upper < -tol`` (a witness ``u`` with ``h_S(u) < 0``, Lemma 3.7);
* ``marginal``: ``-tol <= q_lower <= q_upper <= tol`` (``Q`` is 0 to within ``tol``);
* ``undecided``: a solver failed, the bracket is wider than ``tol``, or a check did not pass
  (``reason`` says which).

The certified radius is ``|q|`` bound over the Lipschitz constant (Theorem 3.6): every grasp
``g'`` with ``d(g, g') < radius`` keeps the sign of ``q(g)``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from importlib import metadata
from typing import Any

import numpy as np

from . import socp, validate
from .bounds import contact_radius, error_bound, lipschitz_constant
from .bracket import TOLERANCE, exact_bracket, supporting_facets
from .errors import HullError, InvalidGraspError
from .grasp import Grasp
from .hull import quality_lower
from .jsonable import jsonable
from .subgradient import witness_threshold
from .wrench import circle_wrenches, contact_frames, grasp_matrix, support_function

VERDICTS = ("stable", "unstable", "marginal", "undecided")
EDGES = (4, 8, 20)
#: Slack allowed when a check re-evaluates a stored number (round-off of the closed forms).
CHECK_ATOL = 1e-12
#: Stored ``Q_l^-`` values must match Qhull's recomputation to this.
HULL_ATOL = 1e-9


@dataclass
class Certificate:
    """The verdict, the brackets, the classical values and the evidence for one grasp.

    ``evidence`` holds plain lists: ``upper_direction`` (``h_S`` of it is ``q_upper``),
    ``witness`` (``h_S < 0``, unstable grasps), ``inner_contact`` / ``inner_angle`` (points
    ``w_i(n_i + mu (cos a t1_i + sin a t2_i))`` of the inner polytope, when ``q_lower > 0``),
    ``lower_forces`` (forces in the cones with ``sum <F_i, n_i> = 1`` and ``q_lower = -|G F|``,
    when ``q_lower <= 0``) and ``internal_forces`` (``G F ~ 0`` strictly inside the cones).
    """

    verdict: str
    q_lower: float
    q_upper: float
    Q_lower: float
    Q_upper: float
    tolerance: float
    quality_lower: dict
    error_bound: dict
    lipschitz_constant: float
    contact_radius: float
    certified_radius: float
    reason: str
    method: str
    evidence: dict
    grasp: dict
    versions: dict = field(default_factory=dict)

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(jsonable(asdict(self)), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> Certificate:
        if not isinstance(text, (str, bytes, bytearray)):
            raise InvalidGraspError("certificate", f"expected JSON text, got {type(text).__name__}")
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InvalidGraspError("certificate", f"not valid JSON ({exc.msg})") from None
        if not isinstance(data, dict):
            raise InvalidGraspError("certificate", "must be a JSON object")
        names = set(cls.__dataclass_fields__)
        missing = names - set(data) - {"versions"}
        if missing:
            raise InvalidGraspError("certificate", f"missing keys: {', '.join(sorted(missing))}")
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
                raise InvalidGraspError(key, "must map edge counts to numbers")
            data[key] = {int(k): _json_number(key, v) for k, v in data[key].items()}
        for key, kind in (
            ("verdict", str),
            ("reason", str),
            ("method", str),
            ("evidence", dict),
            ("grasp", dict),
            ("versions", dict),
        ):
            if key in data and not isinstance(data[key], kind):
                raise InvalidGraspError(
                    key, f"must be a JSON {'string' if kind is str else 'object'}"
                )
        if data["verdict"] not in VERDICTS:
            raise InvalidGraspError(
                "verdict", f"must be one of {VERDICTS}, got {data['verdict']!r}"
            )
        return cls(**data)


def _json_number(field: str, value: Any) -> float:
    """A number read from JSON (not a bool, a string or a list)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidGraspError(field, f"must be a number, got {value!r}")
    return float(value)


@lru_cache(maxsize=1)
def _cached_versions() -> tuple:
    """Package versions, read once per process (importlib.metadata takes ~25 ms per call)."""
    out = []
    for name in ("graspq-verify", "numpy", "scipy", "clarabel", "cvxpy"):
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "unknown"))
    return tuple(out)


def _versions() -> dict:
    return dict(_cached_versions())


def verdict_for(q_lower: float, q_upper: float, tol: float) -> str:
    """The verdict a bracket supports: stable / unstable beyond ``tol``, marginal within it."""
    if not (np.isfinite(q_lower) and np.isfinite(q_upper)) or q_upper - q_lower > tol:
        return "undecided"
    if q_lower > tol:
        return "stable"
    if q_upper < -tol:
        return "unstable"
    return "marginal" if -tol <= q_lower and q_upper <= tol else "undecided"


def _radius(verdict: str, q_lower: float, q_upper: float, L: float) -> float:
    if verdict == "stable":
        return q_lower / L
    if verdict == "unstable":
        return -q_upper / L
    return 0.0


# --- the checks (no solver: closed forms and Qhull only) ----------------------------------------


def _array(value: Any, shape: tuple) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ValueError(f"evidence of shape {arr.shape}, expected {shape}")
    return arr


def _check_upper(g: Grasp, cert: Certificate) -> bool:
    u = _array(cert.evidence.get("upper_direction"), (6,))
    if u is None or not np.isfinite(cert.q_upper):
        return False
    return bool(support_function(g, u / np.linalg.norm(u)) <= cert.q_upper + CHECK_ATOL)


def _check_witness(g: Grasp, cert: Certificate) -> bool:
    u = _array(cert.evidence.get("witness"), (6,))
    if u is None:
        return False
    return bool(support_function(g, u) < -witness_threshold(g.as_batch())[0] * np.linalg.norm(u))


def _check_inner_points(g: Grasp, cert: Certificate) -> bool:
    contact = np.asarray(cert.evidence.get("inner_contact", []), dtype=int)
    angle = _array(cert.evidence.get("inner_angle", []), contact.shape)
    if contact.ndim != 1 or contact.size < 7 or np.any((contact < 0) | (contact >= g.m)):
        return False
    points = circle_wrenches(
        contact_frames(g.offsets[None], g.normals[None])[0], g.mu, contact, angle
    )
    try:
        facets = supporting_facets(points)
    except HullError:
        return False
    return facets is not None and float(np.min(facets[0])) >= cert.q_lower - CHECK_ATOL


def _check_lower_forces(g: Grasp, cert: Certificate) -> bool:
    F = _array(cert.evidence.get("lower_forces"), (g.m, 3))
    if F is None:
        return False
    fn = np.sum(F * g.normals, axis=1)
    ft = np.linalg.norm(F - fn[:, None] * g.normals, axis=1)
    in_cones = np.all(ft <= g.mu * fn + CHECK_ATOL) and abs(np.sum(fn) - 1.0) <= CHECK_ATOL
    return bool(
        in_cones and -np.linalg.norm(grasp_matrix(g) @ F.ravel()) >= cert.q_lower - CHECK_ATOL
    )


def _check_internal_forces(g: Grasp, cert: Certificate) -> bool:
    """Force closure: ``rank G = 6`` and forces whose cone margin exceeds what ``|G F| / sigma_min`` can undo.

    ``F* = F - G^+ (G F)`` has ``G F* = 0`` and ``|F* - F| <= |G F| / sigma_min(G)``; if every
    ``F_i`` is farther than that from its cone's boundary, ``F*`` is strictly inside the cones.
    """
    F = _array(cert.evidence.get("internal_forces"), (g.m, 3))
    if F is None:
        return False
    G = grasp_matrix(g)
    sigma = np.linalg.svd(G, compute_uv=False)
    if sigma.size < 6 or sigma[5] <= 1e-12 * sigma[0]:
        return False
    fn = np.sum(F * g.normals, axis=1)
    ft = np.linalg.norm(F - fn[:, None] * g.normals, axis=1)
    margin = (g.mu * fn - ft) / np.sqrt(1.0 + g.mu**2)  # distance to the cone's boundary
    return bool(np.min(margin) > np.linalg.norm(G @ F.ravel()) / sigma[5])


def check_certificate(g: Grasp, cert: Certificate) -> dict:
    """Every check of ``cert`` against ``g``, by name -> passed.  No solver is called."""
    checks: dict = {}
    try:
        stored = Grasp.from_dict(cert.grasp)
        # normals are normalised again on loading, which may move them by an ulp
        checks["same grasp"] = bool(
            stored.m == g.m
            and np.array_equal(stored.contacts, g.contacts)
            and np.allclose(stored.normals, g.normals, rtol=0.0, atol=1e-14)
            and stored.mu == g.mu
            and np.array_equal(stored.center_of_mass, g.center_of_mass)
        )
    except (InvalidGraspError, TypeError, KeyError):
        checks["same grasp"] = False
    if not checks["same grasp"]:
        return checks
    try:
        checks["verdict follows from the bracket"] = (
            cert.verdict in VERDICTS
            and (
                cert.verdict == verdict_for(cert.q_lower, cert.q_upper, cert.tolerance)
                or cert.verdict == "undecided"
            )
            and cert.Q_lower == max(0.0, cert.q_lower)
            and cert.Q_upper == max(0.0, cert.q_upper)
        )
        checks["contact radius recomputed"] = bool(
            abs(cert.contact_radius - contact_radius(g)) <= CHECK_ATOL
        )
        L = float(lipschitz_constant(contact_radius(g), g.mu))
        checks["Lipschitz radius (Theorem 3.6)"] = bool(
            abs(cert.lipschitz_constant - L) <= CHECK_ATOL * L
            and abs(cert.certified_radius - _radius(cert.verdict, cert.q_lower, cert.q_upper, L))
            <= CHECK_ATOL
        )
        if cert.evidence.get("witness") is not None and _check_witness(g, cert):
            values = [0.0] * len(EDGES)  # q < 0: the origin is outside S ⊇ S_l^-, Q_l^- = 0
        else:
            values = [quality_lower(g, l) for l in EDGES]
        checks["Q_l^- and Err(r, l) recomputed"] = bool(
            set(cert.quality_lower) == set(EDGES)
            and all(
                abs(cert.quality_lower[l] - float(v)) <= HULL_ATOL for l, v in zip(EDGES, values)
            )
            and all(
                abs(cert.error_bound[l] - float(error_bound(contact_radius(g), l, g.mu)))
                <= CHECK_ATOL
                for l in EDGES
            )
        )
        if cert.verdict != "undecided" or np.isfinite(cert.q_upper):
            checks["upper bound: h_S(direction) <= q_upper"] = _check_upper(g, cert)
        if cert.verdict == "unstable":
            checks["witness: h_S(u) < 0 (Lemma 3.7)"] = _check_witness(g, cert)
        if cert.verdict != "undecided" or np.isfinite(cert.q_lower):
            if cert.q_lower > 0:
                checks["lower bound: circle points hold B(0, q_lower)"] = _check_inner_points(
                    g, cert
                )
            else:
                checks["lower bound: forces in the cones, q >= -|G F|"] = _check_lower_forces(
                    g, cert
                )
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


def verify_certificate(g: Grasp, cert: Certificate) -> bool:
    """True when every check of ``check_certificate`` passes (closed forms and Qhull only, no solver)."""
    if not isinstance(g, Grasp) or not isinstance(cert, Certificate):
        raise InvalidGraspError("certificate", "verify_certificate takes a Grasp and a Certificate")
    return all(check_certificate(g, cert).values())


# --- issuing ---------------------------------------------------------------------------------


def certify(g: Grasp, tol: float = TOLERANCE) -> Certificate:
    """Bracket ``q`` to ``tol``, gather the evidence, re-check it, and issue a verdict (see module doc)."""
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    bracket = exact_bracket(g, tol)
    r = contact_radius(g)
    L = float(lipschitz_constant(r, g.mu))
    evidence: dict = {
        "upper_direction": bracket.direction,
        "witness": bracket.witness,
        "inner_contact": bracket.inner_contact if bracket.lower > 0 else None,
        "inner_angle": bracket.inner_angle if bracket.lower > 0 else None,
        "lower_forces": bracket.forces if bracket.lower <= 0 else None,
        "internal_forces": None,
    }
    verdict = verdict_for(bracket.lower, bracket.upper, tol)
    reasons = [] if bracket.converged else [bracket.reason]
    if verdict == "stable":
        margin = socp.force_closure_margin(g)
        if margin.extra["sign"] == "positive":
            evidence["internal_forces"] = margin.forces
        else:
            verdict = "undecided"
            reasons.append(f"force-closure SOCP gave {margin.extra['sign']} ({margin.status})")
    if g.m <= 2:
        reasons.insert(
            0,
            f"{g.m} contact{'s' if g.m > 1 else ''}: no torque about "
            f"{'any axis through the contact' if g.m == 1 else 'the line through the contacts'} "
            "can be resisted, so S has no interior and Q = 0",
        )
    elif verdict == "unstable":
        reasons.append(
            "a direction u with h_S(u) < 0 separates the origin from S (Lemma 3.7), so Q = 0"
        )
    elif verdict == "marginal":
        reasons.append(
            f"|q| <= {tol:g}: the origin lies on the boundary of S to within the tolerance, so Q = 0 "
            "to within it"
            + (
                " (two contacts pinch along their joining line)"
                if bracket.method.startswith("pinch")
                else ""
            )
        )
    if verdict == "undecided" and bracket.lower > tol:
        reasons.append(
            f"q > 0 is proven (q >= {bracket.lower:.9g}) but the bracket is wider than {tol:g}"
        )
    elif verdict == "undecided" and bracket.upper < -tol:
        reasons.append(
            f"q < 0 is proven (q <= {bracket.upper:.9g}) but the bracket is wider than {tol:g}"
        )
    # a witness (h_S(u) < 0) proves Q_l^- = 0 for every l: no Qhull call needed
    try:
        values = {
            l: 0.0 if bracket.witness is not None else float(quality_lower(g, l)) for l in EDGES
        }
    except HullError as exc:
        values = {l: float("nan") for l in EDGES}
        verdict = "undecided"
        reasons.append(f"Qhull failed on Q_l^- ({str(exc).splitlines()[0][:120]})")
    cert = Certificate(
        verdict=verdict,
        q_lower=float(bracket.lower),
        q_upper=float(bracket.upper),
        Q_lower=max(0.0, float(bracket.lower)),
        Q_upper=max(0.0, float(bracket.upper)),
        tolerance=float(tol),
        quality_lower=values,
        error_bound={l: float(error_bound(r, l, g.mu)) for l in EDGES},
        lipschitz_constant=L,
        contact_radius=float(r),
        certified_radius=_radius(verdict, bracket.lower, bracket.upper, L),
        reason="; ".join(x for x in reasons if x),
        method=bracket.method,
        evidence=jsonable(evidence),
        grasp=g.to_dict(),
        versions=_versions(),
    )
    checks = check_certificate(g, cert)
    if not all(checks.values()) and verdict != "undecided":
        failed = [name for name, ok in checks.items() if not ok]
        cert.verdict, cert.certified_radius = "undecided", 0.0
        cert.reason = "; ".join(
            x for x in [cert.reason, "evidence did not re-check: " + ", ".join(failed)] if x
        )
    return cert
