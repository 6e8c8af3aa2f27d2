"""``Q_l^-`` of two soft fingers in closed form: every facet of ``conv(P_1 ∪ P_2)`` by formula.

A parallel jaw with soft fingers (Dex-Net's grasps) has two contacts whose discretised sets are
affine images of one 3-polytope ``U`` (``model.contact_maps``): ``P_i = e_i + M_i U``.  A facet
of ``P = conv(P_1 ∪ P_2)`` (``docs/theory.md``, C.2) touches both sets, in faces ``F_1, F_2``
of dimensions ``(2, 2)``, ``(3, 1)`` or ``(1, 3)``; its normal ``u`` then solves a linear system
fixed by the faces: ``M_1^T u`` and ``M_2^T u`` are non-negative multiples of facet normals of
``U`` (or 0, or in an edge's normal cone) and ``h_1(u) = h_2(u)``.  Each pair of ``U``'s facets
(and each edge beside a whole ``P_i``) gives one candidate normal in closed form, and
``Q_l^-`` is the least support value ``h_P(u) / |u|`` over the candidates: no Qhull call, all
grasps at once.  The least candidate's facet is then refitted through the points it touches
(the same hyperplane, to round-off of the points themselves).

``pair_margins`` answers where the map ``u -> (M_1^T u, M_2^T u)`` has rank 6 or 5 (two soft
fingers of this model always give rank 5: C.2); elsewhere it says it did not solve, and the
caller runs Qhull.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from . import qhull
from .errors import HullError
from .model import unit_inradius, unit_points
from .tolerances import tol

__all__ = [
    "ENABLED",
    "PairResult",
    "UnitFaces",
    "applies",
    "faces_of",
    "pair_margins",
    "union_facets",
    "unit_faces",
]

#: The closed form runs on two soft fingers; False hands them to Qhull, as before it existed
#: (the benchmarks' baseline, measured in the same run).
ENABLED = True
#: Edge counts up to this take the closed form: its candidates grow like the square of the
#: sampled ball's facets (l = 8: 32 facets, about 1100 candidates; l = 16: 128, about 17 000),
#: Qhull on the 2 N points only like N.
MOST_EDGES = 16
#: Grasps are taken in chunks of at most this many (candidate, point) products (about 160 MB
#: of doubles for the support values), so a large batch does not hold them all at once.
CHUNK_ELEMENTS = 20_000_000


@dataclass(frozen=True)
class UnitFaces:
    """The facets ``<normals_k, s> <= offsets_k`` of ``conv(U)`` (unit normals, ``(F, 3)``) and
    its edges as pairs of adjacent facets ``(E, 2)``."""

    normals: np.ndarray
    offsets: np.ndarray
    edges: np.ndarray


@dataclass(frozen=True)
class PairResult:
    """Per grasp: the least facet distance (signed: ``<= 0`` when the origin is not interior)
    and whether the closed form applied (``solved``; elsewhere ``value`` is NaN)."""

    value: np.ndarray
    solved: np.ndarray


def applies(m: int, edges: int) -> bool:
    """Whether grasps of ``m`` contacts at ``edges`` take the closed form: two contacts
    (``model.soft_pairs`` / ``model.contact_maps`` then say whether both are soft fingers), at
    ``MOST_EDGES`` or fewer, while ``ENABLED``."""
    return ENABLED and m == 2 and edges <= MOST_EDGES


@cache
def unit_faces(edges: int, circumscribed: bool = False) -> UnitFaces:
    """Facets and edges of the soft finger's sampled ball ``conv(unit_points(l, soft=True))``
    (scaled by ``1 / unit_inradius`` when circumscribed): Qhull's triangles merged by plane,
    two facets adjacent when they share two of the points.

    Parameters
    ----------
    edges : int
        The discretisation ``l >= 3`` (``model.unit_points``: rings of ``l`` points and the
        two poles).
    circumscribed : bool, default False
        Scale the samples by ``1 / unit_inradius(l, soft=True)``: their hull then contains the
        unit ball (the outer discretisation of ``quality_outer``).

    Returns
    -------
    UnitFaces
        ``normals`` ``(F, 3)`` (unit), ``offsets`` ``(F,)`` (``<normals_k, s> <= offsets_k`` on
        the hull) and ``edges`` ``(E, 2)``, the pairs of adjacent facets; read-only arrays.  The
        result is cached per argument pair (``functools.cache``): the same object each call.

    Raises
    ------
    InvalidArgumentError
        ``edges`` not an integer ``>= 3``.

    Notes
    -----
    The faces of ``U`` are the input of C.2's closed forms (``docs/theory.md``): each pair of
    facets, and each edge beside a whole ``P_i``, gives one candidate facet normal of
    ``conv(P_1 ∪ P_2)``.  Qhull triangulates the hull; triangles whose planes agree to 9
    digits are one facet.

    Examples
    --------
    >>> from graspq_verify.pair_facets import unit_faces
    >>> faces = unit_faces(8)
    >>> faces.normals.shape, faces.edges.shape, round(float(faces.offsets.min()), 4)  # inradius
    ((32, 3), (56, 2), 0.8629)
    >>> round(float(unit_faces(8, circumscribed=True).offsets.min()), 12)  # the unit ball inside
    1.0
    >>> unit_faces(8) is faces
    True
    """
    s = np.array(unit_points(edges, True))
    if circumscribed:
        s = s / unit_inradius(edges, True)
    faces = faces_of(s)
    if faces is None:  # the sampled ball is never flat
        raise AssertionError("the soft finger's samples span R^3")
    return faces


def faces_of(s: np.ndarray, merged: bool = True) -> UnitFaces | None:
    """Facets and edges of ``conv(s)`` for points ``s`` ``(N, 3)`` (``UnitFaces``, read-only
    arrays): Qhull's triangles merged by plane (planes that agree to ``tol.facet_touch``), two
    facets adjacent when they share two of the points.  None when the points are flat.

    ``merged=False`` keeps Qhull's triangles and their neighbours across each edge: two
    neighbours in one plane then make a pair that is not an edge of the hull.  C.2 still
    holds (each facet's normal is a triangle's, each edge of the hull lies between two
    triangles of different facets; an extra pair only adds a candidate), at a quarter of the
    cost for the bracket's small, changing sets."""
    found = qhull.facets(s, exact=True)
    if found is None:
        return None
    if not merged and found.neighbors is not None:
        k = np.repeat(np.arange(len(found.normals)), 3)
        other = found.neighbors.ravel()
        pairs = np.stack([k, other], axis=1)[k < other]
        for arr in (found.normals, found.offsets, pairs):
            arr.setflags(write=False)
        return UnitFaces(found.normals, found.offsets, pairs)
    planes = np.concatenate([found.normals, found.offsets[:, None]], axis=1)
    keys = np.round(planes / tol.facet_touch)
    _, first = np.unique(keys, axis=0, return_index=True)
    normals, offsets = found.normals[np.sort(first)], found.offsets[np.sort(first)]
    on = np.abs(s @ normals.T - offsets) <= tol.facet_touch  # (N, F): the points on each facet
    shared = on.T.astype(int) @ on.astype(int)  # (F, F)
    a, b = np.nonzero(np.triu(shared >= 2, k=1))
    pairs = np.stack([a, b], axis=1)
    for arr in (normals, offsets, pairs):
        arr.setflags(write=False)
    return UnitFaces(normals, offsets, pairs)


