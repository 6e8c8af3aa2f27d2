"""The referee: each claimed quality of a batch classified against what is certified.

``audit(batch, claimed_q, claimed_fc=None, edges=None, ...)`` reads every claim through the
claimant's ``Convention`` (normals, sentinels, torque scale, metric), proves what it needs about
each grasp, and classifies the claim (``KINDS``):

* ``impossible``: no sound implementation of the stated model could return it, shown by a
  certificate (``certify``) that ``verify_certificate`` accepts and whose bracket contradicts the
  claim by more than ``tol`` (``RULES``):

  - ``above``: the claimed ``Q`` (or signed ``q``) exceeds the certified upper bound by more than
    ``tol`` (a positive ``Q`` claimed where ``Q = 0`` is certified, ``unstable`` or ``marginal``,
    is the common case: no inscribed discretisation's ``Q_l^-`` exceeds ``Q``);
  - ``force_closure``: force closure claimed (``claimed_fc``) where the certificate proves
    ``q <= q_upper < -tol``;
  - ``below`` (with ``edges = l``): the claim is below ``Q_lower - Err(r, l) - tol``, less than any
    inscribed ``l``-edge discretisation gives, whatever the rotation of its polygons (Lemma 3.2:
    ``Q - Q_l^- <= Err``, ``model.error_bounds`` for the model; hard contacts only, since a soft
    finger's sampling differs between implementations);
  - ``not_force_closure`` (with ``edges = l``): not force closure claimed where every inscribed
    ``l``-edge discretisation has ``Q_l^- >= Q_lower - Err > tol``;

* ``inconsistent`` (with ``edges``): the claim differs by more than ``tol`` from the robust
  ``Q_l^-`` of the stated discretisation (``edges = l``: the paper's assignment, through the batch
  pipeline; or an explicit ``(m, l, 3)`` / ``(n, m, l, 3)`` array of edge forces), or claims force
  closure the other way than that ``Q_l^-``;
* ``undetermined``: a certificate was needed but its bracket did not close enough to decide
  (``reason`` says which end); never flagged impossible;
* ``consistent``: otherwise.

Soundness first: ``impossible`` is only ever set with a certificate that re-checks, and the
contradiction is recomputed from the certificate's own stated numbers (``Finding.check``).
A force-closure claim on a ``marginal`` grasp (``|q| <= tol``: a pinch has ``q = 0``) is
``undetermined``, not impossible: the bracket cannot refute ``0 < q <= tol``.

Speed: most grasps need no certificate.  Triage first, on whole batches: the min-norm rejection
(``reject_unstable``) proves ``q < 0`` for most grasps of ``D(2)`` in microseconds, so a claim of
``Q = 0`` there needs nothing more; a claim at most ``Q_l^-`` (a sound lower bound: ``S_l^- ⊂
S``; the stated discretisation's, or ``Q_8^-`` from the pipeline) plus ``tol`` cannot be above
``Q``; with ``edges = l``, a claim within ``tol`` of ``Q_l^-`` is neither below ``Q - Err`` nor
inconsistent.  Only the rest is certified (one grasp at a time, on a thread pool), and every
``impossible`` claim gets its certificate.  ``certify_all=True`` certifies every grasp (the naive
baseline ``benchmarks/audit.py`` measures against).  The certificates are ``certify(g,
classical=False)``: no rule reads their classical ``Q_l^-`` (the audit has the stated
discretisation's own, ``quality_lower``), so they state none where the bracket closed, and skip
the Qhull calls that dominate a stable grasp's certificate; bracket, verdict and evidence are those
of ``certify(g)``, which adds the classical values.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from .. import validate
from ..bracket import TOLERANCE
from ..certify import Certificate, certify, verify_certificate, witness_certificate
from ..cones import check_edges
from ..errors import CertificateError, HullError, InvalidArgumentError
from ..grasp import AnyGrasp, Grasp, GraspBatch, as_batch
from ..hull import facet_margins, thread_map
from ..jsonable import jsonable
from ..model import Metric, check_metric, error_bounds, minkowski_points, model_of
from ..pipeline import evaluate
from ..subgradient import reject_unstable
from .conventions import (
    Convention,
    claimed_flags,
    claimed_values,
    convention_of,
    inward,
    torque_scales,
)

KINDS = ("impossible", "inconsistent", "undetermined", "consistent")
#: A claim's classification (``KINDS``).
Kind = Literal["impossible", "inconsistent", "undetermined", "consistent"]
#: What an impossible claim contradicts (module doc).
RULES = ("above", "force_closure", "below", "not_force_closure")
#: What decided a grasp: a rejection witness, the stated discretisation's ``Q_l^-``, the triage
#: ``Q_8^-`` lower bound, a certificate, or nothing needed (a claim of ``Q = 0`` without edges).
STAGES = ("witness", "discretisation", "lower bound", "certificate", "none")
#: Edges of the triage lower bound ``Q_l^- <= Q`` when the claimant states no discretisation.
TRIAGE_EDGES = 8


@dataclass(frozen=True)
class Finding:
    """An impossible claim with the certificate that refutes it.

    ``rule`` is one of ``RULES``; ``claimed`` the number as audited (``Q``, or the signed ``q``
    under a signed convention; NaN for a force-closure claim); ``bound`` the certified number it
    contradicts (``Q_upper``, ``q_upper``, or ``Q_lower - Err``); ``excess > tol`` by how much.
    ``grasp`` is the grasp the certificate is of (inward normals, as this project states them);
    ``edges`` the ``l`` of the ``below`` rules; ``signed`` whether the claim is the signed ``q``.
    ``check()`` re-verifies it without a solver.
    """

    index: int
    rule: str
    claimed: float
    bound: float
    excess: float
    tol: float
    certificate: Certificate
    grasp: Grasp
    edges: int | None
    signed: bool
    message: str

    def contradiction(self) -> float:
        """The contradiction recomputed from the certificate's stated numbers (``> tol``)."""
        cert = self.certificate
        if self.rule == "above":
            return self.claimed - (cert.q_upper if self.signed else cert.Q_upper)
        if self.rule == "force_closure":
            return -cert.q_upper
        if self.edges is None:
            return -np.inf
        err = float(error_bounds(self.grasp.as_batch(), cert.contact_model, self.edges)[0])
        if self.rule == "not_force_closure":
            return cert.Q_lower - err
        return (cert.q_lower if self.signed else cert.Q_lower) - err - self.claimed

    def check(self, tol: float | None = None) -> bool:
        """The certificate re-checks (``verify_certificate``, no solver) and contradicts the
        claim by more than ``tol`` (the audit's, by default)."""
        tol = self.tol if tol is None else float(validate.number("tol", tol, positive=True))
        if not verify_certificate(self.grasp, self.certificate, tol=tol):
            return False
        return bool(self.contradiction() > tol)

    def to_dict(self) -> dict[str, Any]:
        return jsonable(
            {
                "index": self.index,
                "rule": self.rule,
                "claimed": self.claimed,
                "bound": self.bound,
                "excess": self.excess,
                "tol": self.tol,
                "edges": self.edges,
                "signed": self.signed,
                "message": self.message,
                "verdict": self.certificate.verdict,
            }
        )


