"""The adversary: a concrete grasp near ``g`` that is not force closure (the radius's upper end).

``g'`` is not force closure as soon as one unit ``u`` has ``h_i(u; g') <= 0`` for every contact,
and each ``h_i`` depends on contact ``i`` alone, so for a fixed ``u`` the cheapest such ``g'`` in
the paper's distance is found contact by contact (R.4 of ``docs/theory.md``):

    rho*(g) = min_u  sum_i c_i(u),   c_i(u) = min { d_i : h_i(u; n'_i, r'_i) <= 0 }.

``c_i(u)`` is bounded above by the cheaper of two closed-form moves (``model.normal_moves``: the
shortest turn of the normal; ``model.offset_moves``: the shortest shift of the contact), and the
sum is minimised over ``u`` by a seeded local search started at the directions where the
certified bound is least (the facet normals that attain it): the descent direction comes from the
closed forms, not from finite differences.  Each move pushes ``h_i(u)`` to
``-tol.counterexample_margin`` times the wrench scale, so the grasp built is not force closure
with room to spare; the caller certifies it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ..bounds import grasp_distance
from ..errors import GraspqError
from ..grasp import Grasp, GraspBatch
from ..model import Model
from ..model.perturbation import (
    budget_moves,
    contact_gradients,
    contact_values,
    normal_moves,
    offset_moves,
)
from ..model.scale import arms, wrench_scale
from ..tolerances import tol

#: Directions tried per step of the local search, steps at most, first step length (radians on
#: the sphere of directions) and its shrink factor after a step that found nothing better.
CANDIDATES, STEPS, FIRST_STEP, SHRINK = 24, 40, 0.3, 0.5
#: The search stops when the step is this short.
SHORTEST_STEP = 0.001
#: Starts the local search runs from (the best by their first cost).
SEARCHES = 3
#: Points of the segment from ``g`` to the counterexample screened by ``shortcut``, the edges of
#: their ``Q_l^-`` and how many candidates are certified at most.
SHORTCUT_POINTS, SHORTCUT_EDGES, SHORTCUT_TRIES = 24, 8, 5
#: The polish's SLSQP iterations at most and its objective tolerance (it decides nothing: its
#: grasp is checked and certified).
POLISH_STEPS, POLISH_FTOL = 200, 0.0000000001


@dataclass(frozen=True)
class Moves:
    """Per direction ``(k,)`` the summed cost and, per contact, which move and its result."""

    cost: np.ndarray
    use_normal: np.ndarray
    normals: np.ndarray
    shifts: np.ndarray


def _moves(g: Grasp, model: Model, u: np.ndarray, margin: float) -> Moves:
    """The cheaper move of every contact at every direction ``u`` ``(k, 6)``."""
    batch = g.as_batch()
    arm = arms(batch, model)[0]  # (m, 3)
    mu = batch.contact_mu[0]
    twist = batch.contact_torsion[0] * model.torque_scale
    lam = model.torque_scale
    uu = u[:, None, :]
    mg = np.full(mu.shape, margin)
    cn, nn = normal_moves(g.normals, arm, mu, twist, uu, mg)
    cr, shift = offset_moves(g.normals, arm, mu, twist, uu, mg, lam)
    use_normal = cn <= cr
    cost = np.minimum(cn, cr).sum(axis=1)
    normals = np.where(use_normal[..., None], nn, g.normals)
    shifts = np.where(use_normal[..., None], 0.0, shift)
    return Moves(cost, use_normal, normals, shifts)


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _usable(starts: np.ndarray) -> np.ndarray:
    """The finite non-zero starts, as unit directions (``e_1`` when none is)."""
    starts = np.asarray(starts, dtype=float).reshape(-1, 6)
    size = np.linalg.norm(starts, axis=1)
    keep = np.isfinite(size) & (size > 0)
    if not np.any(keep):
        return np.eye(6)[:1]
    return starts[keep] / size[keep, None]


def local_search(
    cost: Callable[[np.ndarray], np.ndarray], starts: np.ndarray, seed: int = 0
) -> tuple[float, np.ndarray]:
    """A seeded local search for ``min_u cost(u)`` on the unit sphere from ``starts`` ``(k, 6)``:
    ``CANDIDATES`` random directions around the best one per step, the step shrunk by ``SHRINK``
    when none is better.  Returns the least cost found and its direction."""
    rng = np.random.default_rng(seed)
    starts = _usable(starts)
    values = cost(starts)
    i = int(np.argmin(values))
    best_u, best = starts[i], float(values[i])
    step = FIRST_STEP
    for _ in range(STEPS):
        if step < SHORTEST_STEP:
            break
        trial = _unit(best_u + step * rng.standard_normal((CANDIDATES, 6)))
        values = cost(trial)
        j = int(np.argmin(values))
        if values[j] < best:
            best_u, best = trial[j], float(values[j])
        else:
            step *= SHRINK
    return best, best_u


def _margin(g: Grasp, model: Model) -> float:
    return tol.counterexample_margin * float(wrench_scale(g.as_batch(), model)[0])


def _polish(g: Grasp, model: Model, u: np.ndarray, moved: Grasp, margin: float) -> Grasp | None:
    """The joint local optimum near the search's grasp (SLSQP on ``u`` and every contact's
    normal and offset at once, with the closed-form derivatives of ``model.contact_gradients``):
    moves that mix a turn and a shift, which the contact-by-contact moves miss.  None when it
    fails to keep every ``h_i(u) <= -margin / 2``."""
    batch = g.as_batch()
    m, lam = g.m, model.torque_scale
    mu = batch.contact_mu[0]
    twist = batch.contact_torsion[0] * lam
    offsets, normals = batch.offsets[0], g.normals
    eps2 = tol.polish_smoothing**2

    def parts(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return x[:6], x[6 : 6 + 3 * m].reshape(m, 3), x[6 + 3 * m :].reshape(m, 3)

    def objective(x: np.ndarray) -> tuple[float, np.ndarray]:
        _, dr, dn = parts(x)
        lr = np.sqrt(np.einsum("ij,ij->i", dr, dr) + eps2)
        ln = np.sqrt(np.einsum("ij,ij->i", dn, dn) + eps2)
        grad = np.concatenate([np.zeros(6), (dr / lr[:, None]).ravel(), (dn / ln[:, None]).ravel()])
        return float(lr.sum() + ln.sum()), grad

    def below(x: np.ndarray) -> np.ndarray:
        uu, dr, dn = parts(x)
        h = contact_values(normals + dn, lam * (offsets + dr), mu, twist, uu[None])
        return np.asarray(-h - margin)

    def below_jac(x: np.ndarray) -> np.ndarray:
        uu, dr, dn = parts(x)
        _, d_n, d_arm, d_u = contact_gradients(normals + dn, lam * (offsets + dr), mu, twist, uu)
        jac = np.zeros((m, 6 + 6 * m))
        jac[:, :6] = -d_u
        for i in range(m):
            jac[i, 6 + 3 * i : 9 + 3 * i] = -lam * d_arm[i]
            jac[i, 6 + 3 * m + 3 * i : 9 + 3 * m + 3 * i] = -d_n[i]
        return jac

    def unit(x: np.ndarray) -> np.ndarray:
        uu, _, dn = parts(x)
        return np.concatenate(
            [[uu @ uu - 1.0], np.einsum("ij,ij->i", normals + dn, normals + dn) - 1.0]
        )

    def unit_jac(x: np.ndarray) -> np.ndarray:
        uu, _, dn = parts(x)
        jac = np.zeros((m + 1, 6 + 6 * m))
        jac[0, :6] = 2 * uu
        for i in range(m):
            jac[1 + i, 6 + 3 * m + 3 * i : 9 + 3 * m + 3 * i] = 2 * (normals[i] + dn[i])
        return jac

    x0 = np.concatenate(
        [u, (moved.contacts - g.contacts).ravel(), (moved.normals - normals).ravel()]
    )
    with np.errstate(all="ignore"):
        res = minimize(
            objective,
            x0,
            jac=True,
            method="SLSQP",
            constraints=[
                {"type": "ineq", "fun": below, "jac": below_jac},
                {"type": "eq", "fun": unit, "jac": unit_jac},
            ],
            options={"maxiter": POLISH_STEPS, "ftol": POLISH_FTOL},
        )
    uu, dr, dn = parts(np.asarray(res.x))
    if not np.all(np.isfinite(res.x)) or np.linalg.norm(uu) == 0:
        return None
    try:
        out = Grasp(
            g.contacts + dr, normals + dn, g.mu, g.center_of_mass, g.torsion, meta=dict(g.meta)
        )
    except GraspqError:
        return None
    if np.max(witness_values(out, model, uu / np.linalg.norm(uu))) > -0.5 * margin:
        return None
    return out


def search(
    g: Grasp, model: Model, starts: np.ndarray, seed: int = 0
) -> tuple[float, np.ndarray, Grasp | None]:
    """The cheapest move found out of force closure: ``(distance, u, g')`` (``g'`` None when no
    move was found from any start).  ``starts`` are directions ``(k, 6)``; the local search runs
    from the ``SEARCHES`` best of them and the best result is polished (``_polish``)."""
    margin = _margin(g, model)
    starts = _usable(starts)
    first = _moves(g, model, starts, margin).cost
    best, best_u = np.inf, starts[0]
    for k, i in enumerate(np.argsort(first)[:SEARCHES]):
        cost, u = local_search(
            lambda u: _moves(g, model, u, margin).cost, starts[i][None], seed + k
        )
        if cost < best:
            best, best_u = cost, u
    if not np.isfinite(best):
        return np.inf, best_u, None
    chosen = _moves(g, model, best_u[None], margin)
    moved = Grasp(
        g.contacts + chosen.shifts[0],
        chosen.normals[0],
        g.mu,
        g.center_of_mass,
        g.torsion,
        meta=dict(g.meta),
    )
    polished = _polish(g, model, best_u, moved, margin)
    if polished is not None:
        distance = float(grasp_distance(g, polished))
        if distance < float(grasp_distance(g, moved)):
            return distance, best_u, polished
    return float(grasp_distance(g, moved)), best_u, moved


def box_search(
    g: Grasp,
    model: Model,
    starts: np.ndarray,
    angle: float,
    shift: float,
    friction: float,
    seed: int = 0,
) -> tuple[float, np.ndarray, Grasp]:
    """The grasp in the box whose ``max_i h_i(u)`` is least at the best ``u`` found: friction
    ``(1 - friction) mu_i``, normals turned by ``angle``, contacts shifted by ``shift`` (the
    centre of mass stays: a shift of it is a common shift of the offsets, which the per-contact
    shifts already reach).  Returns ``(max_i h_i(u) after, u, g')``."""
    batch = g.as_batch()
    arm = arms(batch, model)[0]
    mu = batch.contact_mu[0] * (1.0 - friction)
    twist = batch.contact_torsion[0] * model.torque_scale
    lam = model.torque_scale

    def worst(u: np.ndarray) -> np.ndarray:
        h, _, _ = budget_moves(g.normals, arm, mu, twist, u[:, None, :], angle, shift, lam)
        return np.asarray(h.max(axis=1))

    best, best_u = local_search(worst, starts, seed)
    _, normals, shifts = budget_moves(
        g.normals, arm, mu, twist, best_u[None, None, :], angle, shift, lam
    )
    per_mu = g.contact_mu * (1.0 - friction)
    moved = Grasp(
        g.contacts + shifts[0], normals[0], per_mu, g.center_of_mass, g.torsion, meta=dict(g.meta)
    )
    return best, best_u, moved


def witness_values(g: Grasp, model: Model, u: np.ndarray) -> np.ndarray:
    """``h_i(u)`` of every contact of ``g`` (the counterexample's witness check)."""
    batch: GraspBatch = g.as_batch()
    arm = arms(batch, model)[0]
    twist = batch.contact_torsion[0] * model.torque_scale
    return contact_values(g.normals, arm, batch.contact_mu[0], twist, u[None, :])


def _along(g: Grasp, moved: Grasp, t: np.ndarray) -> GraspBatch:
    """The grasps ``g + t (g' - g)`` for each ``t`` (normals interpolated, then normalised)."""
    tt = t[:, None, None]
    contacts = g.contacts[None] + tt * (moved.contacts - g.contacts)[None]
    normals = g.normals[None] + tt * (moved.normals - g.normals)[None]
    normals = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    shape = (len(t), g.m)
    mu = np.broadcast_to(g.contact_mu, shape)
    torsion = np.broadcast_to(g.contact_torsion, shape)
    return GraspBatch(contacts, normals, mu, g.center_of_mass, torsion)


def shortcut(
    g: Grasp, moved: Grasp, model: Model, verdict: Callable[[Grasp], bool]
) -> Grasp | None:
    """The nearest grasp found on the segment from ``g`` to the counterexample ``g'`` that is not
    force closure, or None: the attack pushes every ``h_i(u)`` strictly below 0 at one ``u``,
    while ``q`` can reach 0 much earlier along the way (a contact whose ``v_i`` vanishes keeps
    ``h_i(u) = 0``).  ``SHORTCUT_POINTS`` points of the segment are screened in one batch (the
    min-norm rejection's witnesses, and ``Q_l^- = 0`` of the pipeline), and ``SHORTCUT_TRIES``
    of the candidates, chosen by bisection in the order of ``t``, are given to ``verdict`` (the
    caller's certificate check)."""
    from ..pipeline import evaluate
    from ..rejection import reject_unstable

    t = np.arange(1, SHORTCUT_POINTS) / SHORTCUT_POINTS
    batch = _along(g, moved, t)
    unstable = reject_unstable(batch, model=model).unstable
    zero = evaluate(batch, edges=SHORTCUT_EDGES, model=model).values <= 0  # Q_l^- <= Q
    candidates = np.flatnonzero(unstable | zero)
    # the nearest candidate that certifies: a bisection over the candidates in the order of t
    # (force closure is usually lost once along the segment; a miss only costs distance)
    best: Grasp | None = None
    lo, hi = 0, len(candidates)
    for _ in range(SHORTCUT_TRIES):
        if lo >= hi:
            break
        mid = (lo + hi) // 2
        trial = batch[int(candidates[mid])]
        trial = Grasp(
            trial.contacts, trial.normals, g.mu, g.center_of_mass, g.torsion, meta=dict(g.meta)
        )
        if verdict(trial):
            best, hi = trial, mid
        else:
            lo = mid + 1
    return best
