"""Contact forces and moments in the model's cones: moved exactly into them, and their wrench.

A hard contact's cone is ``|F_t| <= mu_i <F_i, n_i>``; a soft finger's also bounds its moment
``tau_i`` about ``n_i``: ``|F_t|^2 / mu_i^2 + tau_i^2 / gamma_i^2 <= <F_i, n_i>^2``.  ``G x`` with
``x = (F, tau)`` is a point of the L1 set when ``sum_i <F_i, n_i> = 1`` (``matrix.wrench_matrix``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..grasp import Grasp
from .matrix import wrench_matrix
from .spec import Model


def into_cones(g: Grasp, forces: np.ndarray) -> np.ndarray:
    """Contact forces moved exactly into the cones, ``sum <F_i, n_i> = 1`` (``into_cone_set``
    without moments)."""
    return into_cone_set(g, forces, None)[0]


def into_cone_set(
    g: Grasp, forces: np.ndarray, moments: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray | None]:
    """Contact forces (and soft fingers' moments) moved exactly into the cones and rescaled to
    ``sum <F_i, n_i> = 1``.

    A solver's forces satisfy the cones only to its tolerance; shrinking each tangential part
    (with the moment, for a soft finger) onto the cone (and a negative normal part to zero)
    makes ``G F`` a point of the L1 set itself.  Hard contacts' moments are set to zero.
    """
    F = np.asarray(forces, dtype=float).reshape(g.m, 3)
    mu = g.contact_mu
    fn = np.maximum(np.sum(F * g.normals, axis=1), 0.0)
    ft = F - np.sum(F * g.normals, axis=1)[:, None] * g.normals
    norm_t = np.linalg.norm(ft, axis=1)
    tau = None
    if moments is None or not g.has_torsion:
        scale = np.where(norm_t > mu * fn, mu * fn / np.where(norm_t > 0, norm_t, 1.0), 1.0)
    else:
        gamma = g.contact_torsion
        tau = np.where(gamma > 0, np.asarray(moments, dtype=float).reshape(g.m), 0.0)
        ratio = np.where(gamma > 0, tau / np.where(gamma > 0, gamma, 1.0), 0.0)
        ellipse = np.hypot(norm_t / mu, ratio)  # the cone needs ellipse <= f_n
        scale = np.where(ellipse > fn, fn / np.where(ellipse > 0, ellipse, 1.0), 1.0)
        tau = scale * tau
    F = fn[:, None] * g.normals + scale[:, None] * ft
    total = np.sum(fn)
    if not total > 0:
        raise ValueError("forces with no normal component")
    return F / total, None if tau is None else tau / total


def force_wrench(
    g: Grasp, model: Model, forces: np.ndarray, moments: np.ndarray | None
) -> np.ndarray:
    """``G F`` (with the soft fingers' moment columns) under the model."""
    G, soft = wrench_matrix(g.as_batch(), model)
    x = forces.ravel()
    if len(soft):
        x = np.concatenate([x, np.zeros(len(soft)) if moments is None else moments[soft]])
    return np.asarray(G[0] @ x)


def moment_vector(g: Grasp, moments: np.ndarray | None) -> np.ndarray:
    """The moments ``tau`` ``(m,)`` of every contact: zeros when none are given."""
    return np.zeros(g.m) if moments is None else np.asarray(moments, dtype=float).reshape(g.m)


def soft_moments(g: Grasp, moments: Any) -> np.ndarray | None:
    """The soft fingers' moments ``(m,)`` as evidence: None for hard contacts (or none given)."""
    return None if moments is None or not g.has_torsion else np.asarray(moments, dtype=float)


def force_vector(F: np.ndarray, tau: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """``x = (F, tau)`` in the columns of ``wrench_matrix`` (``cols`` its soft contacts)."""
    return np.concatenate([F.ravel(), tau[cols]])


def cone_excess(g: Grasp, F: np.ndarray, fn: np.ndarray, tau: np.ndarray, lam: float) -> np.ndarray:
    """What moving each ``F_i`` (and its moment ``tau_i``) into its cone moves the wrench, ``(m,)``.

    Hard: ``e_i = max(0, |F_t,i| - mu_i f_i)(1 + lambda r_i)``, plus ``lambda |tau_i|`` for a
    moment at a hard contact (set to zero); soft: with ``E_i = |(F_t,i / mu_i, tau_i / gamma_i)|
    > f_i`` the pair is scaled by ``f_i / E_i``, so ``e_i = (1 - f_i / E_i)(|F_t,i| (1 + lambda
    r_i) + lambda |tau_i|)`` (``docs/theory.md``, section 2).  ``fn`` are the normal parts.
    """
    ft = np.linalg.norm(F - fn[:, None] * g.normals, axis=1)
    mu = g.contact_mu
    arm = np.linalg.norm(g.offsets, axis=1)
    lever = 1.0 + (arm if lam == 1.0 else lam * arm)
    gamma = g.contact_torsion
    soft = gamma > 0
    excess = np.maximum(ft - mu * fn, 0.0) * lever
    if np.any(soft) or np.any(tau != 0):
        ratio = np.where(soft, tau / np.where(soft, gamma, 1.0), 0.0)
        ellipse = np.hypot(ft / mu, ratio)
        shrink = np.where(ellipse > fn, 1.0 - fn / np.where(ellipse > 0, ellipse, 1.0), 0.0)
        soft_excess = shrink * (ft * lever + lam * np.abs(tau))
        excess = np.where(soft, soft_excess, excess + lam * np.abs(tau))
    return np.asarray(excess)


def cone_margins(g: Grasp, F: np.ndarray, tau: np.ndarray) -> np.ndarray | None:
    """Each contact's distance from its cone's boundary, ``(m,)`` (None if a hard contact has a
    moment: not a point of its cone).

    Hard: the distance to the circular cone, ``(mu f_n - |F_t|) / sqrt(1 + mu^2)``.  Soft: in the
    coordinates ``(f_n, F_t / mu, tau / gamma)`` the cone is the standard one, whose boundary is
    ``(f_n - E) / sqrt(2)`` away (``E = |(F_t / mu, tau / gamma)|``), and those coordinates
    stretch distances by at most ``max(1, 1 / mu, 1 / gamma)``.
    """
    mu, gamma = g.contact_mu, g.contact_torsion
    soft = gamma > 0
    if np.any(tau[~soft] != 0):
        return None
    fn = np.sum(F * g.normals, axis=1)
    ft = np.linalg.norm(F - fn[:, None] * g.normals, axis=1)
    margin = (mu * fn - ft) / np.sqrt(1.0 + mu**2)  # distance to the cone's boundary
    if np.any(soft):
        ellipse = np.hypot(ft / mu, np.where(soft, tau / np.where(soft, gamma, 1.0), 0.0))
        stretch = np.maximum(1.0, np.maximum(1.0 / mu, 1.0 / np.where(soft, gamma, 1.0)))
        margin = np.where(soft, (fn - ellipse) / (np.sqrt(2.0) * stretch), margin)
    return np.asarray(margin)


def store_moments(g: Grasp, evidence: dict[str, Any], key: str, moments: Any) -> None:
    """Set ``evidence[key]`` to the soft fingers' moments where the grasp has torsion: the key is
    absent for hard contacts (their certificates state forces only)."""
    if g.has_torsion:
        evidence[key] = moments


def flat_by_count(g: Grasp) -> bool:
    """Whether the number of contacts alone makes ``S`` flat: one contact, or two hard ones (no
    torque about the line through them can be resisted); two soft fingers can resist it."""
    return g.m == 1 or (g.m == 2 and not g.has_torsion)
