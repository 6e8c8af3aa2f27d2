"""Closed-form bounds of the paper: Err(r, l) (Lemma 3.2) and the Lipschitz constant (Theorem 3.6)."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import validate
from .cones import check_edges
from .errors import InvalidGraspError
from .grasp import AnyGrasp, Grasp, as_batch


def error_bound(r: Any, edges: int, mu: Any) -> Any:
    """Worst-case error of Q_l^- against Q for contacts within r of the centre (Lemma 3.2).

    ``Err(r, l) <= mu (1 + r) (1 - cos(pi / l))``; vectorised over ``r`` and ``mu``.
    """
    edges = check_edges(edges, most=None)
    r, mu = validate.number("r", r, nonnegative=True), validate.number("mu", mu, positive=True)
    return mu * (1.0 + r) * (1.0 - np.cos(np.pi / edges)) + 0.0


def lipschitz_constant(r: Any, mu: Any) -> Any:
    """``L = (1 + mu)(1 + r)``: ``|q(g) - q(g')| <= L d(g, g')`` on grasps with ``||c_i - z|| <= r`` (Theorem 3.6)."""
    r, mu = validate.number("r", r, nonnegative=True), validate.number("mu", mu, positive=True)
    return (1.0 + mu) * (1.0 + r) + 0.0


def contact_radius(g: AnyGrasp) -> Any:
    """``r = max_i ||c_i - z||``, the radius that Lemma 3.2 and Theorem 3.6 take (per grasp for a batch)."""
    offsets = as_batch(g).offsets
    r = np.sqrt(np.einsum("nmi,nmi->nm", offsets, offsets).max(axis=-1))
    return float(r[0]) if isinstance(g, Grasp) else r


def grasp_distance(g: AnyGrasp, g2: AnyGrasp) -> Any:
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
