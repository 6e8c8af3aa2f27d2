"""A certified bracket ``lower <= q <= upper`` on the signed quality, closed to a tolerance.

``q > 0`` is the inscribed radius of a convex body, not a convex program, so it is bracketed:

* below by the inscribed radius of an inner polytope whose vertices lie exactly on the
  friction circles (``P ⊂ S``, so ``q >= inradius(P)`` when the origin is inside ``P``);
* above by ``h_S(v)`` at the unit normal ``v`` of ``P``'s facet nearest the origin (any unit
  direction bounds ``q = min h_S`` from above, Theorem 3.6);

and refined by cutting planes (as in Zheng 2013): each contact's support point in direction
``v`` (closed form, Lemma 3.5) is added to ``P``, which cuts that facet away.

``q < 0`` (a grasp rejected with a witness, Lemma 3.7) is the negative distance ``-dist(0, S)``,
a convex program: its primal forces, pushed exactly into the cones, give a point ``x`` of
``S`` and ``q >= -|x|``; its dual direction ``u`` gives ``q <= h_S(u)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from . import socp, validate
from .errors import HullError, InvalidArgumentError, InvalidGraspError
from .grasp import Grasp
from .hull import scaled_equations, wrench_scaling
from .subgradient import pinch_support, reject_unstable
from .tolerances import tol
from .wrench import circle_wrenches, contact_frames, frame_support, grasp_matrix, support_function

#: Default width of the bracket.
TOLERANCE = tol.bracket
#: Friction-circle points per contact in the first inner polytope.
INITIAL_ANGLES = 4
#: Cutting-plane rounds (Qhull builds) before the bracket gives up.
MAX_ROUNDS = 60
#: From this round on, a bracket stops early when the gap's rate over the last ``STALL_WINDOW``
#: rounds cannot close it within ``max_rounds`` (``_stalled``).
STALL_AFTER, STALL_WINDOW, STALL_MARGIN = 20, 10, 100.0
#: Evaluations of ``h_S`` for the first, short rejection attempt (Gilbert steps only).
QUICK_REJECT = 20
#: Qhull option sets for the inner polytope, tried in turn: scipy's default (``Qx``), then
#: ``C-0`` with and without exact pre-merges, ``Qs`` (search all points for the initial
#: simplex), ``Q14`` (merge the vertices of a duplicated ridge), ``Q9`` (process the furthest
#: of the furthest points first) and a 1e-12 centrum pre-merge.  The later ones finish the
#: refined point sets on which the first two stop with ``QH6271`` ("wide merge" at a
#: dupridge), about 1 grasp in 1000 at mu = 1.
INNER_OPTIONS = (None, "Qx C-0", "C-0", "Qs", "Qx Q14", "Q9", "Qx C-1e-12")
#: Facets near the nearest one that each round cuts (all of a symmetric family at once).
FACETS_PER_ROUND = 1


@dataclass(frozen=True)
class Bracket:
    """``lower <= q <= upper``; ``converged`` when ``upper - lower <= tol`` (else ``reason``
    says why).

    Evidence for a later check without any solver:

    * ``direction``: a unit ``u`` with ``h_S(u) = upper`` (the upper bound);
    * ``inner_contact``, ``inner_angle``: the inner polytope's vertices
      ``w_i(n_i + mu (cos a t1_i + sin a t2_i))`` (the lower bound when ``lower > 0``);
    * ``forces``: contact forces in the cones with ``sum <F_i, n_i> = 1`` whose wrench ``x``
      gives ``lower = -|x|`` (the lower bound when ``lower <= 0``);
    * ``witness``: a direction with ``h_S < 0`` when the grasp was rejected (``q < 0``).
    """

    lower: float
    upper: float
    converged: bool
    reason: str
    method: str
    direction: np.ndarray | None = None
    inner_contact: np.ndarray | None = None
    inner_angle: np.ndarray | None = None
    forces: np.ndarray | None = None
    witness: np.ndarray | None = None
    rounds: int = 0
    solver_status: tuple[str, ...] = field(default_factory=tuple)

    @property
    def width(self) -> float:
        return self.upper - self.lower


def into_cones(g: Grasp, forces: np.ndarray) -> np.ndarray:
    """Contact forces moved exactly into the friction cones and rescaled to ``sum <F_i, n_i> = 1``.

    A solver's forces satisfy the cones only to its tolerance; shrinking each tangential part to
    ``mu <F_i, n_i>`` (and a negative normal part to zero) makes ``G F`` a point of ``S`` itself.
    """
    F = np.asarray(forces, dtype=float).reshape(g.m, 3)
    fn = np.maximum(np.sum(F * g.normals, axis=1), 0.0)
    ft = F - np.sum(F * g.normals, axis=1)[:, None] * g.normals
    norm_t = np.linalg.norm(ft, axis=1)
    scale = np.where(norm_t > g.mu * fn, g.mu * fn / np.where(norm_t > 0, norm_t, 1.0), 1.0)
    F = fn[:, None] * g.normals + scale[:, None] * ft
    total = np.sum(fn)
    if not total > 0:
        raise ValueError("forces with no normal component")
    return F / total


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _negative_bracket(g: Grasp, witness: np.ndarray, tol: float) -> Bracket:
    """``q < 0``: the SOCP distance ``dist(0, S)``, checked through the closed form."""
    res = socp.distance_to_wrench_set(g)
    h_witness = float(support_function(g, _unit(witness)))
    if not res.optimal:
        return Bracket(
            -np.inf,
            h_witness,
            False,
            f"distance SOCP ended {res.status}",
            "socp-distance",
            direction=_unit(witness),
            witness=witness,
            solver_status=res.attempts,
        )
    assert res.forces is not None  # an optimal solve has forces
    forces = into_cones(g, res.forces)
    lower = -float(np.linalg.norm(grasp_matrix(g) @ forces.ravel()))
    direction, upper = _unit(witness), h_witness
    if res.dual is not None:
        h_dual = float(support_function(g, res.dual))
        if h_dual < upper:
            direction, upper = res.dual, h_dual
    converged = upper - lower <= tol
    reason = "" if converged else f"distance bracket {upper - lower:.3g} wider than {tol:g}"
    return Bracket(
        lower,
        upper,
        converged,
        reason,
        "socp-distance",
        direction=direction,
        forces=forces,
        witness=witness,
        solver_status=res.attempts,
    )


def _flat_upper(g: Grasp, points: np.ndarray) -> tuple[float, np.ndarray]:
    """A flat ``S`` (affine rank < 6) lies in a hyperplane; its normal ``u`` gives
    ``q <= min h_S(+-u)``."""
    _, _, vt = np.linalg.svd(points, full_matrices=True)
    u = vt[-1]
    hp, hm = float(support_function(g, u)), float(support_function(g, -u))
    return (hp, u) if hp <= hm else (hm, -u)


def _initial_angles(m: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``k`` angles per contact, each contact's set turned by a golden-ratio offset.

    Exactly symmetric starting points (the same angles on every circle of a symmetric grasp)
    give Qhull many coplanar facets; the offsets keep the points exact and in general position.
    """
    offset = (np.arange(m) * 0.6180339887498949) % 1.0
    contact = np.repeat(np.arange(m), k)
    angle = 2 * np.pi * (np.tile(np.arange(k), m) + np.repeat(offset, k)) / k
    return contact, angle


