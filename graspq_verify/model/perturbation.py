"""How a contact's support value moves when the grasp is moved (``docs/theory.md``, "Robustness").

A grasp ``g'`` is not force closure iff some unit ``u`` has ``h_i(u; g') <= 0`` for every contact
(both metrics: ``q_1 > 0`` iff ``Q_inf > 0``).  Everything the robustness layer needs to know
about the contact model is here:

- ``radius_norm``: ``K(u) = max_i max(s_i |v_i| + gamma_i lam |b|, s_i lam |b|)``,
  ``s_i = sqrt(1 + mu_i^2)``, a norm with ``|h_i(u; g') - h_i(u; g)| <= K(u) d_i(g, g')``
  (R.1 of the theory notes) for the contact's share ``d_i = |n_i - n'_i| + |r_i - r'_i|`` of the
  paper's distance;
- ``box_norm``: ``K_box(u) = max_i [f mu_i |v_i| + (s_i |v_i| + gamma_i lam |b|) c
  + s_i lam |b| p]``, the largest drop of any ``h_i(u)`` over the box (normals within chord
  ``c``, offsets within ``p``, friction down to ``(1 - f) mu_i``; R.3);
- ``contact_values``: ``h_i(u)`` at moved normals and offsets (the closed form of ``frames``);
- ``normal_moves`` and ``offset_moves``: the cheapest turn of one normal, or shift of one contact,
  that makes its ``h_i(u) <= -margin`` (the attack's moves, R.4): exact for a hard contact's
  normal (a rotation in the plane of ``n_i`` and ``v_i``), a quadratic per direction for the
  offset (``v`` moves in the plane orthogonal to ``b``), a scan for a soft finger's normal.
"""

from __future__ import annotations

import numpy as np

from ..grasp import GraspBatch
from ..tolerances import tol
from .frames import Frames
from .scale import arms
from .spec import Model

#: Directions tried in the plane an offset move can reach (the plane orthogonal to ``b``).
OFFSET_DIRECTIONS = 48
#: Tangent directions and angles scanned for a soft finger's normal turn.
NORMAL_DIRECTIONS, NORMAL_ANGLES = 12, 48
#: Bisection steps that refine a scanned soft-finger turn.
BISECTIONS = 40


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", x, y)


def _norm(x: np.ndarray) -> np.ndarray:
    return np.sqrt(_dot(x, x))


def _parts(batch: GraspBatch, model: Model, u: np.ndarray) -> tuple[np.ndarray, ...]:
    """``|v_i|``, ``|b|``, ``s_i``, ``gamma_i lam`` at directions ``u`` ``(n, k, 6)``, each
    broadcasting to ``(n, k, m)``."""
    arm = arms(batch, model)  # (n, m, 3)
    a, b = u[..., None, :3], u[..., None, 3:]
    v = a + np.cross(b, arm[:, None, :, :])  # the arm already carries lam
    s = np.sqrt(1.0 + batch.contact_mu**2)[:, None, :]
    twist = (batch.contact_torsion * model.torque_scale)[:, None, :]
    return _norm(v), _norm(b), s, twist


def contact_norms(batch: GraspBatch, model: Model, u: np.ndarray) -> np.ndarray:
    """``K_i(u) = max(s_i |v_i| + gamma_i lam |b|, s_i lam |b|)`` per contact at directions ``u``
    ``(n, k, 6)``: ``(n, k, m)``, with ``|h_i(u; g') - h_i(u; g)| <= K_i(u) d_i`` (R.1)."""
    v, b, s, twist = _parts(batch, model, u)
    lam = model.torque_scale
    return np.asarray(np.maximum(s * v + twist * b, s * lam * b))


def radius_norm(
    batch: GraspBatch, model: Model, u: np.ndarray, weights: np.ndarray | None = None
) -> np.ndarray:
    """``K_w(u) = max_i w_i K_i(u)`` of each grasp at directions ``u`` ``(n, k, 6)``: ``(n, k)``
    (R.2); ``weights`` ``(n, m)`` (or ``(m,)``) positive, all 1 by default."""
    per = contact_norms(batch, model, u)
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        per = per * (w[:, None, :] if w.ndim == 2 else w)
    return np.asarray(per.max(axis=-1))


