"""The exact ``Q_l^-`` of a discretised wrench set by cutting planes on its support function.

``Q_l^-`` is the distance from the origin to the nearest facet of the discretised polytope
``P`` (Eq. 3); it needs only that facet, not all of them.  ``P``'s support function is a max
over points, cheap for any metric (L1: ``max_ij <w_ij, u>``; Linf: ``sum_i max(0, max_j <w_ij,
u>)``, without the ``(N + 1)^m`` Minkowski points).  The search (``docs/theory.md``, "Exact
``Q_l^-`` by cutting planes", C.1) keeps an inner polytope ``I ⊆ P`` spanned by support points
of ``P``; its nearest facet ``F`` (normal ``v``, distance ``b``) gives

    b = d(I) <= d(P) <= h_P(v),

so the search stops when ``h_P(v) - b`` is round-off (``tol.facet_gap``), with ``d(P) = b``;
otherwise the support points of the nearest facets' normals are added (several cuts a round)
and Qhull runs again on the few points of ``I``.  Where ``h_P(v) <= 0`` at a facet with
``b <= 0`` the origin is not inside ``P``: ``Q_l^- = 0``.

``nearest_facet`` answers for one grasp, or None when the search cannot (a flat inner
polytope, the round limit): the caller then runs Qhull on all of ``P`` (``classical``).  Its
values equal the full hull's to Qhull's round-off (tested to 1e-12 relative on every model);
the two Qhull calls see different point sets, so the last bits may differ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import qhull
from .errors import HullError
from .model import MetricRule
from .tolerances import tol

__all__ = [
    "FacetSearch",
    "discrete_support",
    "nearest_facet",
    "seed_directions",
    "worth_searching",
]

#: The search runs where it applies (``worth_searching``, the Linf polytope); False hands every
#: set to Qhull whole, as before the search existed (the benchmarks' baseline, measured in the
#: same run).
ENABLED = True
#: Rounds before the search gives up (the caller then runs Qhull on all of ``P``).
MAX_ROUNDS = 60
#: Support points added per round: those of the nearest facets whose gap is open.  Measured on
#: the stable grasps of D(2) (mu 1, l = 8): 8 cuts a round and a first polytope of the ``+-e_k``
#: support points alone keep the inner hulls smallest (about 31 points for hard contacts under
#: Linf, 22 for soft fingers under L1) and are the fastest of 2-24 cuts and 0-16 extra seed
#: directions; seeding with the contacts' points doubles the hulls and the time.
CUTS_PER_ROUND = 8
#: The union of the contacts' points is searched (rather than handed to Qhull whole) from this
#: many points and at least ``SEARCH_MIN_CONTACTS`` contacts: measured on D(2) (mu 1), three
#: soft fingers at l = 8 (78 points) take about a third of the full hull's time, while the hulls
#: of the hard contacts' 24 points, of 18 soft points (l = 4) and of two soft fingers' 52 points
#: (parallel jaws, whose small inner polytopes are nearly flat) are faster whole.
SEARCH_MIN_POINTS = 64
SEARCH_MIN_CONTACTS = 3
#: Fixed directions, besides ``+-e_k``, whose support points span the first inner polytope.
SEED_DIRECTIONS = 0


@dataclass(frozen=True)
class FacetSearch:
    """The nearest facet's distance (``Q_l^-``, unsigned), rounds and the inner polytope's size.

    What ``nearest_facet`` returns where the search answers.

    Attributes
    ----------
    value : float
        ``d(P) > 0`` or 0 when the origin is not interior to ``P`` (then a facet of the inner
        polytope with ``h_P(v) <= 0`` separates it), in the points' wrench units.
    normal : numpy.ndarray of shape (6,)
        The nearest facet's unit normal (zeros when ``value`` is 0).
    rounds : int
        Qhull builds of the inner polytope (at most ``MAX_ROUNDS``).
    points : int
        Points of the last inner polytope (distinct support points and seeds).

    See Also
    --------
    nearest_facet

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify.facet_search import discrete_support, nearest_facet
    >>> from graspq_verify.model import RULES, Model, contact_points
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> points = contact_points(g.as_batch(), Model(), 8)[0]  # (m, N, 6) = (3, 8, 6)
    >>> found = nearest_facet(points, None)
    >>> round(found.value, 6) == round(gv.quality_lower(g, 8), 6), found.normal.shape
    (True, (6,))
    >>> found.rounds <= 60 and found.points <= 24
    True
    """

    value: float
    normal: np.ndarray
    rounds: int
    points: int


def worth_searching(m: int, n_points: int) -> bool:
    """Whether the union of ``m`` contacts of ``n_points`` each is searched, not hulled whole
    (``SEARCH_MIN_POINTS``; never when ``ENABLED`` is False)."""
    return ENABLED and m >= SEARCH_MIN_CONTACTS and m * n_points >= SEARCH_MIN_POINTS


def seed_directions(count: int | None = None) -> np.ndarray:
    """``+-e_k`` and ``count`` fixed unit directions of R^6 (a seeded draw, the same each call)."""
    rng = np.random.default_rng(20261222)
    extra = rng.normal(size=(SEED_DIRECTIONS if count is None else count, 6))
    extra /= np.linalg.norm(extra, axis=1, keepdims=True)
    return np.concatenate([np.eye(6), -np.eye(6), extra])


def discrete_support(
    points: np.ndarray, rule: MetricRule | None, directions: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Support value and a support point of the discretised set ``P`` of one grasp.

    Parameters
    ----------
    points : numpy.ndarray of shape (m, N, 6)
        The grasp's contacts' discretised ``W_i`` (``N`` wrenches each, e.g.
        ``model.contact_points``).
    rule : MetricRule or None
        The metric whose set is ``P`` (``Model.rule``).  ``rule=None`` is the union of the
        points, ``P = conv(∪ W_i)``: the largest ``<w_ij, u>``.
    directions : numpy.ndarray of shape (k, 6)
        Directions ``u`` (not necessarily unit).

    Returns
    -------
    h : numpy.ndarray of shape (k,)
        ``h_P(u)`` (``rule.aggregate`` of ``h_i(u) = max_j <w_ij, u>``).
    support : numpy.ndarray of shape (k, 6)
        A point of ``P`` attaining ``h_P(u)`` where ``h_P(u) > 0`` (``rule.support``: the
        maximising point, or the sum over the contacts with ``h_i > 0``); elsewhere a point of
        ``P``.  For ``rule=None`` always a maximising point ``w_ij``.

    Notes
    -----
    The support function of a polytope is a maximum over its generators, so no hull is
    needed: ``max_ij <w_ij, u>`` for the union (L1), and, for the Linf polytope
    ``conv({0} ∪ P_1) ⊕ .. ⊕ conv({0} ∪ P_m)``, ``sum_i max(0, max_j <w_ij, u>)`` without its
    ``(N + 1)^m`` Minkowski points (``docs/theory.md``, C.1).

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify.facet_search import discrete_support, nearest_facet
    >>> from graspq_verify.model import RULES, Model, contact_points
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> points = contact_points(g.as_batch(), Model(), 8)[0]  # (m, N, 6) = (3, 8, 6)
    >>> h, x = discrete_support(points, None, np.eye(6))
    >>> h.round(4).tolist()
    [0.9209, 1.1008, 0.626, 0.4215, 0.5, 0.4975]
    >>> bool(np.allclose(np.einsum("kj,kj->k", x, np.eye(6)), h))  # the points attain h
    True
    >>> h, x = discrete_support(points, RULES["Linf"], np.eye(6))
    >>> h.round(4).tolist()
    [1.824, 1.6008, 1.4564, 0.8799, 0.994, 1.4575]

    Below the circular cones' ``support_function``, since ``P ⊆ S``:

    >>> h, _ = discrete_support(points, None, np.eye(6))
    >>> bool(np.all(h <= gv.support_function(g, np.eye(6))))
    True
    """
    dots = np.einsum("mjk,uk->umj", points, directions)  # (k, m, N)
    best = dots.argmax(axis=2)  # (k, m)
    per_contact = np.take_along_axis(dots, best[..., None], axis=2)[..., 0]
    if rule is None:
        contact = per_contact.argmax(axis=1)
        rows = np.arange(len(directions))
        return per_contact[rows, contact], points[contact, best[rows, contact]]

    def point_of(rows: np.ndarray, contact: np.ndarray) -> np.ndarray:
        return np.asarray(points[contact, best[rows, contact]])

    _, vertex = rule.support(per_contact, point_of)
    return np.asarray(rule.aggregate(per_contact)), vertex


