"""Issuing a certificate: bracket ``q``, gather the evidence, state only what re-checks."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import socp, validate
from ..bounds import contact_radius
from ..bracket import TOLERANCE, Bracket, exact_bracket
from ..errors import CertificateError, HullError, InvalidGraspError
from ..grasp import Grasp
from ..jsonable import jsonable
from ..model import (
    Metric,
    Model,
    error_bounds,
    flat_by_count,
    frames_of,
    lipschitz_constants,
    model_from,
    store_moments,
)
from ..rejection import witness_threshold
from .certificate import EDGES, Certificate, _radius, package_versions, verdict_for
from .checks import _quality_lower, check_certificate
from .evidence import (
    _lower_evidence,
    classical_edges,
    classical_points,
    float_bound,
    lower_from_points,
    reused_facets,
    unit_direction,
    upper_from_direction,
)


def _bounds(
    g: Grasp, bracket: Bracket, values: dict[int, float], model: Model
) -> tuple[float, float, dict]:
    """``q_lower``, ``q_upper`` and their evidence: the numbers the checks recompute from it.

    The bracket's own numbers are recomputed from its evidence (a bound is only as good as the
    evidence that re-checks it).  When a classical ``Q_l^-`` is above the bracket's lower end,
    the inscribed pyramids' polytope (exact points of ``S``, Lemma 3.1), with every facet
    checked, may give a better lower bound: it is used when it does.
    """
    evidence: dict[str, Any] = {
        "upper_direction": bracket.direction,
        "witness": bracket.witness,
        **dict.fromkeys(LOWER_KEYS),
        "internal_forces": None,
    }
    store_moments(g, evidence, "internal_moments", None)
    upper = np.inf
    if bracket.direction is not None and np.isfinite(bracket.upper):
        upper = upper_from_direction(g, np.asarray(bracket.direction), model)
    lower = -np.inf
    if bracket.lower > 0 and bracket.inner_contact is not None:
        evidence["inner_contact"], evidence["inner_angle"] = (
            bracket.inner_contact,
            bracket.inner_angle,
        )
        evidence["inner_elevation"] = bracket.inner_elevation
        evidence["inner_group"] = bracket.inner_group
    elif bracket.forces is not None and np.isfinite(bracket.lower):
        evidence["lower_forces"] = bracket.forces
        evidence["lower_moments"] = bracket.moments
    found = _lower_evidence(g, _plain(evidence), model)
    if found is not None:
        lower = found[1]
    best = max((l for l in EDGES if np.isfinite(values[l])), key=values.__getitem__, default=None)
    if not bracket.converged and best is not None and values[best] > max(lower, 0.0):
        value = lower_from_points(classical_points(g, best, model), 2.0 * float_bound(g, model))
        if value > lower:
            lower = value
            evidence.update(dict.fromkeys(LOWER_KEYS))
            evidence["lower_edges"] = best
    if not np.isfinite(lower):
        evidence.update(dict.fromkeys(LOWER_KEYS))
    if not np.isfinite(upper):
        evidence["upper_direction"] = None
    # every upper bound h_S(u) is at least any lower bound (a ball or a point of S); equal
    # bounds computed in two ways may cross by round-off (a pinch: q = 0, h_S(u) = -1e-203)
    return lower, max(upper, lower), evidence


#: The evidence keys of a lower bound (one kind at a time).
LOWER_KEYS = (
    "inner_contact",
    "inner_angle",
    "inner_elevation",
    "inner_group",
    "lower_edges",
    "lower_forces",
    "lower_moments",
)


def _plain(evidence: dict[str, Any]) -> dict[str, Any]:
    """The evidence as stored (``jsonable``), without the keys a default model does not use, so
    that certificates of the paper's model read as before."""
    out = jsonable(evidence)
    for key in ("inner_elevation", "inner_group", "lower_moments", "internal_moments"):
        if key in out and out[key] is None:
            del out[key]
    return dict(out)


def _weakened(cert: Certificate, failed: list[str]) -> None:
    """Drop every claim whose check failed, so that what remains re-checks (``undecided``)."""
    cert.verdict = "undecided"
    if any(name.startswith("lower bound") for name in failed):
        cert.q_lower = -np.inf
        for key in LOWER_KEYS:
            if key in cert.evidence:
                cert.evidence[key] = None
    if any(name.startswith("upper bound") for name in failed):
        cert.q_upper, cert.evidence["upper_direction"] = np.inf, None
    if any(name.startswith("Q_l^-") for name in failed):
        cert.quality_lower = {l: float("nan") for l in EDGES}
    cert.Q_lower, cert.Q_upper = max(0.0, cert.q_lower), max(0.0, cert.q_upper)
    cert.width = cert.q_upper - cert.q_lower
    cert.converged = bool(cert.width <= cert.tolerance)
    cert.certified_radius = 0.0
    cert.reason = "; ".join(
        x for x in [cert.reason, "evidence did not re-check: " + ", ".join(failed)] if x
    )


