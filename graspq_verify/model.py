"""The contact model and the metric: the one module that knows how a contact turns into wrenches.

A grasp's physics (``mu_i``, the torsion ``gamma_i``; ``grasp.py``) and the measuring choices
(``metric``, ``torque_scale``; the ``Model`` here) give, for each contact ``i``, a convex set
``W_i`` of wrenches of unit normal force.  With ``r_i = c_i - z``, ``lambda`` the torque scale
and the contact frame ``(n_i, t1_i, t2_i) = R(n_i)(e3, e1, e2)`` (the paper's assignment):

    W_i = { e_i + mu_i (s_1 T1_i + s_2 T2_i) + gamma_i s_3 T3_i : |s| <= 1 },

    e_i = (n_i, lambda r_i x n_i),  Tk_i = (tk_i, lambda r_i x tk_i),  T3_i = (0, lambda n_i).

``s_3`` is the soft finger's moment (``tau = gamma_i s_3``), so ``W_i`` is the image of the unit
ball: a disc for a hard contact (``gamma_i = 0``: the paper's ``w_i(D(n_i))``), a solid ellipsoid
for a soft finger.  Its support function is (``y = Z_i u`` the frame coordinates of ``u``)

    h_i(u) = y_0 + |(mu_i y_1, mu_i y_2, gamma_i y_3)|
           = <n_i, v> + sqrt(mu_i^2 |n_i x v|^2 + gamma_i^2 lambda^2 <n_i, b>^2),

``v = a + lambda b x r_i`` (Lemma 3.5 for ``gamma = 0``), attained at the support point
``e_i + M_i s*``, ``s* = (mu y_1, mu y_2, gamma y_3) / |.|``.  The metric aggregates them:

- ``"L1"``: ``S = conv(W_1 ∪ .. ∪ W_m)``, ``h_S = max_i h_i`` (the paper's ``S(g)``);
- ``"Linf"``: ``S_inf = conv({0} ∪ W_1) ⊕ .. ⊕ conv({0} ∪ W_m)``,
  ``h_inf = sum_i max(0, h_i)``.  ``0 ∈ S_inf`` always, so ``min h_inf >= 0``; the signed value
  used here (``signed_support``) is ``max_i h_i`` where every ``h_i < 0`` and ``h_inf``
  elsewhere, whose minimum over the sphere is ``q_1`` when ``q_1 <= 0`` and ``Q_inf`` otherwise
  (``docs/theory.md``, "Contact models").

Discretisations for Qhull (``unit_points``): a hard contact keeps the paper's ``l``-gon on its
circle (inradius ``cos(pi / l)``); a soft finger's ball is sampled on ``2 ceil(l / 4) - 1``
latitude rings of ``l`` points and the two poles, the equator being the ``l``-gon, with the
inradius of their hull in closed form (``unit_inradius``).  Scaling the points by
``1 / inradius`` gives a set whose hull contains the ball: the circumscribed discretisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Any, Literal, cast

import numpy as np

from . import validate
from .cones import check_edges, friction_edges, rotation_of_unit
from .errors import InvalidArgumentError, InvalidGraspError
from .grasp import MAX_WRENCH_SCALE, GraspBatch

#: The metrics: ``"L1"`` (sum of normal forces at most 1) and ``"Linf"`` (each at most 1).
Metric = Literal["L1", "Linf"]
METRICS: tuple[Metric, ...] = ("L1", "Linf")


def check_metric(metric: Any) -> Metric:
    """``"L1"`` or ``"Linf"`` (``"L∞"``, ``"linf"``, ``"inf"`` are accepted for the latter)."""
    if isinstance(metric, str):
        key = metric.strip().lower()
        if key == "l1":
            return "L1"
        if key in ("linf", "l∞", "inf", "l_inf"):
            return "Linf"
    raise InvalidArgumentError("metric", f"must be one of {', '.join(METRICS)}, got {metric!r}")


#: The named torque-scale conventions (``objects.GraspObject.torque_scale`` gives each one's
#: number for an object): ``"unit"`` is 1, the others depend on the object's size.
TORQUE_CONVENTIONS: tuple[str, ...] = ("unit", "graspit", "dexnet")


def check_torque_scale(torque_scale: Any) -> float:
    """A finite ``lambda > 0`` (torques are multiplied by it), or ``"unit"`` (1).

    ``"graspit"`` and ``"dexnet"`` are refused with what to pass instead: their number is the
    object's (``1 / max radius``, ``1 / median extent``), which a grasp does not know.
    """
    if isinstance(torque_scale, str):
        name = torque_scale.strip().lower()
        if name == "unit":
            return 1.0
        if name in TORQUE_CONVENTIONS:
            raise InvalidArgumentError(
                "torque_scale",
                f"{torque_scale!r} is an object's convention, and a grasp does not know its "
                f"object: pass torque_scale=obj.torque_scale({name!r}) with obj the "
                "GraspObject the grasp is on (graspq_verify.objects.load_object), or a number",
            )
        raise InvalidArgumentError(
            "torque_scale",
            f"must be a number > 0 or one of {', '.join(TORQUE_CONVENTIONS)}, got {torque_scale!r}",
        )
    value = validate.number("torque_scale", torque_scale)
    if value.ndim != 0:
        raise InvalidArgumentError("torque_scale", f"must be one number, got shape {value.shape}")
    if not value > 0:
        raise InvalidArgumentError("torque_scale", f"must be > 0, got {float(value)!r}")
    return float(value)


@dataclass(frozen=True)
class Model:
    """How wrenches are measured: the metric and the torque scale ``lambda``.

    ``Model()`` is the paper's: L1 and torques in the units of the contacts.  The contact
    physics (per-contact ``mu``, soft-finger ``torsion``) comes from the grasp.
    """

    metric: Metric = "L1"
    torque_scale: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "metric", check_metric(self.metric))
        object.__setattr__(self, "torque_scale", check_torque_scale(self.torque_scale))

    @property
    def is_default(self) -> bool:
        return self.metric == "L1" and self.torque_scale == 1.0

    def to_dict(self) -> dict[str, Any]:
        return {"metric": self.metric, "torque_scale": self.torque_scale}


DEFAULT = Model()


def model_of(metric: Any = "L1", torque_scale: Any = 1.0) -> Model:
    """The ``Model`` of a quality function's ``metric=`` and ``torque_scale=`` arguments."""
    if isinstance(metric, Model):
        return metric
    if isinstance(metric, str) and metric == "L1" and type(torque_scale) is float:
        if torque_scale == 1.0:
            return DEFAULT
    return Model(metric, torque_scale)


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