def pair_margins(
    e: np.ndarray, maps: np.ndarray, points: np.ndarray, faces: UnitFaces
) -> PairResult:
    """The least facet distance of ``conv(P_1 ∪ P_2)`` per grasp, by C.2's closed forms.

    Parameters
    ----------
    e : numpy.ndarray of shape (n, 2, 6)
        The offsets ``e_i`` of the two contacts' sets (``model.contact_maps``).
    maps : numpy.ndarray of shape (n, 2, 6, 3)
        The linear maps ``M_i`` (``model.contact_maps``).
    points : numpy.ndarray of shape (n, 2 N, 6)
        The union of the two sets' points, ``e_i + M_i s`` for the unit points ``s`` whose
        facets are ``faces``.
    faces : UnitFaces
        ``unit_faces(l, circumscribed)`` of the same discretisation.

    Returns
    -------
    PairResult
        ``value`` ``(n,)``: the least facet distance (signed: ``<= 0`` when the origin is not
        interior), in the points' wrench units; ``solved`` ``(n,)``: whether the closed form
        applied (rank 6, or rank 5 with ``T != 0``); ``value`` is NaN elsewhere, where the
        caller runs Qhull.  Nothing is raised.

    See Also
    --------
    unit_faces : The facets of ``U``.
    graspq_verify.classical.hull_quality : Where the closed form is used (method ``"pair"``).

    Notes
    -----
    ``docs/theory.md``, C.2.  With ``P_i = e_i + M_i U`` and ``L u = (M_1^T u, M_2^T u)``, a
    facet of ``P`` touches both sets, in faces of dimensions ``(2, 2)``, ``(3, 1)`` or
    ``(1, 3)``; its normal makes ``M_1^T u`` and ``M_2^T u`` non-negative multiples of facet
    normals of ``U`` (or 0, or in an edge's normal cone) with ``h_1(u) = h_2(u)``, which fixes
    ``u`` through the pseudo-inverse of ``L`` (and, on rank 5, the kernel's multiple).  The
    claim: where ``L`` has rank 6, or rank 5 with ``T = <e_1 - e_2, kappa> != 0`` (``kappa``
    spanning its kernel: the parallel jaw), every facet normal is among the candidates, so the
    least ``h_P(u) / |u|`` over them is ``d(P) = Q_l^-`` (Eq. 3 of [1]_) when ``0 ∈ int P`` and
    ``<= 0`` otherwise.

    Every candidate's value is a support value ``h_P(u) / |u|`` (an upper bound of the least
    one, whatever round-off does to ``u``); C.2 proves that the candidates hold every facet
    normal.  The sign tests keep a candidate in doubt (within ``tol.roundoff``), and the least
    candidate's facet is refitted through the points it touches; the smaller of the two
    support values is kept.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    Two parallel jaws with soft fingers (``mu`` 0.5 and 1, torsion 0.01), 3 cm from the centre:

    >>> import graspq_verify as gv
    >>> from graspq_verify.classical import facet_margins
    >>> from graspq_verify.model import Model, contact_maps, contact_points
    >>> from graspq_verify.pair_facets import pair_margins, unit_faces
    >>> jaws = gv.GraspBatch([[[0, 0.03, 0], [0, -0.03, 0]]] * 2, [[[0, -1, 0], [0, 1, 0]]] * 2,
    ...                      [0.5, 1.0], torsion=0.01)
    >>> e, maps, _ = contact_maps(jaws, Model(), 8)
    >>> union = contact_points(jaws, Model(), 8).reshape(2, -1, 6)  # (n, 2 N, 6)
    >>> res = pair_margins(e, maps, union, unit_faces(8))
    >>> res.solved.tolist(), res.value.round(6).tolist()
    ([True, True], [0.009581, 0.00989])
    >>> facet_margins(union, workers=1).value.round(6).tolist()  # Qhull on the same points
    [0.009581, 0.00989]
    """
    candidates = len(faces.normals) ** 2 + 2 * len(faces.edges)
    step = max(1, CHUNK_ELEMENTS // (candidates * points.shape[1]))
    parts = [
        _pair_chunk(e[k : k + step], maps[k : k + step], points[k : k + step], faces)
        for k in range(0, len(e), step)
    ]
    if not parts:
        return PairResult(np.zeros(0), np.zeros(0, dtype=bool))
    return PairResult(
        np.concatenate([p.value for p in parts]), np.concatenate([p.solved for p in parts])
    )


def _pair_chunk(
    e: np.ndarray, maps: np.ndarray, points: np.ndarray, faces: UnitFaces
) -> PairResult:
    """``pair_margins`` on one chunk of grasps (all arrays at once)."""
    unit, h, solved = _candidates(e, maps, points, faces, faces)
    n = len(e)
    best = np.argmin(h, axis=1)
    rows = np.arange(n)
    value = np.minimum(h[rows, best], _refit(points, unit[rows, best], h[rows, best]))
    solved &= np.isfinite(value)
    return PairResult(np.where(solved, value, np.nan), solved)


def _candidates(
    e: np.ndarray, maps: np.ndarray, points: np.ndarray, faces1: UnitFaces, faces2: UnitFaces
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """C.2's candidate normals of ``conv(P_1 ∪ P_2)`` with ``P_i = e_i + M_i U_i`` (``faces1``,
    ``faces2``: the facets of ``conv(U_1)`` and ``conv(U_2)``): unit normals ``(n, C, 6)``,
    their support values over ``points`` ``(n, C)`` (inf where a sign test or a zero length
    drops the candidate), and whether the closed form applies ``(n,)`` (the rank test)."""
    n = len(e)
    nt = np.swapaxes(np.concatenate([maps[:, 0], maps[:, 1]], axis=-1), -1, -2)  # z = nt u
    left, sv, right = np.linalg.svd(nt)
    big = sv > tol.rank * sv[:, :1]
    nullity = 6 - big.sum(axis=1)
    inverse = np.divide(1.0, sv, out=np.zeros_like(sv), where=big)
    pinv = np.einsum("nji,nj,nkj->nik", right, inverse, left)
    kappa, y = right[:, -1, :], left[:, :, -1]  # the kernel of nt and of its transpose
    delta = e[:, 0] - e[:, 1]
    t = np.einsum("ni,ni->n", delta, kappa)
    scale = np.max(np.linalg.norm(points, axis=-1), axis=-1)
    solved = (nullity == 0) | ((nullity == 1) & (np.abs(t) > tol.rank * scale))
    t = np.where(np.abs(t) > 0, t, 1.0)
    nu1, nu2 = faces1.normals, faces2.normals
    p = nu1 @ np.swapaxes(pinv[:, :, :3], -1, -2)  # (n, F1, 6): M_1^T p_f = nu_f, M_2^T p_f = 0
    q = nu2 @ np.swapaxes(pinv[:, :, 3:], -1, -2)  # (n, F2, 6): M_1^T q_f = 0, M_2^T q_f = nu_f
    a_ = np.einsum("nfi,ni->nf", p, delta) + faces1.offsets  # h_1 - h_2 along p_f (+ kernel)
    b_ = np.einsum("nfi,ni->nf", q, delta) - faces2.offsets
    rank5 = (nullity == 1)[:, None]
    # the ratio of the two multiples: h_1 = h_2 (rank 6), or the image's constraint (rank 5)
    r1 = np.where(rank5, np.einsum("nj,fj->nf", y[:, :3], nu1), a_)
    r2 = np.where(rank5, np.einsum("nj,fj->nf", y[:, 3:], nu2), b_)

    def kernel(mult1: np.ndarray, h1: np.ndarray, mult2: np.ndarray, h2: np.ndarray) -> np.ndarray:
        """The kernel's multiple that makes ``h_1 = h_2`` on the rank-5 map (0 on rank 6)."""
        shape = (n,) + (1,) * (mult1.ndim - 1)
        return np.where(rank5.reshape(shape), -(mult1 * h1 + mult2 * h2) / t.reshape(shape), 0.0)

    # (2, 2): M_1^T u = alpha_1 nu_a, M_2^T u = alpha_2 nu_b
    al1, al2 = np.abs(r2)[:, None, :], np.abs(r1)[:, :, None]
    tau = kernel(al1, a_[:, :, None], al2, b_[:, None, :])
    u22 = (
        al1[..., None] * p[:, :, None]
        + al2[..., None] * q[:, None, :]
        + tau[..., None] * kappa[:, None, None]
    )
    ok22 = _opposite(r1[:, :, None], r2[:, None, :])

    def edge(
        r: np.ndarray, h: np.ndarray, base: np.ndarray, edges: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(3, 1)`` (``r = R2``, ``h = B``, ``base = q``, ``U_2``'s edges: ``M_1^T u = 0``) or
        ``(1, 3)`` (``R1``, ``A``, ``p``, ``U_1``'s): the other map's image in the normal cone
        of the edge between facets ``i`` and ``j``; the candidates and their sign tests."""
        i, j = edges[:, 0], edges[:, 1]
        be_i, be_j = np.abs(r[:, j]), np.abs(r[:, i])
        tau_e = kernel(be_i, h[:, i], be_j, h[:, j])
        u_e = be_i[..., None] * base[:, i] + be_j[..., None] * base[:, j]
        return u_e + tau_e[..., None] * kappa[:, None], _opposite(r[:, i], r[:, j])

    u31, ok31 = edge(r2, b_, q, faces2.edges)
    u13, ok13 = edge(r1, a_, p, faces1.edges)
    u = np.concatenate([u22.reshape(n, -1, 6), u31, u13], axis=1)
    ok = np.concatenate([ok22.reshape(n, -1), ok31, ok13], axis=1)
    length = np.linalg.norm(u, axis=-1)
    ok &= length > tol.tiny
    unit = u / np.where(ok, length, 1.0)[..., None]
    h = np.max(unit @ np.swapaxes(points, -1, -2), axis=-1)  # (n, candidates)
    return unit, np.where(ok, h, np.inf), solved


def union_facets(
    e: np.ndarray, maps: np.ndarray, points: np.ndarray, contact: np.ndarray, most: int = 64
) -> tuple[np.ndarray, np.ndarray] | None:
    """The facet distances and unit normals of ``conv(points)`` for one grasp of two soft fingers
    whose points are ``e_i + M_i s`` (any ``s`` per point: the bracket's inner polytope), by C.2's
    closed forms on the faces of ``conv(U_i)``, ``U_i`` the points' ``s`` of contact ``i``.

    Parameters
    ----------
    e : numpy.ndarray of shape (2, 6)
        The offsets ``e_i`` (``model.pair_maps``).
    maps : numpy.ndarray of shape (2, 6, 3)
        The maps ``M_i``.
    points : numpy.ndarray of shape (k, 6)
        The polytope's points.
    contact : numpy.ndarray of shape (k,)
        The contact (0 or 1) of each point.
    most : int, default 64
        How many of the candidates nearest the origin are returned.

    Returns
    -------
    tuple of numpy.ndarray or None
        Distances ``(F,)``, ascending (signed: the least is ``<= 0`` when the origin is not
        interior), and unit normals ``(F, 6)`` of the ``most`` candidates of C.2 with the least
        values (every facet is a candidate; one that is not a facet carries its support value,
        which is no less than the least facet distance when the origin is interior), equal
        normals once.  The first is lowered by twice the points' distance ``delta`` from the
        images (round-off: the closed form is exact for the projected points, and each support
        value moves by at most ``delta``).  None where the closed form does not apply:
        ``ENABLED`` is False, a point is farther than ``tol.roundoff`` of the points' scale from
        ``e_i + M_i R^3``, a ``conv(U_i)`` is flat or Qhull fails on it, the map's rank test
        fails (C.2), or the points do not span ``R^6``; the caller runs Qhull.

    Notes
    -----
    ``docs/theory.md``, C.2 (two polytopes ``U_1``, ``U_2``): every facet normal of
    ``conv(P_1 ∪ P_2)`` is a candidate and every candidate's value is a support value, so the
    least value is the inscribed radius ``d(P)`` when ``0 ∈ int P``.  The least candidate is
    refitted through the points it touches (``_refit``), as in ``pair_margins``.
    """
    if not ENABLED:
        return None
    points = np.asarray(points, dtype=float)
    scale = float(np.max(np.abs(points)))
    centred = points - points.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if len(sv) < 6 or not sv[5] > tol.rank * sv[0]:
        return None
    faces = []
    off = 0.0  # how far the points are from the two images (their round-off)
    for i in (0, 1):
        offset = points[contact == i] - e[i]
        s = np.linalg.lstsq(maps[i], offset.T, rcond=None)[0].T  # (k_i, 3)
        if len(s) < 4:
            return None
        off = max(off, float(np.max(np.linalg.norm(s @ maps[i].T - offset, axis=1))))
        try:
            found = faces_of(s, merged=False)
        except HullError:
            return None
        if found is None:
            return None
        faces.append(found)
    if off > tol.roundoff * scale:
        return None
    unit, h, solved = _candidates(e[None], maps[None], points[None], faces[0], faces[1])
    if not solved[0]:
        return None
    value, normal = h[0], unit[0]
    if len(value) > most:
        near = np.argpartition(value, most)[:most]
        value, normal = value[near], normal[near]
    order = np.argsort(value, kind="stable")
    value, normal = value[order], normal[order]
    finite = np.isfinite(value)
    value, normal = value[finite], normal[finite]
    _, first = np.unique(np.round(normal / tol.facet_touch), axis=0, return_index=True)
    first = np.sort(first)
    value, normal = value[first], normal[first]
    if len(value) == 0:
        return None
    value[0] = min(value[0], float(_refit(points[None], normal[:1], value[:1])[0]))
    # C.2 is exact for the points' projections onto the images, each within ``off`` of its
    # point: the candidates' support values and the projected hull's radius move by <= off each
    value[0] -= 2.0 * off
    return value, normal


def _opposite(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``x y <= 0`` with room for round-off: a candidate kept in doubt costs nothing (its value
    is a support value), one dropped in error could be the nearest facet."""
    room = tol.roundoff * np.max(np.abs(x)) * np.max(np.abs(y))
    return np.asarray(x * y <= room)


def _refit(points: np.ndarray, normal: np.ndarray, value: np.ndarray) -> np.ndarray:
    """The support value along the hyperplane refitted through the points within round-off of
    ``<normal, x> = value`` (the facet's vertices): the least right singular vector of the
    centred touching points (other rows zeroed), oriented like ``normal``."""
    dots = np.einsum("npj,nj->np", points, normal)
    scale = np.max(np.abs(points), axis=(1, 2))
    touch = dots >= (value - tol.facet_touch * scale)[:, None]
    count = touch.sum(axis=1)
    mean = np.einsum("np,npj->nj", touch, points) / np.maximum(count, 1)[:, None]
    centred = (points - mean[:, None]) * touch[..., None]
    _, _, vt = np.linalg.svd(centred)
    fit = vt[:, -1] * np.sign(np.einsum("nj,nj->n", vt[:, -1], normal))[:, None]
    refit = np.max(np.einsum("npj,nj->np", points, fit), axis=1)
    return np.where(count >= 6, refit, value)
