"""Certified minima over the sphere of ``h(u) / N(u)`` and ``h(u) - N(u)`` from an inner polytope.

``P ⊆ S`` with the origin inside and facets ``<x, u_F> <= b_F`` (``|u_F| = 1``, ``b_F > 0``), and a
norm ``N``:

- ``min_u h_S(u) / N(u) >= min_F b_F / N(u_F)`` (R.2 of ``docs/theory.md``: ``t B_N* ⊆ P`` iff
  ``t N(u_F) <= b_F`` for every facet, and ``h_{B_N*} = N``);
- ``min_{|u| = 1} h_S(u) - N(u) >= min_F b_F - N(u_F)`` when that is positive (R.3: the same with
  the norm ``N + t |.|``).

The polytope is refined by cutting planes (as ``bracket`` does for ``q``): the support point of
``S`` at the facet normal that attains the minimum is added, until the minimum found is within a
relative gap of the value ``h(u_F) / N(u_F)`` at a facet normal (an upper estimate, not a bound the
caller relies on).  The polytope's points are exact points of ``S`` named by their atoms
(``model.Atoms``), so ``recheck`` recomputes the bound from the grasp and the atoms with Qhull and
the closed forms alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import qhull
from .bracket import initial_angles
from .errors import HullError
from .model import Atoms, Frames, first_atoms, support_cuts
from .tolerances import tol

#: ``N(u)`` at unit directions ``(k, 6)``: ``(k,)``.
Norm = Callable[[np.ndarray], np.ndarray]
#: Circle points per contact in the first polytope (``bracket.INITIAL_ANGLES``).
INITIAL_ANGLES = 4
#: Cutting-plane rounds at most, and facets cut per round.
MAX_ROUNDS, FACETS_PER_ROUND = 40, 3
#: The refinement stops when the certified minimum is within this fraction of the estimate: the
#: bound's own looseness (R.1) is far larger, so closing further buys little.
RELATIVE_GAP = 0.002


@dataclass(frozen=True)
class PolytopeBound:
    """``quotient = min_F b_F / N(u_F)`` and ``difference = min_F b_F - N(u_F)`` over the facets of
    the polytope named by ``atoms`` (``-inf`` when the origin is not inside it), the facet normals
    attaining them, the upper estimate of the quotient, rounds and why it stopped."""

    quotient: float
    difference: float
    direction: np.ndarray
    estimate: float
    atoms: Atoms
    rounds: int
    reason: str


def _bounds(points: np.ndarray, norm: Norm) -> tuple[float, float, np.ndarray, np.ndarray]:
    """``(quotient, difference, b_F, u_F)`` of ``conv(points)``; ``-inf`` without the origin."""
    found = qhull.supporting(points)
    if found is None:
        return -np.inf, -np.inf, np.zeros(0), np.zeros((0, 6))
    lam, normals = found
    if float(np.min(lam)) <= 0:
        return -np.inf, -np.inf, lam, normals
    k = norm(normals)
    return float(np.min(lam / k)), float(np.min(lam - k)), lam, normals


def refine(frames: Frames, norm: Norm, max_rounds: int = MAX_ROUNDS) -> PolytopeBound:
    """Cutting planes on an inner polytope of ``frames``' set (one grasp) towards
    ``min_u h(u) / N(u)``; the bound returned is its best polytope's (re-checked by ``recheck``)."""
    m = frames.rows.shape[1]
    contact, angle = initial_angles(m, INITIAL_ANGLES)
    atoms = first_atoms(frames, contact, angle)
    points = atoms.points(frames)
    best = PolytopeBound(-np.inf, -np.inf, np.zeros(6), np.inf, atoms, 0, "")
    estimate, reason = np.inf, f"{max_rounds} rounds"
    for rounds in range(1, max_rounds + 1):
        try:
            quotient, difference, lam, normals = _bounds(points, norm)
        except HullError as exc:
            reason = str(exc)
            break
        if len(lam) == 0:
            reason = "the set is flat"
            break
        k = norm(normals)
        score = np.where(lam > 0, lam / k, lam)
        order = np.argsort(score)[:FACETS_PER_ROUND]
        if quotient > best.quotient:
            best = PolytopeBound(
                quotient, difference, normals[order[0]], estimate, atoms, rounds, ""
            )
        h, new, new_atoms = support_cuts(frames, normals[order], lam[order])
        estimate = min(estimate, float(np.min(h / k[order])))
        if best.quotient > 0 and estimate - best.quotient <= RELATIVE_GAP * estimate:
            reason = "closed"
            break
        if len(new) == 0:
            reason = "no support point cuts the nearest facets"
            break
        atoms, points = atoms.extend(new_atoms), np.concatenate([points, new])
    return PolytopeBound(
        best.quotient,
        best.difference,
        best.direction,
        estimate,
        best.atoms,
        best.rounds,
        reason,
    )


def recheck(frames: Frames, atoms: Atoms, norm: Norm) -> tuple[float, float]:
    """The polytope's ``(quotient, difference)`` recomputed from the grasp's frames and the atoms:
    exact points of the set, Qhull's checked facets (``qhull.supporting``) and the norm."""
    quotient, difference, _, _ = _bounds(atoms.points(frames), norm)
    return quotient, difference


def agrees(claimed: float, recomputed: float) -> bool:
    """A stored bound re-checks when it is at most the recomputed one, up to round-off."""
    if not np.isfinite(claimed):
        return bool(claimed < 0)
    return bool(claimed <= recomputed + tol.check * max(1.0, abs(recomputed)))


def facet_list(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The checked facets ``(b_F, u_F)`` of ``conv(points)`` (``qhull.supporting``), None when
    flat."""
    return qhull.supporting(points)
