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

Every contact model is certified the same way (``model.py``): the certificate records the
``metric`` and ``torque_scale`` (``Certificate.model``; the grasp records ``mu`` per contact and
``torsion``), and the checks recompute everything under them.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from importlib import metadata
from typing import Any, Literal

import numpy as np

from . import files, socp, validate
from .bounds import contact_radius
from .bracket import TOLERANCE, Bracket, exact_bracket, supporting_facets
from .errors import CertificateError, HullError, InvalidArgumentError, InvalidGraspError
from .grasp import Grasp
from .hull import hull_quality, polytope_wrenches
from .jsonable import jsonable
from .model import (
    DEFAULT,
    Metric,
    Model,
    check_metric,
    cone_excess,
    cone_margins,
    error_bounds,
    evidence_matches,
    evidence_points,
    flat_by_count,
    force_vector,
    frames_of,
    lipschitz_constants,
    model_of,
    moment_vector,
    stated_edges,
    store_moments,
    wrench_matrix,
    wrench_scale,
)
from .subgradient import witness_threshold
from .tolerances import tol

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
        if not isinstance(text, (str, bytes, bytearray)):
            raise InvalidArgumentError(
                "certificate", f"expected JSON text, got {type(text).__name__}"
            )
        data = files.parse_json(text, "certificate", "the certificate")
        if not isinstance(data, dict):
            raise InvalidArgumentError("certificate", "must be a JSON object")
        names = set(cls.__dataclass_fields__)
        files.check_keys(data, names, "the certificate", field="certificate")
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


def _versions() -> dict[str, str]:
    return dict(_cached_versions())


def verdict_counts(verdicts: Any) -> dict[str, int]:
    """How many of ``verdicts`` (an array of verdict names) are each of ``VERDICTS``."""
    arr = np.asarray(verdicts, dtype=object)
    return {k: int(np.sum(arr == k)) for k in VERDICTS}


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


def float_bound(g: Grasp, model: Model = DEFAULT) -> float:
    """``B = tol.float_units m eps W``: a bound on the floating-point error of the closed forms
    for this grasp (``W = model.wrench_scale``).  The bounds a certificate states carry ``2 B`` of
    margin (a support value plus ``2 B``, a facet distance or a point's norm minus ``2 B``), and a
    check accepts a stated bound that is at most ``B`` tighter than its recomputation: sound as
    long as each evaluation errs by less than ``B`` (docs/theory.md, section 6)."""
    scale = float(wrench_scale(g.as_batch(), model)[0])
    return tol.float_units * g.m * float(np.finfo(float).eps) * scale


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


def upper_from_direction(g: Grasp, u: np.ndarray, model: Model = DEFAULT) -> float:
    """``h(u / |u|) + 2 B``: an upper bound on ``q = min_{|u|=1} h(u)`` (Theorem 3.6, Lemma 3.5),
    ``h`` the model's signed support value and ``B`` its round-off (``float_bound``); ``inf`` (no
    bound) for a zero direction."""
    v = unit_direction(u)
    if v is None:
        return np.inf
    h = float(frames_of(g.as_batch(), model).support(v[None])[0][0])
    return h + 2.0 * float_bound(g, model)


def lower_from_points(points: np.ndarray, margin: float = 0.0) -> float:
    """``min_k lambda_k - margin`` of ``conv(points)``, every facet checked to support it: a lower
    bound on ``q`` when the points lie in ``S`` to within ``margin / 2`` (their round-off: the
    exact points' hull holds every ball the computed one holds, shrunk by that) and
    ``min_k lambda_k > margin`` (the origin inside); otherwise ``-inf`` (no bound: with the origin
    outside ``P`` the facet distances say nothing about ``dist(0, P)``), also when flat or Qhull
    fails.  Certificates pass ``margin = 2 B`` (``float_bound``)."""
    try:
        facets = supporting_facets(points)
    except HullError:
        return -np.inf
    if facets is None or not float(np.min(facets[0])) > margin:
        return -np.inf
    return float(np.min(facets[0])) - margin


