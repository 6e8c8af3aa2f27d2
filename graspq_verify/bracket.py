"""A certified bracket ``lower <= q <= upper`` on the signed quality, closed to a tolerance.

``q > 0`` is the inscribed radius of a convex body, not a convex program, so it is bracketed:

* below by the inscribed radius of an inner polytope whose vertices lie exactly in ``S``
  (``P ⊂ S``, so ``q >= inradius(P)`` when the origin is inside ``P``): points on the friction
  circles, on a soft finger's ellipsoid, or (Linf) sums of such points of distinct contacts;
* above by the model's support value ``h(v)`` at the unit normal ``v`` of ``P``'s facet nearest
  the origin (any unit direction bounds ``q = min h`` from above, Theorem 3.6);

and refined by cutting planes (as in Zheng 2013): the support point of ``S`` in direction ``v``
(closed form, Lemma 3.5 and ``model/``; for L1 each contact's, for Linf their sum) is added to
``P``, which cuts that facet away.  The Linf body needs no Minkowski sum: only support points.

``q < 0`` (a grasp rejected with a witness, Lemma 3.7) is the negative distance ``-dist(0, S)``,
a convex program: its primal forces, pushed exactly into the cones, give a point ``x`` of
``S`` and ``q >= -|x|``; its dual direction ``u`` gives ``q <= h(u)``.  The signed Linf value is
the L1 one there (``model/``), so that side is the L1 bracket for both metrics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import pair_facets, qhull, socp, validate
from .errors import HullError, InvalidArgumentError, InvalidGraspError
from .grasp import Grasp
from .model import (
    DEFAULT,
    Atoms,
    Frames,
    Metric,
    Model,
    first_atoms,
    force_wrench,
    frames_of,
    into_cone_set,
    model_from,
    pair_maps,
    support_cuts,
    wide_faces,
)
from .model import into_cones as into_cones  # re-exported: its home was bracket
from .pinch import pinch_support
from .rejection import reject_unstable
from .tolerances import tol

#: Default width of the bracket.
TOLERANCE = tol.bracket
#: A new point this close to a known one is not new (``tol.duplicate_point``).
DUPLICATE = tol.duplicate_point
#: Friction-circle points per contact in the first inner polytope.
INITIAL_ANGLES = 4
#: Cutting-plane rounds (Qhull builds) before the bracket gives up.  Soft fingers and Linf close
#: late: their gap can shrink only 1.2-1.5x per 10 rounds for 60 rounds and then collapse (the
#: named examples of issue 29 close in 40-76 rounds); 100 closes 99 of 100 soft Linf grasps of
#: D(2) (``benchmarks/stalls.py``).
MAX_ROUNDS = 100
#: From round ``STALL_AFTER`` on, a bracket stops early when the gap's rate over the last
#: ``STALL_WINDOW`` rounds cannot close it within ``STALL_HORIZON`` rounds (``_stalled``).  Only
#: for bodies without wide faces (``model.wide_faces``: hard contacts under L1), whose brackets
#: close in about 10 rounds and whose true stalls (an exactly symmetric grasp: 3e-4 left after 100
#: rounds of ever larger hulls, 200 s) the rule stops at round 20; for soft fingers and Linf the
#: rate cannot tell a stall from a late collapse, and they run to ``max_rounds``.
STALL_AFTER, STALL_WINDOW, STALL_MARGIN, STALL_HORIZON = 20, 10, 100.0, 60
#: The stall rule for soft fingers and Linf too (False; True is the rule before issue 29, with
#: ``max_rounds = 60``: the benchmarks' baseline).
STALL_WIDE_FACES = False
#: Evaluations of ``h_S`` for the first, short rejection attempt (Gilbert steps only).
QUICK_REJECT = 20
#: Cutting-plane rounds tried on a first polytope that does not hold the origin before the long
#: rejection (``_bracket``): a stable grasp's polytope usually takes the origin inside in 1-5
#: rounds (a few ms each), where the 1000-step rejection of a stable grasp runs to its limit
#: (about 1 s on a soft-finger jaw grasp) and decides nothing.  0 skips the probe (the benchmarks'
#: baseline: the path before it).
PROBE_ROUNDS = 8
#: Qhull option sets for the inner polytope, tried in turn: scipy's default (``Qx``), then
#: ``C-0`` with and without exact pre-merges, ``Qs`` (search all points for the initial
#: simplex), ``Q14`` (merge the vertices of a duplicated ridge), ``Q9`` (process the furthest
#: of the furthest points first) and a 1e-12 centrum pre-merge.  The later ones finish the
#: refined point sets on which the first two stop with ``QH6271`` ("wide merge" at a
#: dupridge), about 1 grasp in 1000 at mu = 1.
INNER_OPTIONS = qhull.EXACT_OPTIONS
#: Facets near the nearest one that each round cuts (all of a symmetric family at once).
FACETS_PER_ROUND = 1
#: The same for soft fingers and Linf (``_facets_per_round``): 12 stable grasps of D(2) closed
#: to 1e-6 in 20-60 rounds cutting one facet a round (Linf soft: 5 of 12), 13-53 cutting three
#: (11 of 12); more facets a round cost more in Qhull rebuilds than they save.
FACETS_PER_ROUND_MODELS = 3


@dataclass(frozen=True)
class Bracket:
    """``lower <= q <= upper``; ``converged`` when ``upper - lower <= tol`` (else ``reason``
    says why).

    What ``exact_bracket`` returns: the bracket and the evidence for a later check without any
    solver.

    Attributes
    ----------
    lower, upper : float
        The bracket on the signed quality ``q`` (wrench units); ``lower`` may be ``-inf``
        where a distance program did not solve.
    converged : bool
        ``upper - lower <= tol``.
    reason : str
        Why the bracket did not close (``""`` when ``converged``).
    method : str
        How it was computed: ``"cutting-plane"``, ``"flat"``, ``"pinch"``,
        ``"socp-distance"``, or ``"cutting-plane+socp-distance"`` / ``"flat+socp-distance"``
        (the lower end from the distance program's forces).
    direction : numpy.ndarray of shape (6,) or None
        A unit ``u`` with ``h(u) = upper`` (the upper bound).
    inner_contact, inner_angle : numpy.ndarray of shape (k,) or None
        With, for soft fingers, ``inner_elevation`` and, for Linf, ``inner_group``: the inner
        polytope's vertices (``model.evidence_points``; hard contacts:
        ``w_i(n_i + mu (cos a t1_i + sin a t2_i))``), the lower bound when ``lower > 0``.
    forces : numpy.ndarray of shape (m, 3) or None
        With ``moments`` of soft fingers: contact forces in the cones with
        ``sum <F_i, n_i> = 1`` whose wrench ``x`` gives ``lower = -|x|`` (when ``lower <= 0``).
    witness : numpy.ndarray of shape (6,) or None
        A direction with every ``h_i < 0`` when the grasp was rejected (``q < 0``).
    rounds : int
        Cutting-plane rounds run.
    solver_status : tuple of str
        The distance program's attempts, where it ran.
    inner_elevation, inner_group, moments : numpy.ndarray or None
        As above (soft fingers; Linf).
    model : Model
        The metric and torque scale it was computed under.
    width : float
        ``upper - lower`` (a property).

    See Also
    --------
    exact_bracket, certify

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> up = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])  # all from above
    >>> br = gv.exact_bracket(gv.Grasp(up, -up, 0.5))
    >>> br.method, br.converged, round(br.lower, 4), bool(br.width <= 1e-6)
    ('socp-distance', True, -0.6913, True)
    >>> br.forces.shape, br.witness is not None
    ((3, 3), True)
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
    inner_elevation: np.ndarray | None = None
    inner_group: np.ndarray | None = None
    moments: np.ndarray | None = None
    model: Model = DEFAULT

    @property
    def width(self) -> float:
        return self.upper - self.lower


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _support(g: Grasp, frames: Frames, u: np.ndarray) -> float:
    """The model's signed support value at one direction ``u`` (``model.Frames.support``)."""
    return float(frames.support(np.asarray(u, dtype=float)[None])[0][0])


