"""The paper's bounds as printed, on numbers: the error ``Err(r, l)`` of Lemma 3.2, the Lipschitz
constant of Theorem 3.6, the contact radius ``r`` and the distance ``d`` of two grasps.

``error_bound(r, l, mu)`` and ``lipschitz_constant(r, mu)`` take the radius and the friction
themselves (the paper's hard contacts, torques in the contacts' units).  For a grasp or a batch
under any contact model (per-contact ``mu``, soft fingers, Linf, a torque scale) use
``error_bounds(batch, model, l)`` and ``lipschitz_constants(batch, model)`` of
``graspq_verify.model``: they equal these on the paper's model, which the tests check.
"""

from __future__ import annotations

from typing import overload

import numpy as np
import numpy.typing as npt

from . import validate
from .cones import check_edges
from .errors import InvalidGraspError
from .grasp import AnyGrasp, Grasp, GraspBatch, as_batch


@overload
def error_bound(r: float, edges: int, mu: float) -> float: ...


@overload
def error_bound(r: npt.ArrayLike, edges: int, mu: npt.ArrayLike) -> np.ndarray: ...


def error_bound(r: npt.ArrayLike, edges: int, mu: npt.ArrayLike) -> float | np.ndarray:
    """Worst-case error of Q_l^- against Q for contacts within r of the centre (Lemma 3.2).

    ``Err(r, l) <= mu (1 + r) (1 - cos(pi / l))``; vectorised over ``r`` and ``mu``.

    Parameters
    ----------
    r : float or array_like
        The contact radius ``r = max_i |c_i - z|``, ``>= 0`` (the grasp's length unit).
    edges : int
        The number ``l >= 3`` of edges of each inscribed friction pyramid.
    mu : float or array_like
        The friction coefficient ``> 0`` (broadcast against ``r``).

    Returns
    -------
    float or numpy.ndarray
        ``Err(r, l)``, a number for numbers, an array of the broadcast shape otherwise.

    Raises
    ------
    InvalidArgumentError
        ``edges`` not an integer ``>= 3``; ``r`` negative or not finite.
    InvalidGraspError
        ``mu`` not a finite number ``> 0``.

    See Also
    --------
    error_bounds : The same bound for a grasp or batch under any contact model.

    Notes
    -----
    Lemma 3.2 of [1]_: for a grasp with hard contacts and ``|c_i - z| <= r``,
    ``Q - Err(r, l) <= Q_l^- <= Q``, where ``Q_l^-`` is the quality of the inscribed
    ``l``-edge pyramids.  The paper's bound, with torques in the contacts' units (torque
    scale 1).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> round(float(gv.error_bound(1.0, 8, 0.5)), 4)
    0.0761
    >>> [round(float(e), 4) for e in gv.error_bound([0.5, 1.0], 4, 0.5)]
    [0.2197, 0.2929]
    """
    edges = check_edges(edges, most=None)
    r, mu = validate.number("r", r, nonnegative=True), validate.number("mu", mu, positive=True)
    return mu * (1.0 + r) * (1.0 - np.cos(np.pi / edges)) + 0.0


@overload
def lipschitz_constant(r: float, mu: float) -> float: ...


@overload
def lipschitz_constant(r: npt.ArrayLike, mu: npt.ArrayLike) -> np.ndarray: ...


