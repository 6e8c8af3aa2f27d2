"""Batch evaluation of ``Q_l^-``: reject what is provably zero first, run Qhull on the rest.

The paper's scheme (Section IV, Figs. 8-10) with two more stages:

0. two soft fingers (a parallel jaw) in closed form (``pair_facets``, ``docs/theory.md`` C.2):
   every facet of their set is known, so the value needs no rejection and no Qhull;
1. ``reject_unstable`` on the circular cones: a witness ``h_S(u) < 0`` proves ``q < 0``, so the
   origin is outside ``S ⊇ S_l^-`` and ``Q_l^- = 0``;
2. pinches in closed form (``pinch_support``): two contacts whose joining line lies in both
   cones, with the supporting direction ``u`` at the origin: ``h_S(u) ~ 0`` bounds the
   inscribed radius of ``S_l^- ⊂ S`` by round-off, so ``Q_l^- = 0`` (naive Qhull returns
   ``+-1e-16`` there, which it reports as 0);
3. ``reject_polytope`` on the ``m * l`` edge wrenches: ``max_ij <u, w_ij> < 0`` proves the origin
   is outside ``S_l^-`` itself, so ``Q_l^- = 0`` — this also decides grasps with ``q >= 0`` but
   ``Q_l^- = 0`` (linearisation loss, most pinches), which stage 1 cannot;
4. Qhull (``facet_margins``, threads) on the survivors' edge wrenches.

Every value equals the naive ``Q_l^-`` (the same Qhull input where Qhull runs; 0, which naive
Qhull also returns, where a witness proves it).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Literal

import numpy as np

from . import pair_facets, validate
from .certify import certify
from .classical import ROUNDOFF, facet_margins, hull_quality, polytope_wrenches, roundoff_scale
from .cones import check_edges
from .errors import CertificateError, HullError, InvalidArgumentError
from .grasp import AnyGrasp, GraspBatch, as_batch
from .model import (
    Metric,
    Model,
    check_scale,
    contact_points,
    is_paper,
    model_from,
    soft_pairs,
    split_by_kind,
)
from .pinch import pinch_support
from .rejection import reject_polytope, reject_unstable

METHODS = ("pipeline", "naive")
#: The evaluation methods of ``evaluate`` (``METHODS``).
EvaluationMethod = Literal["pipeline", "naive"]
#: The keywords of ``distributed.evaluate_dataset`` that ``evaluate`` refuses by name (they
#: were ``evaluate``'s in 0.2.0: a call that still passes one is told where they went).
CLUSTER_KEYWORDS = ("client", "scheduler", "jobs", "chunk", "out")
#: How each grasp was decided.
DECIDED_BY = ("pair", "witness", "pinch", "polytope", "qhull")


@dataclass(frozen=True)
class Evaluation:
    """Values per grasp, the stage that decided each grasp, and the seconds spent per stage.

    What ``evaluate`` returns.  ``converged`` is not "decided": a grasp is ``stable`` with an
    open bracket once ``lower > 1e-6``, and ``undecided`` with a closed one when its
    force-closure or witness evidence did not re-check.

    Attributes
    ----------
    values : numpy.ndarray of shape (n,)
        ``Q_l^-`` per grasp (wrench units), equal to the naive value.
    decided_by : numpy.ndarray of str (object), shape (n,)
        The stage that decided each grasp, one of ``DECIDED_BY``: ``"pair"``, ``"witness"``,
        ``"pinch"``, ``"polytope"`` or ``"qhull"`` (module doc).
    timings : dict of str to float
        Seconds per stage (``"pair"``, ``"witness"``, ``"pinch"``, ``"polytope"``,
        ``"qhull"``; ``"bracket"`` with ``certified``) and ``"total"``.
    edges : int
        The discretisation ``l`` the values are for.
    lower, upper : numpy.ndarray of shape (n,) or None
        With ``certified``, each grasp's certified bracket ``lower <= q <= upper`` (``certify``;
        the evidence itself is not kept); ``(-inf, inf)`` where no certificate re-checks at
        all.  Else None.
    converged : numpy.ndarray of bool, shape (n,), or None
        With ``certified``, whether the bracket closed to 1e-6; else None.
    counts : dict of str to int
        The grasps each stage decided (only the stages that decided some).
    verdict : numpy.ndarray of str (object), shape (n,), or None
        With ``certified``, ``"stable"``, ``"unstable"``, ``"marginal"`` or ``"undecided"``:
        what the re-checked evidence proves; else None.

    See Also
    --------
    evaluate

    Examples
    --------
    >>> import graspq_verify as gv
    >>> ev = gv.evaluate(gv.sample_grasps(100, seed=1), 8)
    >>> ev.counts, ev.edges, ev.lower is None
    ({'witness': 82, 'pinch': 3, 'qhull': 15}, 8, True)
    >>> round(float(ev.values.max()), 4), sorted(ev.timings)[-2:]
    (0.2309, ['total', 'witness'])
    """

    values: np.ndarray
    decided_by: np.ndarray
    timings: dict[str, float]
    edges: int
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    converged: np.ndarray | None = None
    counts: dict[str, int] = field(default_factory=dict)
    verdict: np.ndarray | None = None


def evaluate(
    g: AnyGrasp,
    edges: int = 8,
    method: EvaluationMethod = "pipeline",
    certified: bool = False,
    max_iter: int = 400,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
    **cluster: Any,
) -> Evaluation:
    """``Q_l^-`` for every grasp of a batch in memory, equal to the naive value (module doc).

    A chunked dataset, a Dask cluster and results written per chunk are the distributed layer's
    (``distributed.evaluate_dataset``, the same values): a path or ``Dataset`` given here, or
    one of its keywords (``client``, ``scheduler``, ``jobs``, ``chunk``, ``out``), is refused
    naming it.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The grasps (contacts and centre of mass in one length unit; inward normals).
    edges : int, default 8
        The discretisation ``l`` of ``Q_l^-`` (``3 <= l <= 256``).
    method : {"pipeline", "naive"}, default "pipeline"
        ``"pipeline"``: the stages of the module doc.  ``"naive"`` runs Qhull on every grasp
        (the baseline).
    certified : bool, default False
        Certify every grasp (``certify``, one grasp at a time): the bracket on ``q`` and the
        verdict of a certificate that re-checks, the same numbers as ``certify(batch[k])``
        (certified with ``classical=False``: ``values`` are the classical ``Q_l^-``, so the
        certificate does not state them again, which saves most of its Qhull calls).
    max_iter : int, default 400
        Evaluations of the support function per grasp for each rejection stage.
    workers : int, optional
        Threads for the hull stages (None: one per core).
    progress : callable, optional
        Called with the number of grasps each stage finishes (``n`` in all, ``2 n`` with
        ``certified``), e.g. ``tqdm.update``.
    metric : {"L1", "Linf"}, default "L1"
        The metric (``model/``); every stage runs under it (Linf: the rejections decide the L1
        question, which settles ``Q_inf = 0`` too; Qhull then builds the Minkowski sums only for
        the survivors, ``classical.MAX_POLYTOPE_POINTS``).
    torque_scale : float, default 1.0
        ``lambda > 0``: torques are multiplied by it.
    model : Model, optional
        ``metric`` and ``torque_scale`` as one ``Model`` (not together with them).
    **cluster
        Only the distributed layer's keywords (``CLUSTER_KEYWORDS``), accepted to be refused
        by name when not None.

    Returns
    -------
    Evaluation
        Values, the deciding stage and timings per stage; with ``certified``, the brackets and
        verdicts.

    Raises
    ------
    InvalidArgumentError
        A path or ``Dataset`` for ``g`` (named ``grasp``); one of ``CLUSTER_KEYWORDS`` not None;
        ``method`` not in ``METHODS``; a bad ``edges``, ``max_iter``, ``workers``,
        ``certified``, ``metric``, ``torque_scale`` or ``model``; a torque scale that makes the
        wrench scale overflow; for Linf, a Minkowski polytope beyond
        ``classical.MAX_POLYTOPE_POINTS`` points where the cutting-plane search did not close.
    InvalidGraspError
        ``g`` is not a ``Grasp`` or ``GraspBatch``.
    HullError
        Qhull failed on a full-rank survivor under every option set (a certification that
        fails is not raised: that grasp's bracket is ``(-inf, inf)``, ``undecided``).
    TypeError
        A keyword argument that is neither ``evaluate``'s nor one of ``CLUSTER_KEYWORDS``.

    See Also
    --------
    quality_lower : The same values, Qhull on every grasp.
    evaluate_dataset : A chunked dataset on a Dask cluster.
    certify : One grasp's certificate.

    Notes
    -----
    The scheme of Section IV of [1]_ (Figs. 8-10) with two more stages.  A witness ``u`` with
    ``h_S(u) < 0`` proves ``q < 0`` (Lemma 3.7), so ``Q_l^- = 0`` without Qhull; a separating
    direction of the ``m * l`` edge wrenches proves the same of ``S_l^-`` itself, which also
    decides grasps with ``q >= 0`` but ``Q_l^- = 0``.  Every value equals the naive ``Q_l^-``:
    the same Qhull input where Qhull runs, and 0, which naive Qhull also returns, where a
    witness proves it.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> batch = gv.sample_grasps(100, seed=1)
    >>> ev = gv.evaluate(batch, 8)
    >>> ev.counts
    {'witness': 82, 'pinch': 3, 'qhull': 15}
    >>> bool(np.array_equal(ev.values, gv.evaluate(batch, 8, method="naive").values))
    True

    Certified, a stable grasp and an unstable one:

    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> two = gv.GraspBatch([c, c[[0, 1, 1]]], [-c, -c[[0, 1, 1]]], 0.5)
    >>> ev = gv.evaluate(two, 8, certified=True)
    >>> ev.values.round(4).tolist(), ev.decided_by.tolist(), ev.verdict.tolist()
    ([0.266, 0.0], ['qhull', 'witness'], ['stable', 'unstable'])
    >>> bool(np.all(ev.lower <= ev.upper)), bool(ev.lower[0] > ev.values[0])
    (True, True)
    """
    for name in cluster:
        if name not in CLUSTER_KEYWORDS:
            raise TypeError(f"evaluate() got an unexpected keyword argument {name!r}")
        if cluster[name] is not None:
            raise InvalidArgumentError(
                name,
                f"evaluate works on grasps in memory; {name}= goes to "
                "graspq_verify.evaluate_dataset (the distributed layer: the same values)",
            )
    if isinstance(g, (str, os.PathLike)) or type(g).__name__ == "Dataset":
        raise InvalidArgumentError(
            "grasp",
            "evaluate works on grasps in memory; a dataset directory goes to "
            "graspq_verify.evaluate_dataset (or dataset.load_dataset to read it whole)",
        )
    if method not in METHODS:
        raise InvalidArgumentError("method", f"must be one of {METHODS}, got {method!r}")
    batch = as_batch(g)
    edges = check_edges(edges)
    max_iter, workers = validate.integer("max_iter", max_iter), validate.workers(workers)
    certified = validate.flag("certified", certified)
    n = len(batch)
    model = model_from(model, metric, torque_scale)
    check_scale(batch, model)
    # the paper's model keeps its one Qhull input for both methods; other models go through
    # hull_quality, which builds each grasp's points the same way for any subset
    points = polytope_wrenches(batch, edges) if is_paper(batch, model) else None

    def qhull_values(idx: np.ndarray | None) -> np.ndarray:
        if points is not None:
            part = points if idx is None else points[idx]
            return facet_margins(part, workers=workers, progress=progress).value
        sub = batch if idx is None else batch.subset(idx)
        return hull_quality(
            sub,
            edges,
            workers=workers,
            progress=progress,
            model=model,
        ).value

    values = np.zeros(n)
    decided = np.full(n, "qhull", dtype=object)
    timings: dict[str, float] = {}
    start = time.perf_counter()
    if method == "naive":
        values = qhull_values(None)
        timings["qhull"] = time.perf_counter() - start
    else:
        tick = progress if progress is not None else (lambda k: None)
        two = pair_facets.applies(batch.contacts.shape[1], edges)
        paired = np.flatnonzero(soft_pairs(batch)) if two else np.zeros(0, int)
        if paired.size:  # two soft fingers: every facet in closed form, no rejection needed
            res = hull_quality(batch.subset(paired), edges, workers=workers, model=model)
            values[paired] = res.value
            decided[paired] = np.where(res.method == "pair", "pair", "qhull")
            tick(int(paired.size))
        timings["pair"] = time.perf_counter() - start
        mark = time.perf_counter()
        others = np.setdiff1d(np.arange(n), paired)
        rejected = np.zeros(n, dtype=bool)
        if others.size:
            found = reject_unstable(batch.subset(others), max_iter=max_iter, model=model)
            rejected[others[found.unstable]] = True
        decided[rejected] = "witness"
        tick(int(rejected.sum()))
        timings["witness"] = time.perf_counter() - mark
        rest = np.setdiff1d(others, np.flatnonzero(rejected))
        mark = time.perf_counter()
        if rest.size:
            pinch = pinch_support(batch.subset(rest), model=model)
            scale = roundoff_scale(
                points[rest]
                if points is not None
                else _union_points(batch.subset(rest), model, edges)
            )
            flat = pinch.pinched & (pinch.h <= 0.1 * ROUNDOFF * scale)
            decided[rest[flat]] = "pinch"
            tick(int(flat.sum()))
            rest = rest[~flat]
        timings["pinch"] = time.perf_counter() - mark
        mark = time.perf_counter()
        if rest.size:
            separated = reject_polytope(
                batch.subset(rest),
                edges,
                max_iter,
                model=model,
            ).unstable
            decided[rest[separated]] = "polytope"
            tick(int(separated.sum()))
            rest = rest[~separated]
        timings["polytope"] = time.perf_counter() - mark
        mark = time.perf_counter()
        if rest.size:
            values[rest] = qhull_values(rest)
        timings["qhull"] = time.perf_counter() - mark
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    converged: np.ndarray | None = None
    verdict: np.ndarray | None = None
    if certified:
        mark = time.perf_counter()
        lower, upper, converged = np.empty(n), np.empty(n), np.zeros(n, dtype=bool)
        verdict = np.empty(n, dtype=object)
        for k in range(n):
            try:
                cert = certify(
                    batch[k],
                    model=model,
                    classical=False,  # the values are Q_l^- already
                )
            except (CertificateError, HullError):  # nothing re-checks: no claim on this grasp
                lower[k], upper[k], verdict[k] = -np.inf, np.inf, "undecided"
            else:
                lower[k], upper[k], converged[k] = cert.q_lower, cert.q_upper, cert.converged
                verdict[k] = cert.verdict
            if progress is not None:
                progress(1)
        timings["bracket"] = time.perf_counter() - mark
    timings["total"] = time.perf_counter() - start
    counts = {name: int(np.sum(decided == name)) for name in DECIDED_BY if np.any(decided == name)}
    return Evaluation(
        values, decided, timings, int(edges), lower, upper, converged, counts, verdict
    )


def _union_points(batch: GraspBatch, model: Model, edges: int) -> np.ndarray:
    """Each grasp's inscribed points as one array for the round-off scale: ``(n, N, 6)``, the
    largest point count of the batch's kinds (the scale is a maximum norm, so a kind's points
    are padded with copies of its first)."""
    soft = split_by_kind(batch)
    parts = [
        (idx, contact_points(batch.subset(idx), model, edges).reshape(len(idx), -1, 6))
        for idx in (np.flatnonzero(~soft), np.flatnonzero(soft))
        if len(idx)
    ]
    size = max(p.shape[1] for _, p in parts)
    out = np.empty((len(batch), size, 6))
    for idx, p in parts:
        out[idx, : p.shape[1]] = p
        out[idx, p.shape[1] :] = p[:, :1]
    return out
