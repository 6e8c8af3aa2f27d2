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

    ``value`` is ``d(P) > 0`` or 0 when the origin is not interior to ``P`` (then a facet of
    the inner polytope with ``h_P(v) <= 0`` separates it).  ``normal`` is the nearest facet's
    unit normal (zeros when ``value`` is 0).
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

    ``points`` are its contacts' discretised ``W_i`` ``(m, N, 6)``, ``directions`` ``(k, 6)``.
    Returns ``h_P(u)`` ``(k,)`` (``rule.aggregate`` of ``h_i(u) = max_j <w_ij, u>``) and a point
    of ``P`` ``(k, 6)`` attaining it where ``h_P(u) > 0`` (``rule.support``: the maximising
    point, or the sum over the contacts with ``h_i > 0``); elsewhere a point of ``P``.
    ``rule=None`` is the union of the points, ``P = conv(∪ W_i)``: the largest ``<w_ij, u>``.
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

    ``points`` ``(m, N, 6)``; ``rule``, the metric whose set is searched (None: the union of
    the points, ``discrete_support``); ``seed``, extra points of ``P`` for the first inner
    polytope (e.g. the contacts' points placed in the metric's set, ``rule.place``); ``diag``,
    Qhull's wrench scaling (``qhull.wrench_scaling``); ``scale``, the points' norm as Qhull
    sees them (the stopping rule's unit).  Returns None where the search cannot answer (the
    caller runs Qhull on all of ``P``), always when ``ENABLED`` is False.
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
