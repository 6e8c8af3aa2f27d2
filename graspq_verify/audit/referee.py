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
from ..classical import facet_margins
from ..cones import check_edges
from ..errors import CertificateError, HullError, InvalidArgumentError
from ..grasp import AnyGrasp, Grasp, GraspBatch, as_batch
from ..jsonable import jsonable
from ..model import Metric, check_metric, error_bounds, minkowski_points, model_of
from ..pipeline import evaluate
from ..rejection import reject_unstable
from ..threads import thread_map
from .conventions import (
    Convention,
    claimed_flags,
    claimed_values,
    convention_of,
    inward,
    torque_scales,
)

#: The classifications of a claim, strongest first (module doc).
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

    Parameters
    ----------
    index : int
        The grasp's row in the audited batch.
    rule : str
        One of ``RULES``.
    claimed : float
        The claim as audited.
    bound : float
        The certified number it contradicts.
    excess : float
        By how much, ``> tol``.
    tol : float
        The audit's tolerance.
    certificate : Certificate
        The certificate of ``grasp``.
    grasp : Grasp
        The grasp (inward normals).
    edges : int or None
        The ``l`` of the ``below`` rules.
    signed : bool
        Whether the claim is the signed ``q``.
    message : str
        The finding in one sentence.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> batch = gv.sample_grasps(20, seed=0)
    >>> claims = gv.evaluate(batch, 8, workers=1).values  # honest Q_8^- values
    >>> claims[0] = 0.3  # a positive Q for grasp 0, which is not force closure
    >>> finding = audit.audit(batch, claims, workers=1).findings[0]
    >>> finding.index, finding.rule, finding.certificate.verdict, finding.check()
    (0, 'above', 'unstable', True)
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

    Made by ``audit``; the fields below are its constructor's parameters and its attributes
    (arrays of shape ``(n,)``, one entry per grasp).

    Parameters
    ----------
    kind : numpy.ndarray of str
        One of ``KINDS`` per claim.
    rule : numpy.ndarray of str
        The deciding rule (``""`` when consistent).
    reason : list of str
        One sentence per claim.
    claimed : numpy.ndarray
        The claims as audited.
    claimed_fc : numpy.ndarray of bool or None
        The force-closure claims.
    q_lower, q_upper : numpy.ndarray
        The bracket on the signed ``q`` (see ``bounds_from``).
    quality_lower : numpy.ndarray
        The stated discretisation's ``Q_l^-`` (NaN without edges).
    error_bound : numpy.ndarray
        Its ``Err(r, l)`` (NaN without edges).
    excess : numpy.ndarray
        The deciding contradiction (NaN when consistent).
    stage : numpy.ndarray of str
        What decided each claim (``STAGES``).
    certificates : dict of int to Certificate
        Every certificate issued, by grasp index.
    findings : list of Finding
        One per impossible claim.
    grasps : GraspBatch
        The batch as audited (inward normals).
    torque_scale : numpy.ndarray
        The torque scale of each grasp.
    metric : {"L1", "Linf"}
        The metric.
    tol : float
        The resolution.
    edges : int, str or None
        The stated discretisation.
    convention : Convention
        The claimant's convention.
    timings : dict of str to float, optional
        Seconds per phase.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> batch = gv.sample_grasps(20, seed=0)
    >>> claims = gv.evaluate(batch, 8, workers=1).values  # honest Q_8^- values
    >>> claims[0] = 0.3  # a positive Q for grasp 0, which is not force closure
    >>> result = audit.audit(batch, claims, workers=1)
    >>> len(result), result.counts["impossible"], bool(result.impossible[0])
    (20, 1, True)
    >>> result.worst(1), sorted(result.summary()["counts"])
    ([0], ['consistent', 'impossible', 'inconsistent', 'undetermined'])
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

    Parameters
    ----------
    batch : Grasp or GraspBatch
        The ``n`` grasps, normals in the claimant's direction (``convention``).
    claimed_q : array_like, shape (n,), or None
        The claimed qualities (sentinels as the convention defines them).
    claimed_fc : array_like of bool, shape (n,), optional
        Claimed force closure.
    edges : int or array_like, optional
        The claimant's discretisation: ``l``, or edge forces ``(m, l, 3)`` / ``(n, m, l, 3)``.
    metric : {"L1", "Linf"}, optional
        Default the convention's.
    torque_scale : float, array_like of shape (n,), or "contact_radius", optional
        Default the convention's.
    tol : float, optional
        The resolution ``> 0`` (default ``1e-6``).
    convention : str or Convention, optional
        Keyword only: a preset of ``CONVENTIONS`` (``"graspq"``, ``"signed"``, ``"dexnet"``,
        ``"graspit"``) or a ``Convention``.
    certify_all : bool, optional
        Keyword only: certify every grasp (the slow baseline).
    workers : int, optional
        Keyword only: threads (None: one per core).

    Returns
    -------
    Audit
        Every claim classified, with a certificate per impossible one.

    Raises
    ------
    InvalidArgumentError
        Neither ``claimed_q`` nor ``claimed_fc``; claims of the wrong length, NaN or a value
        the convention forbids; a bad ``tol``, ``edges``, ``metric``, ``torque_scale``,
        ``convention`` or ``workers``; the ``graspit`` convention without ``torque_scale``.
    InvalidGraspError
        ``batch`` is neither a ``Grasp`` nor a ``GraspBatch``.

    See Also
    --------
    audit_callable : Drive a quality function instead of reading its values.

    Notes
    -----
    Soundness: a claim is ``impossible`` only with a certificate that ``verify_certificate``
    accepts and that contradicts it by more than ``tol``: above ``Q_upper`` (no sound ``Q``
    exceeds ``Q``), force closure where ``q_upper < -tol``, or with ``edges = l`` below
    ``Q_lower - Err(r, l)`` (Lemma 3.2 of [1]_: every inscribed ``l``-edge discretisation
    has ``Q_l^- >= Q - Err``).  Triage (the rejection witness of Lemma 3.7, and ``Q_l^-``
    as a sound lower bound) only ever clears a claim, never condemns one.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> batch = gv.sample_grasps(20, seed=0)
    >>> claims = gv.evaluate(batch, 8, workers=1).values  # honest Q_8^- values
    >>> claims[0] = 0.3  # a positive Q for grasp 0, which is not force closure
    >>> result = audit.audit(batch, claims, workers=1)
    >>> result.counts
    {'impossible': 1, 'inconsistent': 0, 'undetermined': 0, 'consistent': 19}
    >>> str(result.kind[0]), str(result.rule[0]), str(result.stage[0])
    ('impossible', 'above', 'certificate')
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


