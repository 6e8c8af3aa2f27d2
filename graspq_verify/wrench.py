"""Wrench map, grasp matrix and the closed-form support function of ``S(g)`` (Lemma 3.5).

Conventions (the README's "Conventions"): the wrench of a force ``f`` at contact ``c`` is
``w(f) = (f, (c - z) x f)``; its adjoint is ``w^t(a, b) = a + b x (c - z)``.  For a direction
``u = (a, b)`` and ``v_i = a + b x (c_i - z)``, Lemma 3.5 gives

    h_i(u) = <n_i, v_i> + mu ||n_i x v_i||,        h_S(u) = max_i h_i(u).

Everything here works on batches: offsets and normals ``(n, m, 3)``, ``mu`` ``(n,)`` and
directions ``(n, k, 6)``.
"""

from __future__ import annotations

from typing import overload

import numpy as np
import numpy.typing as npt

from . import validate
from .errors import InvalidArgumentError
from .grasp import AnyGrasp, Grasp, GraspBatch, as_batch
from .model import Frames, frame_rows, grasp_matrix_of


def wrenches(offsets: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """``w(f) = (f, (c - z) x f)`` for forces ``(n, m, k, 3)`` at offsets ``(n, m, 3)``.

    The result has shape ``(n, m, k, 6)``.
    """
    torques = np.cross(offsets[..., None, :], forces)
    return np.concatenate([forces, torques], axis=-1)


def grasp_matrix(g: AnyGrasp) -> np.ndarray:
    """The grasp matrix ``G`` (``6 x 3m``; ``(n, 6, 3m)`` for a batch): ``G F = sum_i w_i(F_i)``."""
    if isinstance(g, Grasp):
        return grasp_matrix_of(g.offsets)
    return grasp_matrix_of(as_batch(g).offsets)


def adjoint(offsets: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``v_i = w_i^t(u) = a + b x (c_i - z)`` for directions ``(n, k, 6)`` -> ``(n, k, m, 3)``."""
    a, b = u[..., None, :3], u[..., None, 3:]
    return a + np.cross(b, offsets[:, None, :, :])


def contact_support(
    offsets: np.ndarray, normals: np.ndarray, mu: np.ndarray, u: np.ndarray
) -> np.ndarray:
    """``h_i(u) = <n_i, v_i> + mu ||n_i x v_i||`` for every contact (Lemma 3.5): ``(n, k, m)``."""
    v = adjoint(offsets, u)
    vn = np.einsum("nkmi,nmi->nkm", v, normals)
    vt = v - vn[..., None] * normals[:, None, :, :]
    return vn + mu[:, None, None] * np.linalg.norm(vt, axis=-1)


def contact_frames(offsets: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Rows ``(n_i, r_i x n_i)``, ``(t1_i, r_i x t1_i)``, ``(t2_i, r_i x t2_i)`` per contact.

    The result has shape ``(n, m, 3, 6)``: ``model.frame_rows`` with the offsets as moment arms
    (the paper's model).  With ``t1, t2 = R(n_i) e1, R(n_i) e2`` and ``y = Z_i u`` these give
    Lemma 3.5 as ``h_i(u) = y_0 + mu sqrt(y_1^2 + y_2^2)``, since ``<x, v_i> = <w_i(x), u>``.
    """
    return frame_rows(offsets, normals)


def frame_support(
    frames: np.ndarray, mu: np.ndarray, u: np.ndarray, centre: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """``h_S(u)`` and a support point's wrench (a subgradient of ``h_S``) for ``k`` grasps at once.

    Lemma 3.5 in the contact frames: ``y = Z_i u`` gives ``h_i = y_0 + mu |(y_1, y_2)|``, and the
    maximiser on ``C(n_i)`` is the force ``n_i + mu (y_1 t1_i + y_2 t2_i) / |(y_1, y_2)|``, whose
    wrench is the gradient of ``h_i``.  ``frames`` are ``contact_frames`` ``(k, m, 3, 6)``, ``u``
    is ``(k, 6)``.  The first maximising contact is taken (as in Algorithm 1); where its
    tangential part vanishes, the subgradient is the disc centre's wrench when ``centre`` (the
    paper's choice), else the circle point ``n + mu t1``.  The frame is orthonormal, so the
    point lies on the circle to round-off even when ``v`` is nearly parallel to ``n``.
    (``model.Frames.support`` of the paper's model: the same numbers, bit for bit.)
    """
    k, m = frames.shape[:2]
    paper = Frames(frames, np.broadcast_to(mu[:, None], (k, m)), np.zeros((k, m)), None, "L1")
    return paper.support(u, centre)


def circle_wrenches(
    frames: np.ndarray, mu: float, contact: np.ndarray, angle: np.ndarray
) -> np.ndarray:
    """Wrenches ``w_i(n_i + mu (cos a t1_i + sin a t2_i))`` of friction-circle points.

    In the contact frames they are ``Z_i0 + mu (cos a Z_i1 + sin a Z_i2)``.  ``frames`` are one
    grasp's ``contact_frames`` ``(m, 3, 6)``; ``contact`` and ``angle`` ``(k,)``.
    """
    z = frames[contact]
    return z[:, 0] + mu * (np.cos(angle)[:, None] * z[:, 1] + np.sin(angle)[:, None] * z[:, 2])


def _directions(g: AnyGrasp, u: npt.ArrayLike) -> tuple[GraspBatch, np.ndarray, tuple[int, ...]]:
    """Validate directions for a grasp or batch.

    Returns the batch, the directions as ``(n, k, 6)`` and the shape of the output.
    """
    batch = as_batch(g)
    arr = validate.number("u", u)
    if arr.shape[-1:] != (6,):
        raise InvalidArgumentError(
            "u", f"directions must have a last axis of length 6, got shape {arr.shape}"
        )
    if isinstance(g, Grasp):
        if arr.ndim > 2:
            raise InvalidArgumentError(
                "u", f"must have shape (6,) or (k, 6) for one grasp, got {arr.shape}"
            )
        return batch, arr.reshape(1, -1, 6), arr.shape[:-1]
    n = len(batch)
    if arr.ndim not in (2, 3) or arr.shape[0] != n:
        raise InvalidArgumentError(
            "u", f"must have shape ({n}, 6) or ({n}, k, 6) for a batch of {n}, got {arr.shape}"
        )
    return batch, arr.reshape(n, -1, 6), arr.shape[:-1]


@overload
def support_function(
    g: GraspBatch, u: npt.ArrayLike, *, metric: str = "L1", torque_scale: float = 1.0
) -> np.ndarray: ...


@overload
def support_function(
    g: Grasp, u: npt.ArrayLike, *, metric: str = "L1", torque_scale: float = 1.0
) -> float | np.ndarray: ...


def support_function(
    g: AnyGrasp, u: npt.ArrayLike, *, metric: str = "L1", torque_scale: float = 1.0
) -> float | np.ndarray:
    """``h_S(u) = max_i <n_i, v_i> + mu ||n_i x v_i||`` (Lemma 3.5), for a grasp or a batch.

    One grasp: ``u`` of shape ``(6,)`` gives a float, ``(k, 6)`` an array ``(k,)``.  A batch of
    ``n``: ``u`` of shape ``(n, 6)`` gives ``(n,)``, ``(n, k, 6)`` gives ``(n, k)``.

    Other models (``model.py``: per-contact ``mu``, soft fingers, ``torque_scale``, ``metric``)
    give ``h_i = <n_i, v> + sqrt(mu_i^2 |n_i x v|^2 + gamma_i^2 lambda^2 <n_i, b>^2)`` with
    ``v = a + lambda b x (c_i - z)``, aggregated as ``max_i h_i`` (L1) or ``sum_i max(0, h_i)``
    (Linf, the support function of ``S_inf``; 0 where every ``h_i <= 0``).
    """
    from .model import check_scale, frames_of, model_of

    batch, dirs, shape = _directions(g, u)
    model = model_of(metric, torque_scale)
    if model.is_default and batch.mu.ndim == 1 and not batch.has_torsion:
        h = contact_support(batch.offsets, batch.normals, batch.mu, dirs).max(axis=-1)
    else:
        check_scale(batch, model)
        n, k = dirs.shape[:2]
        per = frames_of(batch, model).repeat(k).contact_support(dirs.reshape(n * k, 6))
        h = per.max(axis=-1) if model.metric == "L1" else np.maximum(per, 0.0).sum(axis=-1)
        h = h.reshape(n, k)
    out = h.reshape(shape)
    return float(out) if out.ndim == 0 else out


def support_subgradient(g: AnyGrasp, u: npt.ArrayLike) -> np.ndarray:
    """A subgradient of ``h_S`` at ``u`` (the gradient where smooth), shaped like ``u``.

    It is the wrench of the support point (Lemma 3.5): ``(x, (c_i - z) x x)`` with
    ``x = n_i + mu t`` on the friction circle of the first maximising contact; the paper's
    ``(n_i, (c_i - z) x n_i)`` where ``n_i x v_i = 0``.
    """
    batch, dirs, shape = _directions(g, u)
    n, k = dirs.shape[:2]
    frames = np.repeat(contact_frames(batch.offsets, batch.normals), k, axis=0)
    _, grad = frame_support(frames, np.repeat(batch.mu, k), dirs.reshape(n * k, 6), centre=True)
    return grad.reshape(shape + (6,))
