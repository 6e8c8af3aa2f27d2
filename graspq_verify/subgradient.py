"""The paper's Algorithms 1 and 2 on the closed-form support function, batched, and a
min-norm-point rejection method that reaches the ceiling.

* ``reject_unstable(batch, method="paper")`` — Algorithm 1 as printed: projected subgradient
  on the unit ball from ``u = 0`` with step ``1 / (1 + i)``, stopping at the first ``u`` with
  ``h_S(u) < 0`` (Lemma 3.7: then ``q <= h_S(u / |u|) < 0``).
* ``reject_unstable(batch, method="minnorm")`` (the default) — a short Algorithm 1 phase, then
  a fully corrective Frank–Wolfe / Gilbert min-norm-point iteration on ``S(g)`` with the
  closed-form support point of Lemma 3.5 as its oracle.  Its iterate ``x`` is a point of
  ``S``; ``u = -x / |x|`` is tried as a witness at every step.
* ``upper_bound(batch)`` — Algorithm 2 as printed: ``M`` random restarts on ``S^5``, ``N``
  steps of ``1 / (4 sqrt(i))``, ``q^+ = min h_S(u) >= q``.

Every grasp is processed in parallel numpy arrays; a grasp leaves the working set when it
is decided.  A rejection is only reported with a witness ``u`` that re-checks:
``h_S(u) < -margin``, where the margin (``REJECT_MARGIN`` times the scale of ``h_S``) keeps
round-off from ever rejecting a grasp with ``q = 0`` (a pinch).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .errors import InvalidGraspError
from .grasp import AnyGrasp, as_batch
from .wrench import contact_frames

#: A witness must satisfy ``h_S(u) < -REJECT_MARGIN * |u| * (1 + mu)(1 + r)``: far above the
#: round-off of the closed form (~1e-15 of that scale), far below any ``q`` of interest.
REJECT_MARGIN = 1e-10
METHODS = ("paper", "minnorm")


@dataclass(frozen=True)
class RejectionResult:
    """Outcome of unstable-grasp rejection for every grasp of a batch.

    ``unstable[k]`` is True only with a witness ``witness[k]`` (``|u| <= 1``) whose
    ``h_S`` re-checked negative; ``q_upper[k] = h_S(u / |u|)`` is then an upper bound on
    ``q < 0`` (``nan`` where not rejected).  ``iterations[k]`` counts the evaluations of
    ``h_S`` spent on grasp ``k``.
    """

    unstable: np.ndarray
    witness: np.ndarray
    q_upper: np.ndarray
    iterations: np.ndarray
    method: str


@dataclass(frozen=True)
class UpperBoundResult:
    """Algorithm 2: ``q_upper >= q`` with the unit direction ``witness`` attaining it; ``Q_upper = max(0, q_upper)``."""

    q_upper: np.ndarray
    Q_upper: np.ndarray
    witness: np.ndarray


def _scale(batch) -> np.ndarray:
    r = np.linalg.norm(batch.offsets, axis=-1).max(axis=-1)
    return (1.0 + batch.mu) * (1.0 + r)


def _evaluate(frames: np.ndarray, mu: np.ndarray, u: np.ndarray, centre: bool) -> tuple:
    """``h_S(u)`` and the support point's wrench (a subgradient) for ``k`` grasps at once.

    ``frames`` are ``contact_frames`` ``(k, m, 3, 6)``, ``u`` is ``(k, 6)``.  The first
    maximising contact is taken; where its tangential part vanishes the subgradient is the
    disc centre's wrench when ``centre`` (the paper's choice), else the circle point ``n + mu t1``.
    """
    y = np.matmul(frames, u[:, None, :, None])[..., 0]                 # (k, m, 3)
    tangential = np.hypot(y[..., 1], y[..., 2])
    per_contact = y[..., 0] + mu[:, None] * tangential
    best = np.argmax(per_contact, axis=1)
    rows = np.arange(len(u))
    h = per_contact[rows, best]
    t, y1, y2 = tangential[rows, best], y[rows, best, 1], y[rows, best, 2]
    smooth = t > 1e-13 * (np.abs(y[rows, best, 0]) + t + 1e-300)
    safe = np.where(smooth, t, 1.0)
    c1 = np.where(smooth, y1 / safe, 0.0 if centre else 1.0)
    c2 = np.where(smooth, y2 / safe, 0.0)
    z = frames[rows, best]                                              # (k, 3, 6)
    grad = z[:, 0] + mu[:, None] * (c1[:, None] * z[:, 1] + c2[:, None] * z[:, 2])
    return h, grad


class _Working:
    """The grasps still undecided: their indices, frames, friction and thresholds, compressed as they leave."""

    def __init__(self, batch, idx: np.ndarray, threshold: np.ndarray) -> None:
        self.idx = idx
        self.frames = contact_frames(batch.offsets[idx], batch.normals[idx])
        self.mu = batch.mu[idx]
        self.threshold = threshold[idx]

    def keep(self, mask: np.ndarray) -> None:
        self.idx, self.frames = self.idx[mask], self.frames[mask]
        self.mu, self.threshold = self.mu[mask], self.threshold[mask]


def _paper_phase(batch, max_iter: int, unstable, witness, iterations, threshold) -> None:
    """Algorithm 1 on all grasps at once; updates the output arrays in place."""
    work = _Working(batch, np.arange(len(batch)), threshold)
    u = np.zeros((len(batch), 6))
    for i in range(max_iter):
        if work.idx.size == 0:
            break
        h, s = _evaluate(work.frames, work.mu, u, centre=True)
        iterations[work.idx] += 1
        neg = h < -work.threshold * np.linalg.norm(u, axis=1)
        if np.any(neg):
            unstable[work.idx[neg]] = True
            witness[work.idx[neg]] = u[neg]
            keep = ~neg
            work.keep(keep)
            u, s = u[keep], s[keep]
        norm = np.linalg.norm(s, axis=1, keepdims=True)
        u = u - s / ((1.0 + i) * np.where(norm > 0, norm, 1.0))
        length = np.linalg.norm(u, axis=1, keepdims=True)
        u = np.where(length > 1.0, u / np.where(length > 0, length, 1.0), u)


def _affine_minimiser(gram: np.ndarray, corral: np.ndarray) -> np.ndarray:
    """Barycentric weights of the min-norm point of the affine hull of the corral atoms.

    Solves ``[[G, 1], [1^T, 0]] [alpha; nu] = [0; 1]`` restricted to the corral (other atoms get
    ``alpha = 0``); a relative ``1e-13`` ridge keeps affinely dependent corrals solvable.
    """
    n, k = corral.shape
    system = np.zeros((n, k + 1, k + 1))
    both = corral[:, :, None] & corral[:, None, :]
    ridge = 1e-13 * np.maximum(np.einsum("nkk->n", gram), 1e-300)
    system[:, :k, :k] = np.where(both, gram, 0.0) + np.where(corral, ridge[:, None], 1.0)[:, :, None] * np.eye(k)
    system[:, :k, k] = corral
    system[:, k, :k] = corral
    rhs = np.zeros((n, k + 1))
    rhs[:, k] = 1.0
    return np.linalg.solve(system, rhs[..., None])[:, :k, 0]


def _minor_cycles(gram: np.ndarray, corral: np.ndarray, weight: np.ndarray) -> None:
    """Wolfe's minor cycles: move the weights to the corral's affine minimiser, dropping atoms
    whose weight would turn negative (in place).  Weights stay a convex combination throughout."""
    pending = np.arange(len(weight))
    for _ in range(corral.shape[1] + 1):
        if pending.size == 0:
            return
        alpha = _affine_minimiser(gram[pending], corral[pending])
        w, c = weight[pending], corral[pending]
        interior = np.all(~c | (alpha > 1e-14), axis=1)
        weight[pending[interior]] = alpha[interior]
        rest = ~interior
        if not np.any(rest):
            return
        w, a, c, idx = w[rest], alpha[rest], c[rest], pending[rest]
        blocking = c & (a <= 1e-14)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(blocking, w / (w - a), np.inf)
        theta = np.clip(np.min(ratio, axis=1), 0.0, 1.0)[:, None]
        w = w + theta * (a - w)
        drop = c & (w <= 1e-14)
        w = np.where(drop, 0.0, w)
        c = c & ~drop
        w = w / np.sum(w, axis=1, keepdims=True)
        weight[idx], corral[idx] = w, c
        pending = idx


def _minnorm_phase(batch, idx: np.ndarray, max_iter: int, unstable, witness, iterations, threshold,
                   inside_tol: float = 1e-9) -> None:
    """Wolfe's min-norm-point algorithm on ``S(g)`` (GJK with the support point of Lemma 3.5 as
    its oracle) for grasps ``idx``; updates the outputs in place.

    The iterate ``x = sum_j w_j a_j`` is a convex combination of support points, hence in ``S``.
    Each major cycle tries ``u = -x / |x|`` as a witness (``h_S(u) < 0``: reject), adds the
    support point of ``u`` to the corral and runs the minor cycles.  At the min-norm point of a
    grasp with ``q = -|x*| < 0`` the witness test succeeds, so only grasps with ``q`` near or
    above zero exhaust the budget; one whose ``|x|`` drops below ``inside_tol`` times its scale
    has ``q >= -|x|`` and leaves undetermined.
    """
    if idx.size == 0 or max_iter <= 0:
        return
    work = _Working(batch, idx, threshold)
    n, k = idx.size, 8                                     # a corral in R^6 has at most 7 atoms
    atoms = np.zeros((n, k, 6))
    centres = work.frames[:, :, 0, :]                      # the disc centres' wrenches lie in S
    start = np.argmin(np.linalg.norm(centres, axis=2), axis=1)
    atoms[:, 0] = centres[np.arange(n), start]
    corral = np.zeros((n, k), dtype=bool)
    corral[:, 0] = True
    weight = corral.astype(float)
    gram = np.matmul(atoms, atoms.transpose(0, 2, 1))
    for _ in range(max_iter):
        if work.idx.size == 0:
            break
        x = np.matmul(weight[:, None, :], atoms)[:, 0]
        nx = np.linalg.norm(x, axis=1)
        inside = nx <= inside_tol * work.threshold / REJECT_MARGIN
        u = -x / np.where(inside, 1.0, nx)[:, None]
        h, s = _evaluate(work.frames, work.mu, u, centre=False)
        iterations[work.idx] += 1
        neg = (h < -work.threshold) & ~inside
        if np.any(neg):
            unstable[work.idx[neg]] = True
            witness[work.idx[neg]] = u[neg]
        keep = ~neg & ~inside
        if not np.all(keep):
            work.keep(keep)
            atoms, corral, weight, gram, s = atoms[keep], corral[keep], weight[keep], gram[keep], s[keep]
            if work.idx.size == 0:
                break
        rows = np.arange(work.idx.size)
        full = np.all(corral, axis=1)              # only after round-off; then drop the lightest atom
        slot = np.where(full, np.argmin(np.where(corral, weight, np.inf), axis=1), np.argmax(~corral, axis=1))
        atoms[rows, slot] = s
        weight[rows, slot] = 0.0
        weight /= np.sum(weight, axis=1, keepdims=True)
        corral[rows, slot] = True
        column = np.matmul(atoms, s[:, :, None])[..., 0]
        gram[rows, slot, :] = column
        gram[rows, :, slot] = column
        _minor_cycles(gram, corral, weight)


def reject_unstable(g: AnyGrasp, max_iter: int = 400, method: str = "minnorm",
                    paper_iter: Optional[int] = None) -> RejectionResult:
    """Reject grasps with ``q < 0`` by a witness ``u``, ``|u| <= 1``, with ``h_S(u) < 0`` (Lemma 3.7).

    ``method="paper"``: Algorithm 1 with ``N = max_iter``.  ``method="minnorm"``: Algorithm 1
    for ``paper_iter`` steps (default ``max_iter // 8``), then the min-norm-point iteration for
    the rest of the budget on the survivors.  A grasp with ``Q_l^- > 0`` is never rejected.
    """
    if method not in METHODS:
        raise InvalidGraspError("method", f"must be one of {METHODS}, got {method!r}")
    if isinstance(max_iter, bool) or int(max_iter) != max_iter or max_iter < 1:
        raise InvalidGraspError("max_iter", f"must be a positive integer, got {max_iter!r}")
    batch = as_batch(g)
    n = len(batch)
    unstable = np.zeros(n, dtype=bool)
    witness = np.zeros((n, 6))
    iterations = np.zeros(n, dtype=int)
    threshold = REJECT_MARGIN * _scale(batch)
    if method == "paper":
        _paper_phase(batch, int(max_iter), unstable, witness, iterations, threshold)
    else:
        first = max(1, int(max_iter) // 8) if paper_iter is None else int(paper_iter)
        _paper_phase(batch, min(first, int(max_iter)), unstable, witness, iterations, threshold)
        survivors = np.flatnonzero(~unstable)
        _minnorm_phase(batch, survivors, int(max_iter) - min(first, int(max_iter)),
                       unstable, witness, iterations, threshold)
    # Re-check every witness with the closed form, independently of how it was found.
    q_upper = np.full(n, np.nan)
    if np.any(unstable):
        rows = np.flatnonzero(unstable)
        u = witness[rows]
        h, _ = _evaluate(contact_frames(batch.offsets[rows], batch.normals[rows]), batch.mu[rows], u, centre=False)
        ok = h < -threshold[rows] * np.linalg.norm(u, axis=1)
        unstable[rows[~ok]] = False
        q_upper[rows[ok]] = h[ok] / np.linalg.norm(u[ok], axis=1)
    return RejectionResult(unstable, witness, q_upper, iterations, method)


def upper_bound(g: AnyGrasp, restarts: int = 5, iters: int = 1000, seed: int = 0) -> UpperBoundResult:
    """Algorithm 2: ``q^+ = min h_S(u)`` over ``M = restarts`` subgradient runs on ``S^5`` (``q^+ >= q``).

    Each run starts at a uniform random ``u`` on ``S^5`` (``numpy.random.default_rng(seed)``)
    and takes ``N = iters`` steps ``u <- (u - s / (4 sqrt(i) |s|)) / |.|``.  The restarts of
    all grasps run side by side.  ``Q^+ = max(0, q^+)``.
    """
    for name, value in (("restarts", restarts), ("iters", iters)):
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise InvalidGraspError(name, f"must be a positive integer, got {value!r}")
    batch = as_batch(g)
    n, restarts, iters = len(batch), int(restarts), int(iters)
    rng = np.random.default_rng(seed)
    u = rng.standard_normal((n, restarts, 6))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    frames = np.repeat(contact_frames(batch.offsets, batch.normals), restarts, axis=0)
    mu = np.repeat(batch.mu, restarts)
    u = u.reshape(n * restarts, 6)
    best = np.full(n * restarts, np.inf)
    best_u = u.copy()
    for i in range(1, iters + 1):
        h, s = _evaluate(frames, mu, u, centre=True)
        better = h < best
        best[better] = h[better]
        best_u[better] = u[better]
        norm = np.linalg.norm(s, axis=1, keepdims=True)
        u = u - s / (4.0 * np.sqrt(i) * np.where(norm > 0, norm, 1.0))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
    best, best_u = best.reshape(n, restarts), best_u.reshape(n, restarts, 6)
    j = np.argmin(best, axis=1)
    rows = np.arange(n)
    q_upper = best[rows, j]
    return UpperBoundResult(q_upper, np.maximum(q_upper, 0.0), best_u[rows, j])
