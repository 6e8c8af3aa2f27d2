"""A change of direction coordinates that makes the min-norm search well conditioned.

For any invertible ``B`` (6 x 6), the wrench set ``S' = B^T S`` has the support function

    h_{S'}(u') = max_{x in S} <B^T x, u'> = h_S(B u'),

so ``u'`` is a witness for ``S'`` (``h_{S'}(u') < 0``) exactly when ``u = B u'`` is one for ``S``
(Lemma 3.7), and a point ``x'`` of ``S'`` is the point ``x = B^{-T} x'`` of ``S``.  The
contact frames of ``S'`` are the frames of ``S`` times ``B`` (``Z_i B``).

The choice here whitens the frames: with ``M = [Z_1; ...; Z_m]`` (``3m x 6``),
``(M B)^T (M B) = I``.  Because each contact's frame ``(n_i, t1_i, t2_i)`` is orthonormal, ``M^T M``
has a closed form that depends on the contact offsets only: with ``p`` the contacts' centroid,
``r_i' = r_i - p`` and ``J = sum_i |r_i'|^2 I - r_i' r_i'^T`` (their inertia about ``p``),

    B^T = diag(I / sqrt(m), L^{-1}) [[I, 0], [-[p]x, I]],       J = L L^T (Cholesky).

In these coordinates the disc centres' wrenches are balanced, and Gilbert's first direction
``-mean_i c_i'`` is the least-squares direction whose contact velocities all point against the
normals.  On the paper's U' this halves the min-norm steps (``benchmarks/rejection.py``).

Contact models (``model/``).  The identity ``h_{S'}(u') = h_S(B u')`` holds for every set and
every invertible ``B``, so whitening is sound under any model; only its conditioning depends on
the choice.  ``rejection`` passes the model's moment arms ``lambda r_i`` as the offsets: the
frame rows ``(t, lambda r_i x t)`` are the hard-contact rows at the contacts ``z + lambda r_i``,
which ``B`` whitens exactly as above (a torque scale is a change of the contacts' scale, which
``test_whitening_loses_no_rejection_at_any_scale`` covers).  A soft finger's twist row
``T3_i = (0, lambda n_i)`` is mapped by the same ``B`` (``Whitening.rows``) but is not part of
``M`` (no more than the weights ``mu_i`` are): ``B`` stays the hard-contact whitening of the
arms, sound for the soft ball and measured to shorten the search on it as well.

Nothing here is trusted: every witness found in whitened coordinates is mapped back and
re-checked in the original ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .tolerances import tol

#: Relative ridge added to ``J`` before its Cholesky factor is taken (collinear contacts).
RIDGE = tol.ridge
#: Whitening is skipped when the contacts' centroid is farther than this many times their
#: spread from the centre of mass (torques about the centroid would cancel to round-off):
#: ``tol.whiten_far``.
FAR = tol.whiten_far
#: ... and when the contacts' RMS distance from their centroid leaves this range.  ``B`` then
#: stretches some directions by more than 1e4, and the witnesses the whitened search prefers
#: would have margins too small, in the original units, for the rejection's threshold
#: (``REJECT_MARGIN (1 + mu)(1 + r)``); the original coordinates do better there:
#: ``(tol.whiten_spread_min, tol.whiten_spread_max)``.
SPREAD_RANGE = (tol.whiten_spread_min, tol.whiten_spread_max)


@dataclass(frozen=True)
class Whitening:
    """``B`` per grasp ``(n, 6, 6)`` (``u = B u'``) and the Frobenius norm of ``B^{-T}``,
    ``point_scale >= |x| / |x'|`` for a point ``x' = B^T x``.
    """

    B: np.ndarray
    point_scale: np.ndarray

    def directions(self, u: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Whitened directions ``u'`` ``(k, 6)`` of the grasps ``rows`` as directions of ``S``.

        That is ``B u'`` for each grasp's ``B``.
        """
        return np.einsum("kij,kj->ki", self.B[rows], u)

    def rows(self, rows: np.ndarray) -> np.ndarray:
        """Rows of linear functionals ``<row, u>`` (``(n, ..., 6)``, all grasps) in whitened
        coordinates: ``row B``, since ``<row, B u'> = <row B, u'>`` (e.g. a soft finger's twist)."""
        n = len(rows)
        return np.matmul(rows.reshape(n, -1, 6), self.B).reshape(rows.shape)


def _cross_times(p: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``[p]x A``: each column of ``A`` crossed with ``p`` from the left.

    ``p`` is ``(n, 3)`` and ``A`` ``(n, 3, k)``.
    """
    out = np.empty_like(a)
    out[:, 0] = p[:, 1, None] * a[:, 2] - p[:, 2, None] * a[:, 1]
    out[:, 1] = p[:, 2, None] * a[:, 0] - p[:, 0, None] * a[:, 2]
    out[:, 2] = p[:, 0, None] * a[:, 1] - p[:, 1, None] * a[:, 0]
    return out


def _cholesky3(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower Cholesky factors of symmetric ``(n, 3, 3)`` matrices in closed form.

    Returns the factors and a mask of the matrices where they exist.
    """
    l11 = np.sqrt(np.maximum(a[:, 0, 0], 0.0))
    ok = l11 > 0
    s11 = np.where(ok, l11, 1.0)
    l21, l31 = a[:, 1, 0] / s11, a[:, 2, 0] / s11
    d22 = a[:, 1, 1] - l21 * l21
    ok &= d22 > 0
    l22 = np.sqrt(np.where(ok, d22, 1.0))
    l32 = (a[:, 2, 1] - l31 * l21) / l22
    d33 = a[:, 2, 2] - l31 * l31 - l32 * l32
    ok &= d33 > 0
    l33 = np.sqrt(np.where(ok, d33, 1.0))
    L = np.zeros_like(a)
    L[:, 0, 0], L[:, 1, 0], L[:, 1, 1] = s11, l21, l22
    L[:, 2, 0], L[:, 2, 1], L[:, 2, 2] = l31, l32, l33
    return L, ok


def _lower_inverse3(L: np.ndarray) -> np.ndarray:
    """Inverses of lower-triangular ``(n, 3, 3)`` matrices with positive diagonals (closed form)."""
    a, b, c = L[:, 0, 0], L[:, 1, 1], L[:, 2, 2]
    d, e, f = L[:, 1, 0], L[:, 2, 0], L[:, 2, 1]
    inv = np.zeros_like(L)
    inv[:, 0, 0], inv[:, 1, 1], inv[:, 2, 2] = 1.0 / a, 1.0 / b, 1.0 / c
    inv[:, 1, 0] = -d / (a * b)
    inv[:, 2, 1] = -f / (b * c)
    inv[:, 2, 0] = (d * f - b * e) / (a * b * c)
    return inv


def whiten(frames: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, Whitening]:
    """Whitened contact frames ``Z_i B`` ``(n, m, 3, 6)`` and the ``Whitening`` that maps back.

    The frames are multiplied by ``B`` (one batched 6 x 6 product).  A grasp keeps ``B = I``
    when its contacts are too close to collinear for ``J`` to be factored (after the
    ``RIDGE``), when they sit so far from the centre of mass, relative to their spread
    (``|p|^2 > FAR^2 sum_i |r_i - p|^2``), that the torques about ``p`` would lose their digits,
    or when their RMS spread is outside ``SPREAD_RANGE``.
    """
    n, m = frames.shape[:2]
    p = sum(offsets[:, i] for i in range(m)) / m  # (n, 3): the centroid
    rc = offsets - p[:, None, :]
    x, y, z = rc[..., 0], rc[..., 1], rc[..., 2]
    xx, yy, zz = np.sum(x * x, axis=1), np.sum(y * y, axis=1), np.sum(z * z, axis=1)
    spread = xx + yy + zz
    ridge = RIDGE * spread / 3.0
    J = np.empty((n, 3, 3))  # sum |r'|^2 I - r' r'^T
    J[:, 0, 0], J[:, 1, 1], J[:, 2, 2] = yy + zz + ridge, xx + zz + ridge, xx + yy + ridge
    J[:, 0, 1] = J[:, 1, 0] = -np.sum(x * y, axis=1)
    J[:, 0, 2] = J[:, 2, 0] = -np.sum(x * z, axis=1)
    J[:, 1, 2] = J[:, 2, 1] = -np.sum(y * z, axis=1)
    L, ok = _cholesky3(J)
    with np.errstate(
        divide="ignore", over="ignore", invalid="ignore"
    ):  # such rows keep B = I below
        Linv = _lower_inverse3(L)
    pp = np.einsum("ni,ni->n", p, p)
    ok &= (pp <= FAR**2 * spread) & np.all(np.isfinite(Linv.reshape(n, 9)), axis=1)
    rms = np.sqrt(spread / m)
    ok &= (rms >= SPREAD_RANGE[0]) & (rms <= SPREAD_RANGE[1])
    B = np.zeros((n, 6, 6))  # B = T^T D^T
    LinvT = Linv.transpose(0, 2, 1)
    B[:, :3, :3] = np.eye(3) / np.sqrt(m)
    B[:, :3, 3:] = _cross_times(p, LinvT)
    B[:, 3:, 3:] = LinvT
    # |B^{-T}|_F in closed form: B^{-T} = T^{-1} D^{-1} = [[sqrt(m) I, 0], [sqrt(m) [p]x, L]],
    # with |[p]x|^2 = 2 |p|^2
    with np.errstate(over="ignore", invalid="ignore"):
        scale_x = np.sqrt(3.0 * m + 2.0 * m * pp + np.einsum("nij,nij->n", L, L))
    ok &= np.isfinite(scale_x)
    if not np.all(ok):
        B[~ok], scale_x[~ok] = np.eye(6), np.sqrt(6.0)
    white = np.matmul(frames.reshape(n, 3 * m, 6), B).reshape(frames.shape)
    return white, Whitening(B, scale_x)
