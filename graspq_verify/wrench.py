"""Wrench map, grasp matrix and the closed-form support function of ``S(g)`` (Lemma 3.5).

Conventions (DESIGN.md): the wrench of a force ``f`` at contact ``c`` is
``w(f) = (f, (c - z) x f)``; its adjoint is ``w^t(a, b) = a + b x (c - z)``.  For a direction
``u = (a, b)`` and ``v_i = a + b x (c_i - z)``, Lemma 3.5 gives

    h_i(u) = <n_i, v_i> + mu ||n_i x v_i||,        h_S(u) = max_i h_i(u).

Everything here works on batches: offsets and normals ``(n, m, 3)``, ``mu`` ``(n,)`` and
directions ``(n, k, 6)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .cones import rotation_to_normal
from .errors import InvalidGraspError
from .grasp import AnyGrasp, Grasp, as_batch


def wrenches(offsets: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """``w(f) = (f, (c - z) x f)`` for forces ``(n, m, k, 3)`` at offsets ``(n, m, 3)`` -> ``(n, m, k, 6)``."""
    torques = np.cross(offsets[..., None, :], forces)
    return np.concatenate([forces, torques], axis=-1)


def grasp_matrix_of(offsets: np.ndarray) -> np.ndarray:
    """``G`` from contact offsets ``c_i - z`` of shape ``(..., m, 3)``: ``(..., 6, 3m)``."""
    r = np.asarray(offsets, dtype=float)
    m = r.shape[-2]
    G = np.zeros(r.shape[:-2] + (6, m, 3))
    eye = np.arange(3)
    G[..., eye, :, eye] = 1.0                              # force rows: F_i itself
    G[..., 3, :, 1], G[..., 3, :, 2] = -r[..., 2], r[..., 1]   # torque rows: [r_i]_x F_i
    G[..., 4, :, 0], G[..., 4, :, 2] = r[..., 2], -r[..., 0]
    G[..., 5, :, 0], G[..., 5, :, 1] = -r[..., 1], r[..., 0]
    return G.reshape(r.shape[:-2] + (6, 3 * m))


def grasp_matrix(g: AnyGrasp) -> np.ndarray:
    """The grasp matrix ``G`` (``6 x 3m``; ``(n, 6, 3m)`` for a batch) with ``G F = sum_i w_i(F_i)``."""
    if isinstance(g, Grasp):
        return grasp_matrix_of(g.offsets)
    return grasp_matrix_of(as_batch(g).offsets)


def adjoint(offsets: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``v_i = w_i^t(u) = a + b x (c_i - z)`` for directions ``(n, k, 6)`` -> ``(n, k, m, 3)``."""
    a, b = u[..., None, :3], u[..., None, 3:]
    return a + np.cross(b, offsets[:, None, :, :])