@dataclass(frozen=True)
class Audit:
    """Every claim of a batch classified (module doc), one entry per grasp.

    ``kind`` and ``rule`` (the rule that decided it, ``""`` when consistent), ``reason`` (one
    sentence), ``claimed`` (as audited: ``Q``, or the signed ``q``; NaN where only force closure
    was claimed) and ``claimed_fc``; ``q_lower <= q <= q_upper`` the bracket on the signed ``q``:
    proven where a certificate was issued (``bounds_from`` says ``"certificate"``), else the
    triage's estimate (``"triage"``: a witness, or the pipeline's ``Q_l^-`` and ``Q_l^- + Err``
    in floating point, which decide no finding) or ``-inf`` / ``inf`` (``"none"``),
    ``quality_lower`` the stated discretisation's ``Q_l^-`` and ``error_bound``
    its ``Err(r, l)`` (NaN without edges), ``excess`` the deciding contradiction (NaN when
    consistent), ``stage`` what decided it (``STAGES``).  ``certificates`` holds every certificate
    issued, ``findings`` one per impossible claim.  ``grasps`` is the batch as audited (inward
    normals), ``torque_scale`` one value per grasp.
    """

    kind: np.ndarray
    rule: np.ndarray
    reason: list[str]
    claimed: np.ndarray
    claimed_fc: np.ndarray | None
    q_lower: np.ndarray
    q_upper: np.ndarray
    quality_lower: np.ndarray
    error_bound: np.ndarray
    excess: np.ndarray
    stage: np.ndarray
    certificates: dict[int, Certificate]
    findings: list[Finding]
    grasps: GraspBatch
    torque_scale: np.ndarray
    metric: Metric
    tol: float
    edges: int | str | None
    convention: Convention
    timings: dict[str, float] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.kind)

    @property
    def impossible(self) -> np.ndarray:
        """Per grasp: the claim is impossible (a finding with a certificate)."""
        return np.asarray(self.kind == "impossible")

    @property
    def bounds_from(self) -> np.ndarray:
        """Per grasp: where ``q_lower`` / ``q_upper`` come from: ``"certificate"`` (proven),
        ``"triage"`` (an estimate that decides no finding) or ``"none"``."""
        out = np.where(
            np.isfinite(self.q_lower) | np.isfinite(self.q_upper), "triage", "none"
        ).astype(object)
        out[list(self.certificates)] = "certificate"
        return out.astype(str)

    @property
    def Q_lower(self) -> np.ndarray:
        return np.maximum(self.q_lower, 0.0)

    @property
    def Q_upper(self) -> np.ndarray:
        return np.maximum(self.q_upper, 0.0)

    @property
    def counts(self) -> dict[str, int]:
        """Claims per kind (every kind listed)."""
        return {k: int(np.sum(self.kind == k)) for k in KINDS}

    def worst(self, k: int = 10) -> list[int]:
        """Up to ``k`` grasp indices, impossible claims first, then inconsistent and undetermined
        ones, each by decreasing excess."""
        order: list[int] = []
        for kind in KINDS[:3]:
            idx = np.flatnonzero(self.kind == kind)
            order += [int(i) for i in idx[np.argsort(-np.nan_to_num(self.excess[idx]))]]
        return order[:k]

    def summary(self) -> dict[str, Any]:
        """Counts, the model and the timings (JSON-ready)."""
        scale = self.torque_scale
        return jsonable(
            {
                "claims": len(self),
                "counts": self.counts,
                "rules": {
                    r: int(np.sum((self.kind == "impossible") & (self.rule == r))) for r in RULES
                },
                "certificates": len(self.certificates),
                "tol": self.tol,
                "metric": self.metric,
                "torque_scale": float(scale[0]) if np.all(scale == scale[0]) else "per grasp",
                "edges": self.edges,
                "convention": self.convention.name,
                "seconds": dict(self.timings),
                "us_per_claim": 1e6 * self.timings.get("total", np.nan) / max(1, len(self)),
            }
        )

    def rows(self) -> list[dict[str, Any]]:
        """One JSON-ready record per grasp."""
        out = []
        source = self.bounds_from
        for i in range(len(self)):
            out.append(
                {
                    "index": i,
                    "kind": str(self.kind[i]),
                    "rule": str(self.rule[i]),
                    "claimed": self.claimed[i],
                    "claimed_fc": None if self.claimed_fc is None else bool(self.claimed_fc[i]),
                    "q_lower": self.q_lower[i],
                    "q_upper": self.q_upper[i],
                    "bounds_from": str(source[i]),
                    "quality_lower": self.quality_lower[i],
                    "error_bound": self.error_bound[i],
                    "excess": self.excess[i],
                    "stage": str(self.stage[i]),
                    "reason": self.reason[i],
                }
            )
        return jsonable(out)

    def to_dict(self) -> dict[str, Any]:
        return jsonable(
            {
                **self.summary(),
                "convention": self.convention.to_dict(),
                "findings": [f.to_dict() for f in self.findings],
                "grasps": self.rows(),
            }
        )