def weighted_frames(frames: Frames, weights: np.ndarray) -> Frames:
    """The same contacts with ``W_i`` scaled by ``w_i > 0`` (``weights`` ``(m,)``): the set
    ``⊕ w_i conv({0} ∪ W_i)`` of R.2, its support ``sum_i w_i max(0, h_i)``."""
    w = np.asarray(weights, dtype=float)
    rows = frames.rows * w[None, :, None, None]
    twist = None if frames.twist is None else frames.twist * w[None, :, None]
    return Frames(rows, frames.mu, frames.torsion, twist, frames.metric)


def box_norm(
    batch: GraspBatch, model: Model, u: np.ndarray, chord: float, shift: float, friction: float
) -> np.ndarray:
    """``K_box(u)`` of each grasp at ``u`` ``(n, k, 6)``: ``(n, k)`` (R.3).  ``chord`` bounds
    ``|n_i - n'_i|``, ``shift`` bounds ``|r_i - r'_i|``, ``friction`` is the fraction of ``mu``
    lost."""
    v, b, s, twist = _parts(batch, model, u)
    mu = batch.contact_mu[:, None, :]
    lam = model.torque_scale
    drop = friction * mu * v + (s * v + twist * b) * chord + s * lam * b * shift
    return np.asarray(drop.max(axis=-1))


def contact_values(
    normals: np.ndarray, arm: np.ndarray, mu: np.ndarray, twist: np.ndarray, u: np.ndarray
) -> np.ndarray:
    """``h_i(u) = <n, v> + sqrt(mu^2 |n x v|^2 + (twist <n, b>)^2)``, ``v = a + b x arm``.

    ``arm`` is the moment arm ``lam (c_i - z)``, ``twist`` is ``gamma_i lam``; all arguments
    broadcast over their leading dimensions (``u`` and the vectors end in 6 and 3).
    """
    a, b = u[..., :3], u[..., 3:]
    v = a + np.cross(b, arm)
    cross = np.cross(normals, v)
    return np.asarray(_dot(normals, v) + np.hypot(mu * _norm(cross), twist * _dot(normals, b)))


