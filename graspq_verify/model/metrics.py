"""The metrics: how the contacts' wrench sets ``W_i`` are combined into the grasp's set.

- ``"L1"`` (the paper's ``S(g)``): ``S = conv(W_1 ∪ .. ∪ W_m)``, ``h_S = max_i h_i``; the normal
  forces sum to 1.
- ``"Linf"``: ``S_inf = conv({0} ∪ W_1) ⊕ .. ⊕ conv({0} ∪ W_m)``, ``h_inf = sum_i max(0, h_i)``;
  each normal force is at most 1.  ``0 ∈ S_inf`` always, so the signed value used by the library
  (``signed_support``) is ``max_i h_i`` where every ``h_i < 0`` and ``h_inf`` elsewhere
  (``docs/theory.md``, "Contact models").

Each metric is one ``MetricRule`` object in ``RULES``; the other layers call its methods and never
compare a metric's name.  A third metric is one more subclass registered in ``RULES`` (the user
guide's "Extending", ``docs/guide/extending.md``, shows one).

Examples
--------
>>> import numpy as np
>>> from graspq_verify.model.metrics import METRICS, RULES
>>> METRICS
('L1', 'Linf')
>>> h = np.array([[0.5, -0.25, 0.75]])  # h_i(u) of three contacts at one direction
>>> [float(RULES[name].aggregate(h)[0]) for name in METRICS]  # max_i h_i, sum_i max(0, h_i)
[0.75, 1.25]
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal, Protocol

import numpy as np

#: The metrics: ``"L1"`` (sum of normal forces at most 1) and ``"Linf"`` (each at most 1).
Metric = Literal["L1", "Linf"]
#: The built-in metrics' names, the paper's first: ``"L1"`` (``S = conv(W_1 ∪ .. ∪ W_m)``, the
#: normal forces sum to 1) and ``"Linf"`` (``S_inf``, the Minkowski sum of ``conv({0} ∪ W_i)``:
#: each normal force at most 1).  ``register`` adds a metric to ``RULES``, not to this tuple.
METRICS: tuple[Metric, ...] = ("L1", "Linf")

#: ``point_of(rows, contact)``: the support points ``(k, 6)`` of contact ``contact[j]`` for row
#: ``rows[j]`` (the contacts' own support points, ``Frames._point``).
PointOf = Callable[[np.ndarray, np.ndarray], np.ndarray]


def minkowski_points(points: np.ndarray) -> np.ndarray:
    """The Linf polytope's generators ``sum_i x_i``, ``x_i ∈ {0} ∪ P_i``: ``((N + 1)^m, 6)``.

    ``points`` is one grasp's ``(m, N, 6)``; ``conv`` of the result is
    ``conv({0} ∪ P_1) ⊕ .. ⊕ conv({0} ∪ P_m)``.
    """
    total = np.zeros((1, 6))
    for p in points:
        choice = np.concatenate([np.zeros((1, 6)), p])
        total = (total[:, None, :] + choice[None, :, :]).reshape(-1, 6)
    return total


class NormalForces(Protocol):
    """A program (a solver back-end's model) that can bound the contacts' normal forces."""

    def total_normal(self, with_origin: bool) -> Any:
        """``sum_i <F_i, n_i> = 1`` (``<= 1`` with the origin)."""
        ...

    def each_normal(self) -> Any:
        """``<F_i, n_i> <= 1`` for every contact."""
        ...


class MetricRule:
    """One metric's operations, as the layers need them (the base class states the contract).

    ``grouped``: an evidence point of the set is a sum of atoms over distinct contacts (one
    group per point) rather than one atom.  ``holds_origin``: the set always contains the
    origin, so ``conv({0} ∪ set)`` is the set itself.  ``decided_by_l1``: the facet margins are
    positive exactly where the L1 ones are, and the signed value is the L1 one elsewhere (the
    hull computes the L1 margins first).
    """

    name: Metric
    #: Other spellings ``check_metric`` accepts (lower case).
    aliases: tuple[str, ...] = ()
    grouped: bool = False
    holds_origin: bool = False
    decided_by_l1: bool = False

    def aggregate(self, per_contact: np.ndarray) -> np.ndarray:
        """The set's support value from the contacts' ``h_i`` (last axis): unsigned."""
        raise NotImplementedError

    def support(self, per_contact: np.ndarray, point_of: PointOf) -> tuple[np.ndarray, np.ndarray]:
        """The signed support value ``(k,)`` from ``per_contact`` ``(k, m)`` and a support point
        (a subgradient of the value) ``(k, 6)``."""
        raise NotImplementedError

    def place(self, points: np.ndarray, contact: np.ndarray) -> np.ndarray:
        """The points of the metric's set that points ``(k, 6)`` of the contacts' ``W_i``
        (``contact`` ``(k,)``) stand for: themselves for L1 and Linf (every ``W_i`` lies in
        both sets); a metric that scales the ``W_i`` scales them here."""
        return points

    def total(self, per_contact: np.ndarray) -> np.ndarray:
        """Lemma 3.2's error of the set from the contacts' errors ``(n, m)`` (non-negative)."""
        raise NotImplementedError

    def polytope_size(self, m: int, n_points: int) -> int:
        """Number of points Qhull gets for one grasp of ``m`` contacts of ``n_points`` each."""
        raise NotImplementedError

    def polytope(self, points: np.ndarray) -> np.ndarray:
        """Qhull's input for one grasp's discretised contacts ``(m, N, 6)``."""
        raise NotImplementedError

    def normalise(self, program: NormalForces, with_origin: bool = False) -> Any:
        """The metric's constraint on the normal forces, added to ``program`` (the SOCPs)."""
        raise NotImplementedError

    def own_polytope(self, l1: np.ndarray) -> np.ndarray:
        """The grasps (indices) whose facet margin needs the metric's own polytope, given the
        L1 polytope's signed margins ``l1`` (none for L1: the union is its polytope)."""
        raise NotImplementedError

    def own_margins(self, own: np.ndarray, l1: np.ndarray, signed: bool) -> np.ndarray:
        """The margins of the grasps in ``own_polytope`` from Qhull's signed margins ``own`` of
        the metric's polytope (and the L1 ones ``l1`` of the same grasps)."""
        raise NotImplementedError

    def from_l1(self, l1: np.ndarray, signed: bool) -> np.ndarray:
        """The margins of the grasps not in ``own_polytope``, from the L1 ones (signed when
        ``decided_by_l1``; for L1, as ``facet_margins`` returned them)."""
        raise NotImplementedError

    def drop_count(self, m: int) -> int:
        """How many times the largest drop of one contact's ``h_i(u)`` the set's support value
        can lose when every contact's drops at most that much (``docs/theory.md``, R.3): the
        robustness layer's worst-case value over a box.  A metric without the bound raises."""
        raise NotImplementedError


class L1(MetricRule):
    """``S = conv(∪ W_i)``: the paper's metric."""

    name: Metric = "L1"

    def aggregate(self, per_contact: np.ndarray) -> np.ndarray:
        return np.asarray(per_contact.max(axis=-1))

    def support(self, per_contact: np.ndarray, point_of: PointOf) -> tuple[np.ndarray, np.ndarray]:
        """``max_i h_i`` and the support point of the first maximising contact (Algorithm 1)."""
        best = np.argmax(per_contact, axis=1)
        rows = np.arange(len(per_contact))
        return per_contact[rows, best], point_of(rows, best)

    def total(self, per_contact: np.ndarray) -> np.ndarray:
        return np.asarray(per_contact.max(axis=1))

    def polytope_size(self, m: int, n_points: int) -> int:
        return m * n_points

    def polytope(self, points: np.ndarray) -> np.ndarray:
        return points.reshape(-1, points.shape[-1])

    def normalise(self, program: NormalForces, with_origin: bool = False) -> Any:
        return program.total_normal(with_origin)

    def own_polytope(self, l1: np.ndarray) -> np.ndarray:
        return np.zeros(0, dtype=np.intp)

    def own_margins(self, own: np.ndarray, l1: np.ndarray, signed: bool) -> np.ndarray:
        return own if signed else np.maximum(own, 0.0)

    def from_l1(self, l1: np.ndarray, signed: bool) -> np.ndarray:
        return l1

    def drop_count(self, m: int) -> int:
        """A max of the ``h_i`` drops by at most the largest drop."""
        return 1


class Linf(MetricRule):
    """``S_inf = ⊕ conv({0} ∪ W_i)``: every normal force at most 1."""

    name: Metric = "Linf"
    aliases = ("l∞", "inf", "l_inf")
    grouped = True
    holds_origin = True
    decided_by_l1 = True

    def aggregate(self, per_contact: np.ndarray) -> np.ndarray:
        return np.asarray(np.maximum(per_contact, 0.0).sum(axis=-1))

    def support(self, per_contact: np.ndarray, point_of: PointOf) -> tuple[np.ndarray, np.ndarray]:
        """``sum_i max(0, h_i)`` and the sum of the support points of the contacts with
        ``h_i > 0``; where every ``h_i <= 0``, the L1 value and point (the signed extension)."""
        best = np.argmax(per_contact, axis=1)
        rows = np.arange(len(per_contact))
        h_max = per_contact[rows, best]
        positive = per_contact > 0
        h = np.where(positive, per_contact, 0.0).sum(axis=1)
        point = np.zeros((len(per_contact), 6))
        for i in range(per_contact.shape[1]):
            on = positive[:, i]
            if np.any(on):
                p = point_of(rows, np.full(len(per_contact), i))
                point[on] += p[on]
        none = ~positive.any(axis=1)
        if np.any(none):
            h[none] = h_max[none]
            point[none] = point_of(rows, best)[none]
        return h, point

    def total(self, per_contact: np.ndarray) -> np.ndarray:
        return np.asarray(per_contact.sum(axis=1))

    def polytope_size(self, m: int, n_points: int) -> int:
        return (n_points + 1) ** m

    def polytope(self, points: np.ndarray) -> np.ndarray:
        return minkowski_points(points)

    def normalise(self, program: NormalForces, with_origin: bool = False) -> Any:
        """Each normal force at most 1 (the set holds the origin: ``with_origin`` changes
        nothing)."""
        return program.each_normal()

    def own_polytope(self, l1: np.ndarray) -> np.ndarray:
        """Where the L1 margin is positive: elsewhere the origin is on or outside both sets."""
        return np.flatnonzero(l1 > 0)

    def own_margins(self, own: np.ndarray, l1: np.ndarray, signed: bool) -> np.ndarray:
        """``S ⊆ S_inf``: never below the L1 margin (positive where the own polytope is used)."""
        return np.maximum(own, l1)

    def from_l1(self, l1: np.ndarray, signed: bool) -> np.ndarray:
        """The signed extension: the L1 value where it is ``<= 0`` (its positive part unsigned)."""
        return l1.copy() if signed else np.maximum(l1, 0.0)

    def drop_count(self, m: int) -> int:
        """``max(0, .)`` is 1-Lipschitz: each of the ``m`` terms drops by at most its own drop."""
        return m


#: Every metric's rule, by name (``register`` adds one).
RULES: dict[str, MetricRule] = {"L1": L1(), "Linf": Linf()}


def register(rule: MetricRule) -> MetricRule:
    """Make ``rule`` a metric every layer accepts by its ``name`` (``Model(metric=name)``).

    The built-in metrics are ``METRICS``; a registered one reaches the closed forms, Qhull and
    the evidence through its methods (``docs/guide/extending.md`` shows one).  Returns the rule.
    """
    if not isinstance(rule, MetricRule) or not isinstance(getattr(rule, "name", None), str):
        raise TypeError("register takes a MetricRule with a name")
    RULES[rule.name] = rule
    return rule


def polytope_size(m: int, n_points: int, metric: Metric) -> int:
    """Number of points Qhull gets for one grasp: ``m N`` (L1) or ``(N + 1)^m`` (Linf)."""
    return RULES[metric].polytope_size(m, n_points)