# --- the referee: four phases on one explicit state ---------------------------------------------
#
# ``_referee`` runs the phases in order: ``_witnesses`` (the rejection, closed form),
# ``_classical_values`` (the ``Q_l^-`` of the stated discretisation or of the triage),
# ``_certificates`` (issued where some rule could still fire) and ``_rules`` (the findings), then
# ``_labels`` says what each grasp got.  Soundness lives in one place: a claim is impossible only
# through a ``Finding`` whose certificate re-checks (``_rules``); what the earlier phases compute
# only ever lets a claim through without a certificate, never condemns it.


@dataclass
class _Claims:
    """The validated claims and how to audit them; no phase changes them.

    The fields are ``_referee``'s arguments; derived from them: ``has_q``, ``fc_true`` and
    ``fc_false`` (which grasps claim a value, force closure, not force closure), ``hard`` (hard
    contacts only: Lemma 3.2's rules apply, a soft finger's sampling differs between
    implementations) and ``parts`` (the grasps triaged together, ``_parts``).
    """

    given: GraspBatch
    y: np.ndarray
    fc: np.ndarray | None
    stated: int | None
    forces: np.ndarray | None
    metric: Metric
    scales: np.ndarray
    tol: float
    conv: Convention
    certify_all: bool
    workers: int | None
    has_q: np.ndarray = field(init=False)
    fc_true: np.ndarray = field(init=False)
    fc_false: np.ndarray = field(init=False)
    hard: np.ndarray = field(init=False)
    parts: list[_Part] = field(init=False)

    def __post_init__(self) -> None:
        n = len(self.given)
        self.has_q = ~np.isnan(self.y)
        self.fc_true = np.zeros(n, dtype=bool) if self.fc is None else self.fc
        self.fc_false = np.zeros(n, dtype=bool) if self.fc is None else ~self.fc
        self.hard = ~np.any(self.given.contact_torsion > 0, axis=1)
        self.parts = _parts(self.given, self.scales)

    @property
    def n(self) -> int:
        return len(self.given)

    @property
    def signed(self) -> bool:
        """The claims are the signed ``q`` (checked against both ends of its bracket)."""
        return self.conv.signed