# --- the audit ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Part:
    """Grasps triaged together: their indices, the batch to run on and its torque scale."""

    index: np.ndarray
    batch: GraspBatch
    torque_scale: float


def _parts(batch: GraspBatch, scales: np.ndarray) -> list[_Part]:
    """One part for one torque scale; per-grasp scales on hard contacts move the contacts to
    ``z + s (c - z)`` (the same wrench set: ``model.arms``); soft fingers are grouped by scale."""
    n = len(batch)
    if np.all(scales == scales[0]):
        return [_Part(np.arange(n), batch, float(scales[0]))]
    if not batch.has_torsion:
        z = batch.center_of_mass[:, None, :]
        moved = GraspBatch(
            z + scales[:, None, None] * batch.offsets, batch.normals, batch.mu, batch.center_of_mass
        )
        return [_Part(np.arange(n), moved, 1.0)]
    return [
        _Part(idx, batch.subset(idx), float(s))
        for s in np.unique(scales)
        for idx in [np.flatnonzero(scales == s)]
    ]


def _edge_forces(edges: Any, batch: GraspBatch) -> np.ndarray:
    """Explicit edge forces as ``(n, m, l, 3)``."""
    arr = validate.number("edges", edges)
    n, m = len(batch), batch.m
    if arr.ndim == 3:
        arr = np.broadcast_to(arr, (n,) + arr.shape)
    if arr.ndim != 4 or arr.shape[0] != n or arr.shape[1] != m or arr.shape[3] != 3:
        raise InvalidArgumentError(
            "edges",
            f"an explicit edge array must have shape (m, l, 3) or (n, m, l, 3) = ({n}, {m}, l, "
            f"3), got {np.shape(edges)}",
        )
    if batch.has_torsion:
        raise InvalidArgumentError("edges", "explicit edge forces are for hard contacts only")
    return np.asarray(arr, dtype=float)