def _negative_bracket(
    g: Grasp, frames: Frames, model: Model, witness: np.ndarray, tol: float
) -> Bracket:
    """``q < 0``: the SOCP distance ``dist(0, S_1)``, checked through the closed form."""
    res = socp.distance_to_wrench_set(g, metric="L1", torque_scale=model.torque_scale)
    h_witness = _support(g, frames, _unit(witness))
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
            model=model,
        )
    assert res.forces is not None  # an optimal solve has forces
    forces, moments = into_cone_set(g, res.forces, res.extra.get("moments"))
    lower = -float(np.linalg.norm(force_wrench(g, model, forces, moments)))
    direction, upper = _unit(witness), h_witness
    if res.dual is not None:
        h_dual = _support(g, frames, res.dual)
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
        moments=moments,
        model=model,
    )


def _flat_upper(g: Grasp, frames: Frames, points: np.ndarray) -> tuple[float, np.ndarray]:
    """A flat ``S`` (affine rank < 6) lies in a hyperplane; its normal ``u`` gives
    ``q <= min h(+-u)``."""
    _, _, vt = np.linalg.svd(points, full_matrices=True)
    u = vt[-1]
    hp, hm = _support(g, frames, u), _support(g, frames, -u)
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


#: The first polytope's circle points (also the robustness layer's first polytope).
initial_angles = _initial_angles