@dataclass
class _Bounds:
    """What the phases know of each grasp, refined phase by phase (arrays of length ``n``).

    ``witness``: a rejection witness ``u`` (``directions``) proves ``q < 0``.  ``known_lo``: a
    lower bound on ``Q`` (0, or a ``Q_l^-``, since ``S_l^- ⊂ S``).  ``ql`` and ``err``: the
    stated discretisation's ``Q_l^-`` and ``Err(r, l)`` (NaN without one).  ``lower_bound``: the
    triage ``Q_8^-`` was computed.  ``q_lo <= q <= q_hi``: the bracket on the signed ``q``, the
    triage's estimate until ``_rules`` replaces it with a certificate's.
    """

    witness: np.ndarray
    directions: np.ndarray
    q_lo: np.ndarray
    q_hi: np.ndarray
    ql: np.ndarray
    err: np.ndarray
    known_lo: np.ndarray
    lower_bound: np.ndarray

    @classmethod
    def unknown(cls, n: int) -> _Bounds:
        """Nothing known yet: ``q`` in ``[-inf, inf]``, ``Q >= 0``."""
        return cls(
            witness=np.zeros(n, dtype=bool),
            directions=np.full((n, 6), np.nan),  # the witnesses (certify.witness_certificate)
            q_lo=np.full(n, -np.inf),
            q_hi=np.full(n, np.inf),
            ql=np.full(n, np.nan),
            err=np.full(n, np.nan),
            known_lo=np.zeros(n),
            lower_bound=np.zeros(n, dtype=bool),
        )


@dataclass
class _Ruling:
    """What ``_rules`` decided, per grasp: the rule of the largest proven contradiction
    (``worst_rule``, ``worst``) and of the largest possible one (``pot_rule``, ``pot``: every rule
    for every grasp, ``pot[r, i]``); ``impossible`` (a finding in ``findings`` re-checks) and
    ``open_claim`` (undetermined); ``certified`` and the certificates' ``verdicts``."""

    certified: np.ndarray
    verdicts: np.ndarray
    worst_rule: np.ndarray
    worst: np.ndarray
    pot_rule: np.ndarray
    pot: np.ndarray
    impossible: np.ndarray
    open_claim: np.ndarray
    findings: list[Finding]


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
    c = _Claims(given, y, fc, stated, forces, metric, scales, tol, conv, certify_all, workers)
    timings: dict[str, float] = {}
    bounds = _witnesses(c, timings)
    _classical_values(c, bounds, timings)
    certificates, failed = _certificates(c, bounds, timings)
    mark = time.perf_counter()
    ruling = _rules(c, bounds, certificates, failed)
    kind, rule, excess, stage, reasons = _labels(c, bounds, ruling, failed)
    timings["classify"] = time.perf_counter() - mark
    timings["total"] = time.perf_counter() - start
    return Audit(
        kind=kind.astype(str),
        rule=rule.astype(str),
        reason=reasons,
        claimed=y,
        claimed_fc=fc,
        q_lower=bounds.q_lo,
        q_upper=bounds.q_hi,
        quality_lower=bounds.ql,
        error_bound=bounds.err,
        excess=excess,
        stage=stage.astype(str),
        certificates=certificates,
        findings=ruling.findings,
        grasps=given,
        torque_scale=scales,
        metric=metric,
        tol=tol,
        edges=stated if stated is not None else ("explicit" if forces is not None else None),
        convention=conv,
        timings=timings,
    )


