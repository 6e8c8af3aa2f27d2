"""``robustness(g)``: how far a grasp can be off and provably keep (or lose) force closure.

The stability radius ``rho*(g) = inf { d(g, g') : g' not force closure }`` in the paper's
distance (Theorem 3.6's ``d``) is bracketed:

- ``lower``, certified (``docs/theory.md``, R.1-R.2): ``min_F b_F / K(u_F)`` over the facets of
  an inner polytope of the Minkowski sum ``⊕ conv({0} ∪ W_i)``, ``K`` the norm of
  ``model.radius_norm``; re-checked from the atoms stored in the certificate;
- ``upper``, attained (R.4): the distance of a concrete ``g'`` that is not force closure, found
  by ``attack.search``, whose own certificate says ``unstable`` (or ``marginal``).

Unstable grasps get the radius within which they stay not force closure, from a witness ``u``
(``-max_i h_i(u) / K(u)``), and as upper end the distance of a grasp certified stable found by
turning the normals towards the centre of mass (``inf`` when none on the way is).  A marginal
grasp is its own counterexample (``lower = upper = 0``).

With a box in the user's units (``position``, ``normal``, ``friction``, ``com``) the same question
is asked of every grasp in the box (R.3): ``holds`` (True when proven, False when a grasp of the
box is certified unstable, None otherwise), the certified worst-case ``q`` (``q_worst_lower``) and
an attained one (``q_worst_upper``, the certified upper end of the attack's grasp), and the
largest scale of the box that provably holds (``scale``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import norm_bounds, validate
from ..bounds import grasp_distance
from ..certify import Certificate, certify
from ..certify.robust_evidence import (
    atoms_to_json,
    box_chord,
    box_margins,
    radius_from_witness,
)
from ..errors import HullError, InvalidArgumentError, InvalidGraspError
from ..grasp import Grasp
from ..model import Metric, Model, frames_of, model_from
from ..model.perturbation import (
    box_norm,
    contact_norms,
    radius_norm,
    sum_model,
    union_model,
    weighted_frames,
)
from . import attack

#: Facet normals of the certified polytope the attack starts from (least bound first).
ATTACK_STARTS = 6
#: Distance from a near-zero grasp's upper direction at which the attack starts (radians).
NEAR_ZERO_STEP = 0.001
#: Fractions of the inward turn tried for an unstable grasp's upper end, then bisections.
INWARD_STEPS, INWARD_BISECTIONS = 5, 4
#: Bisection steps for the largest provable scale of a box.
SCALE_STEPS = 40


@dataclass(frozen=True)
class Box:
    """A perturbation box in the grasp's units: every contact within ``position``, every normal
    within ``normal`` radians, friction down to ``(1 - friction) mu_i``, the centre of mass within
    ``com``.

    Made by ``robustness`` from its box arguments (``Robustness.box``), which checks the
    ranges below; the class itself does not.

    Parameters
    ----------
    position : float, optional
        How far every contact may move, ``>= 0`` (the grasp's length unit, e.g. metres).
    normal : float, optional
        How far every normal may turn, in radians, ``0 <= normal < pi``.
    friction : float, optional
        The fraction of every ``mu_i`` that may be lost, ``0 <= friction < 1``.
    com : float, optional
        How far the centre of mass may move, ``>= 0`` (the grasp's length unit).

    Examples
    --------
    >>> from graspq_verify.robustness import Box
    >>> Box(position=0.002, normal=0.087).as_dict()
    {'position': 0.002, 'normal': 0.087, 'friction': 0.0, 'com': 0.0}
    """

    position: float = 0.0
    normal: float = 0.0
    friction: float = 0.0
    com: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {
            "position": self.position,
            "normal": self.normal,
            "friction": self.friction,
            "com": self.com,
        }


@dataclass(frozen=True)
class Robustness:
    """``lower <= rho*(g) <= upper`` and, with a box, whether every grasp in it holds.

    ``ratio = upper / lower``; ``counterexample`` is the attack's grasp (not force closure) at
    distance ``upper`` with its ``counterexample_certificate``; ``global_radius`` is Theorem 3.6's
    ``|q| / L`` of ``certificate`` (``g``'s own).  ``evidence`` is the JSON the certificate
    carries under ``"robustness"`` (``certificate.evidence["robustness"]``), re-checked by
    ``verify_certificate``.

    For an unstable grasp the bracket is of the radius within which it stays not force
    closure, and ``counterexample`` is a grasp certified stable (see ``robustness``).

    Parameters
    ----------
    lower : float
        The certified lower end of the radius (in the distance ``d`` of Theorem 3.6).
    upper : float
        The attained upper end: the distance of ``counterexample`` (``inf`` when none).
    counterexample : Grasp or None
        The grasp at distance ``upper``.
    counterexample_certificate : Certificate or None
        Its certificate.
    certificate : Certificate
        The certificate of ``g``, with the robustness evidence.
    global_radius : float
        ``certificate.certified_radius``: ``|q| / L`` (Theorem 3.6).
    reason : str
        Why an end is missing, or how the lower end was found.
    box : Box or None, optional
        The box asked about (None: no box).
    holds : bool or None, optional
        True when every grasp in the box is proven force closure, False when one is certified
        unstable, None otherwise (or without a box).
    q_worst_lower : float or None, optional
        A certified lower bound on ``q`` over the box.
    q_worst_upper : float or None, optional
        The certified ``q_upper`` of the attack's grasp in the box: an attained worst case.
    scale : float or None, optional
        The largest factor of the box that provably holds (a bisection).
    box_counterexample : Grasp or None, optional
        A grasp of the box certified unstable (when ``holds`` is False).
    box_certificate : Certificate or None, optional
        The certificate of the attack's grasp in the box.
    evidence : dict, optional
        The JSON evidence stored in the certificate under ``"robustness"``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> g = gv.Grasp([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]],
    ...              [[0.0, 0.0, -1.0]] * 3, mu=0.5)  # three fingers pressing down only
    >>> result = gv.robustness(g)
    >>> result.certificate.verdict, round(result.lower, 2), result.upper, result.ratio
    ('unstable', 0.89, inf, inf)
    >>> result.box is None, round(result.global_radius, 3)  # |q| / L: lower is larger
    (True, 0.276)
    """

    lower: float
    upper: float
    counterexample: Grasp | None
    counterexample_certificate: Certificate | None
    certificate: Certificate
    global_radius: float
    reason: str
    box: Box | None = None
    holds: bool | None = None
    q_worst_lower: float | None = None
    q_worst_upper: float | None = None
    scale: float | None = None
    box_counterexample: Grasp | None = None
    box_certificate: Certificate | None = None
    evidence: dict[str, Any] = field(default_factory=dict)

    @property
    def ratio(self) -> float:
        """``upper / lower``: 1 when both are 0 (a marginal grasp), inf when only ``lower`` is."""
        if self.lower > 0:
            return self.upper / self.lower
        return 1.0 if self.upper == 0 else np.inf


def _size(name: str, value: Any, most: float | None = None) -> float:
    x = validate.number(name, value, nonnegative=True)
    if x.ndim:
        raise InvalidArgumentError(name, f"must be one number, got shape {x.shape}")
    out = float(x)
    if most is not None and not out < most:
        raise InvalidArgumentError(name, f"must be below {most:g}, got {out:g}")
    return out


#: Re-weightings of the contacts tried for the radius's bound (R.2: any positive weights give a
#: bound; the next weights are ``1 / K_i(u)`` at the direction the last bound was least).
WEIGHTINGS = 3


def _facets_or_none(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The polytope's checked facets for the attack's starts, or None (flat, or Qhull failed:
    the attack then starts from the bound's direction alone)."""
    try:
        return norm_bounds.facet_list(points)
    except HullError:
        return None


def _stable_radius(
    g: Grasp, model: Model, seed: int
) -> tuple[float, float, Grasp | None, Certificate | None, str, dict[str, Any]]:
    batch = g.as_batch()
    base = frames_of(batch, sum_model(model))
    weights = np.ones(g.m)
    best: norm_bounds.PolytopeBound | None = None
    best_weights = weights
    starts: list[np.ndarray] = []
    for _ in range(WEIGHTINGS):
        w = weights

        def norm(u: np.ndarray, w: np.ndarray = w) -> np.ndarray:
            return np.asarray(radius_norm(batch, model, u[None], w)[0])

        found = norm_bounds.refine(weighted_frames(base, w), norm)
        starts.append(found.direction[None])
        if best is None or found.quotient > best.quotient:
            best, best_weights = found, w
        per = contact_norms(batch, model, found.direction[None, None])[0, 0]
        if not np.all(per > 0):
            break
        weights = per.max() / per
    assert best is not None
    lower = max(best.quotient, 0.0)
    evidence: dict[str, Any] = {}
    if lower > 0:  # no polytope held the origin: nothing is claimed (a radius of 0 needs none)
        evidence = {
            "lower": lower,
            "weights": [float(x) for x in best_weights],
            "atoms": atoms_to_json(best.atoms),
        }
    # the attack starts where the bounds were least: their facet normals
    points = best.atoms.points(weighted_frames(base, best_weights))
    facets = _facets_or_none(points)
    if facets is not None:
        lam, normals = facets
        k = radius_norm(batch, model, normals[None], best_weights)[0]
        score = np.where(lam > 0, lam / k, np.inf)
        starts.append(normals[np.argsort(score)[:ATTACK_STARTS]])
    upper, _, moved = attack.search(g, model, np.concatenate(starts), seed)
    if moved is None:
        return lower, np.inf, None, None, "the attack found no move", evidence
    # force closure does not depend on the metric: candidates are screened under the union
    # model (fast under every metric), the counterexample returned is certified under ``model``
    union = union_model(model)

    def counterexample(trial: Grasp) -> bool:
        return certify(trial, model=union).verdict in ("unstable", "marginal")

    moved_cert = certify(moved, model=model)
    if moved_cert.verdict not in ("unstable", "marginal"):
        reason = f"the attack's grasp certifies {moved_cert.verdict}, not a counterexample"
        return lower, np.inf, None, moved_cert, reason, evidence
    nearer = attack.shortcut(g, moved, union, counterexample)
    if nearer is not None:
        nearer_cert = certify(nearer, model=model)
        if nearer_cert.verdict in ("unstable", "marginal"):
            moved, moved_cert = nearer, nearer_cert
    distance = float(grasp_distance(g, moved))
    return lower, distance, moved, moved_cert, best.reason, evidence


def _unstable_radius(
    g: Grasp, model: Model, cert: Certificate, seed: int
) -> tuple[float, dict[str, Any]]:
    witness = cert.evidence.get("witness") or cert.evidence.get("upper_direction")
    if witness is None:
        return 0.0, {}
    u0 = np.asarray(witness, dtype=float)
    u0 = u0 / np.linalg.norm(u0)

    def cost(u: np.ndarray) -> np.ndarray:
        return np.asarray([-radius_from_witness(g, model, x) for x in u])

    best, u = attack.local_search(cost, u0[None], seed)
    if -best <= radius_from_witness(g, model, u0):
        u = u0
    value = radius_from_witness(g, model, u)
    if not value > 0:
        return 0.0, {}
    return value, {"lower": value, "witness": [float(x) for x in u]}


def _turned_inwards(g: Grasp, t: float) -> Grasp:
    """``g`` with each normal turned a fraction ``t`` of the way to ``-(c_i - z) / |c_i - z|``
    (along the great circle)."""
    offsets = g.contacts - g.center_of_mass
    lengths = np.linalg.norm(offsets, axis=1, keepdims=True)
    inward = -offsets / np.where(lengths > 0, lengths, 1.0)
    inward = np.where(lengths > 0, inward, g.normals)
    cos = np.clip(np.einsum("ij,ij->i", g.normals, inward), -1.0, 1.0)
    angle = np.arccos(cos)
    tangent = inward - cos[:, None] * g.normals
    size = np.linalg.norm(tangent, axis=1, keepdims=True)
    tangent = np.where(size > 0, tangent / np.where(size > 0, size, 1.0), 0.0)
    turn = (t * angle)[:, None]
    normals = np.cos(turn) * g.normals + np.sin(turn) * tangent
    return Grasp(g.contacts, normals, g.mu, g.center_of_mass, g.torsion, meta=dict(g.meta))


def _toward_closure(g: Grasp, model: Model) -> tuple[float, Grasp | None, Certificate | None]:
    """An unstable grasp's upper end: the first grasp on the way that turns every normal towards
    the centre of mass (``_turned_inwards``, ``INWARD_STEPS`` fractions, then bisected) whose own
    certificate says ``stable``; its distance bounds the radius within which ``g`` stays not force
    closure from above (inf when none on the way is)."""
    found: tuple[Grasp, Certificate] | None = None
    below = 0.0
    for k in range(1, INWARD_STEPS + 1):
        trial = _turned_inwards(g, k / INWARD_STEPS)
        cert = certify(trial, model=model)
        if cert.verdict == "stable":
            found, above = (trial, cert), k / INWARD_STEPS
            break
        below = k / INWARD_STEPS
    if found is None:
        return np.inf, None, None
    for _ in range(INWARD_BISECTIONS):
        mid = 0.5 * (below + above)
        trial = _turned_inwards(g, mid)
        cert = certify(trial, model=model)
        if cert.verdict == "stable":
            found, above = (trial, cert), mid
        else:
            below = mid
    return float(grasp_distance(g, found[0])), found[0], found[1]


def _near_zero(
    g: Grasp, model: Model, cert: Certificate, seed: int
) -> tuple[float, Grasp | None, Certificate | None]:
    """A marginal or undecided grasp (``q`` near 0): the attack from the certificate's upper
    direction, which gives the (short) distance to a grasp certified not force closure."""
    u = cert.evidence.get("upper_direction")
    if u is None:
        return np.inf, None, None
    u0 = np.asarray(u, dtype=float)
    # h_S(u0) ~ 0, so directions just off u0 need only tiny moves (at u0 itself a move may not
    # exist: a pinch's pure moment about its axis); the search starts there
    near = u0 + NEAR_ZERO_STEP * np.random.default_rng(seed).standard_normal((attack.CANDIDATES, 6))
    _, _, moved = attack.search(g, model, np.concatenate([u0[None], near]), seed)
    if moved is None:
        return np.inf, None, None
    moved_cert = certify(moved, model=model)
    if moved_cert.verdict not in ("unstable", "marginal"):
        return np.inf, None, moved_cert
    return float(grasp_distance(g, moved)), moved, moved_cert


def _box(
    g: Grasp, model: Model, box: Box, seed: int
) -> tuple[
    bool | None, float | None, float | None, float, Grasp | None, Certificate | None, dict[str, Any]
]:
    batch = g.as_batch()
    chord = box_chord(box.normal)
    shift = box.position + box.com

    def k_box(u: np.ndarray) -> np.ndarray:
        return np.asarray(box_norm(batch, model, u[None], chord, shift, box.friction)[0])

    union = norm_bounds.refine(frames_of(batch, union_model(model)), k_box)
    sizes = box.as_dict()
    margin = box_margins(g, model, union.atoms, sizes, 1.0, True)
    holds: bool | None = True if margin > 0 else None
    q_worst_lower: float | None = margin if margin > 0 else None
    evidence: dict[str, Any] = dict(sizes, atoms=atoms_to_json(union.atoms))
    try:
        count = model.rule.drop_count(g.m)
    except NotImplementedError:
        count = 0
    if count > 1:  # the metric's own polytope may give a larger worst-case value
        own = norm_bounds.refine(frames_of(batch, model), lambda u: count * k_box(u))
        value = box_margins(g, model, own.atoms, sizes, 1.0, False)
        if value > 0 and (q_worst_lower is None or value > q_worst_lower):
            q_worst_lower = value
            evidence["metric_atoms"] = atoms_to_json(own.atoms)
    elif count == 0:
        q_worst_lower = None
    # the largest scale that provably holds: bisection on the union polytope's margins
    lo, hi = 0.0, 1.0
    while box_margins(g, model, union.atoms, sizes, hi, True) > 0 and hi < 2**20:
        lo, hi = hi, 2 * hi
    for _ in range(SCALE_STEPS):
        mid = 0.5 * (lo + hi)
        if box_margins(g, model, union.atoms, sizes, mid, True) > 0:
            lo = mid
        else:
            hi = mid
    scale = lo
    evidence.update(holds=holds, q_worst_lower=q_worst_lower, scale=scale)
    # the attack: the grasp of the box whose support is least at the best direction found
    points = union.atoms.points(frames_of(batch, union_model(model)))
    facets = _facets_or_none(points)
    starts = [union.direction[None]]
    if facets is not None:
        lam, normals = facets
        starts.append(normals[np.argsort(lam - k_box(normals))[:ATTACK_STARTS]])
    _, _, moved = attack.box_search(
        g, model, np.concatenate(starts), box.normal, box.position, box.friction, seed
    )
    moved_cert = certify(moved, model=model)
    q_worst_upper = moved_cert.q_upper
    if moved_cert.verdict == "unstable":
        holds = False
        evidence["holds"] = None
    return holds, q_worst_lower, q_worst_upper, scale, moved, moved_cert, evidence


def robustness(
    g: Grasp,
    position: float | None = None,
    normal: float | None = None,
    friction: float | None = None,
    com: float | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
    seed: int = 0,
) -> Robustness:
    """The stability radius of ``g`` bracketed, and (with any of ``position``, ``normal``,
    ``friction``, ``com``) whether every grasp in that box is force closure.

    ``position`` and ``com`` are lengths in the grasp's units, ``normal`` an angle in radians
    (below pi), ``friction`` the fraction of every ``mu_i`` that may be lost (below 1).  The
    certificate of ``g`` (``.certificate``) carries the robustness evidence under
    ``evidence["robustness"]``; ``verify_certificate`` re-checks it.  The attack is seeded
    (``seed``): the same call gives the same counterexample.

    Parameters
    ----------
    g : Grasp
        The grasp.
    position : float, optional
        The box: how far every contact may move (``>= 0``, the grasp's length unit).
    normal : float, optional
        The box: how far every normal may turn (radians, ``0 <= normal < pi``).
    friction : float, optional
        The box: the fraction of every ``mu_i`` that may be lost (``0 <= friction < 1``).
    com : float, optional
        The box: how far the centre of mass may move (``>= 0``, the grasp's length unit).
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric (as in ``certify``).
    torque_scale : float or "unit", optional
        Keyword only: the torque scale ``lambda > 0`` (as in ``certify``).
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.
    seed : int, optional
        Keyword only: the seed ``>= 0`` of the attack (default 0).

    Returns
    -------
    Robustness
        ``lower <= rho*(g) <= upper``, the counterexample, ``g``'s certificate with the
        evidence and, with a box, ``holds``, ``q_worst_lower``, ``q_worst_upper`` and ``scale``.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A box size that is not one finite number ``>= 0`` (``normal`` not below pi,
        ``friction`` not below 1), ``seed`` not an integer ``>= 0``, or bad model keywords.

    See Also
    --------
    expected_quality : The Monte-Carlo robust quality of random perturbations.

    Notes
    -----
    The stability radius is ``rho*(g) = inf { d(g, g') : g' not force closure }`` with ``d``
    the distance of Theorem 3.6 of the paper, for which ``global_radius = |q| / L`` is a lower
    bound.  ``lower`` comes from the facets of an inner polytope of the Minkowski sum of the
    contacts' sets ``conv({0} U W_i)``, each facet's offset over a norm of its normal
    (``docs/theory.md``, "Robustness", R.1-R.2); the box uses that polytope's margins (R.3);
    ``upper`` is the distance of a grasp found by a seeded search and certified not force
    closure (R.4).  Stable grasps take seconds (the attack certifies many grasps).

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.

    Examples
    --------
    An unstable grasp stays unstable within ``lower`` of itself:

    >>> import graspq_verify as gv
    >>> g = gv.Grasp([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]],
    ...              [[0.0, 0.0, -1.0]] * 3, mu=0.5)  # three fingers pressing down only
    >>> result = gv.robustness(g)
    >>> result.certificate.verdict, round(result.lower, 2), result.holds
    ('unstable', 0.89, None)
    >>> sorted(result.certificate.evidence["robustness"])
    ['radius']
    >>> gv.verify_certificate(g, result.certificate)
    True
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    model = model_from(model, metric, torque_scale)
    seed = validate.integer("seed", seed, least=0)
    asked = {"position": position, "normal": normal, "friction": friction, "com": com}
    box = None
    if any(v is not None for v in asked.values()):
        box = Box(
            position=_size("position", position or 0.0),
            normal=_size("normal", normal or 0.0, np.pi),
            friction=_size("friction", friction or 0.0, 1.0),
            com=_size("com", com or 0.0),
        )
    cert = certify(g, model=model)
    evidence: dict[str, Any] = {}
    moved: Grasp | None = None
    moved_cert: Certificate | None = None
    if cert.verdict == "stable":
        lower, upper, moved, moved_cert, reason, radius = _stable_radius(g, model, seed)
    elif cert.verdict == "unstable":
        lower, radius = _unstable_radius(g, model, cert, seed)
        upper, moved, moved_cert = _toward_closure(g, model)
        reason = "" if moved is not None else "no force-closure grasp found on the way inwards"
    elif cert.verdict == "marginal":
        # |q| <= tol: g itself is the counterexample its own certificate calls marginal
        lower, radius, upper, moved, moved_cert = 0.0, {}, 0.0, g, cert
        reason = "marginal: q is 0 to within the certificate's tolerance"
    else:
        lower, radius = 0.0, {}
        reason = f"{cert.verdict}: no radius is certified"
        upper, moved, moved_cert = _near_zero(g, model, cert, seed)
    if radius:
        evidence["radius"] = radius
    fields: dict[str, Any] = {}
    if box is not None:
        holds, qlo, qhi, scale, bmoved, bcert, box_evidence = _box(g, model, box, seed)
        evidence["box"] = box_evidence
        fields = dict(
            box=box,
            holds=holds,
            q_worst_lower=qlo,
            q_worst_upper=qhi,
            scale=scale,
            box_counterexample=bmoved if holds is False else None,
            box_certificate=bcert,
        )
    cert.evidence["robustness"] = evidence
    return Robustness(
        lower=lower,
        upper=upper,
        counterexample=moved,
        counterexample_certificate=moved_cert,
        certificate=cert,
        global_radius=float(cert.certified_radius),
        reason=reason,
        evidence=evidence,
        **fields,
    )
