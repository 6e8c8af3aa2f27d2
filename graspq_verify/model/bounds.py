"""Lemma 3.2 and Theorem 3.6 for every model: the error bound of ``Q_l^-`` and the Lipschitz
constant per grasp (``docs/theory.md``, "Contact models").  The paper's formulas on numbers are
``graspq_verify.bounds.error_bound`` and ``lipschitz_constant``; these reduce to them on the
paper's model."""

from __future__ import annotations

import math

import numpy as np

from ..cones import check_edges
from ..grasp import GraspBatch
from .discretise import split_by_kind, unit_inradius
from .scale import contact_radii, wrench_scale
from .spec import DEFAULT, Model


def lipschitz_constants(batch: GraspBatch, model: Model = DEFAULT) -> np.ndarray:
    """Theorem 3.6 for the model: ``|q(g) - q(g')| <= L d(g, g')`` with, per grasp,

    ``L = max_i max((1 + mu_i)(1 + lambda r_i) + gamma_i lambda, (1 + mu_i) lambda)``,

    ``r_i`` the contacts' distances of ``g`` (not ``g'``), ``d`` the paper's distance in the
    contacts' own units.  Defaults: ``(1 + mu)(1 + r)``.  The same ``L`` holds for both metrics.
    """
    lam = model.torque_scale
    scale = wrench_scale(batch, model)
    if lam <= 1.0:
        return scale
    return np.maximum(scale, ((1.0 + batch.contact_mu) * lam).max(axis=1))


def error_bounds(batch: GraspBatch, model: Model, edges: int) -> np.ndarray:
    """Lemma 3.2 for the model: ``0 <= Q - Q_l^- <= Err`` per grasp, with

    ``Err_i = (1 - rho_i)(mu_i (1 + lambda r_i) + gamma_i lambda)``, ``rho_i`` the inradius of
    contact ``i``'s samples (``unit_inradius``), and ``Err = max_i Err_i`` (L1) or
    ``sum_i Err_i`` (Linf).  Defaults: ``mu (1 + r)(1 - cos(pi / l))``.
    """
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
