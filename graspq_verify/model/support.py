"""The support function of the model's set, for a grasp or a batch (``support_function``)."""

from __future__ import annotations

from typing import overload

import numpy as np
import numpy.typing as npt

from ..grasp import AnyGrasp, Grasp, GraspBatch
from ..wrench import batch_directions, contact_support
from .frames import frames_of
from .scale import check_scale
from .spec import Model, model_from


def is_paper(batch: GraspBatch, model: Model) -> bool:
    """The paper's model exactly: L1, torque scale 1, one ``mu`` per grasp, hard contacts.

    The predicate of the fast paths (``wrench``'s closed forms of Lemma 3.5, one Qhull input
    per grasp); every other model goes through ``Frames``.  Both give the same numbers on the
    paper's model; the fast path is only cheaper.
    """
    return model.is_default and batch.mu.ndim == 1 and not batch.has_torsion


@overload
def support_function(
    g: GraspBatch,
    u: npt.ArrayLike,
    *,
    metric: str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> np.ndarray: ...


@overload
def support_function(
    g: Grasp,
    u: npt.ArrayLike,
    *,
    metric: str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> float | np.ndarray: ...


def support_function(
    g: AnyGrasp,
    u: npt.ArrayLike,
    *,
    metric: str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> float | np.ndarray:
    """``h_S(u) = max_i <n_i, v_i> + mu ||n_i x v_i||`` (Lemma 3.5), for a grasp or a batch.

    Parameters
    ----------
    g : Grasp or GraspBatch
        One grasp, or a batch of ``n`` (contacts and centre of mass in one length unit;
        inward normals).
    u : array_like
        Directions ``u = (a, b)`` of R^6 (force part ``a``, torque part ``b``), not
        necessarily unit.  One grasp: ``(6,)`` or ``(k, 6)``.  A batch of ``n``: ``(n, 6)``
        (one per grasp) or ``(n, k, 6)``.
    metric : {"L1", "Linf"}, default "L1"
        The metric that aggregates the contacts' values.
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it.
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).

    Returns
    -------
    float or numpy.ndarray
        One grasp: ``u`` of shape ``(6,)`` gives a float, ``(k, 6)`` an array ``(k,)``.  A batch
        of ``n``: ``u`` of shape ``(n, 6)`` gives ``(n,)``, ``(n, k, 6)`` gives ``(n, k)``.
        The support value is positively homogeneous: ``h(t u) = t h(u)`` for ``t >= 0``.

    Raises
    ------
    InvalidArgumentError
        ``u`` not finite numbers of one of the shapes above (named ``u``); a bad ``metric``,
        ``torque_scale`` or ``model``; a torque scale that makes the wrench scale overflow.
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.

    See Also
    --------
    support_subgradient : A support point, the subgradient of ``h_S``.

    Notes
    -----
    Lemma 3.5 of [1]_: with ``v_i = a + b x (c_i - z)`` (the adjoint of the wrench map at
    contact ``i``), the support function of contact ``i``'s friction-cone wrenches (normal
    force 1) is ``h_i(u) = <n_i, v_i> + mu ||n_i x v_i||``, and ``h_S = max_i h_i`` for
    ``S = conv(W_1 ∪ .. ∪ W_m)``.  ``q = min_{|u| = 1} h_S(u)`` is the signed quality.

    Other models (per-contact ``mu``, soft fingers, ``torque_scale``, ``metric``) give
    ``h_i = <n_i, v> + sqrt(mu_i^2 |n_i x v|^2 + gamma_i^2 lambda^2 <n_i, b>^2)`` with
    ``v = a + lambda b x (c_i - z)``, aggregated by the metric (``MetricRule.aggregate``):
    ``max_i h_i`` (L1) or ``sum_i max(0, h_i)`` (Linf, the support function of ``S_inf``; 0
    where every ``h_i <= 0``).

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
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> round(gv.support_function(g, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), 4)
    0.6428
    >>> gv.support_function(g, np.eye(6)).round(4).tolist()
    [0.9326, 1.1159, 0.6428, 0.4346, 0.5, 0.4994]
    >>> gv.support_function(g, np.eye(6), metric="Linf").round(4).tolist()
    [1.8616, 1.6159, 1.4903, 0.9175, 1.0091, 1.4914]
    >>> batch = gv.GraspBatch([c, c], [-c, -c], [0.5, 1.0])
    >>> gv.support_function(batch, np.eye(6)[:2]).round(4).tolist()
    [0.9326, 1.3668]
    """
    batch, dirs, shape = batch_directions(g, u)
    model = model_from(model, metric, torque_scale)
    if is_paper(batch, model):
        h = contact_support(batch.offsets, batch.normals, batch.mu, dirs).max(axis=-1)
    else:
        check_scale(batch, model)
        n, k = dirs.shape[:2]
        per = frames_of(batch, model).repeat(k).contact_support(dirs.reshape(n * k, 6))
        h = model.rule.aggregate(per).reshape(n, k)
    out = h.reshape(shape)
    return float(out) if out.ndim == 0 else out