def _explicit_quality(
    part: _Part, forces: np.ndarray, metric: Metric, workers: int | None
) -> np.ndarray:
    """``Q`` of the polytope of the claimant's own edge wrenches ``(f, lambda (c - z) x f)``
    (L1: their hull; Linf: the Minkowski sum of ``conv({0} ∪ P_i)``), robust Qhull."""
    arm = part.batch.offsets * part.torque_scale
    torques = np.cross(arm[:, :, None, :], forces)
    points = np.concatenate([forces, torques], axis=-1)  # (n, m, l, 6)
    n = len(points)
    if metric == "L1":
        return facet_margins(points.reshape(n, -1, 6), workers=workers).value
    l1 = facet_margins(points.reshape(n, -1, 6), signed=True, workers=workers).value
    out = np.zeros(n)
    for k in np.flatnonzero(l1 > 0):
        sums = minkowski_points(points[k])
        out[k] = max(0.0, float(facet_margins(sums[None], workers=1).value[0]))
    return out


def _stated_quality(
    part: _Part, edges: int, metric: Metric, workers: int | None
) -> tuple[np.ndarray, np.ndarray]:
    """``Q_l^-`` of the paper's assignment by the batch pipeline (NaN where Qhull failed
    everywhere) and, per grasp, whether a rejection witness decided it."""
    try:
        ev = evaluate(
            part.batch, edges, metric=metric, torque_scale=part.torque_scale, workers=workers
        )
        return ev.values, ev.decided_by == "witness"
    except HullError:
        values, witness = np.full(len(part.batch), np.nan), np.zeros(len(part.batch), dtype=bool)
        for k in range(len(part.batch)):
            try:
                one = evaluate(
                    part.batch.subset([k]), edges, metric=metric, torque_scale=part.torque_scale
                )
                values[k], witness[k] = one.values[0], one.decided_by[0] == "witness"
            except HullError:
                pass
        return values, witness


