"""The paper's Algorithm 2: an upper bound ``q^+ = min h_S(u) >= q`` by subgradient restarts on
the sphere, for a grasp or a batch, under every contact model."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import validate
from .grasp import AnyGrasp, as_batch
from .model import (
    Model,
    check_scale,
    frames_of,
    model_from,
)
from .wrench import row_norms


@dataclass(frozen=True)
class UpperBoundResult:
    """Algorithm 2: ``q_upper >= q`` with the unit direction ``witness`` attaining it.

    ``Q_upper = max(0, q_upper)``.
    """

    q_upper: np.ndarray
    Q_upper: np.ndarray
    witness: np.ndarray


def upper_bound(
    g: AnyGrasp,
    restarts: int = 5,
    iters: int = 1000,
    seed: int = 0,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    *,
    model: Model | None = None,
) -> UpperBoundResult:
    """Algorithm 2: ``q^+ = min h_S(u) >= q`` over ``M = restarts`` subgradient runs on ``S^5``.

    Each run starts at a uniform random ``u`` on ``S^5`` (``numpy.random.default_rng(seed)``)
    and takes ``N = iters`` steps ``u <- (u - s / (4 sqrt(i) |s|)) / |.|``.  The restarts of
    all grasps run side by side.  ``Q^+ = max(0, q^+)``.

    ``h`` is the model's signed support value (``Frames.support``: ``h_S`` for ``"L1"``; for
    ``"Linf"`` ``h_inf``, or ``max_i h_i`` where every ``h_i < 0``) and ``s`` its support point;
    the signed ``q`` is the minimum of ``h`` on the sphere, so every ``u`` tried bounds it.
    """
    restarts, iters = validate.integer("restarts", restarts), validate.integer("iters", iters)
    seed = validate.integer("seed", seed, least=0)
    model = model_from(model, metric, torque_scale)
    batch = as_batch(g)
    check_scale(batch, model)
    n, restarts, iters = len(batch), int(restarts), int(iters)
    rng = np.random.default_rng(seed)
    u = rng.standard_normal((n, restarts, 6))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    frames = frames_of(batch, model).repeat(restarts)
    u = u.reshape(n * restarts, 6)
    best: np.ndarray = np.full(n * restarts, np.inf)
    best_u = u.copy()
    for i in range(1, iters + 1):
        h, s = frames.support(u, centre=True)
        better = h < best
        best[better] = h[better]
        best_u[better] = u[better]
        norm = row_norms(s)[:, None]
        u = u - s / (4.0 * np.sqrt(i) * np.where(norm > 0, norm, 1.0))
        u /= row_norms(u)[:, None]
    best, best_u = best.reshape(n, restarts), best_u.reshape(n, restarts, 6)
    j = np.argmin(best, axis=1)
    rows = np.arange(n)
    q_upper = best[rows, j]
    return UpperBoundResult(q_upper, np.maximum(q_upper, 0.0), best_u[rows, j])
