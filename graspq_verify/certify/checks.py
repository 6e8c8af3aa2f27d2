"""The checks of a certificate: every stated number recomputed from its evidence (no solver)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import validate
from ..bounds import contact_radius
from ..classical import hull_quality
from ..errors import HullError, InvalidArgumentError
from ..grasp import Grasp
from ..model import (
    DEFAULT,
    Model,
    cone_margins,
    error_bounds,
    force_vector,
    frames_of,
    lipschitz_constants,
    moment_vector,
    wrench_matrix,
)
from ..rejection import witness_threshold
from ..tolerances import tol
from .certificate import CHECK_ATOL, EDGES, HULL_ATOL, VERDICTS, Certificate, _radius, verdict_for
from .evidence import (
    _array,
    _lower_evidence,
    _optional,
    _slack,
    classical_edges,
    float_bound,
    unit_direction,
    upper_from_direction,
)
from .robust_evidence import check_robustness


def _check_witness(g: Grasp, cert: Certificate, model: Model = DEFAULT) -> bool:
    """``max_i h_i(u) < -threshold |u|`` (Lemma 3.7), evaluated at the unit ``u / |u|`` (both sides
    are positively homogeneous; a tiny ``u`` would otherwise underflow to a frictionless ``h``).
    Every ``h_i < 0`` proves ``q_1 < 0``, hence ``Q = 0`` under either metric."""
    u = _array(cert.evidence.get("witness"), (6,))
    v = None if u is None else unit_direction(u)
    if v is None:
        return False
    batch = g.as_batch()
    h = frames_of(batch, model).contact_support(v[None]).max()
    threshold = witness_threshold(batch, metric="L1", torque_scale=model.torque_scale)[0]
    return bool(h < -threshold)


def _check_internal_forces(g: Grasp, cert: Certificate, model: Model = DEFAULT) -> bool:
    """Force closure: the model's grasp matrix has rank 6 and cone margins larger than
    ``|G x| / sigma_min`` can undo.

    ``x* = x - G^+ (G x)`` has ``G x* = 0`` and ``|x* - x| <= |G x| / sigma_min(G)``; if every
    contact's ``x_i`` (force, and a soft finger's moment) is farther than that from its cone's
    boundary, ``x*`` is strictly inside the cones.  Hard: the distance to the circular cone,
    ``(mu f_n - |F_t|) / sqrt(1 + mu^2)``.  Soft: in the coordinates ``(f_n, F_t / mu, tau /
    gamma)`` the cone is the standard one, whose boundary is ``(f_n - E) / sqrt(2)`` away
    (``E = |(F_t / mu, tau / gamma)|``), and those coordinates stretch distances by at most
    ``max(1, 1 / mu, 1 / gamma)``.
    """
    F = _array(cert.evidence.get("internal_forces"), (g.m, 3))
    tau = _optional(cert.evidence, "internal_moments", (g.m,))
    return internal_forces_hold(g, F, tau, model)


def internal_forces_hold(
    g: Grasp, F: np.ndarray | None, tau: np.ndarray | None = None, model: Model = DEFAULT
) -> bool:
    """Force closure of ``g`` proven by internal forces ``F`` ``(m, 3)`` (and a soft finger's
    moments ``tau`` ``(m,)``): the check of ``_check_internal_forces``, without a solver."""
    big = 0.0 if F is None else float(np.max(np.abs(F)))
    if tau is not None:
        big = max(big, float(np.max(np.abs(tau))))
    if F is None or not big > 0:
        return False
    F = F / big  # the test is positively homogeneous; tiny forces would underflow when squared
    tau = moment_vector(g, None if tau is None else tau / big)
    G, cols = wrench_matrix(g.as_batch(), model)
    G = G[0]
    sigma = np.linalg.svd(G, compute_uv=False)
    if sigma.size < 6:  # fewer than 6 columns (one contact): rank G < 6, no force closure
        return False
    # round-off: G and the SVD err by a few ulps of |G|_F, |G x| by B per unit of sum |x_i|,
    # each margin by a few ulps of (1 + mu_i)|x_i|; twice each is charged
    eps = float(np.finfo(float).eps)
    bound = float_bound(g, model)
    sigma_low = sigma[5] - 2.0 * tol.float_units * g.m * eps * float(np.linalg.norm(G))
    if sigma[5] <= tol.force_rank * sigma[0] or not sigma_low > 0:
        return False
    margin = cone_margins(g, F, tau)
    if margin is None:  # a moment at a hard contact: not in its cone
        return False
    mu = g.contact_mu
    x = force_vector(F, tau, cols)
    size = np.linalg.norm(F, axis=1) + np.abs(tau)
    margin = margin - 2.0 * tol.float_units * eps * (1.0 + mu) * size
    residual = float(np.linalg.norm(G @ x)) + 2.0 * bound * float(np.sum(size))
    return bool(np.min(margin) > residual / sigma_low)


def _same_grasp(g: Grasp, cert: Certificate) -> bool:
    return same_grasp(g, cert.grasp)


def same_grasp(g: Grasp, stored_grasp: Any) -> bool:
    """Whether a stored grasp (``Grasp.to_dict``) is ``g``: the same contacts, friction,
    torsion and centre of mass, normals to 1e-14 (normalised again on loading)."""
    try:
        stored = Grasp.from_dict(stored_grasp)
    except (InvalidArgumentError, TypeError, KeyError, ValueError):
        return False
    # normals are normalised again on loading, which may move them by an ulp
    return bool(
        stored.m == g.m
        and np.array_equal(stored.contacts, g.contacts)
        and np.allclose(stored.normals, g.normals, rtol=0.0, atol=tol.normal_match)
        and np.array_equal(stored.contact_mu, g.contact_mu)
        and np.array_equal(stored.contact_torsion, g.contact_torsion)
        and np.array_equal(stored.center_of_mass, g.center_of_mass)
    )


def _classical_values(g: Grasp, cert: Certificate, model: Model = DEFAULT) -> bool:
    """``Q_l^-`` (unless NaN: no claim) and ``Err(r, l)`` recomputed."""
    if set(cert.quality_lower) != set(EDGES) or set(cert.error_bound) != set(EDGES):
        return False
    batch = g.as_batch()
    # written so that a NaN (null) Err fails: it is recomputed, never "no claim"
    if not all(
        abs(cert.error_bound[l] - float(error_bounds(batch, model, l)[0])) <= CHECK_ATOL
        for l in EDGES
    ):
        return False
    # a witness (q < 0: the origin is outside S ⊇ S_l^-) proves Q_l^- = 0 without Qhull
    proven_zero = cert.evidence.get("witness") is not None and _check_witness(g, cert, model)
    stated = classical_edges(g, model)
    for l in EDGES:
        claimed = cert.quality_lower[l]
        if np.isnan(claimed):
            continue
        if l not in stated and not proven_zero:
            return False
        value = 0.0 if proven_zero else _quality_lower(g, l, model)
        if not abs(claimed - value) <= HULL_ATOL:
            return False
    return True


def _quality_lower(g: Grasp, edges: int, model: Model) -> float:
    return float(hull_quality(g, edges, model=model).value[0])


def check_certificate(g: Grasp, cert: Certificate) -> dict[str, bool]:
    """Every check of ``cert`` against ``g``, by name -> passed.  No solver is called.

    Every number the certificate claims is recomputed from its evidence: a finite ``q_lower``
    needs lower-bound evidence and a finite ``q_upper`` a direction; ``stable`` also needs
    internal forces and ``unstable`` a witness (Lemma 3.7).

    Parameters
    ----------
    g : Grasp
        The grasp the certificate is about (checked first: ``"same grasp"``).
    cert : Certificate
        The certificate, e.g. ``Certificate.from_json`` of a file someone sent.

    Returns
    -------
    dict of str to bool
        Check name -> passed, in the order run.  When the grasp differs only ``"same grasp"``
        is returned; when the model is unreadable, ``"model readable"``; evidence of the wrong
        shape or type is a failed ``"evidence readable (...)"`` entry, never an exception.

    See Also
    --------
    verify_certificate : True when every one of these checks passes.

    Notes
    -----
    The checks use closed forms and Qhull only (``docs/theory.md``, sections 1-6): the upper
    bound ``q <= h_S(u)`` at the stored direction; the lower bound from exact points of ``S``
    whose hull holds ``B(0, q_lower)``, or from forces (``q >= -|G F|``), or from the inscribed
    pyramids ``S_l^-``, a subset of ``S`` (Lemma 3.1); the verdict from the recomputed bracket
    (``verdict_for``); the width and convergence; ``r``; ``L`` and the certified radius
    (Theorem 3.6); ``Q_l^-`` and ``Err(r, l)`` (Lemma 3.2); a witness ``max_i h_i(u) < 0``
    for ``unstable`` (Lemma 3.7); internal forces strictly inside the cones with ``G F = 0``
    for ``stable``; and the robustness claims when the evidence has them.  Every stored
    number is allowed the round-off slack ``CHECK_ATOL`` (``HULL_ATOL`` for ``Q_l^-``).

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> cert = gv.certify(g, tol=0.05)
    >>> all(gv.check_certificate(g, cert).values())
    True

    A tampered lower bound fails the checks that depend on it:

    >>> cert.q_lower = 0.5
    >>> [name for name, ok in gv.check_certificate(g, cert).items() if not ok][:2]
    ['lower bound: exact points of S hold B(0, q_lower)', 'verdict follows from the bracket']
    """
    checks: dict[str, bool] = {"same grasp": _same_grasp(g, cert)}
    if not checks["same grasp"]:
        return checks
    try:
        model = cert.contact_model
    except InvalidArgumentError:
        checks["model readable"] = False
        return checks
    try:
        # the bounds the evidence proves, recomputed; the verdict is judged on these, so that
        # the round-off slack allowed on the stored numbers can never flip a sign
        upper, lower = np.inf, -np.inf
        if np.isfinite(cert.q_upper):
            u = _array(cert.evidence.get("upper_direction"), (6,))
            upper = np.inf if u is None else upper_from_direction(g, u, model)
            checks["upper bound: h_S(direction) <= q_upper"] = bool(
                upper - float_bound(g, model) <= cert.q_upper
            )
        if np.isfinite(cert.q_lower):
            found = _lower_evidence(g, cert.evidence, model)
            name, lower = found if found else ("lower bound: evidence given", -np.inf)
            checks[name] = bool(lower + float_bound(g, model) >= cert.q_lower)
        checks["verdict follows from the bracket"] = bool(
            cert.verdict in VERDICTS
            and cert.verdict in (verdict_for(lower, max(upper, lower), cert.tolerance), "undecided")
            and cert.Q_lower == max(0.0, cert.q_lower)
            and cert.Q_upper == max(0.0, cert.q_upper)
            and cert.q_lower <= cert.q_upper
        )
        width = cert.q_upper - cert.q_lower
        checks["bracket width and convergence recomputed"] = bool(
            (cert.width == width or abs(cert.width - width) <= _slack(width))
            and cert.converged == bool(width <= cert.tolerance)
        )
        checks["contact radius recomputed"] = bool(
            abs(cert.contact_radius - contact_radius(g)) <= CHECK_ATOL
        )
        L = float(lipschitz_constants(g.as_batch(), model)[0])
        radius = _radius(cert.verdict, cert.q_lower, cert.q_upper, L)
        checks["Lipschitz radius (Theorem 3.6)"] = bool(
            abs(cert.lipschitz_constant - L) <= CHECK_ATOL * L
            and abs(cert.certified_radius - radius) <= _slack(radius)
        )
        checks["Q_l^- and Err(r, l) recomputed"] = _classical_values(g, cert, model)
        if cert.verdict == "unstable":
            checks["witness: h_S(u) < 0 (Lemma 3.7)"] = _check_witness(g, cert, model)
        if cert.verdict == "stable":
            checks["force closure: internal forces inside the cones"] = _check_internal_forces(
                g, cert, model
            )
        if "robustness" in cert.evidence:  # docs/theory.md, "Robustness"
            checks.update(check_robustness(g, model, cert.evidence["robustness"]))
    except (
        ValueError,
        TypeError,
        KeyError,
        AttributeError,
        OverflowError,
        IndexError,
        HullError,
    ) as exc:
        checks[f"evidence readable ({type(exc).__name__})"] = False
    return checks


def verify_certificate(g: Grasp, cert: Certificate, tol: float | None = None) -> bool:
    """True when every check of ``check_certificate`` passes (closed forms and Qhull, no solver).

    A verdict holds at the certificate's own ``tolerance`` (``marginal`` says ``|q| <= tolerance``),
    which whoever issued it chose; with ``tol``, a certificate issued at a larger tolerance is
    refused too, so that a ``marginal`` at ``tolerance = 1e9`` cannot pass for one at 1e-6.

    Parameters
    ----------
    g : Grasp
        The grasp the certificate claims to be about.
    cert : Certificate
        The certificate to re-check.
    tol : float, optional
        The largest ``cert.tolerance`` accepted (``> 0``); default: any.

    Returns
    -------
    bool
        Whether ``cert`` is about ``g`` and every claim in it re-checks.

    Raises
    ------
    InvalidArgumentError
        ``g`` is not a ``Grasp`` or ``cert`` not a ``Certificate`` (field ``certificate``), or
        ``tol`` is not a finite number ``> 0`` (field ``tol``).

    See Also
    --------
    check_certificate : The checks by name, to see which one failed.
    certify : Issues certificates that pass these checks.

    Notes
    -----
    The verification trusts nothing the sender computed: the bounds are recomputed from the
    evidence with closed forms and Qhull (``check_certificate``).

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)
    >>> text = gv.certify(g, tol=0.05).to_json()
    >>> cert = gv.Certificate.from_json(text)
    >>> gv.verify_certificate(g, cert), gv.verify_certificate(g, cert, tol=1e-3)
    (True, False)
    >>> other = gv.Grasp(c, -c, mu=0.3)  # not the grasp it was issued for
    >>> gv.verify_certificate(other, cert)
    False
    """
    if not isinstance(g, Grasp) or not isinstance(cert, Certificate):
        raise InvalidArgumentError(
            "certificate", "verify_certificate takes a Grasp and a Certificate"
        )
    if tol is not None:
        tol = float(validate.number("tol", tol, positive=True))
        if cert.tolerance > tol:
            return False
    return all(check_certificate(g, cert).values())
