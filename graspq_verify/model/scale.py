"""The torque scale applied to a batch: moment arms, the wrench scale and its overflow check."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidArgumentError
from ..grasp import MAX_WRENCH_SCALE, GraspBatch
from .spec import DEFAULT, Model


def arms(batch: GraspBatch, model: Model) -> np.ndarray:
    """``lambda (c_i - z)``, ``(n, m, 3)``: the moment arms under the torque scale.

    For hard contacts the model with torque scale ``lambda`` is the unscaled model on these
    contacts (``z + lambda (c_i - z)``); ``lambda = 1`` returns the offsets unchanged.
    """
    offsets = batch.offsets
    return offsets if model.torque_scale == 1.0 else model.torque_scale * offsets


def check_scale(batch: GraspBatch, model: Model) -> None:
    """Refuse a torque scale that makes the wrench scale overflow (``grasp.MAX_WRENCH_SCALE``)."""
    if model.torque_scale == 1.0:
        return
    scale = float(np.max(wrench_scale(batch, model)))
    if not scale <= MAX_WRENCH_SCALE:
        raise InvalidArgumentError(
            "torque_scale",
            f"{model.torque_scale:g} makes the wrench scale {scale:.3g}, beyond "
            f"{MAX_WRENCH_SCALE:g} (wrench lengths would overflow when squared)",
        )


def contact_radii(batch: GraspBatch) -> np.ndarray:
    """``r_i = |c_i - z|`` per contact, ``(n, m)``."""
    offsets = batch.offsets
    return np.sqrt(np.einsum("nmi,nmi->nm", offsets, offsets))


def wrench_scale(batch: GraspBatch, model: Model = DEFAULT) -> np.ndarray:
    """The wrench scale per grasp: ``max_i (1 + mu_i)(1 + lambda r_i) + gamma_i lambda``.

    It also bounds ``|h_i(u)| / |u|`` (every wrench of ``W_i`` has at most this length), the
    scale of round-off in the closed forms.  With the defaults it is ``(1 + mu)(1 + r)``.
    """
    lam = model.torque_scale
    r = contact_radii(batch)
    lr = r if lam == 1.0 else lam * r
    per = (1.0 + batch.contact_mu) * (1.0 + lr)
    if batch.has_torsion:
        per = per + lam * batch.contact_torsion
    return np.asarray(per.max(axis=1))