def inner_points(
    g: Grasp,
    contact: np.ndarray,
    angle: np.ndarray,
    elevation: np.ndarray | None = None,
    group: np.ndarray | None = None,
    model: Model = DEFAULT,
) -> np.ndarray:
    """Exact points of ``S`` (``model.evidence_points``): hard contacts' circle points
    ``w_i(n_i + mu (cos a t1_i + sin a t2_i))``, soft fingers' ellipsoid points, Linf sums."""
    frames = frames_of(g.as_batch(), model)
    return evidence_points(frames, contact, angle, elevation, group)


def lower_from_forces(
    g: Grasp, F: np.ndarray, model: Model = DEFAULT, moments: np.ndarray | None = None
) -> float:
    """``-(|G F| + sum_i e_i) / s`` for forces with normal parts ``f_i >= 0``,
    ``s = sum_i f_i > 0``, and ``e_i`` what moving ``F_i`` (and a soft finger's moment ``tau_i``)
    into its cone moves the wrench: ``G F' / s`` is then a point of the L1 set, so
    ``q >= -|G F'| / s`` (docs/theory.md, section 2; the signed Linf value is the L1 one when
    ``<= 0``).  Hard contacts:
    ``e_i = max(0, |F_t,i| - mu_i f_i)(1 + lambda r_i)``; soft: with ``E_i = |(F_t,i / mu_i,
    tau_i / gamma_i)| > f_i`` the pair is scaled by ``f_i / E_i``, so
    ``e_i = (1 - f_i / E_i)(|F_t,i| (1 + lambda r_i) + lambda |tau_i|)``.  A moment at a hard
    contact is charged in full (``lambda |tau_i|``), and round-off ``2 B sum_i |(F_i, tau_i)|``
    (``float_bound``) too.  ``-inf`` when no ``f_i > 0``."""
    fn = np.sum(F * g.normals, axis=1)
    total = float(np.sum(fn))
    if not (np.all(fn >= 0) and total > 0):
        return -np.inf
    tau = moment_vector(g, moments)
    moved = float(np.sum(cone_excess(g, F, fn, tau, model.torque_scale)))
    G, cols = wrench_matrix(g.as_batch(), model)
    x = force_vector(F, tau, cols)
    # round-off: |G x| and the excess err by at most B per unit of sum_i |(F_i, tau_i)|; twice that
    size = float(np.sum(np.linalg.norm(F, axis=1)) + np.sum(np.abs(tau)))
    charge = 2.0 * float_bound(g, model) * size
    return 0.0 - (float(np.linalg.norm(G[0] @ x)) + moved + charge) / total  # no -0.0


def _optional(evidence: dict[str, Any], key: str, shape: tuple[int, ...]) -> np.ndarray | None:
    """An optional evidence array: absent or null is None, anything else must have ``shape``."""
    return _array(evidence.get(key), shape)


def _indices(value: Any) -> np.ndarray:
    """A list of integers from JSON (not floats, bools or strings that would be cast)."""
    if not isinstance(value, (list, tuple, np.ndarray)):
        raise TypeError("indices must be a list of integers")
    arr = np.asarray(value)
    if arr.dtype.kind not in "iu" and not (
        arr.dtype.kind == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr))
    ):
        raise ValueError("indices must be integers")
    return arr.astype(np.int64)