# --- per-contact frames and the support function ------------------------------------------------


def frame_rows(arm: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Rows ``e_i = (n_i, a_i x n_i)``, ``T1_i``, ``T2_i`` per contact, ``(n, m, 3, 6)``.

    ``a_i`` are the moment arms (``arms``); ``t1, t2 = R(n_i) e1, R(n_i) e2``.  With ``y = Z_i u``
    the support function of a hard contact is ``y_0 + mu |(y_1, y_2)|`` (Lemma 3.5), since
    ``<x, v_i> = <w_i(x), u>``.
    """
    rot = rotation_of_unit(normals)  # (n, m, 3, 3); a grasp's normals are checked already
    frames = np.empty(normals.shape[:-1] + (3, 6))
    frames[..., 0, :3], frames[..., 1, :3], frames[..., 2, :3] = (
        rot[..., :, 2],
        rot[..., :, 0],
        rot[..., :, 1],
    )
    axes = frames[..., :3]
    r = arm[..., None, :]
    frames[..., 3] = r[..., 1] * axes[..., 2] - r[..., 2] * axes[..., 1]
    frames[..., 4] = r[..., 2] * axes[..., 0] - r[..., 0] * axes[..., 2]
    frames[..., 5] = r[..., 0] * axes[..., 1] - r[..., 1] * axes[..., 0]
    return frames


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

    def take(self, idx: Any) -> Frames:
        """The grasps selected by ``idx`` (mask or indices)."""
        return Frames(
            self.rows[idx],
            self.mu[idx],
            self.torsion[idx],
            None if self.twist is None else self.twist[idx],
            self.metric,
        )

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
        best = np.argmax(per_contact, axis=1)
        rows = np.arange(len(u))
        h_max = per_contact[rows, best]
        if self.metric == "L1":
            return h_max, self._point(rows, best, y0, yt, y3, tangential, radial, centre)
        positive = per_contact > 0
        h = np.where(positive, per_contact, 0.0).sum(axis=1)
        point = np.zeros((len(u), 6))
        for i in range(self.rows.shape[1]):
            on = positive[:, i]
            if np.any(on):
                idx = np.full(len(u), i)
                p = self._point(rows, idx, y0, yt, y3, tangential, radial, centre)
                point[on] += p[on]
        none = ~positive.any(axis=1)
        if np.any(none):
            h[none] = h_max[none]
            point[none] = self._point(rows, best, y0, yt, y3, tangential, radial, centre)[none]
        return h, point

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
            t = tangential[rows, best]
            smooth = t > 1e-13 * (np.abs(yb[:, 0]) + t + 1e-300)
            coef = np.empty_like(yb)  # the force n + mu t in the frame (n, t1, t2)
            coef[:, 0] = 1.0
            safe_mu = mu / np.where(smooth, t, 1.0)
            coef[:, 1] = np.where(smooth, safe_mu * yb[:, 1], 0.0 if centre else mu)
            coef[:, 2] = np.where(smooth, safe_mu * yb[:, 2], 0.0)
            return np.einsum("nk,nkj->nj", coef, frames)
        assert self.twist is not None
        gamma = self.torsion[rows, best]
        rad = radial[rows, best]
        y3b = y3[rows, best]
        smooth = rad > 1e-13 * (np.abs(yb[:, 0]) + rad + 1e-300)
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


# --- discretisations for Qhull ------------------------------------------------------------------


def latitude_rings(edges: int) -> int:
    """Number of latitude steps of a soft finger's sampled ball: ``K = 2 ceil(l / 4)``.

    ``K`` is even, so the equator (the friction circle: no moment) is one of the rings, and the
    latitude step ``pi / K`` is about the azimuth step ``2 pi / l``.
    """
    return 2 * math.ceil(edges / 4)


@cache
def unit_points(edges: int, soft: bool) -> np.ndarray:
    """Points ``s`` of the unit ball's boundary sampled for ``l = edges`` (read-only ``(N, 3)``).

    Hard: the paper's ``(cos 2 pi j / l, sin 2 pi j / l, 0)``, ``j = 1..l``.  Soft: rings at
    polar angles ``theta_k = k pi / K`` (``K = latitude_rings(l)``, ``k = 1..K-1``) of ``l``
    points at the same azimuths, then the two poles ``(0, 0, +-1)``; the equator ring is the
    ``l``-gon.
    """
    edges = check_edges(edges, most=None)
    phi = 2.0 * np.pi * np.arange(1, edges + 1) / edges
    if not soft:
        pts = np.stack([np.cos(phi), np.sin(phi), np.zeros(edges)], axis=1)
    else:
        k = latitude_rings(edges)
        theta = np.pi * np.arange(1, k) / k
        ring = [
            np.stack(
                [np.sin(t) * np.cos(phi), np.sin(t) * np.sin(phi), np.full(edges, np.cos(t))], 1
            )
            for t in theta
        ]
        pts = np.concatenate(ring + [np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])])
    pts.setflags(write=False)
    return pts


@cache
def unit_inradius(edges: int, soft: bool) -> float:
    """Inradius of ``conv(unit_points(l, soft))`` about the origin (closed form).

    Hard: ``cos(pi / l)``.  Soft: every facet of the rings' hull is the trapezoid (or, at a pole,
    the triangle) spanned by two adjacent rings ``theta_1 < theta_2`` over two adjacent azimuths;
    by the symmetry about the mid-azimuth its plane is at distance
    ``c sin(theta_2 - theta_1) / sqrt(c^2 (sin theta_1 - sin theta_2)^2 + (cos theta_1 - cos
    theta_2)^2)`` with ``c = cos(pi / l)``; the inradius is the least of these.  It is also the
    Hausdorff distance's complement: ``B(0, rho) ⊆ conv ⊆ B(0, 1)``.
    """
    edges = check_edges(edges, most=None)
    c = math.cos(math.pi / edges)
    if not soft:
        return c
    k = latitude_rings(edges)
    theta = [math.pi * j / k for j in range(k + 1)]
    dist = []
    for t1, t2 in zip(theta[:-1], theta[1:]):
        s1, s2, c1, c2 = math.sin(t1), math.sin(t2), math.cos(t1), math.cos(t2)
        dist.append(c * math.sin(t2 - t1) / math.hypot(c * (s1 - s2), c1 - c2))
    return min(dist)


def split_by_kind(batch: GraspBatch) -> np.ndarray:
    """Boolean mask of the grasps with a soft finger (their contacts are all sampled as balls)."""
    return np.asarray(np.any(batch.contact_torsion > 0, axis=1))


def contact_points(
    batch: GraspBatch, model: Model, edges: int, circumscribed: bool = False
) -> np.ndarray:
    """The discretised ``W_i`` of every contact as wrench points, ``(n, m, N, 6)``.

    Grasps without torsion: the paper's edges ``f_ij`` (``cones.friction_edges``; the
    circumscribed polygon has radius ``mu / cos(pi / l)``) and their wrenches; the arrays are
    today's exactly.  A batch with torsion must be all-soft or all-hard (``split_by_kind``): then
    every contact is sampled with ``unit_points(l, soft=True)`` (a hard contact's samples fall in
    its disc, its equator being the ``l``-gon), scaled by ``1 / unit_inradius`` when
    circumscribed.
    """
    arm = arms(batch, model)
    soft = split_by_kind(batch)
    if not np.any(soft):
        f = friction_edges(batch.normals, batch.mu, edges, circumscribed)  # (n, m, l, 3)
        torques = np.cross(arm[..., None, :], f)
        return np.concatenate([f, torques], axis=-1)
    if not np.all(soft):
        raise InvalidGraspError(
            "torsion", "contact_points needs a batch of one kind (split_by_kind)"
        )
    s = unit_points(edges, True)
    if circumscribed:
        s = s / unit_inradius(edges, True)
    rot = rotation_of_unit(batch.normals)  # (n, m, 3, 3)
    t1, t2, nz = rot[..., :, 0], rot[..., :, 1], rot[..., :, 2]
    mu = batch.contact_mu[..., None, None]
    f = nz[..., None, :] + mu * (
        s[:, 0, None] * t1[..., None, :] + s[:, 1, None] * t2[..., None, :]
    )
    torques = np.cross(arm[..., None, :], f)
    moment = (batch.contact_torsion[..., None] * s[:, 2]) * model.torque_scale  # (n, m, N)
    torques = torques + moment[..., None] * batch.normals[..., None, :]
    return np.concatenate([f, torques], axis=-1)


def minkowski_points(points: np.ndarray) -> np.ndarray:
    """The Linf polytope's generators ``sum_i x_i``, ``x_i ∈ {0} ∪ P_i``: ``((N + 1)^m, 6)``.

    ``points`` is one grasp's ``(m, N, 6)``; ``conv`` of the result is
    ``conv({0} ∪ P_1) ⊕ .. ⊕ conv({0} ∪ P_m)``.
    """
    total = np.zeros((1, 6))
    for p in points:
        choice = np.concatenate([np.zeros((1, 6)), p])
        total = (total[:, None, :] + choice[None, :, :]).reshape(-1, 6)
    return total


def polytope_size(m: int, n_points: int, metric: Metric) -> int:
    """Number of points Qhull gets for one grasp: ``m N`` (L1) or ``(N + 1)^m`` (Linf)."""
    return m * n_points if metric == "L1" else (n_points + 1) ** m


# --- bounds per model (docs/theory.md, "Contact models") ------------------------------------------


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
    return np.asarray(per.max(axis=1) if model.metric == "L1" else per.sum(axis=1)) + 0.0


# --- the exact convex formulation ---------------------------------------------------------------


def grasp_matrix_of(offsets: np.ndarray) -> np.ndarray:
    """``G`` from contact offsets ``c_i - z`` of shape ``(..., m, 3)``: ``(..., 6, 3m)``."""
    r = np.asarray(offsets, dtype=float)
    m = r.shape[-2]
    G = np.zeros(r.shape[:-2] + (6, m, 3))
    eye = np.arange(3)
    G[..., eye, :, eye] = 1.0  # force rows: F_i itself
    G[..., 3, :, 1], G[..., 3, :, 2] = -r[..., 2], r[..., 1]  # torque rows: [r_i]_x F_i
    G[..., 4, :, 0], G[..., 4, :, 2] = r[..., 2], -r[..., 0]
    G[..., 5, :, 0], G[..., 5, :, 1] = -r[..., 1], r[..., 0]
    return G.reshape(r.shape[:-2] + (6, 3 * m))


def wrench_matrix(batch: GraspBatch, model: Model = DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """The grasp matrix under the model: ``(n, 6, 3m + s)`` and the soft contacts' indices.

    Columns ``3i..3i+2`` map a force ``F_i`` to ``(F_i, lambda r_i x F_i)``; one more column per
    soft contact (``torsion > 0``, listed in the second result, ``(s,)``) maps its moment
    ``tau_i`` to ``(0, lambda tau_i n_i)``.  The cones are
    ``|F_i - <F_i, n_i> n_i|^2 / mu_i^2 + tau_i^2 / gamma_i^2 <= <F_i, n_i>^2``.
    """
    G = grasp_matrix_of(arms(batch, model))
    soft = np.flatnonzero(np.any(batch.contact_torsion > 0, axis=0))
    if len(soft) == 0:
        return G, soft
    extra = np.zeros((len(batch), 6, len(soft)))
    extra[:, 3:, :] = model.torque_scale * np.swapaxes(batch.normals[:, soft, :], 1, 2)
    return np.concatenate([G, extra], axis=2), soft


# --- exact points of S as evidence (bracket, certify) ---------------------------------------------
#
# A point of ``W_i`` is named by its contact ``i``, an azimuth ``a`` and an elevation ``theta``:
# ``s = (sin theta cos a, sin theta sin a, cos theta)`` on the unit sphere (hard contacts:
# ``theta = pi / 2``, the friction circle, and the elevation is not stored).  An L1 evidence point
# is one such atom; a Linf point is the sum of the atoms of one group (distinct contacts), a point
# of ``S_inf`` since each atom lies in ``conv({0} ∪ W_i)``.


def unit_of(angle: np.ndarray, elevation: np.ndarray | None) -> np.ndarray:
    """``s`` ``(k, 3)`` of azimuths and elevations (``None``: the circle, ``s_3 = 0``)."""
    if elevation is None:
        return np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=1)
    sin_e = np.sin(elevation)
    return np.stack([sin_e * np.cos(angle), sin_e * np.sin(angle), np.cos(elevation)], axis=1)


def atom_points(
    frames: Frames, contact: np.ndarray, angle: np.ndarray, elevation: np.ndarray | None
) -> np.ndarray:
    """Wrenches ``(k, 6)`` of the atoms ``(contact, angle, elevation)`` of one grasp's ``frames``
    (hard contacts: ``w_i(n_i + mu (cos a t1_i + sin a t2_i))``, the paper's circle points)."""
    return frames.ball_points(contact, unit_of(angle, elevation))


def evidence_points(
    frames: Frames,
    contact: np.ndarray,
    angle: np.ndarray,
    elevation: np.ndarray | None,
    group: np.ndarray | None,
) -> np.ndarray:
    """The evidence points: the atoms themselves (``group`` None), or the sums of each group's
    atoms (Linf).  Raises ``ValueError`` if a group repeats a contact (not a point of ``S_inf``)
    or groups are given for L1."""
    atoms = atom_points(frames, contact, angle, elevation)
    if group is None:
        return atoms
    if frames.metric != "Linf":
        raise ValueError("grouped evidence points are Linf points")
    group = np.asarray(group)
    if group.shape != contact.shape or group.size == 0 or np.any(group < 0):
        raise ValueError("one non-negative group index per atom is needed")
    if np.any(group != np.round(group)):
        raise ValueError("one non-negative group index per atom is needed")
    group = group.astype(np.int64)
    pairs = group * (int(contact.max()) + 1) + contact
    if len(np.unique(pairs)) != len(pairs):
        raise ValueError("a Linf evidence point sums one atom per contact at most")
    n_groups = int(group.max()) + 1
    if n_groups > len(group):
        raise ValueError("group indices must number the points 0, 1, ... (one atom at least each)")
    points = np.zeros((n_groups, 6))
    np.add.at(points, group, atoms)
    used = np.zeros(n_groups, dtype=bool)
    used[group] = True
    return points[used]


def support_atoms(
    frames: Frames, normals: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per direction ``(k, 6)`` of one grasp: the model's signed support value ``(k,)``, each
    contact's ``h_i`` ``(k, m)`` and the azimuth and elevation of its support point ``(k, m)``
    (elevation ``pi / 2`` for hard contacts)."""
    k = len(normals)
    rep = frames.repeat(k)
    h, _ = rep.support(normals)
    y0, yt, y3 = rep.coordinates(normals)
    per = rep.contact_support(normals)
    angle = np.arctan2(yt[..., 1], yt[..., 0])
    if y3 is None:
        elevation = np.full(angle.shape, np.pi / 2)
    else:
        tangential = rep.mu * np.sqrt(yt[..., 0] * yt[..., 0] + yt[..., 1] * yt[..., 1])
        elevation = np.where(rep.torsion > 0, np.arctan2(tangential, rep.torsion * y3), np.pi / 2)
    return h, per, angle, elevation