def _witnesses(c: _Claims, timings: dict[str, float]) -> _Bounds:
    """Phase 1, closed form on whole batches: where the min-norm rejection (``reject_unstable``)
    finds a witness ``u`` proving ``q < 0`` (so ``Q = 0`` and every ``Q_l^- = 0``), and its
    estimate of ``q_upper``.

    Sound because nothing here is a proof the audit relies on: the witness only shortcuts the
    grasp's certificate (``_issue``: ``witness_certificate`` re-proves ``q < -tol`` from ``u``
    and re-checks, else ``certify`` runs), skips the triage ``Q_8^-`` (which is 0 where ``q <
    0``) and labels the stage; ``q_hi`` is a triage estimate that no rule reads."""
    mark = time.perf_counter()
    b = _Bounds.unknown(c.n)
    for part in c.parts:
        rej = reject_unstable(part.batch, metric=c.metric, torque_scale=part.torque_scale)
        b.witness[part.index] = rej.unstable
        b.directions[part.index[rej.unstable]] = rej.witness[rej.unstable]
        b.q_hi[part.index[rej.unstable]] = rej.q_upper[rej.unstable]
    timings["witness"] = time.perf_counter() - mark
    return b


def _classical_values(c: _Claims, b: _Bounds, timings: dict[str, float]) -> None:
    """Phase 2, the classical ``Q_l^-`` (Qhull): the stated discretisation's (``edges = l``: the
    paper's assignment by the pipeline, with ``Err(r, l)``; or the explicit edge forces'), and,
    where no discretisation is stated and a positive claim is not yet allowed, the triage
    ``Q_8^-`` (L1, hard contacts, unless ``certify_all``); then the triage's bracket on ``q``.

    Sound because ``S_l^- ⊂ S`` gives ``Q_l^- <= Q``: ``known_lo`` only ever allows a claim
    (``_certificates`` skips a claim at most ``known_lo + tol``), never refutes one, and the
    bracket ``[known_lo, Q_l^- + Err]`` (Lemma 3.2) is a floating-point estimate that no rule
    reads (``_rules`` decides from certificates).  ``ql`` itself decides ``inconsistent``, which
    is a disagreement with the claimant's own discretisation, never ``impossible``."""
    metric, workers, tol = c.metric, c.workers, c.tol
    mark = time.perf_counter()
    for part in c.parts:
        idx = part.index
        if c.stated is not None:
            values, _ = _stated_quality(part, c.stated, metric, workers)
            b.ql[idx] = values
            b.err[idx] = error_bounds(part.batch, model_of(metric, part.torque_scale), c.stated)
            ok = np.isfinite(values)
            b.known_lo[idx[ok]] = np.maximum(b.known_lo[idx[ok]], values[ok])
            b.q_hi[idx[ok]] = np.minimum(b.q_hi[idx[ok]], values[ok] + b.err[idx[ok]])  # L. 3.2
        elif c.forces is not None:
            b.ql[idx] = _explicit_quality(part, c.forces[idx], metric, workers)
    timings["discretisation"] = time.perf_counter() - mark

    # the triage lower bound Q_8^- <= Q where a positive claim is not yet allowed
    mark = time.perf_counter()
    has_q, y, known_lo = c.has_q, c.y, b.known_lo
    wants = ~b.witness & ((has_q & (y > known_lo + tol)) | (c.fc_true & ~(known_lo > 0)))
    if c.stated is None and not c.certify_all and metric == "L1" and not c.given.has_torsion:
        for part in c.parts:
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
            b.lower_bound[part.index[sub]] = True
    timings["lower bound"] = time.perf_counter() - mark
    b.q_lo = np.where(known_lo > 0, known_lo, b.q_lo)
    b.q_hi[b.witness] = np.minimum(b.q_hi[b.witness], 0.0)