def audit(
    batch: AnyGrasp,
    claimed_q: npt.ArrayLike | None,
    claimed_fc: npt.ArrayLike | None = None,
    edges: int | npt.ArrayLike | None = None,
    metric: Metric | str | None = None,
    torque_scale: float | npt.ArrayLike | str | None = None,
    tol: float = TOLERANCE,
    *,
    convention: str | Convention = "graspq",
    certify_all: bool = False,
    workers: int | None = None,
) -> Audit:
    """Classify every claimed quality of ``batch`` (module doc); returns an ``Audit``.

    ``claimed_q`` holds one claimed value per grasp (or None when only ``claimed_fc``, claimed
    force closure per grasp, is given); both are read through ``convention`` (a preset name of
    ``CONVENTIONS`` or a ``Convention``: normals, sentinels, torque scale, metric).  ``edges`` is
    the claimant's discretisation: ``l`` (the paper's assignment), an explicit array of edge
    forces ``(m, l, 3)`` or ``(n, m, l, 3)`` (forces applied to the object, with unit normal
    component for the L1 model), or None (no discretisation stated: only impossible claims are
    sought).  ``metric`` and ``torque_scale`` (a number, one per grasp, or ``"contact_radius"``:
    ``1 / r`` per grasp, ``r`` its largest contact distance from the centre of mass) default to
    the convention's (L1; 1); the ``graspit`` convention needs ``torque_scale``, GraspIt!'s
    number being the object's (``obj.torque_scale("graspit")``), and refuses without it.
    ``tol`` is the resolution: a claim is impossible only when a certificate contradicts it by
    more than ``tol``.  ``certify_all`` certifies every grasp instead of triaging first;
    ``workers`` is the thread count (None: one per core).
    """
    start = time.perf_counter()
    conv = convention_of(convention)
    tol = float(validate.number("tol", tol, positive=True))
    if np.ndim(tol) != 0:
        raise InvalidArgumentError("tol", "must be one number")
    certify_all = validate.flag("certify_all", certify_all)
    workers = validate.workers(workers)
    given = inward(as_batch(batch), conv)
    n = len(given)
    if claimed_q is None and claimed_fc is None:
        raise InvalidArgumentError("claimed_q", "give claimed_q, claimed_fc or both")
    y = np.full(n, np.nan) if claimed_q is None else claimed_values(claimed_q, n, conv)
    fc = None if claimed_fc is None else claimed_flags(claimed_fc, n)
    metric_name = check_metric(conv.metric if metric is None else metric)
    scales = torque_scales(given, conv, torque_scale)
    for s in np.unique(scales):
        model_of(metric_name, float(s))  # validates each scale against the model
    stated: int | None = None
    forces: np.ndarray | None = None
    if edges is not None:
        if isinstance(edges, (int, np.integer)) and not isinstance(edges, bool):
            stated = check_edges(int(edges))
        else:
            forces = _edge_forces(edges, given)
    return _referee(
        given, y, fc, stated, forces, metric_name, scales, tol, conv, certify_all, workers, start
    )


