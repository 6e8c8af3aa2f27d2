"""A batch as the contact model sees it (``Frames``): each contact's frame rows, ``mu``, torsion.

Every support value and support point of the model's set is computed here, from the closed forms
of ``wrench.py`` (Lemma 3.5) and the soft finger's ellipsoid (``docs/theory.md``, "Contact
models"); the metric's aggregation over the contacts is ``metrics.py``'s.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from ..grasp import GraspBatch
from ..tolerances import tol
from ..wrench import disc_point, frame_rows
from .metrics import RULES, Metric, MetricRule
from .scale import arms
from .spec import DEFAULT, Model


@dataclass(frozen=True)
class Frames:
    """A batch of ``k`` grasps as the model sees them: everything the methods evaluate.

    ``rows`` ``(k, m, 3, 6)`` (``frame_rows``), ``mu`` and ``torsion`` ``(k, m)``, ``twist``
    ``(k, m, 6)`` the moment wrenches ``T3_i = (0, lambda n_i)`` (None when no contact has
    torsion: then nothing of the soft-finger formulas runs) and the metric.
    """

    rows: np.ndarray
    mu: np.ndarray
    torsion: np.ndarray
    twist: np.ndarray | None
    metric: Metric

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def rule(self) -> MetricRule:
        """The metric's operations (``metrics.RULES``)."""
        return RULES[self.metric]

    def take(self, idx: Any) -> Frames:
        """The grasps selected by ``idx`` (mask or indices)."""
        return Frames(
            self.rows[idx],
            self.mu[idx],
            self.torsion[idx],
            None if self.twist is None else self.twist[idx],
            self.metric,
        )

    def with_rows(self, rows: np.ndarray, transform: Callable[[np.ndarray], np.ndarray]) -> Frames:
        """The same contacts with new ``rows`` (e.g. in whitened coordinates), the twist rows
        mapped by ``transform`` (soft fingers' ``T3_i``)."""
        twist = None if self.twist is None else transform(self.twist)
        return Frames(rows, self.mu, self.torsion, twist, self.metric)

    def repeat(self, k: int) -> Frames:
        """Each grasp ``k`` times in a row (for ``k`` directions per grasp)."""
        return Frames(
            np.repeat(self.rows, k, axis=0),
            np.repeat(self.mu, k, axis=0),
            np.repeat(self.torsion, k, axis=0),
            None if self.twist is None else np.repeat(self.twist, k, axis=0),
            self.metric,
        )

    def coordinates(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """``y_0`` and the tangential ``(y_1, y_2)`` of ``u`` ``(k, 6)`` per contact, and
        ``y_3 = <T3_i, u>`` (None without torsion): ``(k, m)``, ``(k, m, 2)``, ``(k, m)``."""
        y = np.einsum("nmkj,nj->nmk", self.rows, u)
        y3 = None if self.twist is None else np.einsum("nmj,nj->nm", self.twist, u)
        return y[..., 0], y[..., 1:], y3

    def moment_parts(self, y3: np.ndarray | None) -> np.ndarray:
        """``gamma_i |y_3|`` per contact ``(k, m)`` (``y_3`` from ``coordinates``): the soft
        fingers' share of ``h_i``; zeros without torsion."""
        return np.zeros(self.mu.shape) if y3 is None else self.torsion * np.abs(y3)

    def cone_blocks(
        self, s: float, weights: np.ndarray, n_var: int, cols: np.ndarray
    ) -> list[np.ndarray]:
        """Per contact of one grasp, the rows ``(<e_i, u> + r_i, -s w_i <T1_i, u>, -s w_i <T2_i,
        u>[, -gamma_i <T3_i, u>])`` over ``n_var`` variables (``u`` first, ``r_i`` in column
        ``cols[i]``): ``h_i(u) <= -r_i`` at friction ``s w_i`` as a second-order cone (the
        fourth row for a soft finger only)."""
        rows = self.rows[0]
        twist = None if self.twist is None else self.twist[0]
        gamma = self.torsion[0]
        blocks = []
        for i in range(rows.shape[0]):
            soft = gamma[i] > 0
            a = np.zeros((4 if soft else 3, n_var))
            a[0, :6], a[0, cols[i]] = rows[i, 0], 1.0
            a[1, :6] = -s * weights[i] * rows[i, 1]
            a[2, :6] = -s * weights[i] * rows[i, 2]
            if soft and twist is not None:
                a[3, :6] = -gamma[i] * twist[i]
            blocks.append(a)
        return blocks

    def contact_support(self, u: np.ndarray) -> np.ndarray:
        """``h_i(u)`` for every contact, ``(k, m)``, ``u`` of shape ``(k, 6)``."""
        y0, yt, y3 = self.coordinates(u)
        tangential = np.sqrt(yt[..., 0] * yt[..., 0] + yt[..., 1] * yt[..., 1])
        if y3 is None:
            return y0 + self.mu * tangential
        return y0 + np.hypot(self.mu * tangential, self.torsion * y3)

    def support(self, u: np.ndarray, centre: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The model's (signed) support value at ``u`` ``(k, 6)`` and a support point's wrench.

        L1: ``h_S(u) = max_i h_i(u)`` and the support point of the first maximising contact
        (as in Algorithm 1).  Linf: ``sum_i max(0, h_i)`` and the sum of the support points of
        the contacts with ``h_i > 0``; where every ``h_i <= 0``, the L1 value and point (the
        signed extension, ``signed_support``).  The point is a subgradient of the value.  Where
        a contact's ``|s*|`` vanishes, its point is the disc centre's wrench when ``centre``
        (the paper's choice), else the boundary point ``e_i + mu T1_i``.
        """
        y0, yt, y3 = self.coordinates(u)
        tangential = np.sqrt(yt[..., 0] * yt[..., 0] + yt[..., 1] * yt[..., 1])
        if y3 is None:
            per_contact = y0 + self.mu * tangential
            radial = tangential
        else:
            radial = np.hypot(self.mu * tangential, self.torsion * y3)
            per_contact = y0 + radial

        def point_of(rows: np.ndarray, contact: np.ndarray) -> np.ndarray:
            return self._point(rows, contact, y0, yt, y3, tangential, radial, centre)

        return self.rule.support(per_contact, point_of)

    def _point(
        self,
        rows: np.ndarray,
        best: np.ndarray,
        y0: np.ndarray,
        yt: np.ndarray,
        y3: np.ndarray | None,
        tangential: np.ndarray,
        radial: np.ndarray,
        centre: bool,
    ) -> np.ndarray:
        """The support point's wrench on ``W_i``, ``i = best[k]`` for each row ``k``."""
        mu = self.mu[rows, best]
        frames = self.rows[rows, best]
        yb = np.concatenate([y0[rows, best][:, None], yt[rows, best]], axis=1)
        if y3 is None:
            return disc_point(frames, yb, tangential[rows, best], mu, centre)
        assert self.twist is not None
        gamma = self.torsion[rows, best]
        rad = radial[rows, best]
        y3b = y3[rows, best]
        smooth = rad > tol.smooth * (np.abs(yb[:, 0]) + rad + tol.tiny)
        scale = 1.0 / np.where(smooth, rad, 1.0)
        coef = np.empty_like(yb)
        coef[:, 0] = 1.0
        coef[:, 1] = np.where(smooth, mu * mu * yb[:, 1] * scale, 0.0 if centre else mu)
        coef[:, 2] = np.where(smooth, mu * mu * yb[:, 2] * scale, 0.0)
        moment = np.where(smooth, gamma * gamma * y3b * scale, 0.0)
        return np.einsum("nk,nkj->nj", coef, frames) + moment[:, None] * self.twist[rows, best]

    def ball_points(self, contact: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Wrenches ``e_i + mu_i (s_1 T1_i + s_2 T2_i) + gamma_i s_3 T3_i`` of one grasp.

        ``self`` holds one grasp; ``contact`` ``(k,)`` and ``s`` ``(k, 3)`` (``|s| <= 1`` for a
        point of ``W_i``).  The third coordinate is ignored for hard contacts.
        """
        z = self.rows[0, contact]
        mu = self.mu[0, contact]
        out = z[:, 0] + mu[:, None] * (s[:, 0, None] * z[:, 1] + s[:, 1, None] * z[:, 2])
        if self.twist is not None:
            out = out + (self.torsion[0, contact] * s[:, 2])[:, None] * self.twist[0, contact]
        return cast(np.ndarray, out)


def frames_of(batch: GraspBatch, model: Model = DEFAULT) -> Frames:
    """The batch's ``Frames`` under ``model`` (moment arms scaled, twist rows for soft fingers)."""
    arm = arms(batch, model)
    twist = None
    if batch.has_torsion:
        twist = np.zeros(batch.contacts.shape[:2] + (6,))
        twist[..., 3:] = model.torque_scale * batch.normals
    return Frames(
        frame_rows(arm, batch.normals),
        np.ascontiguousarray(batch.contact_mu, dtype=float),
        np.ascontiguousarray(batch.contact_torsion, dtype=float),
        twist,
        model.metric,
    )