def _certificates(
    c: _Claims, b: _Bounds, timings: dict[str, float]
) -> tuple[dict[int, Certificate], dict[int, str]]:
    """Phase 3: a certificate for every claim some rule could still refute, and only those
    (``certify_all``: every grasp); returns the certificates and, by grasp, why one could not be
    issued.

    A claim needs one where: it may be above ``Q_upper + tol`` (``y > known_lo + tol``); it
    claims force closure not yet proven (``known_lo = 0``); with ``edges = l`` on hard contacts,
    it may be below ``Q - Err`` (``max(y, 0) < Q_l^- - tol``) or claims not force closure where
    ``Q_l^- > tol``; it is signed (both ends of the bracket on ``q`` are checked).  Every other
    claim is allowed by the triage's lower bound (``Q >= known_lo``), by Lemma 3.2 (``Q - Err
    <= Q_l^-``) or by no rule applying to it, so skipping it can miss no finding.  Sound
    because a certificate is a proof that ``verify_certificate`` re-checks without a solver; one
    that fails to issue leaves its claim undetermined (``_rules``)."""
    has_q, y, tol, known_lo, ql = c.has_q, c.y, c.tol, b.known_lo, b.ql
    need = np.full(c.n, c.certify_all)
    need |= has_q & (y > known_lo + tol)  # above Q_upper + tol is possible
    need |= c.fc_true & ~(known_lo > 0)  # force closure not proven yet
    if c.stated is not None:
        need |= has_q & c.hard & (np.maximum(y, 0.0) < ql - tol)  # below Q - Err is possible
        need |= c.fc_false & c.hard & (ql > tol)
    if c.signed:  # a signed claim is checked against both ends of the bracket on q
        need |= has_q
    mark = time.perf_counter()
    todo = np.flatnonzero(need)
    issued = thread_map(lambda k: _issue(c, b, int(todo[k])), len(todo), c.workers)
    certificates = {int(i): x for i, x in zip(todo, issued) if isinstance(x, Certificate)}
    failed = {int(i): x for i, x in zip(todo, issued) if isinstance(x, str)}
    timings["certificate"] = time.perf_counter() - mark
    return certificates, failed


def _issue(c: _Claims, b: _Bounds, i: int) -> Certificate | str:
    """Grasp ``i``'s certificate, or why none could be issued (the claim stays open).

    Where a witness proved ``q < 0`` and the claim is of ``Q`` (``= 0``), the witness alone
    certifies it (``witness_certificate``, None unless it re-checks); a signed claim needs ``q``
    itself, so ``certify`` (``classical=False``: no rule reads its ``Q_l^-``)."""
    try:
        if b.witness[i] and not c.certify_all and not c.signed:
            quick = witness_certificate(
                c.given[i], b.directions[i], c.tol, metric=c.metric, torque_scale=float(c.scales[i])
            )
            if quick is not None:
                return quick
        return certify(
            c.given[i], c.tol, metric=c.metric, torque_scale=float(c.scales[i]), classical=False
        )
    except (CertificateError, HullError) as exc:  # never seen; the claim stays open
        return f"{type(exc).__name__}: {str(exc).splitlines()[0][:160]}"