def supporting_facets(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Facet distances and unit normals of ``conv(points)``, checked to support it
    (``qhull.supporting``: exact option sets only; None for flat points)."""
    return qhull.supporting(points)


class _InnerHull:
    """The inner polytope's facets, rebuilt from its exact points whenever points are added.

    Two soft fingers (``pair`` = ``model.pair_maps``, with each point's ``contact``) take C.2's
    closed form (``pair_facets.union_facets``: the faces of two 3-D hulls instead of a 6-D
    one), and Qhull where it does not apply.  (Qhull's incremental mode is not used: after a
    precision error in ``add_points`` it can end the whole process.)
    """

    def __init__(
        self,
        points: np.ndarray,
        pair: tuple[np.ndarray, np.ndarray] | None = None,
        contact: np.ndarray | None = None,
    ) -> None:
        self.points = points
        self.pair = pair
        self.contact = contact
        self.lam: np.ndarray | None = None
        self.normals: np.ndarray | None = None
        self.flat = False
        self._rebuild()

    def _rebuild(self) -> None:
        if self.pair is not None and self.contact is not None:
            found = pair_facets.union_facets(*self.pair, self.points, self.contact)
            if found is not None:
                self.lam, self.normals = found
                return
        facets = supporting_facets(self.points)
        if facets is None:
            self.flat = True
        else:
            self.lam, self.normals = facets

    def add(self, new: np.ndarray, contact: np.ndarray | None = None) -> None:
        """Add points (with their contacts); on a Qhull failure the polytope (and its facets)
        stay as they were."""
        before = self.points, self.contact
        self.points = np.concatenate([self.points, new])
        if self.contact is not None and contact is not None:
            self.contact = np.concatenate([self.contact, contact])
        else:
            self.contact = None
        try:
            self._rebuild()
        except HullError:
            self.points, self.contact = before
            raise

    def nearest_facets(self, band: float, most: int) -> tuple[np.ndarray, np.ndarray]:
        """Distances and unit normals of the facets within ``band`` of the nearest (at most
        ``most``)."""
        assert self.lam is not None and self.normals is not None  # not flat: facets exist
        order = np.argsort(self.lam)[:most]
        order = order[self.lam[order] <= self.lam[order[0]] + band]
        return self.lam[order], self.normals[order]


def _first_polytope(
    g: Grasp, frames: Frames, model: Model = DEFAULT
) -> tuple[Atoms, _InnerHull | None, HullError | None]:
    """The first inner polytope: ``INITIAL_ANGLES`` circle points per contact and what the model
    adds to them (``model.first_atoms``); or the Qhull error."""
    contact, angle = _initial_angles(g.m, INITIAL_ANGLES)
    atoms = first_atoms(frames, contact, angle)
    pair = pair_maps(g.as_batch(), model) if atoms.group is None else None
    try:
        return atoms, _InnerHull(atoms.points(frames), pair, atoms.contact), None
    except HullError as exc:
        return atoms, None, exc


def _stalled(gaps: list[float], max_rounds: int, tol: float) -> str:
    """Why further rounds are futile, or ``""``: from round ``STALL_AFTER`` on, the gap of the last
    ``STALL_WINDOW`` rounds, extrapolated at its rate over the rounds left of
    ``min(max_rounds, STALL_HORIZON)``, stays above ``STALL_MARGIN * tol``.

    Ordinary grasps close in about 10 rounds at about 4x per round and never stop here.  The
    margin leaves room for a late speed-up: the stable example scaled by 1e6 shrinks its gap only
    6.7x over rounds 13-23, then closes at round 34.  A grasp whose nearest facets come in
    symmetric families shrinks its gap about 3x in 10 rounds and stops.
    """
    if len(gaps) < STALL_AFTER or not np.isfinite(gaps[-1 - STALL_WINDOW]):
        return ""
    horizon = min(max_rounds, STALL_HORIZON)
    rate = gaps[-1] / gaps[-1 - STALL_WINDOW]
    projected = gaps[-1] * rate ** ((horizon - len(gaps)) / STALL_WINDOW) if rate < 1 else gaps[-1]
    if projected <= STALL_MARGIN * tol:
        return ""
    return (
        f"the gap of {gaps[-1]:.3g} shrank only {1 / rate:.3g}x in the last {STALL_WINDOW} "
        "cutting-plane "
        f"rounds: at that rate {horizon} rounds cannot close it to {tol:g}"
    )


def _cutting_plane(
    g: Grasp,
    tol: float,
    floor: float,
    max_rounds: int,
    frames: Frames,
    first: tuple[Atoms, _InnerHull | None, HullError | None],
    model: Model = DEFAULT,
    probe: int = 0,
) -> Bracket | None:
    """Cutting planes on an inner polytope of exact points of ``S`` (``q`` near or above zero).

    ``first`` is ``_first_polytope``'s result; ``floor`` a lower bound on ``q`` known beforehand,
    used only up to 0: a positive lower bound is always the inscribed radius of the polytope
    whose points are returned as evidence (the best one seen, not necessarily the last: a
    rebuilt hull's facet slack can lower its radius by round-off), so that it re-checks.

    ``probe > 0``: None when the polytope does not hold the origin after ``probe`` rounds, or
    as soon as a support value ``upper <= 0`` shows that it never will (``first``'s polytope has
    then grown: build a new one for another attempt).
    """
    atoms, inner, error = first
    upper, direction = np.inf, None
    lower, rounds = min(floor, 0.0), 0

    def bracket(converged: bool, reason: str, method: str, rounds: int, kept: Atoms) -> Bracket:
        return Bracket(
            lower,
            upper,
            converged,
            reason,
            method,
            direction,
            kept.contact,
            kept.angle,
            rounds=rounds,
            inner_elevation=kept.elevation,
            inner_group=kept.group,
            model=model,
        )

    if inner is None:
        return bracket(False, str(error), "cutting-plane", 0, atoms)
    if inner.flat:
        upper, direction = _flat_upper(g, frames, inner.points)
        converged = upper - lower <= tol
        return bracket(converged, "" if converged else "flat wrench set", "flat", 0, atoms)
    gaps: list[float] = []
    evidence = len(inner.points)  # points of the polytope that gave ``lower`` (a prefix)
    n_points = len(inner.points)
    for rounds in range(1, max_rounds + 1):
        gap = upper - lower if np.isfinite(upper - lower) else np.inf
        radii, normals = inner.nearest_facets(min(0.5 * gap, 1.0), _facets_per_round(g, frames))
        h, new, new_atoms = support_cuts(frames, normals, radii)  # h: upper bounds on q
        best = int(np.argmin(h))
        if h[best] < upper:
            upper, direction = float(h[best]), normals[best]
        if float(radii[0]) > lower:
            lower, evidence = float(radii[0]), n_points
        if upper - lower <= tol:
            return bracket(True, "", "cutting-plane", rounds, atoms.prefix(evidence))
        if probe and lower <= 0 and (rounds >= probe or upper <= 0):
            return None  # not inside yet, or never (q <= upper <= 0): the caller goes on
        gaps.append(upper - lower)
        stalls = STALL_WIDE_FACES or not wide_faces(frames)
        stalled = _stalled(gaps, max_rounds, tol) if stalls else ""
        if stalled:
            return bracket(False, stalled, "cutting-plane", rounds, atoms.prefix(evidence))
        # keep the points that are new: not within DUPLICATE of a point already there or of an
        # earlier new one (each is compared only with the earlier ones)
        known = np.concatenate([inner.points, new])
        dist = np.linalg.norm(known[None, :, :] - new[:, None, :], axis=2)  # (new, known)
        dist[:, len(inner.points) :][np.triu_indices(len(new))] = np.inf
        fresh = np.min(dist, axis=1) > DUPLICATE if len(new) else np.zeros(0, dtype=bool)
        if not np.any(fresh):
            break
        try:
            inner.add(new[fresh], new_atoms.contact[fresh] if new_atoms.group is None else None)
        except HullError as exc:
            # the evidence stays the polytope whose checked facets gave ``lower``
            return bracket(False, str(exc), "cutting-plane", rounds, atoms.prefix(evidence))
        atoms = atoms.extend(new_atoms.select(fresh))
        n_points = len(inner.points)
    return bracket(
        False,
        f"{rounds} cutting-plane rounds left a gap of {upper - lower:.3g}",
        "cutting-plane",
        rounds,
        atoms.prefix(evidence),
    )


def exact_bracket(
    g: Grasp,
    tol: float = TOLERANCE,
    max_rounds: int = MAX_ROUNDS,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> Bracket:
    """``lower <= q <= upper``, ``upper - lower <= tol`` unless ``converged`` is False (``reason``).

    Parameters
    ----------
    g : Grasp
        One grasp (contacts and centre of mass in one length unit; inward normals).
    tol : float, default ``TOLERANCE`` (1e-6)
        The width ``> 0`` to close the bracket to (wrench units).
    max_rounds : int, default ``MAX_ROUNDS`` (100)
        Cutting-plane rounds (Qhull builds) before the bracket gives up (hard contacts under
        L1 stop earlier when their gap stalls: ``STALL_AFTER``).
    metric : {"L1", "Linf"}, default "L1"
        The metric (``model/``); ``q`` is its signed value.
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it.
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).

    Returns
    -------
    Bracket
        ``lower <= q <= upper`` with its evidence; ``converged`` False with a ``reason`` where
        it did not close (a Qhull failure on the inner polytope, a flat set, a stalled
        search, the round limit, a distance program that did not solve).

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp`` (a batch is refused: one grasp at a time).
    InvalidArgumentError
        ``tol`` not one finite number ``> 0``; ``max_rounds`` not an integer ``>= 1``; a bad
        ``metric``, ``torque_scale`` or ``model``; a torque scale that makes the wrench scale
        overflow.

    See Also
    --------
    certify : The bracket as a certificate that re-checks.
    upper_bound, quality_lower, quality_outer : Cheaper one-sided values.

    Notes
    -----
    ``q > 0`` is the inscribed radius of a convex body, not a convex program, so it is
    bracketed (module doc): below by the inscribed radius of an inner polytope whose vertices
    lie exactly in ``S``, above by the support value at the unit normal of its facet nearest
    the origin (any unit direction bounds ``q = min h``), refined by cutting planes as in
    [2]_ with the closed-form support points of Lemma 3.5 of [1]_.  ``q < 0`` (Lemma 3.7) is
    ``-dist(0, S)``, a convex program: its primal forces give ``q >= -|x|``, its dual direction
    ``q <= h(u)``.

    A grasp that the min-norm rejection proves unstable is bracketed by the SOCP distance;
    every other grasp by cutting planes.  The order keeps both common cases cheap: a short
    rejection (``QUICK_REJECT`` steps) first, then the first inner polytope, which for most
    stable grasps already holds the origin (then no pinch test or longer search is needed).
    While the inner polytope does not hold the origin,
    the min-norm method's point of ``S`` near the origin bounds ``q`` from below; in the end
    such a lower bound is taken from the SOCP distance's forces, which a check can re-verify.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.
    .. [2] Y. Zheng, "An efficient algorithm for a grasp quality measure", IEEE Transactions
       on Robotics 29(2), 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> br = gv.exact_bracket(g, tol=0.01)
    >>> br.converged, br.method, bool(br.width <= 0.01)
    (True, 'cutting-plane', True)
    >>> lo, hi = gv.quality_lower(g, 8), gv.quality_outer(g, 8)  # Q_8^- <= Q <= Q_8^+ too
    >>> bool(lo <= br.upper and br.lower <= hi)
    True
    >>> bool(np.isclose(gv.support_function(g, br.direction), br.upper))
    True
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    tol_arr = validate.number("tol", tol, positive=True)
    if tol_arr.ndim:
        raise InvalidArgumentError("tol", f"must be one number, got shape {tol_arr.shape}")
    tol = float(tol_arr)
    max_rounds = validate.integer("max_rounds", max_rounds)
    model = model_from(model, metric, torque_scale)
    return _bracket(g, tol, max_rounds, model)


def _bracket(g: Grasp, tol: float, max_rounds: int, model: Model) -> Bracket:
    frames = frames_of(g.as_batch(), model)
    # Most unstable grasps are rejected within a few Gilbert steps; a grasp that is not may be
    # stable, and then the first inner polytope (P ⊂ S) usually holds the origin: q > 0, no pinch,
    # no search.
    rejection = reject_unstable(g, max_iter=QUICK_REJECT, model=model)
    if rejection.unstable[0]:
        return _negative_bracket(g, frames, model, rejection.witness[0], tol)
    first = _first_polytope(g, frames, model)
    inner = first[1]
    if (
        inner is not None
        and not inner.flat
        and inner.lam is not None
        and float(np.min(inner.lam)) > 0
    ):
        result = _cutting_plane(g, tol, -np.inf, max_rounds, frames, first, model)
        assert result is not None  # no probe
        return result
    if PROBE_ROUNDS and inner is not None and not inner.flat:
        # Not rejected quickly and not inside yet: a few rounds usually put the origin inside
        # the polytope of a stable grasp (q > 0), and then the bracket goes on from there.
        result = _cutting_plane(
            g, tol, -np.inf, max_rounds, frames, first, model, probe=min(PROBE_ROUNDS, max_rounds)
        )
        if result is not None and result.lower > 0:  # a negative facet distance bounds nothing
            return result
        first = _first_polytope(g, frames, model)  # the probe grew the polytope: start again
    rejection = reject_unstable(g, max_iter=1000, model=model)
    if rejection.unstable[0]:
        return _negative_bracket(g, frames, model, rejection.witness[0], tol)
    pinch = pinch_support(g.as_batch(), model=model)
    if pinch.pinched[0] and pinch.h[0] <= 0.5 * tol:
        # q = 0 in closed form: the pinch forces balance (q >= -|G F| ~ 0) and u supports S at 0
        forces = pinch.forces[0]
        lower = 0.0 - float(np.linalg.norm(force_wrench(g, model, forces, None)))  # no -0.0
        # h(u) >= <u, G F> >= lower in exact arithmetic; at tiny scales round-off can put the
        # computed h(u) (e.g. -3e-203) below the computed lower end: the bracket stays ordered
        upper = max(_support(g, frames, pinch.direction[0]), lower)
        converged = upper - lower <= tol
        return Bracket(
            lower,
            upper,
            converged,
            "" if converged else "pinch bracket wider than tol",
            "pinch",
            direction=pinch.direction[0],
            forces=forces,
            model=model,
        )
    floor = float(rejection.q_lower[0]) if np.isfinite(rejection.q_lower[0]) else -np.inf
    result = _cutting_plane(g, tol, floor, max_rounds, frames, first, model)
    assert result is not None  # no probe
    if result.lower > 0:
        return result
    # The lower bound is not the inner polytope's: replace it by a re-checkable one.
    res = socp.distance_to_wrench_set(g, metric="L1", torque_scale=model.torque_scale)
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
            inner_elevation=result.inner_elevation,
            inner_group=result.inner_group,
            model=model,
        )
    assert res.forces is not None  # an optimal solve has forces
    forces, moments = into_cone_set(g, res.forces, res.extra.get("moments"))
    lower = -float(np.linalg.norm(force_wrench(g, model, forces, moments)))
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
        inner_elevation=result.inner_elevation,
        inner_group=result.inner_group,
        moments=moments,
        model=model,
    )


def _facets_per_round(g: Grasp, frames: Frames) -> int:
    """``FACETS_PER_ROUND``; ``FACETS_PER_ROUND_MODELS`` for bodies with wide flat or symmetric
    faces near the origin (``model.wide_faces``: soft fingers, Linf)."""
    return FACETS_PER_ROUND_MODELS if wide_faces(frames) else FACETS_PER_ROUND