def _lower_evidence(
    g: Grasp, evidence: dict[str, Any], model: Model = DEFAULT
) -> tuple[str, float] | None:
    """The lower-bound evidence of a certificate, by name, and the bound it proves (or None)."""
    if evidence.get("lower_edges") is not None:
        edges = evidence["lower_edges"]
        if isinstance(edges, bool) or not isinstance(edges, int) or edges not in EDGES:
            raise ValueError(f"lower_edges must be one of {EDGES}, got {edges!r}")
        name = f"lower bound: the inscribed {edges}-edge pyramids hold B(0, q_lower)"
        if edges not in classical_edges(g, model):
            raise ValueError(f"lower_edges {edges} is not stated for this grasp and model")
        margin = 2.0 * float_bound(g, model)
        return name, lower_from_points(classical_points(g, edges, model), margin)
    if evidence.get("inner_contact") is not None:
        contact = _indices(evidence["inner_contact"])
        angle = _array(evidence.get("inner_angle"), contact.shape)
        name = "lower bound: exact points of S hold B(0, q_lower)"
        if contact.ndim != 1 or contact.size < 7 or np.any((contact < 0) | (contact >= g.m)):
            return name, -np.inf
        if angle is None:  # "inner_angle": null is unreadable evidence
            raise TypeError("inner_angle is null")
        elevation = _optional(evidence, "inner_elevation", contact.shape)
        group = evidence.get("inner_group")
        groups = None if group is None else _indices(group)
        if not evidence_matches(frames_of(g.as_batch(), model), elevation, groups):
            raise ValueError("inner_elevation goes with soft fingers, inner_group with Linf")
        points = inner_points(g, contact, angle, elevation, groups, model)
        if len(points) < 7:
            return name, -np.inf
        return name, lower_from_points(points, 2.0 * float_bound(g, model))
    F = _array(evidence.get("lower_forces"), (g.m, 3))
    if F is not None:
        moments = _optional(evidence, "lower_moments", (g.m,))
        name = "lower bound: forces in the cones, q >= -|G F|"
        return name, lower_from_forces(g, F, model, moments)
    return None


def classical_points(g: Grasp, edges: int, model: Model = DEFAULT) -> np.ndarray:
    """The inscribed discretisation's points: the ``m l`` edge wrenches (L1) or their Linf
    Minkowski sums (``model.minkowski_points``)."""
    points = polytope_wrenches(g, edges, metric=model.metric, torque_scale=model.torque_scale)[0]
    return model.rule.polytope(points.reshape(g.m, -1, 6))


def _check_witness(g: Grasp, cert: Certificate, model: Model = DEFAULT) -> bool:
    """``max_i h_i(u) < -threshold |u|`` (Lemma 3.7), evaluated at the unit ``u / |u|`` (both sides
    are positively homogeneous; a tiny ``u`` would otherwise underflow to a frictionless ``h``).
    Every ``h_i < 0`` proves ``q_1 < 0``, hence ``Q = 0`` under either metric."""
    u = _array(cert.evidence.get("witness"), (6,))
    v = None if u is None else unit_direction(u)
    if v is None:
        return False
    batch = g.as_batch()
    h = frames_of(batch, model).contact_support(v[None]).max()
    threshold = witness_threshold(batch, metric="L1", torque_scale=model.torque_scale)[0]
    return bool(h < -threshold)


def _check_internal_forces(g: Grasp, cert: Certificate, model: Model = DEFAULT) -> bool:
    """Force closure: the model's grasp matrix has rank 6 and cone margins larger than
    ``|G x| / sigma_min`` can undo.

    ``x* = x - G^+ (G x)`` has ``G x* = 0`` and ``|x* - x| <= |G x| / sigma_min(G)``; if every
    contact's ``x_i`` (force, and a soft finger's moment) is farther than that from its cone's
    boundary, ``x*`` is strictly inside the cones.  Hard: the distance to the circular cone,
    ``(mu f_n - |F_t|) / sqrt(1 + mu^2)``.  Soft: in the coordinates ``(f_n, F_t / mu, tau /
    gamma)`` the cone is the standard one, whose boundary is ``(f_n - E) / sqrt(2)`` away
    (``E = |(F_t / mu, tau / gamma)|``), and those coordinates stretch distances by at most
    ``max(1, 1 / mu, 1 / gamma)``.
    """
    F = _array(cert.evidence.get("internal_forces"), (g.m, 3))
    tau = _optional(cert.evidence, "internal_moments", (g.m,))
    return internal_forces_hold(g, F, tau, model)


