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
