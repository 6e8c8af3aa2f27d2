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

    One grasp: ``u`` of shape ``(6,)`` gives a float, ``(k, 6)`` an array ``(k,)``.  A batch of
    ``n``: ``u`` of shape ``(n, 6)`` gives ``(n,)``, ``(n, k, 6)`` gives ``(n, k)``.

    Other models (per-contact ``mu``, soft fingers, ``torque_scale``, ``metric``) give
    ``h_i = <n_i, v> + sqrt(mu_i^2 |n_i x v|^2 + gamma_i^2 lambda^2 <n_i, b>^2)`` with
    ``v = a + lambda b x (c_i - z)``, aggregated by the metric (``MetricRule.aggregate``):
    ``max_i h_i`` (L1) or ``sum_i max(0, h_i)`` (Linf, the support function of ``S_inf``; 0
    where every ``h_i <= 0``).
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