def internal_forces_hold(
    g: Grasp, F: np.ndarray | None, tau: np.ndarray | None = None, model: Model = DEFAULT
) -> bool:
    """Force closure of ``g`` proven by internal forces ``F`` ``(m, 3)`` (and a soft finger's
    moments ``tau`` ``(m,)``): the check of ``_check_internal_forces``, without a solver."""
    big = 0.0 if F is None else float(np.max(np.abs(F)))
    if tau is not None:
        big = max(big, float(np.max(np.abs(tau))))
    if F is None or not big > 0:
        return False
    F = F / big  # the test is positively homogeneous; tiny forces would underflow when squared
    tau = moment_vector(g, None if tau is None else tau / big)
    G, cols = wrench_matrix(g.as_batch(), model)
    G = G[0]
    sigma = np.linalg.svd(G, compute_uv=False)
    if sigma.size < 6:  # fewer than 6 columns (one contact): rank G < 6, no force closure
        return False
    # round-off: G and the SVD err by a few ulps of |G|_F, |G x| by B per unit of sum |x_i|,
    # each margin by a few ulps of (1 + mu_i)|x_i|; twice each is charged
    eps = float(np.finfo(float).eps)
    bound = float_bound(g, model)
    sigma_low = sigma[5] - 2.0 * tol.float_units * g.m * eps * float(np.linalg.norm(G))
    if sigma[5] <= 1e-12 * sigma[0] or not sigma_low > 0:
        return False
    margin = cone_margins(g, F, tau)
    if margin is None:  # a moment at a hard contact: not in its cone
        return False
    mu = g.contact_mu
    x = force_vector(F, tau, cols)
    size = np.linalg.norm(F, axis=1) + np.abs(tau)
    margin = margin - 2.0 * tol.float_units * eps * (1.0 + mu) * size
    residual = float(np.linalg.norm(G @ x)) + 2.0 * bound * float(np.sum(size))
    return bool(np.min(margin) > residual / sigma_low)


def _same_grasp(g: Grasp, cert: Certificate) -> bool:
    return same_grasp(g, cert.grasp)


def same_grasp(g: Grasp, stored_grasp: Any) -> bool:
    """Whether a stored grasp (``Grasp.to_dict``) is ``g``: the same contacts, friction,
    torsion and centre of mass, normals to 1e-14 (normalised again on loading)."""
    try:
        stored = Grasp.from_dict(stored_grasp)
    except (InvalidArgumentError, TypeError, KeyError, ValueError):
        return False
    # normals are normalised again on loading, which may move them by an ulp
    return bool(
        stored.m == g.m
        and np.array_equal(stored.contacts, g.contacts)
        and np.allclose(stored.normals, g.normals, rtol=0.0, atol=1e-14)
        and np.array_equal(stored.contact_mu, g.contact_mu)
        and np.array_equal(stored.contact_torsion, g.contact_torsion)
        and np.array_equal(stored.center_of_mass, g.center_of_mass)
    )


def classical_edges(g: Grasp, model: Model = DEFAULT) -> tuple[int, ...]:
    """The edge counts of ``EDGES`` whose ``Q_l^-`` a certificate states: all of them for hard
    contacts under L1 (``m l`` points), else those whose Qhull input has at most
    ``CLASSICAL_POINTS`` points (``model.polytope_size``)."""
    return stated_edges(g.as_batch(), model, EDGES, CLASSICAL_POINTS)


def _classical_values(g: Grasp, cert: Certificate, model: Model = DEFAULT) -> bool:
    """``Q_l^-`` (unless NaN: no claim) and ``Err(r, l)`` recomputed."""
    if set(cert.quality_lower) != set(EDGES) or set(cert.error_bound) != set(EDGES):
        return False
    batch = g.as_batch()
    if any(
        abs(cert.error_bound[l] - float(error_bounds(batch, model, l)[0])) > CHECK_ATOL
        for l in EDGES
    ):
        return False
    # a witness (q < 0: the origin is outside S ⊇ S_l^-) proves Q_l^- = 0 without Qhull
    proven_zero = cert.evidence.get("witness") is not None and _check_witness(g, cert, model)
    stated = classical_edges(g, model)
    for l in EDGES:
        claimed = cert.quality_lower[l]
        if np.isnan(claimed):
            continue
        if l not in stated and not proven_zero:
            return False
        value = 0.0 if proven_zero else _quality_lower(g, l, model)
        if not abs(claimed - value) <= HULL_ATOL:
            return False
    return True