def _witness_value(g: Grasp, u: Any, model: Model) -> float:
    """``max_i h_i(u / |u|)``: below ``-threshold`` a direction is a rejection witness."""
    v = unit_direction(np.asarray(u, dtype=float))
    if v is None:
        return np.inf
    return float(frames_of(g.as_batch(), model).contact_support(v[None]).max())


def _reasons(
    g: Grasp, verdict: str, lower: float, upper: float, bracket: Bracket, tol: float
) -> list[str]:
    reasons: list[str] = []
    if flat_by_count(g):
        axis = "any axis through the contact" if g.m == 1 else "the line through the contacts"
        reasons.append(
            f"{g.m} contact{'s' if g.m > 1 else ''}: no torque about {axis} can be resisted, "
            "so S has no interior and Q = 0"
        )
    if verdict == "stable":
        reasons.append(
            f"q >= {lower:.9g} > {tol:g} is proven: exact points of S hold the ball B(0, "
            f"{lower:.9g}), and internal forces inside the cones balance (force closure)"
        )
    elif verdict == "unstable" and g.m > 2:
        reasons.append(
            "a direction u with h_S(u) < 0 separates the origin from S (Lemma 3.7), so Q = 0"
        )
    elif verdict == "marginal" and g.m > 2:
        pinch = (
            " (two contacts pinch along their joining line)"
            if bracket.method.startswith("pinch")
            else ""
        )
        reasons.append(
            f"|q| <= {tol:g}: the origin lies on the boundary of S to within the tolerance, "
            f"so Q = 0 to within it{pinch}"
        )
    if upper - lower > tol:
        why = f" ({bracket.reason})" if bracket.reason else ""
        reasons.append(f"the bracket's width {upper - lower:.3g} did not reach {tol:g}{why}")
    return reasons