def _rotate(n: np.ndarray, toward: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """``n`` turned by ``angle`` in the plane of ``n`` and the unit tangent ``toward``."""
    return np.cos(angle)[..., None] * n + np.sin(angle)[..., None] * toward


def _tangent(n: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The unit tangent at ``n`` towards ``x`` (any unit tangent where ``x`` is along ``n``)."""
    t = x - _dot(x, n)[..., None] * n
    length = _norm(t)
    spare = np.where(np.abs(n[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    other = np.cross(n, spare)
    other = other / _norm(other)[..., None]
    ok = length > tol.tiny * (1.0 + _norm(x))
    return np.where(ok[..., None], t / np.where(ok, length, 1.0)[..., None], other)


def normal_moves(
    normals: np.ndarray,
    arm: np.ndarray,
    mu: np.ndarray,
    twist: np.ndarray,
    u: np.ndarray,
    margin: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The cheapest found turn of each normal making ``h_i(u) <= -margin``: its chord
    ``|n - n'|`` (0 where ``h_i(u) <= -margin`` already; inf where none was found) and ``n'``.

    Hard contact: ``h = s |v| sin(theta - alpha)`` with ``theta`` the angle between ``v`` and
    ``-n`` and ``alpha = atan(1 / mu)``, so the turn of ``-n`` towards ``v`` by
    ``theta - alpha + asin(margin / (s |v|))`` is the shortest (R.4).  Soft finger: the first
    angle at which ``h`` falls below ``-margin`` along ``NORMAL_DIRECTIONS`` great circles.
    """
    shape = np.broadcast_shapes(normals.shape, arm.shape, u.shape[:-1] + (3,))
    n = np.broadcast_to(normals, shape)
    a, b = u[..., :3], u[..., 3:]
    v = np.broadcast_to(a + np.cross(b, arm), shape)
    mu = np.broadcast_to(mu, shape[:-1])
    twist = np.broadcast_to(twist, shape[:-1])
    margin = np.broadcast_to(margin, shape[:-1])
    h0 = contact_values(n, arm, mu, twist, u)
    done = h0 <= -margin
    if not np.any(twist > 0):
        vlen = _norm(v)
        s = np.sqrt(1.0 + mu * mu)
        theta = np.arccos(np.clip(-_dot(n, v) / np.where(vlen > 0, vlen, 1.0), -1.0, 1.0))
        alpha = np.arctan2(1.0, mu)
        ratio = margin / np.where(vlen > 0, s * vlen, 1.0)
        reach = ratio <= 1.0
        turn = theta - alpha + np.arcsin(np.minimum(ratio, 1.0))
        toward = _tangent(-n, v)
        new = -_rotate(-n, toward, np.maximum(turn, 0.0))
        ok = reach & (vlen > 0) & (turn <= np.pi)
        cost = np.where(done, 0.0, np.where(ok, 2.0 * np.sin(np.maximum(turn, 0.0) / 2.0), np.inf))
        return cost, np.where(done[..., None] | ~ok[..., None], n, new)
    return _scanned_turns(n, arm, mu, twist, u, margin, h0, done)


def _scanned_turns(
    n: np.ndarray,
    arm: np.ndarray,
    mu: np.ndarray,
    twist: np.ndarray,
    u: np.ndarray,
    margin: np.ndarray,
    h0: np.ndarray,
    done: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Soft fingers: along each of ``NORMAL_DIRECTIONS`` tangents the first scanned angle with
    ``h <= -margin``, bisected; the shortest over the tangents."""
    a, b = u[..., :3], u[..., 3:]
    v = a + np.cross(b, arm)
    first = _tangent(n, -v)
    second = np.cross(n, first)
    phi = 2 * np.pi * np.arange(NORMAL_DIRECTIONS) / NORMAL_DIRECTIONS
    dirs = (
        np.cos(phi)[:, None] * first[..., None, :] + np.sin(phi)[:, None] * second[..., None, :]
    )  # (..., D, 3)
    grid = np.pi * np.arange(1, NORMAL_ANGLES + 1) / NORMAL_ANGLES  # (A,)
    nn = n[..., None, None, :]
    turned = np.cos(grid)[:, None] * nn + np.sin(grid)[:, None] * dirs[..., None, :]
    ex = (...,) + (None, None)
    h = contact_values(
        turned, arm[..., None, None, :], mu[ex], twist[ex], u[..., None, None, :]
    )  # (..., D, A)
    below = h <= -margin[ex]
    has = below.any(axis=-1)
    idx = np.where(has, below.argmax(axis=-1), NORMAL_ANGLES - 1)
    hi = grid[idx]
    lo = np.where(idx > 0, grid[np.maximum(idx - 1, 0)], 0.0)
    ext = (...,) + (None,)
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        hm = contact_values(
            _rotate(n[..., None, :], dirs, mid),
            arm[..., None, :],
            mu[ext],
            twist[ext],
            u[..., None, :],
        )
        bad = hm > -margin[ext]
        lo, hi = np.where(bad, mid, lo), np.where(bad, hi, mid)
    chord = np.where(has, 2.0 * np.sin(hi / 2.0), np.inf)
    best = chord.argmin(axis=-1)
    cost = np.take_along_axis(chord, best[..., None], -1)[..., 0]
    angle = np.take_along_axis(hi, best[..., None], -1)[..., 0]
    d = np.take_along_axis(dirs, best[..., None, None], -2)[..., 0, :]
    new = _rotate(n, d, angle)
    final = contact_values(new, arm, mu, twist, u)
    ok = np.isfinite(cost) & (final <= -margin)
    cost = np.where(done, 0.0, np.where(ok, cost, np.inf))
    return cost, np.where((done | ~ok)[..., None], n, new)


def offset_moves(
    normals: np.ndarray,
    arm: np.ndarray,
    mu: np.ndarray,
    twist: np.ndarray,
    u: np.ndarray,
    margin: np.ndarray,
    lam: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The cheapest found shift of each contact making ``h_i(u) <= -margin``: ``|r - r'|`` (0
    where already; inf where none) and the shift of the offset ``r' - r``.

    The arm's shift ``delta`` moves ``v`` by ``lam b x delta``: any ``w`` orthogonal to ``b``,
    at cost ``|w| / (lam |b|)`` (``delta = w x b / (lam |b|^2)``).  Along each of
    ``OFFSET_DIRECTIONS`` unit ``e`` in that plane, ``h(v + t e) <= -margin`` is ``p <= -margin``
    and ``mu^2 (|x|^2 - p^2) + (twist <n, b>)^2 <= (margin + p)^2`` with ``x = v + t e``,
    ``p = <n, x>``: a quadratic in ``t``, whose roots are checked against ``h`` itself.
    """
    shape = np.broadcast_shapes(normals.shape, arm.shape, u.shape[:-1] + (3,))
    n = np.broadcast_to(normals, shape)
    a, b = u[..., :3], u[..., 3:]
    b = np.broadcast_to(b, shape)
    v = np.broadcast_to(a + np.cross(b, arm), shape)
    mu = np.broadcast_to(mu, shape[:-1])
    twist = np.broadcast_to(twist, shape[:-1])
    margin = np.broadcast_to(margin, shape[:-1])
    h0 = contact_values(n, arm, mu, twist, u)
    done = h0 <= -margin
    blen = _norm(b)
    e1 = _tangent(b / np.where(blen > 0, blen, 1.0)[..., None], n)
    e2 = np.cross(b / np.where(blen > 0, blen, 1.0)[..., None], e1)
    phi = 2 * np.pi * np.arange(OFFSET_DIRECTIONS) / OFFSET_DIRECTIONS
    e = np.cos(phi)[:, None] * e1[..., None, :] + np.sin(phi)[:, None] * e2[..., None, :]
    ex = (...,) + (None,)
    vv, nn = v[..., None, :], n[..., None, :]
    p0, pe = _dot(nn, vv), _dot(nn, e)
    m2, mg = (mu * mu)[ex], margin[ex]
    c3 = (twist * _dot(n, b))[ex]
    qa = m2 * (1.0 - pe * pe) - pe * pe
    qb = 2.0 * m2 * (_dot(vv, e) - p0 * pe) - 2.0 * (mg + p0) * pe
    qc = m2 * (_dot(vv, vv) - p0 * p0) + c3 * c3 - (mg + p0) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(qb * qb - 4.0 * qa * qc, 0.0))
        flat = np.abs(qa) <= tol.tiny * (np.abs(qb) + np.abs(qc) + tol.tiny)
        roots = np.stack(
            [
                np.where(flat, -qc / qb, (-qb - disc) / (2.0 * qa)),
                np.where(flat, np.inf, (-qb + disc) / (2.0 * qa)),
                (-mg - p0) / pe,
            ],
            axis=-1,
        )  # (..., E, 3)
    roots = np.where(
        np.isfinite(roots) & (roots >= 0), roots * (1.0 + tol.move_overshoot) + tol.tiny, np.inf
    )
    x = vv[..., None, :] + np.where(np.isfinite(roots), roots, 0.0)[..., None] * e[..., None, :]
    value = contact_values(
        nn[..., None, :],
        np.zeros(3),
        mu[ex][..., None],
        twist[ex][..., None],
        np.concatenate([x, np.broadcast_to(b[..., None, None, :], x.shape)], axis=-1),
    )
    roots = np.where(value <= -margin[ex][..., None], roots, np.inf)
    t = roots.min(axis=-1)  # (..., E)
    best = t.argmin(axis=-1)
    tb = np.take_along_axis(t, best[..., None], -1)[..., 0]
    eb = np.take_along_axis(e, best[..., None, None], -2)[..., 0, :]
    ok = np.isfinite(tb) & (blen > 0)
    w = np.where(ok, tb, 0.0)[..., None] * eb
    safe = np.where(blen > 0, blen, 1.0)
    shift = np.cross(w, b) / (lam * safe * safe)[..., None]
    cost = np.where(done, 0.0, np.where(ok, _norm(shift), np.inf))
    return cost, np.where((done | ~ok)[..., None], 0.0, shift)


def sum_model(model: Model) -> Model:
    """The Minkowski-sum model of ``model``'s contacts (``sum_i max(0, h_i)``, the same torque
    scale): the radius's polytope (R.2), whatever metric the grasp is measured in."""
    return Model(metric="Linf", torque_scale=model.torque_scale)


def union_model(model: Model) -> Model:
    """The union model of ``model``'s contacts (``max_i h_i``, the same torque scale): force
    closure is ``0 ∈ int conv(∪ W_i)`` under every metric (R.3's ``holds``)."""
    return Model(metric="L1", torque_scale=model.torque_scale)


def budget_moves(
    normals: np.ndarray,
    arm: np.ndarray,
    mu: np.ndarray,
    twist: np.ndarray,
    u: np.ndarray,
    angle: float,
    shift: float,
    lam: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Moves within a box that lower ``h_i(u)`` most (found, not proven least): each normal
    turned by ``angle`` away from ``v`` in the plane of ``n_i`` and ``v`` (the hard contact's
    steepest turn), then each contact shifted by ``shift`` along the best of
    ``OFFSET_DIRECTIONS`` in the plane ``v`` can move in.  Returns ``(h_i after, n', r' - r)``."""
    shape = np.broadcast_shapes(normals.shape, arm.shape, u.shape[:-1] + (3,))
    n = np.broadcast_to(normals, shape)
    a, b = u[..., :3], u[..., 3:]
    b = np.broadcast_to(b, shape)
    v = np.broadcast_to(a + np.cross(b, arm), shape)
    toward = _tangent(-n, v)
    turned = -_rotate(-n, toward, np.full(shape[:-1], angle))
    blen = _norm(b)
    safe = np.where(blen > 0, blen, 1.0)[..., None]
    e1 = _tangent(b / safe, turned)
    e2 = np.cross(b / safe, e1)
    phi = 2 * np.pi * np.arange(OFFSET_DIRECTIONS) / OFFSET_DIRECTIONS
    e = np.cos(phi)[:, None] * e1[..., None, :] + np.sin(phi)[:, None] * e2[..., None, :]
    w = (lam * blen * shift)[..., None, None] * e  # (..., E, 3)
    x = v[..., None, :] + w
    ex = (...,) + (None,)
    h = contact_values(
        turned[..., None, :],
        np.zeros(3),
        np.broadcast_to(mu, shape[:-1])[ex],
        np.broadcast_to(twist, shape[:-1])[ex],
        np.concatenate([x, np.broadcast_to(b[..., None, :], x.shape)], axis=-1),
    )
    best = h.argmin(axis=-1)
    hb = np.take_along_axis(h, best[..., None], -1)[..., 0]
    wb = np.take_along_axis(w, best[..., None, None], -2)[..., 0, :]
    moved = np.cross(wb, b) / (lam * safe * safe)
    return hb, turned, np.where((blen > 0)[..., None], moved, 0.0)


def contact_gradients(
    normals: np.ndarray, arm: np.ndarray, mu: np.ndarray, twist: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``h_i`` and its derivatives in ``n_i`` (as a vector of R^3), the arm and ``u``: ``(m,)``,
    ``(m, 3)``, ``(m, 3)``, ``(m, 6)`` for one grasp's contacts and one ``u`` ``(6,)``.

    With ``v = a + b x arm``, ``c = n x v``, ``p = <n, b>`` and ``rho = sqrt(mu^2 |c|^2 +
    twist^2 p^2)``: ``dh/dn = v + (mu^2 (|v|^2 n - <n, v> v) + twist^2 p b) / rho``,
    ``g = dh/dv = n + mu^2 (|n|^2 v - <n, v> n) / rho``, ``dh/da = g``,
    ``dh/db = arm x g + twist^2 p n / rho`` and ``dh/darm = g x b`` (the attack's polish).
    """
    a, b = u[:3], u[3:]
    v = a + np.cross(b, arm)
    nv = _dot(normals, v)
    cross = np.cross(normals, v)
    p = normals @ b
    rho = np.sqrt(mu * mu * _dot(cross, cross) + (twist * p) ** 2)
    safe = np.where(rho > tol.tiny, rho, 1.0)[:, None]
    on = (rho > tol.tiny)[:, None]
    m2 = (mu * mu)[:, None]
    t2p = (twist * twist * p)[:, None]
    vv = _dot(v, v)[:, None]
    nn = _dot(normals, normals)[:, None]
    dn = v + np.where(on, (m2 * (vv * normals - nv[:, None] * v) + t2p * b) / safe, 0.0)
    g = normals + np.where(on, m2 * (nn * v - nv[:, None] * normals) / safe, 0.0)
    db = np.cross(arm, g) + np.where(on, t2p * normals / safe, 0.0)
    darm = np.cross(g, b)
    h = nv + rho
    return h, dn, darm, np.concatenate([g, db], axis=1)
