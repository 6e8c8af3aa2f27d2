"""Lemma 3.2 and Theorem 3.6 for every model: the error bound of ``Q_l^-`` and the Lipschitz
constant per grasp (``docs/theory.md``, "Contact models").  The paper's formulas on numbers are
``graspq_verify.bounds.error_bound`` and ``lipschitz_constant``; these reduce to them on the
paper's model."""

from __future__ import annotations

import math

import numpy as np

from ..cones import check_edges
from ..grasp import AnyGrasp, as_batch
from .discretise import split_by_kind, unit_inradius
from .scale import contact_radii, wrench_scale
from .spec import DEFAULT, Model


def lipschitz_constants(batch: AnyGrasp, model: Model = DEFAULT) -> np.ndarray:
    """Theorem 3.6 for the model: ``|q(g) - q(g')| <= L d(g, g')`` with, per grasp,

    ``L = max_i max((1 + mu_i)(1 + lambda r_i) + gamma_i lambda, (1 + mu_i) lambda)``,

    ``r_i`` the contacts' distances of ``g`` (not ``g'``), ``d`` the paper's distance in the
    contacts' own units.  Defaults: ``(1 + mu)(1 + r)``.  The same ``L`` holds for both metrics.

    Parameters
    ----------
    batch : GraspBatch or Grasp
        ``n`` grasps (a ``Grasp`` is a batch of one; anything else raises
        ``InvalidGraspError``); per-contact ``mu_i`` and soft-finger
        ``gamma_i`` (``torsion``) come from it.
    model : Model, default ``Model()``
        The torque scale ``lambda`` (the metric does not change ``L``).

    Returns
    -------
    numpy.ndarray of shape (n,)
        ``L`` per grasp (dimensionless with ``d`` in the contacts' units).

    Raises
    ------
    InvalidGraspError
        ``batch`` neither a ``GraspBatch`` nor a ``Grasp`` (field ``grasp``).

    See Also
    --------
    lipschitz_constant : The paper's ``(1 + mu)(1 + r)`` on numbers.
    grasp_distance : The distance ``d``.

    Notes
    -----
    Theorem 3.6 of [1]_, extended to per-contact friction, soft fingers and a torque scale
    (``docs/theory.md``, "Contact models").  Hence a grasp with ``q(g) > 0`` stays force closure
    within ``d < q(g) / L``.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> batch = gv.GraspBatch([c, c], [-c, -c], [0.5, 1.0])
    >>> gv.lipschitz_constants(batch).tolist()  # (1 + mu)(1 + r), r = 1
    [3.0, 4.0]
    >>> gv.lipschitz_constants(batch, gv.Model("L1", 2.0)).tolist()
    [4.5, 6.0]
    """
    batch = as_batch(batch)  # a Grasp is a batch of one
    lam = model.torque_scale
    scale = wrench_scale(batch, model)
    if lam <= 1.0:
        return scale
    return np.maximum(scale, ((1.0 + batch.contact_mu) * lam).max(axis=1))


def error_bounds(batch: AnyGrasp, model: Model, edges: int) -> np.ndarray:
    """Lemma 3.2 for the model: ``0 <= Q - Q_l^- <= Err`` per grasp, with

    ``Err_i = (1 - rho_i)(mu_i (1 + lambda r_i) + gamma_i lambda)``, ``rho_i`` the inradius of
    contact ``i``'s samples (``unit_inradius``), and ``Err = max_i Err_i`` (L1) or
    ``sum_i Err_i`` (Linf).  Defaults: ``mu (1 + r)(1 - cos(pi / l))``.

    Parameters
    ----------
    batch : GraspBatch or Grasp
        ``n`` grasps (a ``Grasp`` is a batch of one; anything else raises
        ``InvalidGraspError``); per-contact ``mu_i`` and soft-finger
        ``gamma_i`` (``torsion``) come from it.
    model : Model
        The metric and the torque scale ``lambda``.
    edges : int
        The discretisation ``l >= 3`` of ``Q_l^-`` (no upper limit here).

    Returns
    -------
    numpy.ndarray of shape (n,)
        ``Err`` per grasp, in wrench units.

    Raises
    ------
    InvalidArgumentError
        ``edges`` not an integer ``>= 3``.
    InvalidGraspError
        ``batch`` neither a ``GraspBatch`` nor a ``Grasp`` (field ``grasp``).

    See Also
    --------
    error_bound : The paper's bound on numbers.
    quality_lower : The ``Q_l^-`` it bounds.

    Notes
    -----
    Lemma 3.2 of [1]_ for hard contacts: the inscribed ``l``-gon contains the unit friction disc
    shrunk by ``rho = cos(pi / l)`` about its centre; a soft finger's samples contain the unit
    ball shrunk by ``rho_i = unit_inradius(l, soft=True)``.  The bound for every model is
    derived in ``docs/theory.md``, "Contact models".

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> batch = gv.GraspBatch([c, c], [-c, -c], [0.5, 1.0])
    >>> gv.error_bounds(batch, gv.Model(), 8).round(4).tolist()  # mu (1 + r)(1 - cos(pi / 8))
    [0.0761, 0.1522]
    >>> gv.error_bounds(batch, gv.Model("Linf"), 8).round(4).tolist()  # the sum over 3 contacts
    [0.2284, 0.4567]
    """
    batch = as_batch(batch)  # a Grasp is a batch of one
    edges = check_edges(edges, most=None)
    lam = model.torque_scale
    r = contact_radii(batch)
    lr = r if lam == 1.0 else lam * r
    soft = split_by_kind(batch)[:, None]
    gap = np.where(soft, 1.0 - unit_inradius(edges, True), 1.0 - math.cos(math.pi / edges))
    per = batch.contact_mu * (1.0 + lr) * gap
    if batch.has_torsion:
        per = per + lam * batch.contact_torsion * gap
    return model.rule.total(per) + 0.0