def witness_certificate(
    g: Grasp,
    u: Any,
    tol: float = TOLERANCE,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> Certificate | None:
    """An ``unstable`` certificate from a rejection witness alone, without a bracket: ``q <=
    h_S(u) + 2 B < -tol`` and ``max_i h_i(u) < -threshold`` (Lemma 3.7), so ``Q = 0`` and every
    ``Q_l^- = 0``; ``q_lower`` is ``-inf`` (no claim), ``converged`` false.  No SOCP and no
    bracket: about half the time of ``certify`` on ``D(2)`` (the checks dominate); for a verdict,
    not for ``q`` to ``tol``.
    None when ``u`` does not prove ``q < -tol`` or the certificate does not re-check
    (``check_certificate``, the same checks as every certificate): then use ``certify``.

    Parameters
    ----------
    g : Grasp
        The grasp.
    u : array_like, shape (6,)
        A candidate witness direction (e.g. ``reject_unstable(...).witness[k]``).
    tol : float, optional
        The tolerance ``> 0`` (default ``1e-6``).
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric.
    torque_scale : float or "unit", optional
        Keyword only: the torque scale ``lambda > 0``.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    Certificate or None
        An ``unstable`` certificate with ``method = "witness"``, or None.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``tol``, model keyword, or ``u`` that is not 6 numbers.

    Notes
    -----
    Lemma 3.7 of the paper: if ``max_i h_i(u) < 0`` for some ``u``, every wrench of the grasp
    has ``<u, w> < 0``, the origin is outside ``S`` and ``Q = 0``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> from graspq_verify.certify import witness_certificate
    >>> g = gv.Grasp([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]],
    ...              [[0.0, 0.0, -1.0]] * 3, mu=0.5)  # pressing down only
    >>> cert = witness_certificate(g, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0])  # every force has f_z < 0
    >>> cert.verdict, cert.method, round(cert.q_upper, 6), gv.verify_certificate(g, cert)
    ('unstable', 'witness', -1.0, True)
    >>> witness_certificate(g, [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]) is None
    True
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    tol = float(validate.number("tol", tol, positive=True))
    model = model_from(model, metric, torque_scale)
    direction = unit_direction(np.asarray(u, dtype=float).reshape(6))
    if direction is None:
        return None
    upper = upper_from_direction(g, direction, model)
    batch = g.as_batch()
    threshold = float(witness_threshold(batch, metric="L1", torque_scale=model.torque_scale)[0])
    if not (upper < -tol and _witness_value(g, direction, model) < -threshold):
        return None
    L = float(lipschitz_constants(batch, model)[0])
    evidence: dict[str, Any] = {
        "upper_direction": direction,
        "witness": direction,
        **dict.fromkeys(LOWER_KEYS),
        "internal_forces": None,
    }
    store_moments(g, evidence, "internal_moments", None)
    cert = Certificate(
        verdict="unstable",
        q_lower=-np.inf,
        q_upper=upper,
        Q_lower=0.0,
        Q_upper=0.0,
        tolerance=tol,
        width=np.inf,
        converged=False,
        quality_lower=dict.fromkeys(EDGES, 0.0),
        error_bound={l: float(error_bounds(batch, model, l)[0]) for l in EDGES},
        lipschitz_constant=L,
        contact_radius=float(contact_radius(g)),
        certified_radius=_radius("unstable", -np.inf, upper, L),
        reason="a direction u with h_S(u) < 0 separates the origin from S (Lemma 3.7), so Q = 0; "
        f"q <= {upper:.9g} (a witness certificate: q is not bracketed)",
        method="witness",
        evidence=_plain(evidence),
        grasp=g.to_dict(),
        versions=package_versions(),
        model=model.to_dict(),
    )
    return cert if all(check_certificate(g, cert).values()) else None


def certify(
    g: Grasp,
    tol: float = TOLERANCE,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
    classical: bool = True,
) -> Certificate:
    """Bracket ``q`` to ``tol``, gather the evidence, re-check it, and issue a verdict.

    The verdict says what is proven, whether or not the bracket closed to ``tol`` (module doc,
    ``verdict_for``).  The certificate returned always re-checks (``verify_certificate``): a
    claim whose evidence does not is dropped and the verdict is then ``undecided``.  ``metric``
    and ``torque_scale`` choose the model (``model/``); the certificate records them.

    The numbers do not depend on what this thread solved before: the SOCPs start from fresh
    solvers (``socp.reset_solvers``; a reused solver's answer differs in the last digits), so
    ``certify(g)`` is the same certificate in a batch, a Dask chunk or alone.

    ``classical=False`` states no classical ``Q_l^-`` (NaN: no claim) unless a witness proves it
    0 or the bracket did not close to the width it aimed at (then ``_bounds`` may take its lower
    end from the inscribed pyramids, so the values are computed as with ``classical=True``): the
    same bracket, verdict and evidence of ``q`` as ``classical=True`` (the reason lacks only a
    note of a Qhull failure on ``Q_l^-``), without most of the Qhull calls that dominate its cost
    (for ``evaluate(certified=True)``, which has ``Q_l^-`` already).

    Parameters
    ----------
    g : Grasp
        One grasp (for a batch, ``evaluate(batch, certified=True)``).
    tol : float, optional
        The tolerance ``> 0`` of the bracket and of the verdict (default ``1e-6``; a larger
        one is much faster when only the verdict matters).
    metric : {"L1", "Linf"}, optional
        Keyword only.  ``"L1"`` (the paper's: the hull of the contacts' wrench sets, unit total
        normal force) or ``"Linf"`` (their Minkowski sum: every contact up to unit normal
        force).
    torque_scale : float or "unit", optional
        Keyword only.  ``lambda > 0``: torques are multiplied by it (1 / a length); default 1,
        torques in force times the contacts' length unit.
    model : Model, optional
        Keyword only: the metric and torque scale as one ``Model`` (not with ``metric`` or
        ``torque_scale``).
    classical : bool, optional
        Keyword only.  Whether to compute the classical ``Q_l^-`` for ``l`` in (4, 8, 20)
        (default True; see above).

    Returns
    -------
    Certificate
        The verdict, the bracket ``q_lower <= q <= q_upper``, the classical values and the
        evidence; ``verify_certificate(g, cert)`` is True.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        ``tol`` is not a finite number ``> 0``; a ``metric`` other than ``L1`` / ``Linf``; a
        ``torque_scale`` that is not a finite number ``> 0`` (or ``"unit"``); ``model``
        together with ``metric`` / ``torque_scale``; ``classical`` not a bool.
    CertificateError
        No certificate of this grasp re-checks even after every failing claim was dropped
        (never seen).

    See Also
    --------
    verify_certificate, check_certificate : Re-check a certificate without a solver.
    witness_certificate : An ``unstable`` certificate from a rejection witness alone.

    Notes
    -----
    With ``S`` the grasp wrench set (unit normal force) and ``h_S`` its support function
    (Lemma 3.5 of the paper), ``q = min_{|u|=1} h_S(u)`` and ``Q = max(0, q)``; ``q_upper`` is
    ``h_S`` at a direction (``q <= h_S(u)``), ``q_lower`` the radius of a ball about the origin
    held by the hull of exact points of ``S`` (or ``-|G F|`` for forces ``F``), each stated
    with a round-off margin (``docs/theory.md``, sections 1-6).  The certified radius is
    ``|q| / L`` with ``L`` the Lipschitz constant of Theorem 3.6.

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
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> cert = gv.certify(g, tol=0.05)
    >>> cert.verdict, round(cert.q_lower, 1), bool(cert.width <= 0.05)
    ('stable', 0.3, True)
    >>> bool(cert.certified_radius > 0), gv.verify_certificate(g, cert)
    (True, True)

    Two opposite fingers cannot resist a torque about the line through them: ``Q = 0``.

    >>> pinch = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
    ...                  [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], mu=0.5)
    >>> gv.certify(pinch).verdict
    'marginal'
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    model = model_from(model, metric, torque_scale)
    classical = validate.flag("classical", classical)
    with reused_facets():  # the check below reuses the facets of the evidence just computed
        return _certified(g, tol, model, classical)


def _certified(g: Grasp, tol: float, model: Model, classical: bool) -> Certificate:
    """``certify`` after its arguments are checked."""
    socp.reset_solvers()
    # the stated bounds carry 2 B of round-off margin each (``float_bound``): the bracket aims
    # that much inside ``tol`` so that the certificate's width still reaches it
    reserve = 4.0 * float_bound(g, model)
    aim = tol - reserve if reserve < 0.5 * tol else tol
    bracket = exact_bracket(g, aim, model=model)
    r = contact_radius(g)
    batch = g.as_batch()
    L = float(lipschitz_constants(batch, model)[0])
    extra: list[str] = []
    # a witness (h_S(u) < 0) proves Q_l^- = 0 for every l: no Qhull call needed
    stated = classical_edges(g, model)
    if not classical and bracket.converged:  # the lower end does not need them (``_bounds``)
        stated = ()
    try:
        values = {
            l: 0.0
            if bracket.witness is not None
            else (_quality_lower(g, l, model) if l in stated else float("nan"))
            for l in EDGES
        }
    except HullError as exc:
        values = {l: float("nan") for l in EDGES}
        extra.append(f"Qhull failed on Q_l^- ({str(exc).splitlines()[0][:120]})")
    lower, upper, evidence = _bounds(g, bracket, values, model)
    verdict = verdict_for(lower, upper, tol)
    if verdict == "stable":
        margin = socp.force_closure_margin(g, model=model)
        if margin.extra["sign"] == "positive":
            evidence["internal_forces"] = margin.forces
            store_moments(g, evidence, "internal_moments", margin.extra.get("moments"))
        else:
            verdict = "undecided"
            extra.append(
                f"q >= {lower:.9g} is proven, but the force-closure SOCP gave "
                f"{margin.extra['sign']} ({margin.status}), so force closure is not confirmed"
            )
    if verdict == "unstable" and evidence["witness"] is None:
        # the upper direction itself separates the origin from S when h_S(u) is below the
        # rejection threshold (Lemma 3.7), e.g. a flat S that misses the origin
        threshold = float(witness_threshold(batch, metric="L1", torque_scale=model.torque_scale)[0])
        direction = evidence["upper_direction"]
        if direction is not None and _witness_value(g, direction, model) < -threshold:
            evidence["witness"] = direction
        else:
            verdict = "undecided"
            extra.append(f"q <= {upper:.9g} is proven, but no rejection witness was found")
    cert = Certificate(
        verdict=verdict,
        q_lower=lower,
        q_upper=upper,
        Q_lower=max(0.0, lower),
        Q_upper=max(0.0, upper),
        tolerance=float(tol),
        width=upper - lower,
        converged=bool(upper - lower <= tol),
        quality_lower=values,
        error_bound={l: float(error_bounds(batch, model, l)[0]) for l in EDGES},
        lipschitz_constant=L,
        contact_radius=float(r),
        certified_radius=_radius(verdict, lower, upper, L),
        reason="; ".join(x for x in _reasons(g, verdict, lower, upper, bracket, tol) + extra if x),
        method=bracket.method + ("+edges" if evidence["lower_edges"] else ""),
        evidence=_plain(evidence),
        grasp=g.to_dict(),
        versions=package_versions(),
        model=model.to_dict(),
    )
    checks = check_certificate(g, cert)
    if not all(checks.values()):
        _weakened(cert, [name for name, ok in checks.items() if not ok])
        checks = check_certificate(g, cert)
        if not all(checks.values()):
            failed = ", ".join(name for name, ok in checks.items() if not ok)
            raise CertificateError(f"no certificate of this grasp re-checks ({failed})")
    return cert