def _referee(
    given: GraspBatch,
    y: np.ndarray,
    fc: np.ndarray | None,
    stated: int | None,
    forces: np.ndarray | None,
    metric: Metric,
    scales: np.ndarray,
    tol: float,
    conv: Convention,
    certify_all: bool,
    workers: int | None,
    start: float,
) -> Audit:
    """``audit`` on validated input: ``given`` has inward normals, ``y`` the claims as audited."""
    n = len(given)
    signed = conv.signed
    has_q = ~np.isnan(y)
    fc_true = np.zeros(n, dtype=bool) if fc is None else fc
    fc_false = np.zeros(n, dtype=bool) if fc is None else ~fc
    timings: dict[str, float] = {}
    parts = _parts(given, scales)

    # --- triage: what whole-batch methods prove -----------------------------------------------
    mark = time.perf_counter()
    witness = np.zeros(n, dtype=bool)
    directions = np.full((n, 6), np.nan)  # the rejection witnesses (certify.witness_certificate)
    q_lo, q_hi = np.full(n, -np.inf), np.full(n, np.inf)
    ql, err = np.full(n, np.nan), np.full(n, np.nan)
    known_lo = np.zeros(n)  # a sound lower bound on Q
    for part in parts:
        rej = reject_unstable(part.batch, metric=metric, torque_scale=part.torque_scale)
        witness[part.index] = rej.unstable
        directions[part.index[rej.unstable]] = rej.witness[rej.unstable]
        q_hi[part.index[rej.unstable]] = rej.q_upper[rej.unstable]
    timings["witness"] = time.perf_counter() - mark
    mark = time.perf_counter()
    for part in parts:
        idx = part.index
        if stated is not None:
            values, _ = _stated_quality(part, stated, metric, workers)
            ql[idx] = values
            err[idx] = error_bounds(part.batch, model_of(metric, part.torque_scale), stated)
            ok = np.isfinite(values)
            known_lo[idx[ok]] = np.maximum(known_lo[idx[ok]], values[ok])
            q_hi[idx[ok]] = np.minimum(q_hi[idx[ok]], values[ok] + err[idx[ok]])  # Lemma 3.2
        elif forces is not None:
            ql[idx] = _explicit_quality(part, forces[idx], metric, workers)
    timings["discretisation"] = time.perf_counter() - mark

    # the triage lower bound Q_8^- <= Q where a positive claim is not yet allowed
    mark = time.perf_counter()
    lower_bound = np.zeros(n, dtype=bool)
    wants = ~witness & ((has_q & (y > known_lo + tol)) | (fc_true & ~(known_lo > 0)))
    if stated is None and not certify_all and metric == "L1" and not given.has_torsion:
        for part in parts:
            sub = np.flatnonzero(wants[part.index])
            if sub.size == 0:
                continue
            values = evaluate(
                part.batch.subset(sub),
                TRIAGE_EDGES,
                metric=metric,
                torque_scale=part.torque_scale,
                workers=workers,
            ).values
            known_lo[part.index[sub]] = np.maximum(known_lo[part.index[sub]], values)
            lower_bound[part.index[sub]] = True
    timings["lower bound"] = time.perf_counter() - mark
    q_lo = np.where(known_lo > 0, known_lo, q_lo)
    q_hi[witness] = np.minimum(q_hi[witness], 0.0)

    # --- certificates where a claim needs one -----------------------------------------------
    need = np.full(n, certify_all)
    need |= has_q & (y > known_lo + tol)  # above Q_upper + tol is possible
    need |= fc_true & ~(known_lo > 0)  # force closure not proven yet
    hard = ~np.any(given.contact_torsion > 0, axis=1)
    if stated is not None:
        need |= has_q & hard & (np.maximum(y, 0.0) < ql - tol)  # below Q - Err is possible
        need |= fc_false & hard & (ql > tol)
    if signed:  # a signed claim is checked against both ends of the bracket on q
        need |= has_q
    mark = time.perf_counter()
    todo = np.flatnonzero(need)

    def issue(k: int) -> Certificate | str:
        i = int(todo[k])
        try:
            # q < 0 proven: for Q (= 0) the witness alone certifies it; a signed claim needs q
            if witness[i] and not certify_all and not signed:
                quick = witness_certificate(
                    given[i], directions[i], tol, metric=metric, torque_scale=float(scales[i])
                )
                if quick is not None:
                    return quick
            return certify(
                given[i], tol, metric=metric, torque_scale=float(scales[i]), classical=False
            )
        except (CertificateError, HullError) as exc:  # never seen; the claim stays open
            return f"{type(exc).__name__}: {str(exc).splitlines()[0][:160]}"

    issued = thread_map(issue, len(todo), workers)
    certificates = {int(i): c for i, c in zip(todo, issued) if isinstance(c, Certificate)}
    failed = {int(i): c for i, c in zip(todo, issued) if isinstance(c, str)}
    timings["certificate"] = time.perf_counter() - mark

    # --- classification ----------------------------------------------------------------------
    mark = time.perf_counter()
    certified = np.zeros(n, dtype=bool)
    certified[list(certificates)] = True
    converged = np.zeros(n, dtype=bool)
    verdicts = np.full(n, "", dtype=object)
    for i, cert in certificates.items():
        q_lo[i], q_hi[i], converged[i], verdicts[i] = (
            cert.q_lower,
            cert.q_upper,
            cert.converged,
            cert.verdict,
        )
    Q_lo, Q_hi = np.maximum(q_lo, 0.0), np.maximum(q_hi, 0.0)
    with np.errstate(invalid="ignore"):
        Y_lo_v, Y_hi_v = (q_lo, q_hi) if signed else (Q_lo, Q_hi)
        excess = {r: np.full(n, -np.inf) for r in RULES}
        potential = {r: np.full(n, -np.inf) for r in RULES}
        excess["above"] = np.where(has_q, y - Y_hi_v, -np.inf)
        potential["above"] = np.where(has_q, y - Y_lo_v, -np.inf)
        excess["force_closure"] = np.where(fc_true, -q_hi, -np.inf)
        potential["force_closure"] = np.where(fc_true & ~(q_lo > 0), np.inf, -np.inf)
        if stated is not None:  # Lemma 3.2 (hard contacts: a soft finger's sampling varies)
            below = has_q & hard
            excess["below"] = np.where(below, Y_lo_v - err - y, -np.inf)
            potential["below"] = np.where(below, Y_hi_v - err - y, -np.inf)
            excess["not_force_closure"] = np.where(fc_false & hard, Q_lo - err, -np.inf)
            potential["not_force_closure"] = np.where(fc_false & hard, Q_hi - err, -np.inf)
    stacked = np.stack([excess[r] for r in RULES])
    worst_rule = np.argmax(stacked, axis=0)
    worst = stacked[worst_rule, np.arange(n)]
    impossible = certified & (worst > tol)
    pot = np.stack([potential[r] for r in RULES])
    pot_rule = np.argmax(pot, axis=0)
    open_claim = certified & ~impossible & (pot[pot_rule, np.arange(n)] > tol)
    # a converged bracket decides value claims to within its width; a force-closure claim is
    # open until q > 0 is proven
    open_claim &= ~converged | (np.asarray(RULES)[pot_rule] == "force_closure")
    open_claim[list(failed)] = True  # a certificate was needed and could not be issued
    candidates = [
        _finding(
            i, RULES[int(worst_rule[i])], y[i], float(worst[i]), tol, certificates[i], given[i],
            stated, signed,
        )
        for i in map(int, np.flatnonzero(impossible))
    ]  # fmt: skip
    # every finding re-checked without a solver, as anyone holding it would
    checked = thread_map(lambda k: candidates[k].check(tol), len(candidates), workers)
    findings: list[Finding] = []
    for finding, ok in zip(candidates, checked):
        if ok:
            findings.append(finding)
        else:  # never seen: certify only issues certificates that re-check
            impossible[finding.index] = False
            open_claim[finding.index] = True
    inconsistent = np.zeros(n, dtype=bool)
    if stated is not None or forces is not None:
        with np.errstate(invalid="ignore"):
            off = has_q & (np.abs(np.maximum(y, 0.0) - ql) > tol)
            off |= fc_true & (ql == 0.0)
            off |= fc_false & (ql > tol)
        inconsistent = off & ~impossible
    kind = np.full(n, "consistent", dtype=object)
    kind[open_claim] = "undetermined"
    kind[inconsistent] = "inconsistent"
    kind[impossible] = "impossible"
    rule_out = np.full(n, "", dtype=object)
    rule_out[impossible] = np.asarray(RULES, dtype=object)[worst_rule[impossible]]
    rule_out[inconsistent] = "discretisation"
    und = kind == "undetermined"
    rule_out[und] = np.asarray(RULES, dtype=object)[pot_rule[und]]
    out_excess = np.full(n, np.nan)
    out_excess[impossible] = worst[impossible]
    with np.errstate(invalid="ignore"):
        gap = np.where(has_q, np.abs(np.maximum(y, 0.0) - ql), np.nan)
    out_excess[inconsistent] = gap[inconsistent]
    out_excess[und] = pot[pot_rule[und], np.flatnonzero(und)]
    stage = np.full(n, "none", dtype=object)
    stage[lower_bound] = "lower bound"
    if stated is not None:
        stage[:] = "discretisation"
    stage[witness] = "witness"
    stage[certified] = "certificate"
    reasons = [
        _reason(
            i,
            str(kind[i]),
            str(rule_out[i]),
            y[i],
            None if fc is None else bool(fc[i]),
            q_lo[i],
            q_hi[i],
            ql[i],
            err[i],
            out_excess[i],
            str(stage[i]),
            str(verdicts[i]),
            stated,
            tol,
        )
        for i in range(n)
    ]
    for i, why in failed.items():
        reasons[i] = f"a certificate was needed, but none could be issued ({why})"
    timings["classify"] = time.perf_counter() - mark
    timings["total"] = time.perf_counter() - start
    return Audit(
        kind=kind.astype(str),
        rule=rule_out.astype(str),
        reason=reasons,
        claimed=y,
        claimed_fc=fc,
        q_lower=q_lo,
        q_upper=q_hi,
        quality_lower=ql,
        error_bound=err,
        excess=out_excess,
        stage=stage.astype(str),
        certificates=certificates,
        findings=findings,
        grasps=given,
        torque_scale=scales,
        metric=metric,
        tol=tol,
        edges=stated if stated is not None else ("explicit" if forces is not None else None),
        convention=conv,
        timings=timings,
    )


