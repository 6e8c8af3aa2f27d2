"""Wrench map, grasp matrix and the closed-form support function of ``S(g)`` (Lemma 3.5).

Conventions (``docs/guide/conventions.md``): the wrench of a force ``f`` at contact ``c`` is
``w(f) = (f, (c - z) x f)``; its adjoint is ``w^t(a, b) = a + b x (c - z)``.  For a direction
``u = (a, b)`` and ``v_i = a + b x (c_i - z)``, Lemma 3.5 gives

    h_i(u) = <n_i, v_i> + mu ||n_i x v_i||,        h_S(u) = max_i h_i(u).

Everything here works on batches: offsets and normals ``(n, m, 3)``, ``mu`` ``(n,)`` and
directions ``(n, k, 6)``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from . import validate
from .cones import rotation_of_unit
from .errors import InvalidArgumentError
from .grasp import AnyGrasp, Grasp, GraspBatch, as_batch
from .tolerances import tol


def grasp_matrix_of(offsets: np.ndarray) -> np.ndarray:
    """``G`` from contact offsets ``c_i - z`` of shape ``(..., m, 3)``: ``(..., 6, 3m)``."""
    r = np.asarray(offsets, dtype=float)
    m = r.shape[-2]
    G = np.zeros(r.shape[:-2] + (6, m, 3))
    eye = np.arange(3)
    G[..., eye, :, eye] = 1.0  # force rows: F_i itself
    G[..., 3, :, 1], G[..., 3, :, 2] = -r[..., 2], r[..., 1]  # torque rows: [r_i]_x F_i
    G[..., 4, :, 0], G[..., 4, :, 2] = r[..., 2], -r[..., 0]
    G[..., 5, :, 0], G[..., 5, :, 1] = -r[..., 1], r[..., 0]
    return G.reshape(r.shape[:-2] + (6, 3 * m))


def frame_rows(arm: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Rows ``e_i = (n_i, a_i x n_i)``, ``T1_i``, ``T2_i`` per contact, ``(n, m, 3, 6)``.

    ``a_i`` are the moment arms (``arms``); ``t1, t2 = R(n_i) e1, R(n_i) e2``.  With ``y = Z_i u``
    the support function of a hard contact is ``y_0 + mu |(y_1, y_2)|`` (Lemma 3.5), since
    ``<x, v_i> = <w_i(x), u>``.
    """
    rot = rotation_of_unit(normals)  # (n, m, 3, 3); a grasp's normals are checked already
    frames = np.empty(normals.shape[:-1] + (3, 6))
    frames[..., 0, :3], frames[..., 1, :3], frames[..., 2, :3] = (
        rot[..., :, 2],
        rot[..., :, 0],
        rot[..., :, 1],
    )
    axes = frames[..., :3]
    r = arm[..., None, :]
    frames[..., 3] = r[..., 1] * axes[..., 2] - r[..., 2] * axes[..., 1]
    frames[..., 4] = r[..., 2] * axes[..., 0] - r[..., 0] * axes[..., 2]
    frames[..., 5] = r[..., 0] * axes[..., 1] - r[..., 1] * axes[..., 0]
    return frames