def _rules(
    c: _Claims, b: _Bounds, certificates: dict[int, Certificate], failed: dict[int, str]
) -> _Ruling:
    """Phase 4, the rules (``RULES``) on the certified brackets: which claims are impossible
    (each with its ``Finding``) and which stay undetermined.

    Per rule, ``excess`` is the contradiction the bracket proves and ``potential`` the largest it
    could still be (the bracket's other end).  A claim is impossible only where it is certified,
    its largest excess exceeds ``tol`` and its ``Finding`` re-checks as anyone holding it would
    (``Finding.check``: ``verify_certificate`` without a solver, the contradiction recomputed
    from the certificate's own numbers); that is the audit's only way to ``impossible``, hence
    its soundness.  It is undetermined where a certified potential still exceeds ``tol`` (a
    converged bracket decides value claims to within its width; force closure is open until
    ``q > 0`` is proven), where a needed certificate failed, or where a finding did not
    re-check.  The certificates' brackets replace the triage's in ``b``."""
    n, y, tol, signed, has_q, hard = c.n, c.y, c.tol, c.signed, c.has_q, c.hard
    fc_true, fc_false, q_lo, q_hi, err = c.fc_true, c.fc_false, b.q_lo, b.q_hi, b.err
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
        if c.stated is not None:  # Lemma 3.2 (hard contacts: a soft finger's sampling varies)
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
            i, RULES[int(worst_rule[i])], y[i], float(worst[i]), tol, certificates[i],
            c.given[i], c.stated, signed,
        )
        for i in map(int, np.flatnonzero(impossible))
    ]  # fmt: skip
    # every finding re-checked without a solver, as anyone holding it would
    checked = thread_map(lambda k: candidates[k].check(tol), len(candidates), c.workers)
    findings: list[Finding] = []
    for finding, ok in zip(candidates, checked):
        if ok:
            findings.append(finding)
        else:  # never seen: certify only issues certificates that re-check
            impossible[finding.index] = False
            open_claim[finding.index] = True
    return _Ruling(
        certified, verdicts, worst_rule, worst, pot_rule, pot, impossible, open_claim, findings
    )


def _labels(
    c: _Claims, b: _Bounds, r: _Ruling, failed: dict[int, str]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """What each grasp got: its kind, deciding rule, excess, stage and reason (``Audit``).

    Decides one thing more: ``inconsistent``, a claim more than ``tol`` from the stated
    discretisation's own ``Q_l^-`` (or claiming force closure the other way), which needs no
    certificate and is never ``impossible``.  Kinds rank impossible, inconsistent, undetermined,
    consistent; the stage is what decided the grasp (``STAGES``)."""
    n, y, tol, stated, has_q, ql = c.n, c.y, c.tol, c.stated, c.has_q, b.ql
    impossible, worst_rule, pot_rule = r.impossible, r.worst_rule, r.pot_rule
    inconsistent = np.zeros(n, dtype=bool)
    if stated is not None or c.forces is not None:
        with np.errstate(invalid="ignore"):
            off = has_q & (np.abs(np.maximum(y, 0.0) - ql) > tol)
            off |= c.fc_true & (ql == 0.0)
            off |= c.fc_false & (ql > tol)
        inconsistent = off & ~impossible
    kind = np.full(n, "consistent", dtype=object)
    kind[r.open_claim] = "undetermined"
    kind[inconsistent] = "inconsistent"
    kind[impossible] = "impossible"
    rule_out = np.full(n, "", dtype=object)
    rule_out[impossible] = np.asarray(RULES, dtype=object)[worst_rule[impossible]]
    rule_out[inconsistent] = "discretisation"
    und = kind == "undetermined"
    rule_out[und] = np.asarray(RULES, dtype=object)[pot_rule[und]]
    out_excess = np.full(n, np.nan)
    out_excess[impossible] = r.worst[impossible]
    with np.errstate(invalid="ignore"):
        gap = np.where(has_q, np.abs(np.maximum(y, 0.0) - ql), np.nan)
    out_excess[inconsistent] = gap[inconsistent]
    out_excess[und] = r.pot[pot_rule[und], np.flatnonzero(und)]
    stage = np.full(n, "none", dtype=object)
    stage[b.lower_bound] = "lower bound"
    if stated is not None:
        stage[:] = "discretisation"
    stage[b.witness] = "witness"
    stage[r.certified] = "certificate"
    reasons = [
        _reason(
            i,
            str(kind[i]),
            str(rule_out[i]),
            y[i],
            None if c.fc is None else bool(c.fc[i]),
            b.q_lo[i],
            b.q_hi[i],
            ql[i],
            b.err[i],
            out_excess[i],
            str(stage[i]),
            str(r.verdicts[i]),
            stated,
            tol,
        )
        for i in range(n)
    ]
    for i, why in failed.items():
        reasons[i] = f"a certificate was needed, but none could be issued ({why})"
    return kind, rule_out, out_excess, stage, reasons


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