def _finding(
    i: int,
    rule: str,
    y: float,
    excess: float,
    tol: float,
    cert: Certificate,
    g: Grasp,
    edges: int | None,
    signed: bool,
) -> Finding:
    if rule == "above":
        bound = cert.q_upper if signed else cert.Q_upper
        name = "q" if signed else "Q"
        message = (
            f"claims {name} = {y:.9g}, but {name} <= {bound:.9g} is certified ({cert.verdict}): "
            f"above it by {excess:.3g} > tol {tol:g}"
        )
    elif rule == "force_closure":
        bound = cert.q_upper
        message = (
            f"claims force closure, but q <= {bound:.9g} < -tol is certified ({cert.verdict}: "
            "a witness u with h_S(u) < 0 separates the origin from S)"
        )
    else:
        err = float(error_bounds(g.as_batch(), cert.contact_model, int(edges or 0))[0])
        lower = cert.q_lower if (rule == "below" and signed) else cert.Q_lower
        bound = lower - err
        what = ("q" if signed else "Q") + f" = {y:.9g}" if rule == "below" else "not force closure"
        message = (
            f"claims {what}, but every inscribed {edges}-edge discretisation has Q_l^- >= Q - "
            f"Err >= {lower:.9g} - {err:.3g} = {bound:.9g} (Lemma 3.2): short by {excess:.3g}"
        )
    return Finding(i, rule, float(y), float(bound), excess, tol, cert, g, edges, signed, message)


