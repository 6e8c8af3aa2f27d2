"""Friction-cone edges: the paper's assignment ``R(n)`` and the inscribed / circumscribed l-gons.

Section III ("Continuity"): ``D_l(n) = R(n) D_l(e3)`` with ``R(n)`` the rotation taking
``e3`` to ``n`` about ``e3 x n`` (Rodrigues' formula) and ``R(-e3) = diag(1, -1, -1)``, the
``theta = pi/2`` limit.  The map is continuous on the punctured sphere (Lemma 3.4).
"""

from __future__ import annotations

import numpy as np

from . import validate
from .errors import InvalidArgumentError, InvalidGraspError
from .tolerances import tol


def rotation_to_normal(normals: np.ndarray) -> np.ndarray:
    """``R(n)`` for unit normals of shape ``(..., 3)``; returns ``(..., 3, 3)``.

    With ``k = e3 x n = (-n_y, n_x, 0)`` and ``c = n_z``, Rodrigues' formula reads
    ``R = I + [k]_x + [k]_x^2 / (1 + c)``.  Near the south pole ``1 / (1 + c)`` is evaluated
    as ``(1 - c) / (n_x^2 + n_y^2)``, which keeps full precision, and within 1e-75 of the pole
    (where ``n_x^2 + n_y^2`` underflows) through the unit direction of ``(n_x, n_y)``; at
    ``n = -e3`` exactly the paper's choice ``diag(1, -1, -1)`` is returned.

    Parameters
    ----------
    normals : numpy.ndarray, shape (..., 3)
        Unit vectors (within 1e-6).

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        Rotations with ``R(n) e3 = n``; their first two columns are the tangents ``t1, t2``
        the friction-cone edges are placed on.

    Raises
    ------
    InvalidGraspError
        A normal that is not a finite unit vector, or a last axis other than 3.

    Notes
    -----
    The assignment ``n -> R(n)`` of Section III ("Continuity") of [1]_: continuous on the
    sphere without the south pole (Lemma 3.4), which makes ``Q_l^-`` continuous there.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> R = gv.rotation_to_normal(np.array([0.0, 1.0, 0.0]))
    >>> bool(np.allclose(R @ [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]))
    True
    >>> bool(np.allclose(R @ R.T, np.eye(3)))
    True
    >>> gv.rotation_to_normal(np.array([0.0, 0.0, -1.0])).diagonal().tolist()
    [1.0, -1.0, -1.0]
    """
    return rotation_of_unit(validate.vectors("normals", normals, unit=True))


def rotation_of_unit(n: np.ndarray) -> np.ndarray:
    """``rotation_to_normal`` for normals already checked to be finite unit vectors (a grasp's)."""
    x, y, c = (np.asarray(n[..., k]) for k in range(3))
    s2 = x * x + y * y
    pole = (c < 0) & (x == 0.0) & (y == 0.0)  # exactly -e3 (s2 itself may underflow to 0)
    with np.errstate(all="ignore"):  # the entries near the pole are replaced below
        f = np.where(c >= 0, 1.0 / (1.0 + np.maximum(c, 0.0)), (1.0 - c) / np.where(pole, 1.0, s2))
        fxx, fxy, fyy, fs2 = (np.asarray(v) for v in (f * x * x, f * x * y, f * y * y, f * s2))
    # Within 1e-75 of the south pole s2 loses precision, underflows or makes f overflow: there
    # ``f x x = (1 - c) xh^2`` etc. with the unit direction ``(xh, yh)`` of ``(x, y)``
    # (the same values in exact arithmetic; elsewhere the original expressions are kept).
    near = (c < 0) & (s2 < tol.pole) & ~pole
    if np.any(near):
        big = np.maximum(np.abs(x[near]), np.abs(y[near]))  # subnormals: scale to 1 first
        xs, ys = x[near] / big, y[near] / big
        rho = np.hypot(xs, ys)
        xh, yh, one_c = xs / rho, ys / rho, 1.0 - c[near]
        fxx[near], fxy[near], fyy[near], fs2[near] = (
            one_c * xh * xh,
            one_c * xh * yh,
            one_c * yh * yh,
            one_c,
        )
    rot = np.empty(n.shape[:-1] + (3, 3))
    rot[..., 0, 0], rot[..., 0, 1], rot[..., 0, 2] = 1.0 - fxx, -fxy, x
    rot[..., 1, 0], rot[..., 1, 1], rot[..., 1, 2] = -fxy, 1.0 - fyy, y
    rot[..., 2, 0], rot[..., 2, 1], rot[..., 2, 2] = -x, -y, 1.0 - fs2
    south = np.diag([1.0, -1.0, -1.0])
    rot[pole] = south
    return rot