def nearest_facet(
    points: np.ndarray,
    rule: MetricRule | None,
    seed: np.ndarray | None = None,
    diag: np.ndarray | None = None,
    scale: float | None = None,
) -> FacetSearch | None:
    """``Q_l^-`` of one grasp's discretised set by cutting planes (module doc; C.1).

    Parameters
    ----------
    points : numpy.ndarray of shape (m, N, 6)
        The grasp's contacts' discretised ``W_i`` (e.g. ``model.contact_points``).
    rule : MetricRule or None
        The metric whose set is searched (None: the union of the points,
        ``discrete_support``).
    seed : numpy.ndarray of shape (s, 6), optional
        Extra points of ``P`` for the first inner polytope (e.g. the contacts' points placed in
        the metric's set, ``rule.place``).
    diag : numpy.ndarray of shape (6,), optional
        Qhull's wrench scaling (``qhull.wrench_scaling``).
    scale : float, optional
        The points' norm as Qhull sees them (the stopping rule's unit); by default the
        largest norm of the first inner polytope's points.

    Returns
    -------
    FacetSearch or None
        The nearest facet's distance and normal (``value`` 0 when the origin is not interior
        to ``P``).  None where the search cannot answer (a flat inner polytope, a Qhull
        failure, a round that adds no new point, the round limit ``MAX_ROUNDS``): the caller
        runs Qhull on all of ``P``.  Always None when ``ENABLED`` is False.  Nothing is raised:
        a Qhull failure is a None.

    See Also
    --------
    discrete_support : The support function searched.
    graspq_verify.classical.hull_quality : Where the search is used.

    Notes
    -----
    ``Q_l^-`` is the distance from the origin to the nearest facet of ``P`` (Eq. 3 of [1]_).
    The first inner polytope ``I ⊆ P`` is spanned by the support points of ``+-e_k``
    (``seed_directions``) and ``seed``.  Each round, Qhull's least facet of ``I`` (unit normal
    ``v``, distance ``b``) gives ``b = d(I) <= d(P) <= h_P(v)`` when the origin is interior
    (``docs/theory.md``, C.1); the search stops with ``d(P) = b`` (0 where ``b <= 0``) when
    ``h_P(v) - b`` is within ``tol.facet_gap`` of ``scale``, and with 0 when ``b <= 0`` and
    ``h_P(v) <= 0`` (a hyperplane through or beyond the origin supports ``P``).  Otherwise the
    support points of up to ``CUTS_PER_ROUND`` nearest facets whose gap is open are added,
    which cuts those facets off.  The value equals the full hull's to Qhull's round-off (the
    two Qhull calls see different point sets).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify.facet_search import discrete_support, nearest_facet
    >>> from graspq_verify.model import RULES, Model, contact_points
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> points = contact_points(g.as_batch(), Model(), 8)[0]  # (m, N, 6) = (3, 8, 6)
    >>> found = nearest_facet(points, None)
    >>> round(found.value, 4), round(gv.quality_lower(g, 8), 4)
    (0.266, 0.266)
    >>> found = nearest_facet(points, RULES["Linf"])  # the Minkowski polytope, by support points
    >>> round(found.value, 4), round(gv.quality_lower(g, 8, metric="Linf"), 4)
    (0.6533, 0.6533)

    A grasp whose contacts all push from above: the origin is outside ``P``.

    >>> up = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])
    >>> above = contact_points(gv.Grasp(up, -up, 0.5).as_batch(), Model(), 8)[0]
    >>> found = nearest_facet(above, None)
    >>> found.value, bool(np.all(found.normal == 0))
    (0.0, True)
    """
    if not ENABLED:
        return None
    start = seed_directions()
    _, vertices = discrete_support(points, rule, start)
    inner = vertices if seed is None else np.concatenate([seed, vertices])
    if scale is None:
        scale = float(np.max(np.linalg.norm(inner, axis=1)))
    gap = tol.facet_gap * max(scale, tol.tiny)
    inner = _distinct(inner)
    for rounds in range(1, MAX_ROUNDS + 1):
        try:
            found = qhull.facets(inner, diag)
        except HullError:
            return None
        if found is None:
            return None
        order = np.argsort(found.offsets)
        near = order[: 8 * CUTS_PER_ROUND]
        h, support = discrete_support(points, rule, found.normals[near])
        b = found.offsets[near]
        if h[0] - b[0] <= gap:
            if b[0] <= 0:
                return FacetSearch(0.0, np.zeros(6), rounds, len(inner))
            return FacetSearch(float(b[0]), found.normals[near[0]], rounds, len(inner))
        if b[0] <= 0 and h[0] <= 0:  # a hyperplane through or beyond the origin supports P
            return FacetSearch(0.0, np.zeros(6), rounds, len(inner))
        upper = float(h.min())  # d(P) <= h_P(v) for every unit v
        open_ = (b < upper) & (h - b > gap)
        new = support[open_][:CUTS_PER_ROUND]
        grown = _distinct(np.concatenate([inner, new]))
        if len(grown) == len(inner):  # no new point: Qhull's facets are not P's to round-off
            return None
        inner = grown
    return None


def _distinct(points: np.ndarray) -> np.ndarray:
    return np.unique(points, axis=0)
