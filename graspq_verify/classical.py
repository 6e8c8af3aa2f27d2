"""The classical quality ``Q_l^-`` (Ferrari–Canny) by Qhull on the ``m * l`` edge wrenches.

``S_l^-(g) = conv{w_i(f_ij)}`` (Section II).  scipy's Qhull writes each facet ``k`` as
``normal_k . x + offset_k <= 0`` with a unit normal, so ``lambda_k = -offset_k`` (Eq. 3) and

    Q_l^-(g) = max(0, min_k lambda_k)          (signed variant: min_k lambda_k).

The circumscribed polygons (``mu / cos(pi / l)``) give an outer polytope ``S_l^+ ⊇ S`` and,
through the same code, ``Q_l^+ >= Q`` (Lemma 3.1's counterpart); its signed value is ``>= q``.

Degenerate input is handled before Qhull sees it: a wrench set of affine rank < 6 (one or two
contacts, an antipodal pinch) has no interior, so ``Q_l^- = 0``; its signed value is computed
inside its affine hull.  A Qhull error on near-degenerate input is retried with other options
and never reaches the caller.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, overload

import numpy as np

from . import facet_search, pair_facets, qhull, validate
from .cones import check_edges
from .errors import InvalidArgumentError
from .grasp import AnyGrasp, Grasp, GraspBatch, as_batch
from .model import (
    Metric,
    MetricRule,
    Model,
    check_scale,
    contact_maps,
    contact_points,
    kind_parts,
    model_from,
)
from .qhull import roundoff_scale, scaled_equations, wrench_scaling
from .threads import thread_map
from .tolerances import tol

__all__ = [
    "HullResult",
    "facet_margins",
    "hull_quality",
    "polytope_wrenches",
    "quality_lower",
    "paired_margins",
    "quality_outer",
    "roundoff_scale",
    "searched_margins",
    "scaled_equations",
    "thread_map",
    "wrench_scaling",
]

#: Affine rank: singular values of the centred wrench points below this fraction of the
#: largest count as zero.  A set that flat has an inscribed radius of at most its smallest
#: singular value (``<= RANK_TOLERANCE * s_max``), so calling it ``Q = 0`` errs by no more.
RANK_TOLERANCE = tol.rank
#: Facet distances within this fraction of the largest wrench norm (as Qhull sees it, after
#: ``wrench_scaling``: ``roundoff_scale``) are Qhull round-off
#: (a pinch with ``q = 0`` otherwise comes out as ``+-1e-16``) and are reported as 0.
ROUNDOFF = tol.roundoff
#: The Qhull retry policy (``qhull.OPTIONS``).
QHULL_OPTIONS = qhull.OPTIONS
#: Most Minkowski-sum points per grasp for the naive Linf hull, ``(N + 1)^m``: Qhull's time in
#: 6-D grows fast with them (3 hard contacts, l = 8: 729 points, 0.4 s; 4 contacts: 6561
#: points, 6 s; 3 soft fingers, l = 8: 19683 points, 18 s).  Beyond it ``exact_bracket`` gives
#: ``Q_inf`` to 1e-6 from support points alone.
MAX_POLYTOPE_POINTS = 20_000


@dataclass(frozen=True)
class HullResult:
    """Per-grasp facet margin ``min_k lambda_k`` (or its positive part) and how it was obtained.

    What ``hull_quality`` and ``facet_margins`` return, one entry per grasp of the batch.

    Attributes
    ----------
    value : numpy.ndarray of shape (n,)
        The facet margin ``min_k lambda_k`` of the polytope, or its positive part
        ``max(0, min_k lambda_k)`` unless a signed value was asked for (a wrench magnitude: the
        unit of the forces, torques in the contacts' units times the torque scale).
    rank : numpy.ndarray of int, shape (n,)
        The affine rank of the wrench points (at most 6).  For Linf, the rank of the L1
        polytope, which decides whether the Linf one is full-dimensional around the origin.
    method : numpy.ndarray of str (object), shape (n,)
        How the value was obtained: ``"qhull"`` (default options), ``"qhull:<options>"`` after a
        retry, ``"flat"`` (rank < 6: no Qhull call in 6-D, ``Q = 0``; for Linf, the L1
        polytope's), ``"cutting-plane"`` (the nearest facet found by ``facet_search``) or
        ``"pair"`` (two soft fingers in closed form, ``pair_facets``).

    See Also
    --------
    hull_quality, facet_margins

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> res = gv.hull_quality(gv.GraspBatch([c, c[[0, 1, 1]]], [-c, -c[[0, 1, 1]]], 0.5))
    >>> res.value.round(4).tolist(), res.rank.tolist(), res.method.tolist()
    ([0.266, 0.0], [6, 5], ['qhull', 'flat'])
    """

    value: np.ndarray
    rank: np.ndarray
    method: np.ndarray


def polytope_wrenches(
    g: AnyGrasp,
    edges: int,
    circumscribed: bool = False,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> np.ndarray:
    """The discretised contact wrench sets as one point array per grasp, ``(n, m * N, 6)``.

    The vertices ``w_i(f_ij)`` of ``S_l^-`` (or of the outer ``S_l^+``) for hard contacts;
    ``model.contact_points`` for soft fingers (``N`` points per contact).  For Linf these are the
    sets ``P_i`` whose ``conv({0} ∪ P_i)`` are summed (``model.minkowski_points``).  A batch
    mixing grasps with and without torsion has two point counts: pass its parts
    (``model.split_by_kind``).
    """
    batch = as_batch(g)
    mod = model_from(model, metric, torque_scale)
    check_scale(batch, mod)
    w = contact_points(batch, mod, edges, circumscribed)  # (n, m, N, 6)
    return w.reshape(len(batch), -1, 6)


def _min_facet_distance(
    points: np.ndarray, origin: np.ndarray, diag: np.ndarray | None = None
) -> tuple[float | None, str]:
    """``min_k lambda_k`` of ``conv(points)`` seen from ``origin`` (``qhull.facets``: every option
    set of the retry policy).

    Returns ``(value, method)``, or ``(None, "flat")`` when Qhull finds the input flat.
    """
    found = qhull.facets(points, diag)
    if found is None:
        return None, "flat"
    lam = found.offsets - found.normals @ origin
    return float(lam.min()), found.method


def _flat_signed_distance(points: np.ndarray, rank: int) -> float:
    """Signed facet margin of a polytope of affine rank < 6, computed inside its affine hull.

    In R^6 the polytope is bounded by its facets within the affine hull ``A`` and by the two
    sides of ``A`` itself; the latter contribute ``-dist(0, A)``.  The result is ``<= 0``.
    """
    mean = points.mean(axis=0)
    if rank == 0:
        return -float(np.linalg.norm(mean))
    _, _, vt = np.linalg.svd(points - mean, full_matrices=False)
    basis = vt[:rank]
    local = (points - mean) @ basis.T
    origin = -mean @ basis.T
    off_plane = float(np.linalg.norm(-mean - origin @ basis))
    inner: float | None
    if rank == 1:
        inner = float(min(origin[0] - local[:, 0].min(), local[:, 0].max() - origin[0]))
    else:
        inner, method = _min_facet_distance(local, origin)
        if inner is None:  # flatter than our rank estimate: one dimension less
            return _flat_signed_distance(points, rank - 1)
    return min(inner, -off_plane)


def _hull_input(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What every margin path needs of point sets ``(n, N, 6)``: Qhull's wrench scaling, the
    affine ranks of the scaled points and the round-off scale."""
    diag = wrench_scaling(points)
    return diag, _affine_ranks(points * diag[:, None, :]), roundoff_scale(points, diag)


def _affine_ranks(points: np.ndarray) -> np.ndarray:
    sv = np.linalg.svd(points - points.mean(axis=1, keepdims=True), compute_uv=False)
    return np.sum(sv > RANK_TOLERANCE * sv[:, :1], axis=1)


def hull_quality(
    g: AnyGrasp,
    edges: int = 8,
    signed: bool = False,
    circumscribed: bool = False,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> HullResult:
    """Facet margins of ``S_l^-`` (or ``S_l^+``) for every grasp of a batch, rank and method.

    The engine of ``quality_lower`` and ``quality_outer``, with the rank and the method of
    each grasp kept.

    Parameters
    ----------
    g : Grasp or GraspBatch
        One grasp or ``n`` grasps (contacts and centre of mass in one length unit; inward
        normals; per-contact ``mu`` and soft-finger ``torsion`` come from the grasp).
    edges : int, default 8
        The discretisation ``l``: edges of each friction pyramid (``3 <= l <= 256``); a soft
        finger is sampled at the same ``l`` (``model.unit_points``).
    signed : bool, default False
        Return ``min_k lambda_k`` itself (negative when the origin is outside the polytope;
        for a flat set, its signed value inside its affine hull) instead of its positive part.
    circumscribed : bool, default False
        Use the outer polytope ``S_l^+ ⊇ S`` (``mu / cos(pi / l)``; a soft finger's samples
        scaled by ``1 / unit_inradius``) instead of the inscribed ``S_l^-``.
    workers : int, optional
        Threads for the batch (None: one per core).
    progress : callable, optional
        Called with the number of grasps finished, as they finish (e.g. ``tqdm.update``).
    metric : {"L1", "Linf"}, default "L1"
        The metric (``Model``); ``"L1"`` is the paper's.
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it (the contacts' units when 1).
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).

    Returns
    -------
    HullResult
        ``value`` (shape ``(n,)``, also for one grasp), ``rank`` and ``method`` per grasp.

    Raises
    ------
    InvalidArgumentError
        ``edges`` not an integer in ``[3, 256]``; a bad ``metric``, ``torque_scale`` or
        ``model`` (or ``model`` together with the other two); a torque scale that makes the
        wrench scale overflow; ``workers`` not an integer ``>= 1``; for Linf, a grasp whose
        Minkowski polytope needs more than ``MAX_POLYTOPE_POINTS`` points where the
        cutting-plane search did not close (named ``edges``).
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.
    HullError
        Qhull failed on full-rank input under every option set (``qhull.OPTIONS``).

    See Also
    --------
    quality_lower, quality_outer : The values alone.
    facet_margins : The same on wrench points given directly.

    Notes
    -----
    Qhull writes each facet ``k`` of ``conv(points)`` as ``normal_k . x + offset_k <= 0`` with a
    unit normal, so ``lambda_k = -offset_k`` is the origin's distance from the facet's plane
    (Eq. 3 of [1]_) and ``Q_l^- = max(0, min_k lambda_k)``.

    L1: Qhull on the union of the contacts' points (two soft fingers: every facet in closed
    form, ``pair_facets``, ``docs/theory.md`` C.2; unsigned, three or more contacts with many
    points: the nearest facet by cutting planes, ``facet_search``, C.1).  Linf: the L1
    polytope decides first (its margin is ``> 0`` exactly when the Linf polytope's is: both
    contain the origin in their interior iff the points' cone is all of R^6); where it is, the
    nearest facet of the Minkowski polytope by cutting planes, or Qhull on the ``(N + 1)^m``
    Minkowski-sum points (``MAX_POLYTOPE_POINTS``).  Signed Linf values are the L1 ones where
    those are ``<= 0`` (``model/``: the signed extension).

    A wrench set of affine rank < 6 has no interior: its unsigned value is 0 (``method``
    ``"flat"``).
    Margins within ``ROUNDOFF`` of the largest wrench norm are Qhull round-off and reported as
    0.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    A stable three-finger grasp and a flat one (two of its contacts coincide):

    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> batch = gv.GraspBatch([c, c[[0, 1, 1]]], [-c, -c[[0, 1, 1]]], 0.5)
    >>> res = gv.hull_quality(batch, 8, signed=True)
    >>> res.value.round(4).tolist(), res.method.tolist()
    ([0.266, -0.0576], ['qhull', 'flat'])

    Two soft fingers (a parallel jaw) are solved in closed form:

    >>> jaw = gv.Grasp([[0, 0.03, 0], [0, -0.03, 0]], [[0, -1, 0], [0, 1, 0]], 0.5, torsion=0.01)
    >>> res = gv.hull_quality(jaw, 8)
    >>> round(float(res.value[0]), 5), res.method.tolist()
    (0.00958, ['pair'])
    """
    edges = check_edges(edges)
    batch = as_batch(g)
    mod = model_from(model, metric, torque_scale)
    check_scale(batch, mod)
    rule = mod.rule
    n = len(batch)
    value, rank = np.zeros(n), np.zeros(n, dtype=int)
    method = np.empty(n, dtype=object)
    for idx in kind_parts(batch):  # the kinds are sampled apart (their point counts differ)
        part = batch if len(idx) == n else batch.subset(idx)
        points = contact_points(part, mod, edges, circumscribed)  # (k, m, N, 6)
        union = points.reshape(len(part), -1, 6)
        want_signed = signed or rule.decided_by_l1
        maps = (
            contact_maps(part, mod, edges, circumscribed)
            if pair_facets.applies(points.shape[1], edges)
            else None
        )
        if maps is not None:
            res = paired_margins(union, maps, edges, circumscribed, want_signed, workers, progress)
        elif want_signed or not facet_search.worth_searching(*points.shape[1:3]):
            res = facet_margins(union, want_signed, workers, progress)
        else:
            res = searched_margins(points, workers, progress)
        value[idx], rank[idx], method[idx] = res.value, res.rank, res.method
        value[idx] = _own_margins(rule, points, res.value, signed, workers)
    return HullResult(value, rank, method)


def _own_margins(
    rule: MetricRule, points: np.ndarray, l1: np.ndarray, signed: bool, workers: int | None
) -> np.ndarray:
    """The metric's facet margins from the L1 ones (``facet_margins`` of the union), with the
    metric's own polytope where it asks for it (Linf: where the L1 margin is positive).

    The own polytope's nearest facet comes from the cutting-plane search
    (``facet_search.nearest_facet``); Qhull runs on all of its points only where the search
    cannot answer or finds the origin not interior (``MAX_POLYTOPE_POINTS``).
    """
    size = rule.polytope_size(points.shape[1], points.shape[2])
    closed = rule.own_polytope(l1)
    out = rule.from_l1(l1, signed)

    def one(k: int) -> float:
        grasp = points[closed[k]]
        contact = np.repeat(np.arange(grasp.shape[0]), grasp.shape[1])
        diag = wrench_scaling(rule.place(grasp.reshape(-1, grasp.shape[-1]), contact))
        scaled = bool(np.any(diag != 1.0))
        found = facet_search.nearest_facet(grasp, rule, diag=diag if scaled else None)
        # a positive value is the signed one too; else the origin is not interior and the
        # signed margin needs every facet
        if found is not None and found.value > 0:
            return _roundoff_own(rule, grasp, found.value, diag)
        if size > MAX_POLYTOPE_POINTS:
            raise InvalidArgumentError(
                "edges",
                f"the naive {rule.name} hull needs {size} points per grasp (N = "
                f"{points.shape[2]} per contact, m = {points.shape[1]}), beyond "
                f"{MAX_POLYTOPE_POINTS}, and the cutting-plane search did not close; use fewer "
                "edges, or exact_bracket / certify (support points only)",
            )
        sums = rule.polytope(grasp)
        return float(facet_margins(sums[None], signed=True, workers=1).value[0])

    values = thread_map(one, len(closed), workers)
    if len(closed):
        out[closed] = rule.own_margins(np.array(values, dtype=float), l1[closed], signed)
    return out


def _roundoff_own(rule: MetricRule, grasp: np.ndarray, value: float, diag: np.ndarray) -> float:
    """``facet_margins``' round-off rule on a cutting-plane value: 0 within ``ROUNDOFF`` of the
    own polytope's largest point norm (as Qhull would see it).  The sum of the contacts' largest
    norms bounds that norm, so the polytope's points are formed only when the value is that
    close to 0."""
    bound = float(np.sum(np.max(np.linalg.norm(grasp * diag, axis=-1), axis=-1)))
    if value > ROUNDOFF * bound:
        return value
    sums = rule.polytope(grasp)
    return 0.0 if value <= ROUNDOFF * float(roundoff_scale(sums[None])[0]) else value


def facet_margins(
    points: np.ndarray,
    signed: bool = False,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
    roundoff: bool = True,
) -> HullResult:
    """``min_k lambda_k`` of ``conv(points[i])`` for wrench point sets ``(n, N, 6)``.

    The core of ``hull_quality``: Qhull on each point set, as given.

    Parameters
    ----------
    points : numpy.ndarray of shape (n, N, 6)
        ``N`` wrenches (force, then torque) per grasp, e.g. ``polytope_wrenches``.
    signed : bool, default False
        Return ``min_k lambda_k`` itself (negative when the origin is outside the hull; for a
        set of affine rank < 6, its signed margin inside its affine hull, ``<= 0``) instead of
        its positive part.
    workers : int, optional
        Threads for the batch (None: one per core).
    progress : callable, optional
        Called with the number of point sets finished, as they finish.
    roundoff : bool, default True
        Report margins within ``ROUNDOFF`` of the largest wrench norm as 0.  ``roundoff=False``
        keeps Qhull's raw value where it lies within ``ROUNDOFF`` of zero (what an
        implementation without that rule reports: a pinch's ``+-1e-16``); only the reports use
        it.

    Returns
    -------
    HullResult
        ``value``, ``rank`` and ``method`` (``"qhull"``, ``"qhull:<options>"`` or ``"flat"``)
        per point set.

    Raises
    ------
    InvalidArgumentError
        ``workers`` not an integer ``>= 1``.
    HullError
        Qhull failed on full-rank input under every option set (``qhull.OPTIONS``).

    Notes
    -----
    Qhull writes each facet as ``normal_k . x + offset_k <= 0`` with a unit normal, so
    ``lambda_k = -offset_k`` (Eq. 3 of [1]_).  The points are rescaled per coordinate before
    Qhull sees them (``wrench_scaling``) and the rank is measured on the rescaled points
    (``RANK_TOLERANCE``); a set of rank < 6, or one Qhull finds flat, gets no 6-D hull.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> from graspq_verify.classical import facet_margins
    >>> cube = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T  # [-1, 1]^6
    >>> res = facet_margins(np.stack([cube, cube + 3.0]), signed=True, workers=1)
    >>> res.value.round(6).tolist(), res.rank.tolist()
    ([1.0, -2.0], [6, 6])
    """
    diag, ranks, scale = _hull_input(points)
    scaled = np.any(diag != 1.0, axis=1)
    origin = np.zeros(6)

    def one(i: int) -> tuple[float, str]:
        if ranks[i] >= 6:
            value, method = _min_facet_distance(points[i], origin, diag[i] if scaled[i] else None)
            if value is not None:
                return value, method
            rank, method = 5, "flat"
        else:
            rank, method = int(ranks[i]), "flat"
        return (_flat_signed_distance(points[i], rank) if signed else 0.0), method

    out = thread_map(one, len(points), workers, progress)
    value = np.array([v for v, _ in out], dtype=float)
    if roundoff:
        value[np.abs(value) <= ROUNDOFF * scale] = 0.0
    if not signed:
        value = np.maximum(value, 0.0)
    return HullResult(value, ranks, np.array([m for _, m in out], dtype=object))


def searched_margins(
    points: np.ndarray,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> HullResult:
    """``facet_margins`` (unsigned) of the union of the contacts' points ``(n, m, N, 6)``, the
    nearest facet found by cutting planes (``facet_search``, method ``"cutting-plane"``) and
    Qhull on all the points only where the search cannot answer.  The same rank test and
    round-off rule as ``facet_margins``; the values equal its to Qhull's round-off."""
    union = points.reshape(len(points), -1, 6)
    diag, ranks, scale = _hull_input(union)
    scaled = np.any(diag != 1.0, axis=1)
    origin = np.zeros(6)

    def one(i: int) -> tuple[float, str]:
        if ranks[i] < 6:
            return 0.0, "flat"
        d = diag[i] if scaled[i] else None
        found = facet_search.nearest_facet(points[i], None, diag=d, scale=float(scale[i]))
        if found is not None:
            return found.value, "cutting-plane"
        value, method = _min_facet_distance(union[i], origin, d)
        return (0.0, "flat") if value is None else (value, method)

    out = thread_map(one, len(points), workers, progress)
    value = np.array([v for v, _ in out], dtype=float)
    value[np.abs(value) <= ROUNDOFF * scale] = 0.0
    return HullResult(np.maximum(value, 0.0), ranks, np.array([m for _, m in out], dtype=object))


def paired_margins(
    union: np.ndarray,
    maps: tuple[np.ndarray, np.ndarray, np.ndarray],
    edges: int,
    circumscribed: bool,
    signed: bool = False,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> HullResult:
    """``facet_margins`` of two soft fingers' union ``(n, 2 N, 6)`` by the closed form
    (``pair_facets``, method ``"pair"``; ``maps`` from ``model.contact_maps``), with Qhull where
    it does not solve or, for a signed value, where the origin is not interior (the closed form
    is the least facet distance there too, but the signed margins of flat sets are Qhull's
    affine-hull ones).  The same round-off rule as ``facet_margins``."""
    e, m, _ = maps
    found = pair_facets.pair_margins(e, m, union, pair_facets.unit_faces(edges, circumscribed))
    diag, ranks, scale = _hull_input(union)
    value = found.value.copy()
    method = np.full(len(union), "pair", dtype=object)
    rest = ~found.solved | (ranks < 6) | (signed & ~(value > ROUNDOFF * scale))
    if progress is not None and np.any(~rest):
        progress(int(np.sum(~rest)))
    if np.any(rest):
        other = facet_margins(union[rest], signed, workers, progress)
        value[rest], method[rest] = other.value, other.method
    done = ~rest
    value[done & (np.abs(value) <= ROUNDOFF * scale)] = 0.0
    if not signed:
        value = np.maximum(value, 0.0)
    return HullResult(value, ranks, method)


def _scalar_or_array(g: AnyGrasp, values: np.ndarray) -> float | np.ndarray:
    return float(values[0]) if isinstance(g, Grasp) else values


@overload
def quality_lower(
    g: Grasp,
    edges: int = 8,
    signed: bool = False,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> float: ...


@overload
def quality_lower(
    g: GraspBatch,
    edges: int = 8,
    signed: bool = False,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> np.ndarray: ...


def quality_lower(
    g: AnyGrasp,
    edges: int = 8,
    signed: bool = False,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> float | np.ndarray:
    """``Q_l^-(g) = max(0, min_k lambda_k)`` over the inscribed discretisation (Section II, Eq. 3).

    The classical Ferrari–Canny value: the radius of the largest ball about the origin inside
    ``S_l^-(g)``, the convex hull of the ``m * l`` edge wrenches.  Batches are evaluated on a
    thread pool.

    Parameters
    ----------
    g : Grasp or GraspBatch
        One grasp or ``n`` grasps (contacts and centre of mass in one length unit; inward
        normals).
    edges : int, default 8
        The discretisation ``l``: edges of each inscribed friction pyramid (``3 <= l <= 256``).
    signed : bool, default False
        Return ``min_k lambda_k`` (negative when the origin is outside ``S_l^-``; not a bound on
        ``q`` then).
    workers : int, optional
        Threads for a batch (None: one per core).
    metric : {"L1", "Linf"}, default "L1"
        The metric (``model/``); ``"L1"`` is the paper's.
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it (the contacts' units when 1).
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).  Soft
        fingers and per-contact ``mu`` come from the grasp.

    Returns
    -------
    float or numpy.ndarray of shape (n,)
        ``Q_l^-`` (a float for a ``Grasp``, one value per grasp for a batch), in wrench units.

    Raises
    ------
    InvalidArgumentError
        ``edges`` not an integer in ``[3, 256]``; ``signed`` not a bool; a bad ``metric``,
        ``torque_scale``, ``model`` or ``workers``; a torque scale that makes the wrench scale
        overflow; for Linf, a Minkowski polytope beyond ``MAX_POLYTOPE_POINTS`` points where
        the cutting-plane search did not close (named ``edges``).
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.
    HullError
        Qhull failed on full-rank input under every option set.

    See Also
    --------
    quality_outer : The upper value ``Q_l^+ >= Q``.
    hull_quality : The same with rank and method per grasp.
    exact_bracket : ``Q`` itself, bracketed to a tolerance.

    Notes
    -----
    ``S_l^-(g) ⊆ S(g)`` (the pyramids are inscribed in the friction cones), so
    ``Q_l^- <= Q``, and Lemma 3.2 of [1]_ bounds the loss: ``Q - Q_l^- <= Err(r, l) =
    mu (1 + r)(1 - cos(pi / l))`` (``error_bound``; ``error_bounds`` for other models).
    Computed by ``hull_quality`` (module doc: rank < 6 is ``Q_l^- = 0`` without Qhull).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> round(gv.quality_lower(g, 4), 4), round(gv.quality_lower(g, 8), 4)
    (0.2141, 0.266)
    >>> round(gv.quality_lower(g, 8, metric="Linf"), 4)
    0.6533
    >>> batch = gv.GraspBatch([c, c[[0, 1, 1]]], [-c, -c[[0, 1, 1]]], 0.5)
    >>> gv.quality_lower(batch, 8, signed=True).round(4).tolist()
    [0.266, -0.0576]
    """
    flag = validate.flag("signed", signed)
    result = hull_quality(
        g, edges, flag, False, workers, metric=metric, torque_scale=torque_scale, model=model
    )
    return _scalar_or_array(g, result.value)


@overload
def quality_outer(
    g: Grasp,
    edges: int = 8,
    signed: bool = False,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> float: ...


@overload
def quality_outer(
    g: GraspBatch,
    edges: int = 8,
    signed: bool = False,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> np.ndarray: ...


def quality_outer(
    g: AnyGrasp,
    edges: int = 8,
    signed: bool = False,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> float | np.ndarray:
    """``Q_l^+ >= Q`` from the circumscribed discretisation (``mu / cos(pi / l)``; a soft
    finger's samples scaled by ``1 / unit_inradius``), by the same code as ``quality_lower``.

    Parameters
    ----------
    g : Grasp or GraspBatch
        One grasp or ``n`` grasps (contacts and centre of mass in one length unit; inward
        normals).
    edges : int, default 8
        The discretisation ``l``: edges of each circumscribed pyramid (``3 <= l <= 256``).
    signed : bool, default False
        Return ``min_k lambda_k`` of ``S_l^+`` (``>= q``) instead of its positive part.
    workers : int, optional
        Threads for a batch (None: one per core).
    metric : {"L1", "Linf"}, default "L1"
        The metric (``model/``).
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it.
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).

    Returns
    -------
    float or numpy.ndarray of shape (n,)
        ``Q_l^+`` (a float for a ``Grasp``, one value per grasp for a batch), in wrench units.

    Raises
    ------
    InvalidArgumentError
        As ``quality_lower``: a bad ``edges``, ``signed``, ``metric``, ``torque_scale``,
        ``model`` or ``workers``, a torque scale that overflows, or the Linf point limit.
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.
    HullError
        Qhull failed on full-rank input under every option set.

    See Also
    --------
    quality_lower : The inscribed value ``Q_l^- <= Q``.

    Notes
    -----
    ``S(g) ⊆ S_l^+(g)``, so the inscribed radius can only grow: ``Q <= Q_l^+`` (the
    counterpart of Lemma 3.1 of [1]_); the signed value is ``>= q`` (outside, every facet
    margin is at least ``-dist(0, S_l^+) >= -dist(0, S)``).  With ``quality_lower`` it brackets
    ``Q`` without a solver: ``Q_l^- <= Q <= Q_l^+``.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> round(gv.quality_lower(g, 8), 4), round(gv.quality_outer(g, 8), 4)
    (0.266, 0.2891)
    """
    flag = validate.flag("signed", signed)
    result = hull_quality(
        g, edges, flag, True, workers, metric=metric, torque_scale=torque_scale, model=model
    )
    return _scalar_or_array(g, result.value)