def contact_support(offsets: np.ndarray, normals: np.ndarray, mu: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``h_i(u) = <n_i, v_i> + mu ||n_i x v_i||`` for every contact (Lemma 3.5): ``(n, k, m)``."""
    v = adjoint(offsets, u)
    vn = np.einsum("nkmi,nmi->nkm", v, normals)
    vt = v - vn[..., None] * normals[:, None, :, :]
    return vn + mu[:, None, None] * np.linalg.norm(vt, axis=-1)


@dataclass(frozen=True)
class SupportPoint:
    """``h_S(u)``, the maximising contact and the maximising wrench, for each direction.

    ``force`` is a point of the friction circle ``C(n_i)`` of the maximising contact ``i``
    (``index``) with ``<force, v_i> = h_S(u)``; ``wrench = w_i(force)`` is a point of ``S(g)``
    and a subgradient of ``h_S`` at ``u``.  ``smooth`` is False where ``n_i x v_i = 0``: there
    every point of the circle attains the maximum.
    """

    value: np.ndarray
    index: np.ndarray
    force: np.ndarray
    wrench: np.ndarray
    smooth: np.ndarray


def support_point(offsets: np.ndarray, normals: np.ndarray, mu: np.ndarray, u: np.ndarray,
                  centre_if_degenerate: bool = False) -> SupportPoint:
    """The support point of ``S(g)`` in each direction ``u`` (``(n, k, 6)``), in closed form.

    The first contact attaining ``h_S`` is chosen (as in the paper's Algorithm 1).  Its
    maximiser on ``C(n_i)`` is ``n_i + mu t``, ``t`` the unit tangential part of ``v_i``; the
    gradient of ``h_i`` is that point's wrench.  Where ``n_i x v_i = 0`` the paper's
    subgradient ``(n_i, (c_i - z) x n_i)`` (the disc's centre) is used when
    ``centre_if_degenerate``, otherwise a point of the circle (``n_i + mu R(n_i) e1``).
    """
    v = adjoint(offsets, u)                                             # (n, k, m, 3)
    vn = np.einsum("nkmi,nmi->nkm", v, normals)
    vt = v - vn[..., None] * normals[:, None, :, :]
    vt_norm = np.linalg.norm(vt, axis=-1)
    h = vn + mu[:, None, None] * vt_norm
    index = np.argmax(h, axis=-1)                                       # first maximiser
    take = index[..., None, None]
    n_sel = np.take_along_axis(np.broadcast_to(normals[:, None], v.shape), take, axis=2)[:, :, 0]
    r_sel = np.take_along_axis(np.broadcast_to(offsets[:, None], v.shape), take, axis=2)[:, :, 0]
    vt_sel = np.take_along_axis(vt, take, axis=2)[:, :, 0]
    # a second projection: when v is nearly parallel to n the first leaves a normal part of
    # relative size eps / |v_t|, which would lift the support point off the circle's plane
    vt_sel = vt_sel - np.einsum("nki,nki->nk", vt_sel, n_sel)[..., None] * n_sel
    norm_sel = np.linalg.norm(vt_sel, axis=-1)
    # A tangential part at round-off level carries no direction: treat it as zero.
    smooth = norm_sel > 1e-13 * (1.0 + np.linalg.norm(v, axis=-1).max(axis=-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        tangent = np.where(smooth[..., None], vt_sel / norm_sel[..., None], 0.0)
    if not centre_if_degenerate and not np.all(smooth):
        fallback = rotation_to_normal(n_sel)[..., :, 0]
        tangent = np.where(smooth[..., None], tangent, fallback)
    force = n_sel + mu[:, None, None] * tangent
    wrench = np.concatenate([force, np.cross(r_sel, force)], axis=-1)
    return SupportPoint(np.max(h, axis=-1), index, force, wrench, smooth)


def contact_frames(offsets: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Rows ``(n_i, r_i x n_i)``, ``(t1_i, r_i x t1_i)``, ``(t2_i, r_i x t2_i)`` per contact: ``(n, m, 3, 6)``.

    With ``t1, t2 = R(n_i) e1, R(n_i) e2`` and ``y = Z_i u`` these give Lemma 3.5 as
    ``h_i(u) = y_0 + mu sqrt(y_1^2 + y_2^2)``, since ``<x, v_i> = <w_i(x), u>``: the three rows
    are the wrenches of ``n_i``, ``t1_i`` and ``t2_i``.  Precomputing them turns every
    evaluation of ``h_S`` into one batched matrix-vector product.
    """
    rot = rotation_to_normal(normals)                                   # (n, m, 3, 3)
    frames = np.empty(normals.shape[:-1] + (3, 6))
    frames[..., 0, :3], frames[..., 1, :3], frames[..., 2, :3] = rot[..., :, 2], rot[..., :, 0], rot[..., :, 1]
    axes = frames[..., :3]
    r = offsets[..., None, :]
    frames[..., 3] = r[..., 1] * axes[..., 2] - r[..., 2] * axes[..., 1]
    frames[..., 4] = r[..., 2] * axes[..., 0] - r[..., 0] * axes[..., 2]
    frames[..., 5] = r[..., 0] * axes[..., 1] - r[..., 1] * axes[..., 0]
    return frames


def _directions(g: AnyGrasp, u: Any) -> tuple:
    """Validate directions for a grasp or batch; return the batch, ``(n, k, 6)`` directions and the output shape."""
    batch = as_batch(g)
    arr = np.asarray(u, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise InvalidGraspError("u", "contains NaN or infinity")
    if arr.shape[-1:] != (6,):
        raise InvalidGraspError("u", f"directions must have a last axis of length 6, got shape {arr.shape}")
    if isinstance(g, Grasp):
        if arr.ndim > 2:
            raise InvalidGraspError("u", f"must have shape (6,) or (k, 6) for one grasp, got {arr.shape}")
        return batch, arr.reshape(1, -1, 6), arr.shape[:-1]
    n = len(batch)
    if arr.ndim not in (2, 3) or arr.shape[0] != n:
        raise InvalidGraspError("u", f"must have shape ({n}, 6) or ({n}, k, 6) for a batch of {n}, got {arr.shape}")
    return batch, arr.reshape(n, -1, 6), arr.shape[:-1]


def support_function(g: AnyGrasp, u: Any) -> Any:
    """``h_S(u) = max_i <n_i, v_i> + mu ||n_i x v_i||`` (Lemma 3.5), for a grasp or a batch.

    One grasp: ``u`` of shape ``(6,)`` gives a float, ``(k, 6)`` an array ``(k,)``.  A batch of
    ``n``: ``u`` of shape ``(n, 6)`` gives ``(n,)``, ``(n, k, 6)`` gives ``(n, k)``.
    """
    batch, dirs, shape = _directions(g, u)
    h = contact_support(batch.offsets, batch.normals, batch.mu, dirs).max(axis=-1)
    out = h.reshape(shape)
    return float(out) if out.ndim == 0 else out


def support_subgradient(g: AnyGrasp, u: Any) -> np.ndarray:
    """A subgradient of ``h_S`` at ``u`` (the gradient where smooth), shaped like ``u``.

    It is the wrench of the support point (Lemma 3.5): ``(x, (c_i - z) x x)`` with
    ``x = n_i + mu t`` on the friction circle of the first maximising contact; the paper's
    ``(n_i, (c_i - z) x n_i)`` where ``n_i x v_i = 0``.
    """
    batch, dirs, shape = _directions(g, u)
    sp = support_point(batch.offsets, batch.normals, batch.mu, dirs, centre_if_degenerate=True)
    return sp.wrench.reshape(shape + (6,))