def lipschitz_constant(r: npt.ArrayLike, mu: npt.ArrayLike) -> float | np.ndarray:
    """``L = (1 + mu)(1 + r)``: ``|q(g) - q(g')| <= L d(g, g')`` (Theorem 3.6).

    The bound holds on grasps with ``||c_i - z|| <= r``; vectorised over ``r`` and ``mu``.

    Parameters
    ----------
    r : float or array_like
        The contact radius, ``>= 0`` (the grasp's length unit).
    mu : float or array_like
        The friction coefficient ``> 0`` (broadcast against ``r``).

    Returns
    -------
    float or numpy.ndarray
        ``L``, a number for numbers, an array of the broadcast shape otherwise.

    Raises
    ------
    InvalidArgumentError
        ``r`` negative or not finite.
    InvalidGraspError
        ``mu`` not a finite number ``> 0``.

    See Also
    --------
    lipschitz_constants : The constant for a grasp or batch under any contact model.
    grasp_distance : The distance ``d`` the constant is for.

    Notes
    -----
    Theorem 3.6 of [1]_: ``q`` is Lipschitz in the grasp, with ``d(g, g')`` of
    ``grasp_distance``.  Hence a grasp with ``q(g) > 0`` stays force closure within
    ``d < q(g) / L`` (the certified radius of a ``Certificate``).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> float(gv.lipschitz_constant(1.0, 0.5))
    3.0
    >>> gv.lipschitz_constant([1.0, 2.0], [0.5, 1.0]).tolist()
    [3.0, 6.0]
    """
    r, mu = validate.number("r", r, nonnegative=True), validate.number("mu", mu, positive=True)
    return (1.0 + mu) * (1.0 + r) + 0.0


@overload
def contact_radius(g: Grasp) -> float: ...


@overload
def contact_radius(g: GraspBatch) -> np.ndarray: ...


def contact_radius(g: AnyGrasp) -> float | np.ndarray:
    """``r = max_i ||c_i - z||``, the radius that Lemma 3.2 and Theorem 3.6 take.

    A float for a grasp, one value per grasp for a batch.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The grasp or ``n`` grasps.

    Returns
    -------
    float or numpy.ndarray of shape (n,)
        The largest distance of a contact from the centre of mass (the grasp's length unit).

    Raises
    ------
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    ...              [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    ...              mu=0.5, center_of_mass=[0.0, 0.0, 0.5])
    >>> round(gv.contact_radius(g), 4), gv.contact_radius(g.as_batch()).shape
    (1.118, (1,))
    """
    offsets = as_batch(g).offsets
    r = np.sqrt(np.einsum("nmi,nmi->nm", offsets, offsets).max(axis=-1))
    return float(r[0]) if isinstance(g, Grasp) else r


@overload
def grasp_distance(g: Grasp, g2: Grasp) -> float: ...


@overload
def grasp_distance(g: GraspBatch, g2: AnyGrasp) -> np.ndarray: ...


@overload
def grasp_distance(g: AnyGrasp, g2: GraspBatch) -> np.ndarray: ...


def grasp_distance(g: AnyGrasp, g2: AnyGrasp) -> float | np.ndarray:
    """``d(g, g') = sum_i ||(c_i - z) - (c'_i - z')|| + sum_i ||n_i - n'_i||`` (Theorem 3.6).

    Both arguments need the same number of contacts (and, for batches, the same length).

    Parameters
    ----------
    g, g2 : Grasp or GraspBatch
        The grasps compared, contact ``i`` with contact ``i``.

    Returns
    -------
    float or numpy.ndarray of shape (n,)
        ``d`` (a float when both are grasps, one value per grasp otherwise).

    Raises
    ------
    InvalidGraspError
        The contacts' shapes differ, or an argument is neither a ``Grasp`` nor a
        ``GraspBatch``.

    Notes
    -----
    The distance of Theorem 3.6 of [1]_: the positions are taken relative to each grasp's
    centre of mass, and friction is not part of it (compare grasps of equal ``mu``).  It adds
    lengths to normal differences (dimensionless), as the paper does.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    ...              [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], mu=0.5)
    >>> moved = gv.Grasp(g.contacts + [0.01, 0.0, 0.0], g.normals, mu=0.5)
    >>> round(gv.grasp_distance(g, moved), 6)
    0.03
    """
    a, b = as_batch(g), as_batch(g2)
    if a.contacts.shape != b.contacts.shape:
        raise InvalidGraspError(
            "contacts",
            f"grasps of shapes {a.contacts.shape} and {b.contacts.shape} cannot be compared",
        )
    d = np.linalg.norm(a.offsets - b.offsets, axis=-1).sum(axis=-1) + np.linalg.norm(
        a.normals - b.normals, axis=-1
    ).sum(axis=-1)
    return float(d[0]) if isinstance(g, Grasp) and isinstance(g2, Grasp) else d