def supporting_facets(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Facet distances ``lambda_k`` and unit normals of ``conv(points)``, checked to support it.

    Only option sets that keep facets exact, or merge within 1e-12, are used (``INNER_OPTIONS``):
    never the wide merges of ``Q12`` or the joggle of ``QJ``.  Every facet is then checked to be a
    supporting hyperplane: the largest ``<p_j, v_k> - lambda_k`` over all points and facets is
    subtracted from the distances (a facet that cuts into the points), and each distance is at
    most ``max_j <p_j, v_k>`` (a facet reported beyond every point), so that ``min_k lambda_k``
    stays a lower bound of the inscribed radius as long as Qhull lists every facet.  Returns
    None for a flat point set; raises ``HullError`` if Qhull fails or a facet is off by more
    than ``1e-9`` of the points' scale.
    """
    diag = wrench_scaling(points)
    for opts in INNER_OPTIONS:
        try:
            eq = ConvexHull(points * diag, qhull_options=opts).equations
        except QhullError as exc:
            if "QH6154" in str(exc):
                return None
            continue
        normals, lam = scaled_equations(eq, diag)
        support = np.max(points @ normals.T, axis=0)  # h_P(v_k)
        slack = float(np.max(support - lam))
        if slack > 1e-9 * (1.0 + float(np.max(np.linalg.norm(points, axis=1)))):
            raise HullError(
                f"a Qhull facet misses a point by {slack:.3g}: the hull is not reliable"
            )
        return np.minimum(lam - max(slack, 0.0), support), normals
    raise HullError("Qhull failed on the inner polytope under every exact option set")


class _InnerHull:
    """The inner polytope's facets, rebuilt from its exact points whenever points are added.

    (Qhull's incremental mode is not used: after a precision error in ``add_points`` it can end
    the whole process.)
    """

    def __init__(self, points: np.ndarray) -> None:
        self.points = points
        self.lam: np.ndarray | None = None
        self.normals: np.ndarray | None = None
        self.flat = False
        self._rebuild()

    def _rebuild(self) -> None:
        facets = supporting_facets(self.points)
        if facets is None:
            self.flat = True
        else:
            self.lam, self.normals = facets

    def add(self, new: np.ndarray) -> None:
        """Add points; on a Qhull failure the polytope (and its facets) stay as they were."""
        before = self.points
        self.points = np.concatenate([self.points, new])
        try:
            self._rebuild()
        except HullError:
            self.points = before
            raise

    def nearest_facets(self, band: float, most: int) -> tuple[np.ndarray, np.ndarray]:
        """Distances and unit normals of the facets within ``band`` of the nearest (at most
        ``most``)."""
        assert self.lam is not None and self.normals is not None  # not flat: facets exist
        order = np.argsort(self.lam)[:most]
        order = order[self.lam[order] <= self.lam[order[0]] + band]
        return self.lam[order], self.normals[order]


def _first_polytope(
    g: Grasp, frames: np.ndarray
) -> tuple[np.ndarray, np.ndarray, _InnerHull | None, HullError | None]:
    """The first inner polytope: ``INITIAL_ANGLES`` circle points per contact (or the Qhull
    error)."""
    contact, angle = _initial_angles(g.m, INITIAL_ANGLES)
    try:
        return contact, angle, _InnerHull(circle_wrenches(frames, g.mu, contact, angle)), None
    except HullError as exc:
        return contact, angle, None, exc


def _circle_support(
    frames: np.ndarray, mu: float, normals: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``h_S`` at unit ``normals`` ``(k, 6)`` (``frame_support``: Lemma 3.5 in the contact
    frames) and each contact's support angle on its circle: ``(k,)`` and ``(k, m)``."""
    k = len(normals)
    h, _ = frame_support(np.broadcast_to(frames, (k,) + frames.shape), np.full(k, mu), normals)
    y = np.einsum("mkj,fj->fmk", frames, normals)  # (k, m, 3): <Z_ik, v_f>
    return h, np.arctan2(y[..., 2], y[..., 1])


def _stalled(gaps: list[float], max_rounds: int, tol: float) -> str:
    """Why further rounds are futile, or ``""``: from round ``STALL_AFTER`` on, the gap of the last
    ``STALL_WINDOW`` rounds, extrapolated at its rate over the rounds left, stays above
    ``STALL_MARGIN * tol``.

    Ordinary grasps close in about 10 rounds at about 4x per round and never stop here.  The
    margin leaves room for a late speed-up: the stable example scaled by 1e6 shrinks its gap only
    6.7x over rounds 13-23, then closes at round 34.  A grasp whose nearest facets come in
    symmetric families shrinks its gap about 3x in 10 rounds and stops.
    """
    if len(gaps) < STALL_AFTER or not np.isfinite(gaps[-1 - STALL_WINDOW]):
        return ""
    rate = gaps[-1] / gaps[-1 - STALL_WINDOW]
    projected = (
        gaps[-1] * rate ** ((max_rounds - len(gaps)) / STALL_WINDOW) if rate < 1 else gaps[-1]
    )
    if projected <= STALL_MARGIN * tol:
        return ""
    return (
        f"the gap of {gaps[-1]:.3g} shrank only {1 / rate:.3g}x in the last {STALL_WINDOW} "
        "cutting-plane "
        f"rounds: at that rate {max_rounds} rounds cannot close it to {tol:g}"
    )


def _cutting_plane(
    g: Grasp,
    tol: float,
    floor: float,
    max_rounds: int,
    frames: np.ndarray,
    first: tuple[np.ndarray, np.ndarray, _InnerHull | None, HullError | None],
) -> Bracket:
    """Cutting planes on an inner polytope of circle points (``q`` near or above zero).

    ``first`` is ``_first_polytope``'s result; ``floor`` a lower bound on ``q`` known beforehand,
    used only up to 0: a positive lower bound is always the inscribed radius of the polytope
    whose points are returned as evidence (the best one seen, not necessarily the last: a
    rebuilt hull's facet slack can lower its radius by round-off), so that it re-checks.
    """
    contact, angle, inner, error = first
    upper, direction = np.inf, None
    lower, rounds = min(floor, 0.0), 0
    if inner is None:
        return Bracket(lower, upper, False, str(error), "cutting-plane", None, contact, angle)
    if inner.flat:
        upper, direction = _flat_upper(g, inner.points)
        converged = upper - lower <= tol
        reason = "" if converged else "flat wrench set"
        return Bracket(lower, upper, converged, reason, "flat", direction, contact, angle)
    gaps: list[float] = []
    evidence = len(contact)  # points of the polytope that gave ``lower`` (a prefix of ``contact``)

    def bracket(converged: bool, reason: str, rounds: int) -> Bracket:
        return Bracket(
            lower,
            upper,
            converged,
            reason,
            "cutting-plane",
            direction,
            contact[:evidence],
            angle[:evidence],
            rounds=rounds,
        )

    for rounds in range(1, max_rounds + 1):
        gap = upper - lower if np.isfinite(upper - lower) else np.inf
        radii, normals = inner.nearest_facets(min(0.5 * gap, 1.0), FACETS_PER_ROUND)
        h, new_angle = _circle_support(frames, g.mu, normals)  # h: upper bounds on q
        best = int(np.argmin(h))
        if h[best] < upper:
            upper, direction = float(h[best]), normals[best]
        if float(radii[0]) > lower:
            lower, evidence = float(radii[0]), len(contact)
        if upper - lower <= tol:
            return bracket(True, "", rounds)
        gaps.append(upper - lower)
        stalled = _stalled(gaps, max_rounds, tol)
        if stalled:
            return bracket(False, stalled, rounds)
        # each contact's support point in each facet's normal; only those beyond their facet cut it
        new_contact = np.broadcast_to(np.arange(g.m), new_angle.shape)
        new = circle_wrenches(frames, g.mu, new_contact.ravel(), new_angle.ravel())
        new = new.reshape(len(normals), g.m, 6)
        cuts = (np.einsum("fmj,fj->fm", new, normals) > radii[:, None] + 1e-12).ravel()
        new = new.reshape(-1, 6)[cuts]
        new_contact, new_angle = new_contact.ravel()[cuts], new_angle.ravel()[cuts]
        # keep the points that are new: not within 1e-12 of a point already there or of an
        # earlier new one (each is compared only with the earlier ones)
        known = np.concatenate([inner.points, new])
        dist = np.linalg.norm(known[None, :, :] - new[:, None, :], axis=2)  # (new, known)
        dist[:, len(inner.points) :][np.triu_indices(len(new))] = np.inf
        fresh = np.min(dist, axis=1) > 1e-12 if len(new) else np.zeros(0, dtype=bool)
        if not np.any(fresh):
            break
        try:
            inner.add(new[fresh])
        except HullError as exc:
            # the evidence stays the polytope whose checked facets gave ``lower``
            return bracket(False, str(exc), rounds)
        contact = np.concatenate([contact, new_contact[fresh]])
        angle = np.concatenate([angle, new_angle[fresh]])
    return bracket(
        False, f"{rounds} cutting-plane rounds left a gap of {upper - lower:.3g}", rounds
    )


def exact_bracket(g: Grasp, tol: float = TOLERANCE, max_rounds: int = MAX_ROUNDS) -> Bracket:
    """``lower <= q <= upper``, ``upper - lower <= tol`` unless ``converged`` is False (``reason``).

    A grasp that the min-norm rejection proves unstable is bracketed by the SOCP distance;
    every other grasp by cutting planes.  The order keeps both common cases cheap: a short
    rejection (``QUICK_REJECT`` steps) first, then the first inner polytope, which for most
    stable grasps already holds the origin (then no pinch test or longer search is needed).
    While the inner polytope does not hold the origin,
    the min-norm method's point of ``S`` near the origin bounds ``q`` from below; in the end
    such a lower bound is taken from the SOCP distance's forces, which a check can re-verify.
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    tol_arr = validate.number("tol", tol, positive=True)
    if tol_arr.ndim:
        raise InvalidArgumentError("tol", f"must be one number, got shape {tol_arr.shape}")
    tol = float(tol_arr)
    max_rounds = validate.integer("max_rounds", max_rounds)
    # Most unstable grasps are rejected within a few Gilbert steps; a grasp that is not may be
    # stable, and then the first inner polytope (P ⊂ S) usually holds the origin: q > 0, no pinch,
    # no search.
    rejection = reject_unstable(g, max_iter=QUICK_REJECT)
    if rejection.unstable[0]:
        return _negative_bracket(g, rejection.witness[0], tol)
    frames = contact_frames(g.offsets[None], g.normals[None])[0]  # (m, 3, 6)
    first = _first_polytope(g, frames)
    if (
        first[2] is not None
        and not first[2].flat
        and first[2].lam is not None
        and float(np.min(first[2].lam)) > 0
    ):
        return _cutting_plane(g, tol, -np.inf, max_rounds, frames, first)
    rejection = reject_unstable(g, max_iter=1000)
    if rejection.unstable[0]:
        return _negative_bracket(g, rejection.witness[0], tol)
    pinch = pinch_support(g.as_batch())
    if pinch.pinched[0] and pinch.h[0] <= 0.5 * tol:
        # q = 0 in closed form: the pinch forces balance (q >= -|G F| ~ 0) and u supports S at 0
        forces = pinch.forces[0]
        lower = 0.0 - float(np.linalg.norm(grasp_matrix(g) @ forces.ravel()))  # no -0.0
        # h_S(u) >= <u, G F> >= lower in exact arithmetic; at tiny scales round-off can put the
        # computed h_S(u) (e.g. -3e-203) below the computed lower end: the bracket stays ordered
        upper = max(float(support_function(g, pinch.direction[0])), lower)
        converged = upper - lower <= tol
        return Bracket(
            lower,
            upper,
            converged,
            "" if converged else "pinch bracket wider than tol",
            "pinch",
            direction=pinch.direction[0],
            forces=forces,
        )
    floor = float(rejection.q_lower[0]) if np.isfinite(rejection.q_lower[0]) else -np.inf
    result = _cutting_plane(g, tol, floor, max_rounds, frames, first)
    if result.lower > 0:
        return result
    # The lower bound is not the inner polytope's: replace it by a re-checkable one.
    res = socp.distance_to_wrench_set(g)
    if not res.optimal:
        return Bracket(
            -np.inf,
            result.upper,
            False,
            f"distance SOCP ended {res.status}",
            result.method,
            result.direction,
            result.inner_contact,
            result.inner_angle,
            rounds=result.rounds,
            solver_status=res.attempts,
        )
    assert res.forces is not None  # an optimal solve has forces
    forces = into_cones(g, res.forces)
    lower = -float(np.linalg.norm(grasp_matrix(g) @ forces.ravel()))
    converged = result.upper - lower <= tol
    reason = (
        ""
        if converged
        else (result.reason or f"bracket {result.upper - lower:.3g} wider than {tol:g}")
    )
    return Bracket(
        lower,
        result.upper,
        converged,
        reason,
        result.method + "+socp-distance",
        result.direction,
        result.inner_contact,
        result.inner_angle,
        forces,
        rounds=result.rounds,
        solver_status=res.attempts,
    )