def edge_angles(edges: int) -> np.ndarray:
    """The angles ``2 pi j / l`` for ``j = 1..l``."""
    return 2.0 * np.pi * np.arange(1, edges + 1) / edges


#: Most edges per cone for Qhull: its time on ``m l`` points in 6-D grows like ``l^3`` (3 contacts:
#: 0.5 s at l = 40, 5 s at l = 80 on this project's machine), so l = 256 is minutes per grasp.
#: ``exact_bracket`` gives ``Q`` to 1e-6 in milliseconds instead.
MAX_EDGES = 256


def check_edges(edges: int, most: int | None = MAX_EDGES) -> int:
    """Validate the number of cone edges: an integer ``3 <= l <= most``.

    There is no upper limit when ``most`` is None.
    """
    if isinstance(edges, bool) or not isinstance(edges, (int, np.integer)) or edges < 3:
        raise InvalidArgumentError("edges", f"must be an integer >= 3, got {edges!r}")
    if most is not None and edges > most:
        raise InvalidArgumentError(
            "edges",
            f"must be at most {most} for Qhull (its time grows like l^3), got {edges}; "
            "exact_bracket / certify give Q to 1e-6 instead",
        )
    return int(edges)


def friction_edges(
    normals: np.ndarray, mu: np.ndarray, edges: int, circumscribed: bool = False
) -> np.ndarray:
    """Edges ``f_ij = R(n_i)(rho cos(2 pi j / l), rho sin(2 pi j / l), 1)`` of the l-gon discs.

    ``normals`` has shape ``(n, m, 3)`` and ``mu`` shape ``(n,)`` (or ``(n, m)``, per contact); the
    result has shape ``(n, m, l, 3)``.  ``rho = mu`` gives the inscribed polygon
    ``D_l(n) ⊂ D(n)`` on the circle ``C(n)``; ``circumscribed=True`` uses
    ``rho = mu / cos(pi / l)``, a polygon containing ``D(n)``.

    Parameters
    ----------
    normals : numpy.ndarray, shape (n, m, 3)
        Unit inward normals of ``n`` grasps of ``m`` contacts.
    mu : numpy.ndarray, shape (n,) or (n, m)
        Friction coefficients ``> 0``.
    edges : int
        The number of edges ``l``, ``3 <= l <= MAX_EDGES`` (256).
    circumscribed : bool, optional
        Whether to return the circumscribed polygon (default: the inscribed one).

    Returns
    -------
    numpy.ndarray, shape (n, m, l, 3)
        The edge forces (unit normal component).

    Raises
    ------
    InvalidArgumentError
        ``edges`` not an integer in ``[3, 256]``.
    InvalidGraspError
        ``normals`` not unit vectors of shape ``(n, m, 3)``; ``mu`` not ``> 0`` or of another
        shape.

    Notes
    -----
    The hull of the wrenches of these edges is ``S_l^-`` (inscribed) or ``S_l^+``
    (circumscribed), with ``S_l^- ⊂ S ⊂ S_l^+`` (Lemma 3.1 of [1]_).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> normals = np.array([[[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]])
    >>> f = gv.friction_edges(normals, np.array([0.5]), 4)
    >>> f.shape
    (1, 2, 4, 3)
    >>> bool(np.allclose(np.linalg.norm(f[0, 0] - normals[0, 0], axis=-1), 0.5))
    True
    """
    edges = check_edges(edges)
    rot = rotation_to_normal(normals)  # (n, m, 3, 3)
    if rot.ndim != 4:
        raise InvalidGraspError("normals", f"must have shape (n, m, 3), got {np.shape(normals)}")
    rho = validate.number("mu", mu, positive=True)
    if rho.shape not in (rot.shape[:1], rot.shape[:2]):
        raise InvalidGraspError(
            "mu", f"must have shape ({rot.shape[0]},) or {rot.shape[:2]}, got {rho.shape}"
        )
    if circumscribed:
        rho = rho / np.cos(np.pi / edges)
    phi = edge_angles(edges)
    t1, t2, nz = rot[..., :, 0], rot[..., :, 1], rot[..., :, 2]  # columns: R e1, R e2, R e3 = n
    radial = np.cos(phi)[:, None] * t1[..., None, :] + np.sin(phi)[:, None] * t2[..., None, :]
    scale = rho[:, None, None, None] if rho.ndim == 1 else rho[:, :, None, None]
    return nz[..., None, :] + scale * radial