def wrenches(offsets: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """``w(f) = (f, (c - z) x f)`` for forces ``(n, m, k, 3)`` at offsets ``(n, m, 3)``.

    The result has shape ``(n, m, k, 6)``.
    """
    torques = np.cross(offsets[..., None, :], forces)
    return np.concatenate([forces, torques], axis=-1)


def grasp_matrix(g: AnyGrasp) -> np.ndarray:
    """The grasp matrix ``G`` (``6 x 3m``; ``(n, 6, 3m)`` for a batch): ``G F = sum_i w_i(F_i)``.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The grasp, or ``n`` grasps.

    Returns
    -------
    numpy.ndarray, shape (6, 3m) or (n, 6, 3m)
        Columns ``3i .. 3i+2`` map the force ``F_i`` at contact ``i`` (newtons, or per unit
        normal force) to its wrench ``(F_i, (c_i - z) x F_i)``: force rows, then torque rows
        (force times the contacts' length unit).

    Notes
    -----
    The paper's model: no torque scale and no soft-finger moments (``socp.grasp_matrix_rank``
    and the models of ``graspq_verify.model`` add those).

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    ...              [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], mu=0.5)
    >>> G = gv.grasp_matrix(g)
    >>> G.shape, gv.grasp_matrix(g.as_batch()).shape
    ((6, 9), (1, 6, 9))
    >>> squeeze = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    >>> bool(np.allclose(G @ squeeze.ravel(), 0.0))  # an internal force: no net wrench
    True
    """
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

    The result has shape ``(n, m, 3, 6)``: ``frame_rows`` with the offsets as moment arms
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
    (``model.Frames.support`` of the paper's model: the same numbers, bit for bit; both call
    ``disc_point``.)
    """
    k, m = frames.shape[:2]
    y = np.einsum("nmkj,nj->nmk", frames, u)
    y0, yt = y[..., 0], y[..., 1:]
    tangential = np.sqrt(yt[..., 0] * yt[..., 0] + yt[..., 1] * yt[..., 1])
    mu_rows = np.broadcast_to(mu[:, None], (k, m))
    per_contact = y0 + mu_rows * tangential
    best = np.argmax(per_contact, axis=1)
    rows = np.arange(len(u))
    yb = np.concatenate([y0[rows, best][:, None], yt[rows, best]], axis=1)
    point = disc_point(frames[rows, best], yb, tangential[rows, best], mu_rows[rows, best], centre)
    return per_contact[rows, best], point


def disc_point(
    frames: np.ndarray, y: np.ndarray, tangential: np.ndarray, mu: np.ndarray, centre: bool
) -> np.ndarray:
    """The wrench of the maximiser of ``<w_i(x), u>`` over one contact's disc (Lemma 3.5).

    ``frames`` are the contact's rows ``(k, 3, 6)``, ``y = Z_i u`` ``(k, 3)``, ``tangential`` is
    ``|(y_1, y_2)|`` and ``mu`` the friction ``(k,)``.  The maximiser is the force ``n_i + mu (y_1
    t1_i + y_2 t2_i) / |(y_1, y_2)|``; where the tangential part vanishes (to round-off), the
    disc centre ``n_i`` when ``centre``, else the circle point ``n_i + mu t1_i``.
    """
    t = tangential
    smooth = t > tol.smooth * (np.abs(y[:, 0]) + t + tol.tiny)
    coef = np.empty_like(y)  # the force n + mu t in the frame (n, t1, t2)
    coef[:, 0] = 1.0
    safe_mu = mu / np.where(smooth, t, 1.0)
    coef[:, 1] = np.where(smooth, safe_mu * y[:, 1], 0.0 if centre else mu)
    coef[:, 2] = np.where(smooth, safe_mu * y[:, 2], 0.0)
    return np.asarray(np.einsum("nk,nkj->nj", coef, frames))


def circle_wrenches(
    frames: np.ndarray, mu: float, contact: np.ndarray, angle: np.ndarray
) -> np.ndarray:
    """Wrenches ``w_i(n_i + mu (cos a t1_i + sin a t2_i))`` of friction-circle points.

    In the contact frames they are ``Z_i0 + mu (cos a Z_i1 + sin a Z_i2)``.  ``frames`` are one
    grasp's ``contact_frames`` ``(m, 3, 6)``; ``contact`` and ``angle`` ``(k,)``.
    """
    z = frames[contact]
    return z[:, 0] + mu * (np.cos(angle)[:, None] * z[:, 1] + np.sin(angle)[:, None] * z[:, 2])


def batch_directions(
    g: AnyGrasp, u: npt.ArrayLike
) -> tuple[GraspBatch, np.ndarray, tuple[int, ...]]:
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


def support_subgradient(g: AnyGrasp, u: npt.ArrayLike) -> np.ndarray:
    """A subgradient of ``h_S`` at ``u`` (the gradient where smooth), shaped like ``u``.

    It is the wrench of the support point (Lemma 3.5): ``(x, (c_i - z) x x)`` with
    ``x = n_i + mu t`` on the friction circle of the first maximising contact; the paper's
    ``(n_i, (c_i - z) x n_i)`` where ``n_i x v_i = 0``.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The grasp (hard contacts, one ``mu`` per grasp: the paper's model; others are
        refused), or ``n`` grasps.
    u : array_like, shape (6,) or (k, 6); (n, 6) or (n, k, 6) for a batch
        Wrench-space directions ``(force, torque)``; need not be unit.

    Returns
    -------
    numpy.ndarray
        The subgradients, shaped like ``u``.

    Raises
    ------
    InvalidArgumentError
        ``u`` not finite, or of another shape; a per-contact ``mu`` (field ``mu``) or a soft
        finger (field ``torsion``): outside the paper's model, whose closed form this is.

    See Also
    --------
    support_function : ``h_S(u)`` itself.

    Notes
    -----
    ``h_S(u) = max_i h_i(u)`` with ``h_i(u) = <n_i, v_i> + mu |n_i x v_i|`` and
    ``v_i = a + b x (c_i - z)`` for ``u = (a, b)`` (Lemma 3.5 of [1]_); ``h_S`` is convex and
    positively homogeneous, and the wrench returned satisfies ``<w, u> = h_S(u)``; its contact
    is the first maximising one, as in Algorithm 1 of [1]_.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    ...              [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], mu=0.5)
    >>> u = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    >>> w = gv.support_subgradient(g, u)
    >>> bool(np.isclose(w @ u, gv.support_function(g, u)))
    True
    >>> gv.support_subgradient(g, np.eye(6)).shape
    (6, 6)
    """
    batch, dirs, shape = batch_directions(g, u)
    validate.paper_model("support_subgradient", batch)
    n, k = dirs.shape[:2]
    frames = np.repeat(contact_frames(batch.offsets, batch.normals), k, axis=0)
    _, grad = frame_support(frames, np.repeat(batch.mu, k), dirs.reshape(n * k, 6), centre=True)
    return grad.reshape(shape + (6,))


def row_norms(x: np.ndarray) -> np.ndarray:
    """Row norms of ``(k, d)`` arrays (cheaper than ``np.linalg.norm`` in the hot loops)."""
    return np.sqrt(np.einsum("ij,ij->i", x, x))
