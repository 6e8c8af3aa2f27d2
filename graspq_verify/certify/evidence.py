"""Evidence and the bounds it proves, recomputed without a solver: inner points, forces in the
cones, the classical polytope, a direction's support value (closed forms and Qhull only)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any

import numpy as np

from ..bracket import supporting_facets
from ..classical import polytope_wrenches
from ..errors import HullError
from ..grasp import Grasp
from ..model import (
    DEFAULT,
    Model,
    cone_excess,
    evidence_matches,
    evidence_points,
    force_vector,
    frames_of,
    moment_vector,
    stated_edges,
    wrench_matrix,
    wrench_scale,
)
from ..tolerances import tol
from .certificate import CHECK_ATOL, CLASSICAL_POINTS, EDGES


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


#: ``reused_facets`` keeps the facets of the point sets seen; False computes every one (the
#: benchmarks' baseline).
REUSE_FACETS = True
#: Within ``reused_facets``: the facets (or Qhull's error) of each point set seen, by its bytes.
_SEEN: ContextVar[dict[tuple, Any] | None] = ContextVar("graspq_seen_facets", default=None)


@contextmanager
def reused_facets() -> Iterator[None]:
    """Within this block ``lower_from_points`` computes the facets of a point set once: a second
    call on the same points (the same shape and bytes) gets the first call's facets.  ``certify``
    checks the certificate it has just issued in such a block: its check derives the points from
    the stored evidence again, and only identical points, whose Qhull run would repeat the first
    exactly, are not rebuilt.  ``verify_certificate`` and ``check_certificate`` outside it
    compute everything afresh."""
    token = _SEEN.set({} if REUSE_FACETS else None)
    try:
        yield
    finally:
        _SEEN.reset(token)


def _supporting_facets(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``supporting_facets``, once per point set within ``reused_facets``."""
    seen = _SEEN.get()
    if seen is None:
        return supporting_facets(points)
    key = (points.shape, points.dtype.str, np.ascontiguousarray(points).tobytes())
    if key not in seen:
        try:
            found = supporting_facets(points)
        except HullError as exc:
            seen[key] = exc
        else:
            for arr in found or ():
                arr.setflags(write=False)  # shared by every caller of the block
            seen[key] = found
    found = seen[key]
    if isinstance(found, HullError):
        raise found
    return found


def lower_from_points(points: np.ndarray, margin: float = 0.0) -> float:
    """``min_k lambda_k - margin`` of ``conv(points)``, every facet checked to support it: a lower
    bound on ``q`` when the points lie in ``S`` to within ``margin / 2`` (their round-off: the
    exact points' hull holds every ball the computed one holds, shrunk by that) and
    ``min_k lambda_k > margin`` (the origin inside); otherwise ``-inf`` (no bound: with the origin
    outside ``P`` the facet distances say nothing about ``dist(0, P)``), also when flat or Qhull
    fails.  Certificates pass ``margin = 2 B`` (``float_bound``)."""
    try:
        facets = _supporting_facets(np.asarray(points, dtype=float))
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
        frames = frames_of(g.as_batch(), model)  # once, for the check and the points
        if not evidence_matches(frames, elevation, groups):
            raise ValueError("inner_elevation goes with soft fingers, inner_group with Linf")
        points = evidence_points(frames, contact, angle, elevation, groups)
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
    points = polytope_wrenches(g, edges, model=model)[0]
    return model.rule.polytope(points.reshape(g.m, -1, 6))


def classical_edges(g: Grasp, model: Model = DEFAULT) -> tuple[int, ...]:
    """The edge counts of ``EDGES`` whose ``Q_l^-`` a certificate states: all of them for hard
    contacts under L1 (``m l`` points), else those whose Qhull input has at most
    ``CLASSICAL_POINTS`` points (``model.polytope_size``)."""
    return stated_edges(g.as_batch(), model, EDGES, CLASSICAL_POINTS)