def _quality_lower(g: Grasp, edges: int, model: Model) -> float:
    return float(
        hull_quality(g, edges, metric=model.metric, torque_scale=model.torque_scale).value[0]
    )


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
        model = cert.contact_model
    except InvalidArgumentError:
        checks["model readable"] = False
        return checks
    try:
        # the bounds the evidence proves, recomputed; the verdict is judged on these, so that
        # the round-off slack allowed on the stored numbers can never flip a sign
        upper, lower = np.inf, -np.inf
        if np.isfinite(cert.q_upper):
            u = _array(cert.evidence.get("upper_direction"), (6,))
            upper = np.inf if u is None else upper_from_direction(g, u, model)
            checks["upper bound: h_S(direction) <= q_upper"] = bool(
                upper - float_bound(g, model) <= cert.q_upper
            )
        if np.isfinite(cert.q_lower):
            found = _lower_evidence(g, cert.evidence, model)
            name, lower = found if found else ("lower bound: evidence given", -np.inf)
            checks[name] = bool(lower + float_bound(g, model) >= cert.q_lower)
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
        L = float(lipschitz_constants(g.as_batch(), model)[0])
        radius = _radius(cert.verdict, cert.q_lower, cert.q_upper, L)
        checks["Lipschitz radius (Theorem 3.6)"] = bool(
            abs(cert.lipschitz_constant - L) <= CHECK_ATOL * L
            and abs(cert.certified_radius - radius) <= _slack(radius)
        )
        checks["Q_l^- and Err(r, l) recomputed"] = _classical_values(g, cert, model)
        if cert.verdict == "unstable":
            checks["witness: h_S(u) < 0 (Lemma 3.7)"] = _check_witness(g, cert, model)
        if cert.verdict == "stable":
            checks["force closure: internal forces inside the cones"] = _check_internal_forces(
                g, cert, model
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


def _bounds(
    g: Grasp, bracket: Bracket, values: dict[int, float], model: Model
) -> tuple[float, float, dict]:
    """``q_lower``, ``q_upper`` and their evidence: the numbers the checks recompute from it.

    The bracket's own numbers are recomputed from its evidence (a bound is only as good as the
    evidence that re-checks it).  When a classical ``Q_l^-`` is above the bracket's lower end,
    the inscribed pyramids' polytope (exact points of ``S``, Lemma 3.1), with every facet
    checked, may give a better lower bound: it is used when it does.
    """
    evidence: dict[str, Any] = {
        "upper_direction": bracket.direction,
        "witness": bracket.witness,
        **dict.fromkeys(LOWER_KEYS),
        "internal_forces": None,
    }
    store_moments(g, evidence, "internal_moments", None)
    upper = np.inf
    if bracket.direction is not None and np.isfinite(bracket.upper):
        upper = upper_from_direction(g, np.asarray(bracket.direction), model)
    lower = -np.inf
    if bracket.lower > 0 and bracket.inner_contact is not None:
        evidence["inner_contact"], evidence["inner_angle"] = (
            bracket.inner_contact,
            bracket.inner_angle,
        )
        evidence["inner_elevation"] = bracket.inner_elevation
        evidence["inner_group"] = bracket.inner_group
    elif bracket.forces is not None and np.isfinite(bracket.lower):
        evidence["lower_forces"] = bracket.forces
        evidence["lower_moments"] = bracket.moments
    found = _lower_evidence(g, _plain(evidence), model)
    if found is not None:
        lower = found[1]
    best = max((l for l in EDGES if np.isfinite(values[l])), key=values.__getitem__, default=None)
    if not bracket.converged and best is not None and values[best] > max(lower, 0.0):
        value = lower_from_points(classical_points(g, best, model), 2.0 * float_bound(g, model))
        if value > lower:
            lower = value
            evidence.update(dict.fromkeys(LOWER_KEYS))
            evidence["lower_edges"] = best
    if not np.isfinite(lower):
        evidence.update(dict.fromkeys(LOWER_KEYS))
    if not np.isfinite(upper):
        evidence["upper_direction"] = None
    # every upper bound h_S(u) is at least any lower bound (a ball or a point of S); equal
    # bounds computed in two ways may cross by round-off (a pinch: q = 0, h_S(u) = -1e-203)
    return lower, max(upper, lower), evidence


#: The evidence keys of a lower bound (one kind at a time).
LOWER_KEYS = (
    "inner_contact",
    "inner_angle",
    "inner_elevation",
    "inner_group",
    "lower_edges",
    "lower_forces",
    "lower_moments",
)


def _plain(evidence: dict[str, Any]) -> dict[str, Any]:
    """The evidence as stored (``jsonable``), without the keys a default model does not use, so
    that certificates of the paper's model read as before."""
    out = jsonable(evidence)
    for key in ("inner_elevation", "inner_group", "lower_moments", "internal_moments"):
        if key in out and out[key] is None:
            del out[key]
    return dict(out)


def _weakened(cert: Certificate, failed: list[str]) -> None:
    """Drop every claim whose check failed, so that what remains re-checks (``undecided``)."""
    cert.verdict = "undecided"
    if any(name.startswith("lower bound") for name in failed):
        cert.q_lower = -np.inf
        for key in LOWER_KEYS:
            if key in cert.evidence:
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


def _witness_value(g: Grasp, u: Any, model: Model) -> float:
    """``max_i h_i(u / |u|)``: below ``-threshold`` a direction is a rejection witness."""
    v = unit_direction(np.asarray(u, dtype=float))
    if v is None:
        return np.inf
    return float(frames_of(g.as_batch(), model).contact_support(v[None]).max())


def _reasons(
    g: Grasp, verdict: str, lower: float, upper: float, bracket: Bracket, tol: float
) -> list[str]:
    reasons: list[str] = []
    if flat_by_count(g):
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


def witness_certificate(
    g: Grasp,
    u: Any,
    tol: float = TOLERANCE,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
) -> Certificate | None:
    """An ``unstable`` certificate from a rejection witness alone, without a bracket: ``q <=
    h_S(u) + 2 B < -tol`` and ``max_i h_i(u) < -threshold`` (Lemma 3.7), so ``Q = 0`` and every
    ``Q_l^- = 0``; ``q_lower`` is ``-inf`` (no claim), ``converged`` false.  No SOCP and no
    bracket: about half the time of ``certify`` on ``D(2)`` (the checks dominate); for a verdict,
    not for ``q`` to ``tol``.
    None when ``u`` does not prove ``q < -tol`` or the certificate does not re-check
    (``check_certificate``, the same checks as every certificate): then use ``certify``."""
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    tol = float(validate.number("tol", tol, positive=True))
    model = model_of(metric, torque_scale)
    direction = unit_direction(np.asarray(u, dtype=float).reshape(6))
    if direction is None:
        return None
    upper = upper_from_direction(g, direction, model)
    batch = g.as_batch()
    threshold = float(witness_threshold(batch, metric="L1", torque_scale=model.torque_scale)[0])
    if not (upper < -tol and _witness_value(g, direction, model) < -threshold):
        return None
    L = float(lipschitz_constants(batch, model)[0])
    evidence: dict[str, Any] = {
        "upper_direction": direction,
        "witness": direction,
        **dict.fromkeys(LOWER_KEYS),
        "internal_forces": None,
    }
    store_moments(g, evidence, "internal_moments", None)
    cert = Certificate(
        verdict="unstable",
        q_lower=-np.inf,
        q_upper=upper,
        Q_lower=0.0,
        Q_upper=0.0,
        tolerance=tol,
        width=np.inf,
        converged=False,
        quality_lower=dict.fromkeys(EDGES, 0.0),
        error_bound={l: float(error_bounds(batch, model, l)[0]) for l in EDGES},
        lipschitz_constant=L,
        contact_radius=float(contact_radius(g)),
        certified_radius=_radius("unstable", -np.inf, upper, L),
        reason="a direction u with h_S(u) < 0 separates the origin from S (Lemma 3.7), so Q = 0; "
        f"q <= {upper:.9g} (a witness certificate: q is not bracketed)",
        method="witness",
        evidence=_plain(evidence),
        grasp=g.to_dict(),
        versions=_versions(),
        model=model.to_dict(),
    )
    return cert if all(check_certificate(g, cert).values()) else None


def certify(
    g: Grasp,
    tol: float = TOLERANCE,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    classical: bool = True,
) -> Certificate:
    """Bracket ``q`` to ``tol``, gather the evidence, re-check it, and issue a verdict.

    The verdict says what is proven, whether or not the bracket closed to ``tol`` (module doc,
    ``verdict_for``).  The certificate returned always re-checks (``verify_certificate``): a
    claim whose evidence does not is dropped and the verdict is then ``undecided``.  ``metric``
    and ``torque_scale`` choose the model (``model.py``); the certificate records them.

    The numbers do not depend on what this thread solved before: the SOCPs start from fresh
    solvers (``socp.reset_solvers``; a reused solver's answer differs in the last digits), so
    ``certify(g)`` is the same certificate in a batch, a Dask chunk or alone.

    ``classical=False`` states no classical ``Q_l^-`` (NaN: no claim) unless a witness proves it
    0 or the bracket did not close to the width it aimed at (then ``_bounds`` may take its lower
    end from the inscribed pyramids, so the values are computed as with ``classical=True``): the
    same bracket, verdict and evidence of ``q`` as ``classical=True`` (the reason lacks only a
    note of a Qhull failure on ``Q_l^-``), without most of the Qhull calls that dominate its cost
    (for ``evaluate(certified=True)``, which has ``Q_l^-`` already).
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    model = model_of(metric, torque_scale)
    classical = validate.flag("classical", classical)
    socp.reset_solvers()
    # the stated bounds carry 2 B of round-off margin each (``float_bound``): the bracket aims
    # that much inside ``tol`` so that the certificate's width still reaches it
    reserve = 4.0 * float_bound(g, model)
    aim = tol - reserve if reserve < 0.5 * tol else tol
    bracket = exact_bracket(g, aim, metric=model.metric, torque_scale=model.torque_scale)
    r = contact_radius(g)
    batch = g.as_batch()
    L = float(lipschitz_constants(batch, model)[0])
    extra: list[str] = []
    # a witness (h_S(u) < 0) proves Q_l^- = 0 for every l: no Qhull call needed
    stated = classical_edges(g, model)
    if not classical and bracket.converged:  # the lower end does not need them (``_bounds``)
        stated = ()
    try:
        values = {
            l: 0.0
            if bracket.witness is not None
            else (_quality_lower(g, l, model) if l in stated else float("nan"))
            for l in EDGES
        }
    except HullError as exc:
        values = {l: float("nan") for l in EDGES}
        extra.append(f"Qhull failed on Q_l^- ({str(exc).splitlines()[0][:120]})")
    lower, upper, evidence = _bounds(g, bracket, values, model)
    verdict = verdict_for(lower, upper, tol)
    if verdict == "stable":
        margin = socp.force_closure_margin(g, metric=model.metric, torque_scale=model.torque_scale)
        if margin.extra["sign"] == "positive":
            evidence["internal_forces"] = margin.forces
            store_moments(g, evidence, "internal_moments", margin.extra.get("moments"))
        else:
            verdict = "undecided"
            extra.append(
                f"q >= {lower:.9g} is proven, but the force-closure SOCP gave "
                f"{margin.extra['sign']} ({margin.status}), so force closure is not confirmed"
            )
    if verdict == "unstable" and evidence["witness"] is None:
        # the upper direction itself separates the origin from S when h_S(u) is below the
        # rejection threshold (Lemma 3.7), e.g. a flat S that misses the origin
        threshold = float(witness_threshold(batch, metric="L1", torque_scale=model.torque_scale)[0])
        direction = evidence["upper_direction"]
        if direction is not None and _witness_value(g, direction, model) < -threshold:
            evidence["witness"] = direction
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
        error_bound={l: float(error_bounds(batch, model, l)[0]) for l in EDGES},
        lipschitz_constant=L,
        contact_radius=float(r),
        certified_radius=_radius(verdict, lower, upper, L),
        reason="; ".join(x for x in _reasons(g, verdict, lower, upper, bracket, tol) + extra if x),
        method=bracket.method + ("+edges" if evidence["lower_edges"] else ""),
        evidence=_plain(evidence),
        grasp=g.to_dict(),
        versions=_versions(),
        model=model.to_dict(),
    )
    checks = check_certificate(g, cert)
    if not all(checks.values()):
        _weakened(cert, [name for name, ok in checks.items() if not ok])
        checks = check_certificate(g, cert)
        if not all(checks.values()):
            failed = ", ".join(name for name, ok in checks.items() if not ok)
            raise CertificateError(f"no certificate of this grasp re-checks ({failed})")
    return cert