def _reason(
    i: int,
    kind: str,
    rule: str,
    y: float,
    fc: bool | None,
    q_lo: float,
    q_hi: float,
    ql: float,
    err: float,
    excess: float,
    stage: str,
    verdict: str,
    edges: int | None,
    tol: float,
) -> str:
    """One sentence saying why grasp ``i`` got its kind."""
    claim = f"Q = {y:.6g}" if y == y else ""
    if fc is not None:
        claim = ", ".join(x for x in [claim, "force closure" if fc else "not force closure"] if x)
    bracket = f"q in [{q_lo:.6g}, {q_hi:.6g}]"
    if kind == "impossible":
        return f"claims {claim}: refuted by the {verdict} certificate ({bracket}), rule {rule}"
    if kind == "inconsistent":
        name = f"Q_{edges}^-" if edges is not None else "Q of the stated edges"
        return f"claims {claim}, but {name} = {ql:.9g} (differs by more than tol {tol:g})"
    if kind == "undetermined":
        return (
            f"claims {claim}: the {verdict} certificate's bracket {bracket} does not decide rule "
            f"{rule} at tol {tol:g}"
        )
    if stage == "witness":
        return f"claims {claim}: a witness proves q < 0 (Q = 0)"
    if stage == "certificate":
        return f"claims {claim}: allowed by the {verdict} certificate ({bracket})"
    if stage == "discretisation":
        return f"claims {claim}: within tol of Q_{edges}^- = {ql:.9g}"
    if stage == "lower bound":
        return f"claims {claim}: at most Q_{TRIAGE_EDGES}^- <= Q (plus tol)"
    return f"claims {claim}: Q >= 0 allows it"
