"""Proving a grasp unstable: the paper's Algorithm 1 and a min-norm-point rejection method that
reaches the ceiling, on the closed-form support function, batched.

* ``reject_unstable(batch, method="paper")`` -- Algorithm 1 as printed: projected subgradient
  on the unit ball from ``u = 0`` with step ``1 / (1 + i)``, stopping at the first ``u`` with
  ``h_S(u) < 0`` (Lemma 3.7: then ``q <= h_S(u / |u|) < 0``).
* ``reject_unstable(batch, method="minnorm")`` (the default) -- the min-norm point of ``S(g)``
  by Gilbert's steps and then Wolfe's algorithm (GJK), with the closed-form support point of
  Lemma 3.5 as the oracle.  Every iterate ``x`` is a point of ``S``; ``u = -x / |x|`` is
  tried as a witness at every step, and ``|x| ~ 0`` certifies ``q >= -|x|``.
* ``reject_polytope(batch, l)`` -- the same search on the discretised ``S_l^-``.

Algorithm 2 (the upper bound) is ``upper_bound.py``; the antipodal pinch, ``pinch.py``.

Every function takes the measuring choices ``metric`` and ``torque_scale`` (``graspq_verify.model``)
and evaluates the grasps through the model's ``Frames``, so per-contact friction, soft fingers and
torque scales all work; the defaults are the paper's model, on which every number is the one
the hard-contact formulas give.  Rejection asks the L1 question for both metrics: a witness
``u`` with ``max_i h_i(u) < 0`` proves ``q_1 < 0`` and, for ``"Linf"``, that the origin lies on
the boundary of ``S_inf`` (``Q_inf = 0``; the signed Linf value at ``u / |u|`` is then
``max_i h_i(u / |u|)``).

Every grasp is processed in parallel numpy arrays; a grasp leaves the working set when it
is decided.  A rejection is only reported with a witness ``u`` that re-checks:
``max_i h_i(u) < -margin``, where the margin (``REJECT_MARGIN`` times the model's wrench scale)
keeps round-off from ever rejecting a grasp with ``q = 0`` (a pinch).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from . import validate
from .errors import InvalidArgumentError
from .grasp import AnyGrasp, GraspBatch, as_batch
from .model import (
    Frames,
    Model,
    arms,
    check_scale,
    contact_points,
    frames_of,
    kind_parts,
    model_from,
    wrench_scale,
)
from .pinch import pinch_pairs
from .tolerances import tol
from .whitening import Whitening, whiten
from .wrench import row_norms

#: A witness must satisfy ``max_i h_i(u) < -REJECT_MARGIN * |u| * L``, ``L`` the model's wrench
#: scale (``model.wrench_scale``; ``(1 + mu)(1 + r)`` for the paper's model): far above the
#: round-off of the closed form (~1e-15 of that scale), far below any ``q`` of interest.
REJECT_MARGIN = tol.reject_margin
#: The min-norm search stops, undecided, at a point ``x`` of ``S`` with ``|x|`` below this
#: fraction of the wrench scale: then ``q >= -|x|`` (near zero, or above it).
INSIDE_TOL = tol.inside
METHODS = ("paper", "minnorm")
#: The rejection methods of ``reject_unstable`` (``METHODS``).
RejectionMethod = Literal["paper", "minnorm"]


def _inside_radius(threshold: np.ndarray) -> np.ndarray:
    """``INSIDE_TOL L``, from the threshold ``REJECT_MARGIN L`` (``L`` the wrench scale)."""
    return INSIDE_TOL / REJECT_MARGIN * threshold


@dataclass(frozen=True)
class RejectionResult:
    """Outcome of unstable-grasp rejection for every grasp of a batch.

    What ``reject_unstable`` and ``reject_polytope`` return, one entry per grasp.

    Attributes
    ----------
    unstable : numpy.ndarray of bool, shape (n,)
        ``unstable[k]`` is True only with a witness ``witness[k]`` whose ``h_S`` re-checked
        negative (below ``-REJECT_MARGIN |u| L``).
    witness : numpy.ndarray of shape (n, 6)
        The witness direction ``u`` (``|u| <= 1``; a unit vector from the min-norm method)
        where ``unstable``; not a witness elsewhere.
    q_upper : numpy.ndarray of shape (n,)
        ``q_upper[k] = h_S(u / |u|)``, an upper bound on ``q < 0`` where rejected (``nan``
        where not rejected); for ``reject_polytope``, ``max_ij <u, w_ij> / |u|``.
    q_lower : numpy.ndarray of shape (n,)
        A lower bound on ``q`` where the min-norm method holds the origin (nearly) in ``S``:
        ``0`` for a pinch (``pinch_pairs``), ``-|x|`` where it found a point ``x`` of ``S``
        within its tolerance of the origin; ``nan`` elsewhere.  Such a grasp has ``q`` too close
        to zero, or above it, to reject.
    iterations : numpy.ndarray of int, shape (n,)
        ``iterations[k]`` counts the evaluations of ``h_S`` spent on grasp ``k``.
    method : {"paper", "minnorm", "polytope"}
        The method that produced the result.

    See Also
    --------
    reject_unstable

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> up = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])  # all from above
    >>> batch = gv.GraspBatch([c, up], [-c, -up], 0.5)
    >>> res = gv.reject_unstable(batch)
    >>> res.unstable.tolist(), res.method, round(float(res.q_upper[1]), 4)
    ([False, True], 'minnorm', -0.6663)
    >>> bool(np.isnan(res.q_upper[0])), bool(abs(res.q_lower[0]) < 1e-9)
    (True, True)
    """

    unstable: np.ndarray
    witness: np.ndarray
    q_upper: np.ndarray
    q_lower: np.ndarray
    iterations: np.ndarray
    method: Literal["paper", "minnorm", "polytope"]


def witness_threshold(
    batch: GraspBatch, metric: Any = "L1", torque_scale: Any = 1.0, *, model: Model | None = None
) -> np.ndarray:
    """``REJECT_MARGIN L`` per grasp: a witness needs ``max_i h_i(u) < -threshold |u|``.

    ``L = model.wrench_scale`` (``max_i (1 + mu_i)(1 + lambda r_i) + gamma_i lambda``; the
    defaults give ``(1 + mu)(1 + r)``, Theorem 3.6's Lipschitz constant) bounds
    ``|h_i(u)| / |u|``, so the margin is relative to the size of the numbers the closed form adds
    up.  ``metric`` may also be a ``Model``; the threshold does not depend on the metric.
    """
    return REJECT_MARGIN * wrench_scale(batch, model_from(model, metric, torque_scale))


def _rejection_model(model: Model) -> Model:
    """The model whose set the rejection searches: the same torque scale, metric ``"L1"``.

    For ``"Linf"`` a witness with every ``h_i(u) < 0`` proves ``q_1 < 0``, hence ``h_inf(u) = 0``:
    the origin is on the boundary of ``S_inf`` (``Q_inf = 0``), and the signed Linf value at
    ``u / |u|`` is ``max_i h_i(u / |u|)``.  So Linf rejection is the L1 question, asked on the L1
    set ``S`` explicitly: the min-norm oracle needs support points of ``S`` (those of ``S_inf``,
    sums over contacts, are not points of ``S``), and the L1 value is the one a witness must make
    negative.
    """
    return model.l1


def _hard_frames(rows: np.ndarray, mu: np.ndarray) -> Frames:
    """``Frames`` of hard contacts with one ``mu`` per grasp, from bare rows ``(k, m, 3, 6)``."""
    shape = rows.shape[:2]
    mu_rows = np.broadcast_to(np.asarray(mu, dtype=float).reshape(-1, 1), shape)
    return Frames(rows, mu_rows, np.zeros(shape), None, "L1")


def _whitened(frames: Frames, rows: np.ndarray, w: Whitening) -> Frames:
    """``frames`` in whitened direction coordinates: rows ``Z_i B`` (given), twists ``T3_i B``."""
    return frames.with_rows(rows, w.rows)


@dataclass
class _Outcome:
    """The per-grasp outputs that the phases fill in."""

    unstable: np.ndarray
    witness: np.ndarray
    iterations: np.ndarray
    q_lower: np.ndarray


class _Working:
    """The grasps still undecided: indices, the model's frames and thresholds.

    The arrays are compressed as grasps leave.  ``threshold``: a witness of ``S`` needs
    ``h_S(u) < -threshold |u|``.  With whitened frames (``B`` given, for the whole batch:
    ``whitening.py``) a unit direction ``u'`` of these frames is the direction ``B u'`` of ``S``, so
    the test is ``h < -threshold |B u'|``.  ``inside``: an iterate with ``|x|`` below it proves
    ``q >= -point_scale |x|`` (``point_scale`` bounds the stretch from these frames' points to
    points of ``S``; 1 unless whitened).  ``frames`` are ``model.Frames`` (metric ``"L1"``: the
    set searched), or bare hard-contact rows ``(k, m, 3, 6)`` with one ``mu`` per grasp.
    """

    def __init__(
        self,
        frames: Frames | np.ndarray,
        mu: np.ndarray | None,
        threshold: np.ndarray,
        idx: np.ndarray,
        inside: np.ndarray | None = None,
        point_scale: np.ndarray | None = None,
        B: np.ndarray | None = None,
    ) -> None:
        if not isinstance(frames, Frames):
            assert mu is not None  # bare rows come with their friction
            frames = _hard_frames(frames, mu)
        self.idx, self.B = idx, B
        self.frames, self.threshold = frames.take(idx), threshold[idx]
        self.inside = (_inside_radius(threshold) if inside is None else inside)[idx]
        self.point_scale = np.ones(idx.size) if point_scale is None else point_scale[idx]

    def witnesses(self, h: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Which unit directions ``u`` (``h`` their support values here) are witnesses of ``S``."""
        if self.B is None:
            return h < -self.threshold
        neg = h < 0
        rows = np.flatnonzero(neg)
        if rows.size:  # |B u'| only where it can matter
            bu = np.einsum("kij,kj->ki", self.B[self.idx[rows]], u[rows])
            neg[rows] = h[rows] < -self.threshold[rows] * row_norms(bu)
        return neg

    def keep(self, mask: np.ndarray) -> None:
        self.idx, self.frames = self.idx[mask], self.frames.take(mask)
        self.threshold = self.threshold[mask]
        self.inside, self.point_scale = self.inside[mask], self.point_scale[mask]

    def support(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``h_S(u)`` and a support point of ``S(g)``, on the boundary of a ``W_i`` (Lemma 3.5)."""
        return self.frames.support(u, centre=False)

    def start(self) -> np.ndarray:
        """A point of ``S``: the mean of the disc (or ball) centres' wrenches ``e_i``."""
        return self.frames.rows[:, :, 0, :].mean(axis=1)


class _PolytopeWorking(_Working):
    """The same search on a polytope ``conv(vertices)`` (``S_l^-``): support points are vertices."""

    def __init__(self, vertices: np.ndarray, threshold: np.ndarray, idx: np.ndarray) -> None:
        self.idx, self.vertices, self.threshold, self.B = idx, vertices[idx], threshold[idx], None
        self.inside, self.point_scale = _inside_radius(self.threshold), np.ones(idx.size)

    def keep(self, mask: np.ndarray) -> None:
        self.idx, self.vertices, self.threshold = (
            self.idx[mask],
            self.vertices[mask],
            self.threshold[mask],
        )
        self.inside, self.point_scale = self.inside[mask], self.point_scale[mask]

    def support(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        values = np.einsum("nkj,nj->nk", self.vertices, u)
        best = np.argmax(values, axis=1)
        rows = np.arange(len(u))
        return values[rows, best], self.vertices[rows, best]

    def start(self) -> np.ndarray:
        return self.vertices.mean(axis=1)


def _paper_phase(work: _Working, max_iter: int, out: _Outcome) -> None:
    """Algorithm 1 on all grasps of ``work`` at once; fills ``out`` in place."""
    u = np.zeros((work.idx.size, 6))
    for i in range(max_iter):
        if work.idx.size == 0:
            break
        h, s = work.frames.support(u, centre=True)
        out.iterations[work.idx] += 1
        neg = h < -work.threshold * row_norms(u)
        if np.any(neg):
            out.unstable[work.idx[neg]] = True
            out.witness[work.idx[neg]] = u[neg]
            keep = ~neg
            work.keep(keep)
            u, s = u[keep], s[keep]
        norm = row_norms(s)[:, None]
        u = u - s / ((1.0 + i) * np.where(norm > 0, norm, 1.0))
        length = row_norms(u)[:, None]
        u = np.where(length > 1.0, u / np.where(length > 0, length, 1.0), u)


def _spd_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``a x = b`` for a batch of small symmetric positive definite systems ``(n, k, k)``.

    Gaussian elimination without pivoting (stable for SPD matrices), vectorised over the
    batch: for ``k = 8`` it is much cheaper than one LAPACK call per system.
    """
    a, b = a.copy(), b.copy()
    k = a.shape[1]
    for j in range(k - 1):
        f = a[:, j + 1 :, j] / a[:, j, j][:, None]
        a[:, j + 1 :, j + 1 :] -= f[:, :, None] * a[:, None, j, j + 1 :]
        b[:, j + 1 :] -= f * b[:, j, None]
    x = np.empty_like(b)
    for j in range(k - 1, -1, -1):
        x[:, j] = (b[:, j] - np.einsum("nk,nk->n", a[:, j, j + 1 :], x[:, j + 1 :])) / a[:, j, j]
    return x


def _affine_minimiser(gram: np.ndarray, corral: np.ndarray) -> np.ndarray:
    """Barycentric weights of the min-norm point of the affine hull of the corral atoms.

    ``alpha = G^-1 1 / (1^T G^-1 1)`` on the corral (the KKT conditions of
    ``min |A^T alpha|^2, sum alpha = 1``), other atoms get ``alpha = 0``.  A relative ``1e-13``
    ridge keeps ``G`` positive definite when the origin is (nearly) in the affine hull; then
    the weights tend to the combination that reaches it.
    """
    n, k = corral.shape
    used = int(
        np.max(k - np.argmax(corral[:, ::-1], axis=1))
    )  # slots beyond the last corral atom are idle
    c, g = corral[:, :used], gram[:, :used, :used]
    both = c[:, :, None] & c[:, None, :]
    ridge = tol.corral_ridge * np.maximum(np.einsum("nkk->n", g), tol.tiny)
    system = np.where(both, g, 0.0) + np.where(c, ridge[:, None], 1.0)[:, :, None] * np.eye(used)
    y = np.zeros((n, k))
    y[:, :used] = _spd_solve(system, c.astype(float))
    return y / np.sum(y, axis=1, keepdims=True)


def _minor_cycles(gram: np.ndarray, corral: np.ndarray, weight: np.ndarray) -> None:
    """Wolfe's minor cycles: move the weights to the corral's affine minimiser, dropping atoms
    whose weight would turn negative (in place).  Weights stay a convex combination throughout."""
    pending = np.arange(len(weight))
    for _ in range(corral.shape[1] + 1):
        if pending.size == 0:
            return
        alpha = _affine_minimiser(gram[pending], corral[pending])
        w, c = weight[pending], corral[pending]
        interior = np.all(~c | (alpha > tol.corral_weight), axis=1)
        weight[pending[interior]] = alpha[interior]
        rest = ~interior
        if not np.any(rest):
            return
        w, a, c, idx = w[rest], alpha[rest], c[rest], pending[rest]
        blocking = c & (a <= tol.corral_weight)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(blocking, w / (w - a), np.inf)
        theta = np.clip(np.min(ratio, axis=1), 0.0, 1.0)[:, None]
        w = w + theta * (a - w)
        drop = c & (w <= tol.corral_weight)
        w = np.where(drop, 0.0, w)
        c = c & ~drop
        w = w / np.sum(w, axis=1, keepdims=True)
        weight[idx], corral[idx] = w, c
        pending = idx


def _gilbert_phase(work: _Working, max_iter: int, out: _Outcome, x: np.ndarray) -> np.ndarray:
    """Gilbert's iteration for the min-norm point of ``S(g)``: ``x <- argmin |.|`` on ``[x, s]``.

    ``s`` is the support point of ``u = -x / |x|``; every iterate is a point of ``S``.  Each step
    tries ``u`` as a witness.  Cheap per step (one evaluation of ``h_S``), it decides most grasps
    in a few steps; it returns the iterates of the grasps left in ``work`` (compressed in place).
    """
    for _ in range(max_iter):
        if work.idx.size == 0:
            break
        nx = row_norms(x)
        u = -x / np.where(nx > 0, nx, 1.0)[:, None]
        h, s = work.support(u)
        out.iterations[work.idx] += 1
        neg = work.witnesses(h, u) & (nx > 0)
        if np.any(neg):
            out.unstable[work.idx[neg]] = True
            out.witness[work.idx[neg]] = u[neg]
            work.keep(~neg)
            x, s = x[~neg], s[~neg]
        d = x - s
        dd = np.einsum("ij,ij->i", d, d)
        gamma = np.clip(np.einsum("ij,ij->i", x, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
        x = x - gamma[:, None] * d
    return x


def _minnorm_phase(work: _Working, max_iter: int, out: _Outcome, gilbert_iter: int = 20) -> None:
    """Min-norm point of ``S(g)``: Gilbert steps, then Wolfe's algorithm (GJK with the support
    point of Lemma 3.5 as its oracle) for the grasps still open; fills ``out`` in place.

    Wolfe's iterate ``x = sum_j w_j a_j`` is a convex combination of points of ``S`` (Gilbert's
    last iterate and support points).  Each major cycle tries ``u = -x / |x|`` as a witness
    (``h_S(u) < 0``: reject), adds the support point of ``u`` to the corral and runs the minor
    cycles.  At the min-norm point of a grasp with ``q = -|x*| < 0`` the witness test succeeds,
    so only grasps with ``q`` near or above zero exhaust the budget; one whose ``|x|`` drops
    below ``work.inside`` has ``q >= -point_scale |x|`` and leaves undetermined.
    """
    if work.idx.size == 0 or max_iter <= 0:
        return
    x = work.start()
    first = min(gilbert_iter, max_iter)
    x = _gilbert_phase(work, first, out, x)
    max_iter -= first
    if work.idx.size == 0 or max_iter <= 0:
        return
    n, k = work.idx.size, 8  # a corral in R^6 has at most 7 atoms
    atoms = np.zeros((n, k, 6))
    atoms[:, 0] = x
    corral = np.zeros((n, k), dtype=bool)
    corral[:, 0] = True
    weight = corral.astype(float)
    gram = np.matmul(atoms, atoms.transpose(0, 2, 1))
    for _ in range(max_iter):
        if work.idx.size == 0:
            break
        x = np.matmul(weight[:, None, :], atoms)[:, 0]
        nx = row_norms(x)
        inside = nx <= work.inside
        u = -x / np.where(inside, 1.0, nx)[:, None]
        h, s = work.support(u)
        out.iterations[work.idx] += 1
        neg = work.witnesses(h, u) & ~inside
        if np.any(neg):
            out.unstable[work.idx[neg]] = True
            out.witness[work.idx[neg]] = u[neg]
        out.q_lower[work.idx[inside]] = -(work.point_scale * nx)[inside]
        keep = ~neg & ~inside
        if not np.all(keep):
            work.keep(keep)
            atoms, corral, weight, gram, s = (
                atoms[keep],
                corral[keep],
                weight[keep],
                gram[keep],
                s[keep],
            )
            if work.idx.size == 0:
                break
        rows = np.arange(work.idx.size)
        full = np.all(corral, axis=1)  # only after round-off; then drop the lightest atom
        slot = np.where(
            full, np.argmin(np.where(corral, weight, np.inf), axis=1), np.argmax(~corral, axis=1)
        )
        atoms[rows, slot] = s
        weight[rows, slot] = 0.0
        weight /= np.sum(weight, axis=1, keepdims=True)
        corral[rows, slot] = True
        column = np.matmul(atoms, s[:, :, None])[..., 0]
        gram[rows, slot, :] = column
        gram[rows, :, slot] = column
        _minor_cycles(gram, corral, weight)


def reject_unstable(
    g: AnyGrasp,
    max_iter: int = 400,
    method: RejectionMethod = "minnorm",
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    *,
    model: Model | None = None,
) -> RejectionResult:
    """Reject grasps with ``q < 0`` by a witness ``u``, ``|u| <= 1``, ``h_S(u) < 0`` (Lemma 3.7).

    A grasp with ``q >= 0`` (in particular one with ``Q_l^- > 0``) is never rejected.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The grasps (contacts and centre of mass in one length unit; inward normals).  The
        grasp brings per-contact ``mu`` and ``torsion``.
    max_iter : int, default 400
        ``method="paper"``: Algorithm 1's ``N``.  ``method="minnorm"``: the most evaluations of
        ``h_S`` per grasp.
    method : {"minnorm", "paper"}, default "minnorm"
        ``"paper"``: Algorithm 1 with ``N = max_iter``.  ``"minnorm"``: the min-norm point of
        ``S(g)`` by Gilbert's steps, then Wolfe's algorithm, within ``max_iter`` evaluations
        of ``h_S`` per grasp, in whitened direction coordinates (``whitening.py``).
    metric : {"L1", "Linf"}, default "L1"
        The metric (``model.model_of``; a ``Model`` is accepted too).
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it.
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).

    Returns
    -------
    RejectionResult
        ``unstable``, ``witness``, ``q_upper``, ``q_lower`` and ``iterations`` per grasp.

    Raises
    ------
    InvalidArgumentError
        ``method`` not in ``METHODS``; ``max_iter`` not an integer ``>= 1``; a bad ``metric``,
        ``torque_scale`` or ``model``; a torque scale that makes the wrench scale overflow.
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.

    See Also
    --------
    upper_bound : Algorithm 2, an upper bound on ``q`` of any sign.
    exact_bracket : ``q`` itself, bracketed.

    Notes
    -----
    Lemma 3.7 of [1]_: for ``|u| <= 1`` with ``h_S(u) < 0``, ``q <= h_S(u / |u|) < 0``; the
    support function ``h_S`` is the closed form of Lemma 3.5.  Algorithm 1 runs projected
    subgradient steps on the unit ball from ``u = 0`` with step ``1 / (1 + i)`` and stops at
    the first such ``u``.  The min-norm method's iterates ``x`` are points of ``S``; ``u =
    -x / |x|`` is tried as a witness at every step, and ``|x| ~ 0`` certifies ``q >= -|x|``.

    Every witness re-checks as ``max_i h_i(u) < -REJECT_MARGIN |u| L`` (``L =
    model.wrench_scale``), so round-off never rejects a grasp with ``q = 0`` (a pinch).  For
    ``"Linf"`` the question is the same (``_rejection_model``): such a ``u`` proves
    ``Q_inf = 0``, and ``q_upper = max_i h_i(u / |u|) < 0`` bounds the signed Linf ``q``
    (equal to ``q_1`` there).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    A stable grasp and one whose contacts all push from above:

    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> up = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])  # all from above
    >>> batch = gv.GraspBatch([c, up], [-c, -up], 0.5)
    >>> res = gv.reject_unstable(batch)
    >>> res.unstable.tolist(), res.q_upper.round(4).tolist()
    ([False, True], [nan, -0.6663])
    >>> u = res.witness[1]
    >>> round(float(np.linalg.norm(u)), 12), bool(gv.support_function(batch[1], u) < 0)
    (1.0, True)
    >>> paper = gv.reject_unstable(batch, method="paper")
    >>> paper.unstable.tolist(), paper.iterations.tolist()
    ([False, True], [400, 2])
    """
    if method not in METHODS:
        raise InvalidArgumentError("method", f"must be one of {METHODS}, got {method!r}")
    max_iter = validate.integer("max_iter", max_iter)
    model = model_from(model, metric, torque_scale)
    batch = as_batch(g)
    check_scale(batch, model)
    n = len(batch)
    out = _Outcome(
        np.zeros(n, dtype=bool), np.zeros((n, 6)), np.zeros(n, dtype=int), np.full(n, np.nan)
    )
    frames = frames_of(batch, _rejection_model(model))  # the L1 set S, for both metrics
    threshold = witness_threshold(batch, model)
    if method == "paper":
        _paper_phase(_Working(frames, None, threshold, np.arange(n)), int(max_iter), out)
    else:
        # q >= 0 in closed form: nothing to search (two hard contacts; any torque scale)
        pinched = pinch_pairs(batch)
        out.q_lower[pinched] = 0.0
        # the search runs on S' = B^T S (whitening.py): h_S'(u') = h_S(B u'), so a unit u' with
        # h_S' < -threshold |B u'| gives the witness B u' / |B u'| of S.  B is built from the
        # model's moment arms (it whitens the rows of the hard-contact frames at those arms);
        # soft fingers' twist rows are carried along by the same B (any invertible B is sound)
        rows_white, w = whiten(frames.rows, arms(batch, model))
        work = _Working(
            _whitened(frames, rows_white, w),
            None,
            threshold,
            np.flatnonzero(~pinched),
            inside=_inside_radius(threshold) / w.point_scale,
            point_scale=w.point_scale,
            B=w.B,
        )
        _minnorm_phase(work, int(max_iter), out)
        rows = np.flatnonzero(out.unstable)
        if rows.size:
            u = w.directions(out.witness[rows], rows)
            out.witness[rows] = u / row_norms(u)[:, None]
    # Re-check every witness with the closed form, independently of how it was found.
    q_upper = np.full(n, np.nan)
    rows = np.flatnonzero(out.unstable)
    if rows.size:
        u = out.witness[rows]
        h, _ = frames.take(rows).support(u, centre=False)  # max_i h_i(u): metric L1
        ok = h < -threshold[rows] * np.linalg.norm(u, axis=1)
        out.unstable[rows[~ok]] = False
        q_upper[rows[ok]] = h[ok] / np.linalg.norm(u[ok], axis=1)
    return RejectionResult(out.unstable, out.witness, q_upper, out.q_lower, out.iterations, method)


def reject_polytope(
    g: AnyGrasp,
    edges: int,
    max_iter: int = 400,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    *,
    model: Model | None = None,
) -> RejectionResult:
    """Prove that ``S_l^-(g)`` misses the origin, by ``max_ij <u, w_ij> < 0``: then ``Q_l^- = 0``.

    The min-norm machinery of ``reject_unstable`` run on the inscribed discretisation's wrenches
    (``model.contact_points``: the ``m * l`` edge wrenches for hard contacts; the support point
    of a polytope is its best vertex).  Beyond the circular cones, this also decides the grasps
    with ``q >= 0`` but ``Q_l^- = 0`` (linearisation loss, pinches).  ``q_upper`` holds
    ``max_ij <u, w_ij> / |u|``, an upper bound on ``min_{|u|=1} h_{S_l^-}(u) = -dist(0, S_l^-)``
    (Qhull's signed ``min_k lambda_k`` is at least that and may lie above ``q_upper``: a facet's
    violation at the origin can be less than the distance), ``q_lower`` where the iterate came
    within tolerance of the origin (``S_l^-`` then holds it, or nearly).  For ``"Linf"`` the
    question is the L1 one on the same points: a witness puts the origin on the boundary of the
    Minkowski polytope, so its ``Q_l^-`` is 0 as well.  A batch mixing grasps with and without a
    soft finger is run in two parts (``model.split_by_kind``: their point sets differ in size).
    """
    batch = as_batch(g)
    max_iter = validate.integer("max_iter", max_iter)
    model = model_from(model, metric, torque_scale)
    check_scale(batch, model)
    n = len(batch)
    parts = kind_parts(batch)
    if len(parts) > 1:  # sampled apart: their point sets differ in size
        done = [reject_polytope(batch.subset(idx), edges, max_iter, model) for idx in parts]
        fields: dict[str, Any] = {}
        for name in ("unstable", "witness", "q_upper", "q_lower", "iterations"):
            first = getattr(done[0], name)
            fields[name] = np.empty((n,) + first.shape[1:], dtype=first.dtype)
            for idx, res in zip(parts, done):
                fields[name][idx] = getattr(res, name)
        return RejectionResult(method="polytope", **fields)
    out = _Outcome(
        np.zeros(n, dtype=bool), np.zeros((n, 6)), np.zeros(n, dtype=int), np.full(n, np.nan)
    )
    vertices = contact_points(batch, model, edges).reshape(n, -1, 6)
    threshold = witness_threshold(batch, model)
    _minnorm_phase(_PolytopeWorking(vertices, threshold, np.arange(n)), max_iter, out)
    q_upper = np.full(n, np.nan)
    rows = np.flatnonzero(out.unstable)
    if rows.size:  # re-check every witness on the vertices
        u = out.witness[rows]
        h = np.max(np.einsum("nkj,nj->nk", vertices[rows], u), axis=1)
        ok = h < -threshold[rows] * row_norms(u)
        out.unstable[rows[~ok]] = False
        q_upper[rows[ok]] = h[ok] / row_norms(u[ok])
    return RejectionResult(
        out.unstable, out.witness, q_upper, out.q_lower, out.iterations, "polytope"
    )
