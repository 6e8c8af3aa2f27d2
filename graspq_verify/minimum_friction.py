"""The certified minimum friction of a grasp: the smallest ``mu`` for which it is force closure.

Every contact's friction is scaled together: ``mu_i(s) = s w_i`` with the weights
``w_i = mu_i / max_j mu_j`` of the grasp as given (all 1 for one ``mu``), so ``s`` is the
friction of the contacts with the largest stated ``mu``.  Torsion (soft fingers) is kept as
given.  The friction cones grow with ``s``, so force closure holds on a ray ``s > mu*``; the
result brackets ``mu* <= s`` with evidence at both ends that re-checks without a solver:

* **lower end** (``mu* >= lower``): a witness ``u`` with ``max_i h_i(u) <= 0`` at ``s = lower``
  (``h_i`` the closed-form support function of contact ``i``, Lemma 3.5): every wrench of the
  grasp lies in the half-space ``<u, w> <= 0``, so the origin is not interior to the wrench set,
  at ``lower`` and, since ``h_i`` grows with ``s``, at every smaller friction;
* **upper end** (``mu* < upper``): internal forces strictly inside the cones of ``s = upper``
  with ``G F = 0`` and ``rank G = 6`` (``certify.internal_forces_hold``): force closure.

The bracket is found by a Dinkelbach-type iteration for generalised fractional programs
(Crouzeix, Ferland & Schaible 1985): ``mu* = max_u min_i l_i(u)``, where ``l_i(u)`` is the largest
friction at which ``h_i(u) <= 0`` (closed form, ``contact_limits``); each step solves one small
SOCP (the direction ``u`` that separates the origin by the most at the current friction) and
moves to ``min_i l_i(u)``, a proven lower bound.  Its superlevel sets are convex cones, so the
iteration climbs to the global ``mu*``; the last step is checked by the force-closure program.

``min_friction`` is graspnet's score (which tries six values of ``mu``) computed exactly.  One
contact, or two hard contacts, are never force closure: ``inf`` with that reason.  Two soft
fingers are force closure when the line through them lies strictly inside both cones (Nguyen);
when the normals and that line are coplanar this is also necessary, so ``mu*`` is the larger
tangent of the two angles between the line and the normals; otherwise torsional moments can
balance forces tilted towards the normals and less friction does (docs/theory.md, "Minimum
friction"; ``tests/test_friction.py`` checks both).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from fractions import Fraction
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import files, socp, validate
from .certify import internal_forces_hold, json_number, same_grasp, unit_direction
from .errors import InvalidArgumentError, InvalidGraspError
from .grasp import Grasp
from .jsonable import jsonable
from .model import (
    Frames,
    Model,
    flat_by_count,
    force_vector,
    frames_of,
    moment_vector,
    soft_moments,
    wrench_matrix,
)
from .tolerances import tol

STATUSES = ("bracketed", "infinite", "undecided")
#: The outcome of ``min_friction`` (``STATUSES``).
Status = Literal["bracketed", "infinite", "undecided"]
#: The bracket's default width.
TOLERANCE = tol.bracket
#: The largest friction searched: a grasp still not force closure there is reported with
#: ``lower = MU_MAX`` (proven) and ``upper = inf``, ``undecided``.
MU_MAX = 1e4
#: The relative steps below a found lower end at which its witness is tried (each exactly,
#: ``witness_separates``): trial values, not tolerances (none decides anything unchecked).
SHRINKS = (0.0, 1e-14, 1e-12, 1e-10, 1e-8, 1e-6)
#: Dinkelbach steps at most (each one SOCP); 6 to 12 are typical at 1e-6.
MAX_STEPS = 60
#: Trials at which neither end moves before the search stops (the solvers' resolution).
MAX_UNRESOLVED = 8
#: A separation margin ``t`` at most this (relative to the wrench scale) is no separation.
SEPARATION_TOL = tol.separation


@dataclass
class MinFriction:
    """The minimum friction ``mu*`` of a grasp bracketed: ``lower <= mu* < upper``.

    ``lower`` and ``upper`` are values of ``s`` (``mu_i = s weights_i``); ``upper = inf``
    claims nothing (no force closure was found), ``lower = 0`` needs no evidence; ``status`` is
    ``bracketed`` (both ends proven and ``width <= tolerance``), ``infinite`` (no friction gives
    force closure: one contact or two hard ones; ``lower = upper = inf``) or ``undecided``
    (the bracket proven so far, wider than the tolerance, ``reason`` says why).  ``evidence``:
    ``witness`` ``(6,)`` (``max_i h_i <= 0`` at ``lower``; None when ``lower`` is 0, which needs
    none), ``forces`` ``(m, 3)`` and ``moments`` ``(m,)`` (internal forces at ``upper``; None when
    ``upper`` is inf) and ``torque_scale`` (the ``lambda`` both were computed with: force closure
    does not depend on it, the round-off does).

    Made by ``min_friction``; re-checked by ``verify_min_friction`` / ``check_min_friction``;
    ``to_json`` / ``from_json`` write and read it (infinities as ``null``).  The fields below
    are its constructor's parameters and its attributes.

    Parameters
    ----------
    lower, upper : float
        The bracket ``lower <= mu* < upper`` of the friction scale ``s`` (dimensionless).
    tolerance : float
        The width aimed at (``max(tol, rtol * lower)`` of ``min_friction``).
    width : float
        ``upper - lower`` (``inf`` when ``upper`` is).
    converged : bool
        ``width <= tolerance``.
    status : {"bracketed", "infinite", "undecided"}
        As above.
    reason : str
        What is proven, in words.
    weights : list of float
        ``w_i = mu_i / max_j mu_j`` of the grasp as given, one per contact.
    evidence : dict
        ``witness``, ``forces``, ``moments`` and ``torque_scale``, as above (plain lists).
    grasp : dict
        The grasp, as ``Grasp.to_dict``.
    steps : int, optional
        The number of iteration steps taken.
    versions : dict of str to str, optional
        The package versions that computed it.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> n = np.array([[-1.0, 0.2, 0.0], [1.0, 0.0, 0.0]])
    >>> n /= np.linalg.norm(n, axis=1, keepdims=True)
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], n, mu=0.5, torsion=0.1)
    >>> result = gv.min_friction(g, tol=1e-3)
    >>> result.status, round(result.lower, 2), bool(result.width <= 1e-3)
    ('bracketed', 0.2, True)
    >>> result.mu == result.upper
    True
    >>> gv.verify_min_friction(g, gv.MinFriction.from_json(result.to_json()))
    True
    """

    lower: float
    upper: float
    tolerance: float
    width: float
    converged: bool
    status: Status
    reason: str
    weights: list[float]
    evidence: dict[str, Any]
    grasp: dict[str, Any]
    steps: int = 0
    versions: dict[str, str] = field(default_factory=dict)

    @property
    def mu(self) -> float:
        """The bracket's upper end: the least friction proven to give force closure."""
        return self.upper

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(jsonable(asdict(self)), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> MinFriction:
        names = set(cls.__dataclass_fields__)
        data = files.json_record(text, names, "min_friction", "the minimum-friction result")
        missing = names - set(data) - {"steps", "versions"}
        if missing:
            raise InvalidArgumentError(
                "min_friction", f"missing keys: {', '.join(sorted(missing))}"
            )
        for key in ("lower", "upper", "width", "tolerance"):  # JSON has no infinity: null is
            none = None if key == "tolerance" else math.inf
            data[key] = json_number(key, data[key], none)
        if data["status"] not in STATUSES:
            raise InvalidArgumentError("status", f"must be one of {STATUSES}")
        for key, kind in (("evidence", dict), ("grasp", dict), ("weights", list)):
            if not isinstance(data[key], kind):
                raise InvalidArgumentError(key, f"must be a JSON {kind.__name__}")
        return cls(**data)


def friction_weights(g: Grasp) -> np.ndarray:
    """``w_i = mu_i / max_j mu_j``: the shape of the friction that ``s`` scales, ``(m,)``."""
    mu = g.contact_mu
    return mu / float(np.max(mu))


def with_friction(g: Grasp, s: float, weights: npt.ArrayLike | None = None) -> Grasp:
    """``g`` with friction ``mu_i = s w_i`` (``w`` = ``friction_weights(g)`` by default)."""
    w = friction_weights(g) if weights is None else np.asarray(weights, dtype=float)
    mu: float | np.ndarray = float(s) if np.all(w == 1.0) else float(s) * w
    return Grasp(g.contacts, g.normals, mu, g.center_of_mass, g.torsion)


def normalising_scale(g: Grasp) -> float:
    """``lambda = 1 / max_i |c_i - z|``: the torque scale that brings the torque rows of ``G`` to
    the forces' size (force closure does not depend on it; the round-off does)."""
    reach = float(np.max(np.linalg.norm(g.offsets, axis=1)))
    return 1.0 / reach if reach > 0 and np.isfinite(1.0 / reach) else 1.0


def contact_limits(frames: Frames, weights: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``l_i(u)``: the largest ``s`` with ``h_i(u) <= 0`` at friction ``s w_i``, ``(m,)``.

    With ``a = -y_0``, ``|t| = |(y_1, y_2)|`` and ``y_3`` the coordinates of ``u`` (Lemma 3.5):
    ``h_i = -a + |(s w_i |t|, gamma_i y_3)| <= 0`` iff ``a >= gamma_i |y_3|`` and
    ``s <= sqrt(a^2 - gamma_i^2 y_3^2) / (w_i |t|)``: that, ``inf`` for ``t = 0``, ``-inf``
    when ``a < gamma_i |y_3|`` (no friction separates).
    """
    y0, yt, y3 = frames.coordinates(u[None])
    a = -y0[0]
    t = np.hypot(yt[0, :, 0], yt[0, :, 1]) * weights
    moment = frames.moment_parts(y3)[0]
    room = np.where(a >= moment, np.sqrt(np.maximum(a * a - moment * moment, 0.0)), -1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(room < 0, -np.inf, np.where(t > 0, room / t, np.inf))
    return np.asarray(out)


def _frames(g: Grasp, torque_scale: float) -> Frames:
    """The frames of ``g`` (friction enters the programs as ``s w``, not through the frames)."""
    return frames_of(g.as_batch(), Model("L1", torque_scale))


# --- the evidence and its checks (no solver; the lower end in exact rational arithmetic) --------


def _fractions(values: Any) -> list[Fraction]:
    return [Fraction(float(v)) for v in np.asarray(values, dtype=float).ravel()]


def _cross(x: list[Fraction], y: list[Fraction]) -> list[Fraction]:
    return [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]


def _dot(x: list[Fraction], y: list[Fraction]) -> Fraction:
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


def witness_direction(g: Grasp, witness: dict[str, Any]) -> tuple[list[Fraction], list[Fraction]]:
    """The exact direction ``u = (a, b)`` a witness names (``ValueError`` if malformed).

    ``{"a": [3], "b": [3]}``: ``u`` itself.  ``{"anchor": j, "b": [3]}``: the torque about the
    line through contact ``j`` with direction ``b``, ``a = -lambda b x (c_j - z)``, so that
    contact ``j`` exerts exactly none.  ``{"anchor": j, "through": k}``: the line through
    contacts ``j`` and ``k`` (``b = c_k - c_j``), about which neither exerts any torque — the
    witness of a pinch, whose zeros no floating-point ``u`` could represent.
    """
    if not isinstance(witness, dict):
        raise TypeError("a witness is a JSON object")
    anchor, through = witness.get("anchor"), witness.get("through")
    for name, index in (("anchor", anchor), ("through", through)):
        if index is not None and (
            isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < g.m
        ):
            raise ValueError(f"witness {name} must be a contact index, got {index!r}")
    contacts = [_fractions(c) for c in g.contacts]
    if anchor is None:
        a, b = _vector3(witness.get("a")), _vector3(witness.get("b"))
        return a, b
    if through is not None:
        if through == anchor:
            raise ValueError("a witness axis needs two different contacts")
        b = [contacts[through][k] - contacts[anchor][k] for k in range(3)]
    else:
        b = _vector3(witness.get("b"))
    return [], b  # a is derived per contact (witness_separates): only differences enter


def _vector3(value: Any) -> list[Fraction]:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"witness vectors have 3 finite entries, got {value!r}")
    return _fractions(arr)


def witness_separates(g: Grasp, witness: dict[str, Any], s: float, torque_scale: float) -> bool:
    """``h_i(u) <= 0`` for every contact at friction ``s w_i``, decided in exact rational
    arithmetic: then every wrench of ``g`` lies in the half-space ``<u, w> <= 0`` (``u != 0``),
    the origin is not interior to the wrench set, and ``g`` is not force closure at ``s`` nor at
    any smaller friction.

    Contact ``i`` pairs ``u = (a, b)`` with its force ``f`` as ``<v_i, f>``,
    ``v_i = a + lambda b x (c_i - z)``, and with a soft finger's moment ``tau`` as
    ``lambda tau <b, n_i>``; over its cone (``|f_t|^2 / mu_i^2 + tau^2 / gamma_i^2 <= f_n^2``,
    hard: ``tau = 0``, ``|f_t| <= mu_i f_n``; ``n^ = n_i / |n_i|`` exactly) the largest value
    per unit ``f_n`` is ``h_i = <v_i, n^> +
    |(mu_i |v_t|, gamma_i lambda <b, n^>)|``, and ``h_i <= 0`` iff ``<v_i, n_i> <= 0`` and
    ``<v_i, n_i>^2 >= mu_i^2 (|v_i|^2 |n_i|^2 - <v_i, n_i>^2) + gamma_i^2 lambda^2 <b, n_i>^2``.
    With an ``anchor`` ``j`` only ``c_i - c_j`` enters (``v_i = lambda b x (c_i - c_j)``).
    """
    if not (np.isfinite(s) and s >= 0 and np.isfinite(torque_scale) and torque_scale > 0):
        return False
    a, b = witness_direction(g, witness)
    lam = Fraction(float(torque_scale))
    anchor = witness.get("anchor")
    contacts = [_fractions(c) for c in g.contacts]
    origin = contacts[anchor] if anchor is not None else _fractions(g.center_of_mass)
    if anchor is None and not any(a) and not any(b):
        return False  # u = 0 separates nothing
    if anchor is not None and not any(b):
        return False
    top = Fraction(float(np.max(g.contact_mu)))
    friction = Fraction(float(s))
    for i in range(g.m):
        arm = [contacts[i][k] - origin[k] for k in range(3)]
        turn = _cross(b, arm)
        v = (
            [lam * t for t in turn]
            if anchor is not None
            else [a[k] + lam * turn[k] for k in range(3)]
        )
        n = _fractions(g.normals[i])
        mu = friction * Fraction(float(g.contact_mu[i])) / top
        gamma = Fraction(float(g.contact_torsion[i]))
        vn, vv, nn, bn = _dot(v, n), _dot(v, v), _dot(n, n), _dot(b, n)
        if vn > 0 or vn * vn < mu * mu * (vv * nn - vn * vn) + gamma * gamma * lam * lam * bn * bn:
            return False
    return True


def forces_hold(g: Grasp, forces: Any, moments: Any, s: float, torque_scale: float) -> bool:
    """Internal forces (and moments) strictly inside the cones of friction ``s w`` with
    ``G F = 0`` and ``rank G = 6`` (``certify.internal_forces_hold``): force closure at ``s``.

    The friction ``fl(s w_i)`` the check uses is within 2 ulps of ``s w_i``; the check's
    round-off charge (``2 tol.float_units eps (1 + mu_i) |F_i|`` per cone margin) covers that
    change of the cones (docs/theory.md, "Minimum friction")."""
    if forces is None or not (np.isfinite(s) and s > 0):
        return False
    F = np.asarray(forces, dtype=float)
    tau = None if moments is None else np.asarray(moments, dtype=float)
    if F.shape != (g.m, 3) or (tau is not None and tau.shape != (g.m,)):
        return False
    if not (np.all(np.isfinite(F)) and (tau is None or np.all(np.isfinite(tau)))):
        return False
    return internal_forces_hold(with_friction(g, s), F, tau, Model("L1", torque_scale))


def _structural(g: Grasp) -> str | None:
    """Why no friction can give force closure, when the number of contacts says so."""
    if g.m == 1:
        return "one contact: no torque about an axis through it can be resisted"
    if flat_by_count(g):
        return (
            "two hard contacts: no torque about the line through them can be resisted, "
            "whatever the friction"
        )
    return None


# --- the search -----------------------------------------------------------------------------


def _separating(
    frames: Frames, weights: np.ndarray, s: float
) -> tuple[Literal["separated", "closed", "failed"], np.ndarray]:
    """Is there ``u != 0`` with ``h_i(u) <= 0`` for every contact at friction ``s w``?

    With ``rank G = 6`` every such ``u`` has ``sum_i a_i > 0`` (``a_i = -<e_i, u>``), so the
    question is the SOCP: ``max sum_i r_i`` over ``u`` with ``sum_i a_i = 1`` and
    ``(a_i - r_i, s w_i <T1_i, u>, s w_i <T2_i, u>[, gamma_i <T3_i, u>]) in SOC``, ``r_i >= 0``:
    feasible iff the grasp is not force closure at ``s``, and then every ``l_i(u) >= s`` (the
    objective pushes ``u`` into the cones).  ``closed``: Clarabel proved it infeasible.
    """
    import clarabel
    import scipy.sparse as sp

    rows = frames.rows[0]
    m = rows.shape[0]
    n_var = 6 + m
    # s_0 = -<e_i, u> - r_i, r_i in column 6 + i
    blocks = frames.cone_blocks(s, weights, n_var, 6 + np.arange(m))
    cones = [clarabel.SecondOrderConeT(len(a)) for a in blocks]
    total = np.zeros((1, n_var))
    total[0, :6] = -rows[:, 0].sum(axis=0)  # sum_i a_i = 1
    slack = np.zeros((m, n_var))
    slack[:, 6:] = -np.eye(m)  # r_i >= 0
    A = np.vstack([total, slack, *blocks])
    b = np.concatenate([[1.0], np.zeros(len(A) - 1)])
    q = np.zeros(n_var)
    q[6:] = -1.0
    solution = clarabel.DefaultSolver(
        sp.csc_matrix((n_var, n_var)),
        q,
        sp.csc_matrix(A),
        b,
        [clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(m), *cones],
        socp.settings_of(socp.SETTINGS),
    ).solve()
    status = str(solution.status).split(".")[-1]
    x = np.asarray(solution.x, dtype=float)
    if status == "PrimalInfeasible":
        return "closed", np.zeros(6)
    if status in ("Solved", "AlmostSolved") and x.shape == (n_var,) and np.all(np.isfinite(x)):
        return "separated", x[:6]
    return "failed", np.zeros(6)


def _pair_witnesses(g: Grasp) -> list[dict[str, Any]]:
    """The pinch axes: the line through every pair of hard contacts, in both orientations
    (``b = c_k - c_j`` and ``c_j - c_k``, exact: the two witnesses are each other's negatives)."""
    hard = np.flatnonzero(g.contact_torsion == 0)
    out = []
    for x, j in enumerate(hard):
        for k in hard[x + 1 :]:
            out.append({"anchor": int(j), "through": int(k)})
            out.append({"anchor": int(k), "through": int(j)})  # the opposite orientation
    return out


def _axis_limit(g: Grasp, j: int, b: np.ndarray, lam: float) -> float:
    """``min_i l_i`` of the torque about the line through contact ``j`` with direction ``b``
    (floating point; the exact check decides)."""
    v = lam * np.cross(b, g.contacts - g.contacts[j])  # (m, 3)
    vn = np.sum(v * g.normals, axis=1)
    vt = np.linalg.norm(v - vn[:, None] * g.normals, axis=1)
    bn = lam * (g.normals @ b) * g.contact_torsion
    w = friction_weights(g)
    room = vn * vn - bn * bn
    with np.errstate(divide="ignore", invalid="ignore"):
        limit = np.where(
            (vn <= 0) & (room >= 0),
            np.where(vt * w > 0, np.sqrt(np.maximum(room, 0.0)) / (vt * w), np.inf),
            -np.inf,
        )
    limit[j] = np.inf if bn[j] == 0 else -np.inf
    return float(np.min(limit))


def _certify_lower(g: Grasp, witness: dict[str, Any], value: float, lam: float) -> float:
    """The largest of a few values at or just below ``value`` at which ``witness`` separates
    exactly (``witness_separates``), or 0 (no evidence needed)."""
    for shrink in SHRINKS:
        s = value * (1.0 - shrink)
        if s > 0 and np.isfinite(s) and witness_separates(g, witness, s, lam):
            return s
    return 0.0


def _float_witness(u: np.ndarray) -> dict[str, Any]:
    v = unit_direction(u)
    v = np.zeros(6) if v is None else v
    return {"a": v[:3].tolist(), "b": v[3:].tolist()}


def _strict_separation(frames: Frames, weights: np.ndarray, s: float) -> np.ndarray | None:
    """The direction that separates the origin by the most at friction ``s w``: ``max t`` over
    ``|u|_inf <= 1`` with ``h_i(u) + t <= 0`` for every contact.  Well conditioned where
    ``_separating``'s feasible set is thin; ``t > 0`` gives every ``l_i(u) > s``."""
    import clarabel
    import scipy.sparse as sp

    blocks = frames.cone_blocks(s, weights, 7, np.full(frames.rows.shape[1], 6))
    cones = [clarabel.SecondOrderConeT(len(a)) for a in blocks]
    box = np.zeros((12, 7))
    box[:6, :6], box[6:, :6] = np.eye(6), -np.eye(6)
    A = np.vstack([box, *blocks])
    b = np.concatenate([np.ones(12), np.zeros(len(A) - 12)])
    q = np.zeros(7)
    q[6] = -1.0
    solution = clarabel.DefaultSolver(
        sp.csc_matrix((7, 7)),
        q,
        sp.csc_matrix(A),
        b,
        [clarabel.NonnegativeConeT(12), *cones],
        socp.settings_of(socp.SETTINGS),
    ).solve()
    x = np.asarray(solution.x, dtype=float)
    if x.shape == (7,) and np.all(np.isfinite(x)) and x[6] > SEPARATION_TOL:
        return x[:6]
    return None


def _search(
    g: Grasp,
    frames: Frames,
    weights: np.ndarray,
    lam: float,
    tol: float,
    mu_max: float,
    rtol: float = 0.0,
) -> tuple[float, dict[str, Any] | None, float, Any, int, list[str]]:
    """The bracket: ``(lower, witness, upper, forces, steps, reasons)``, each end proven, to the
    width ``max(tol, rtol * lower)`` (``tolerance_at``).

    The pinch axes give closed-form lower candidates.  Then at each trial friction ``s``: a
    separating direction (``_separating``, then ``_strict_separation``) whose witness re-checks
    raises the lower end to ``min_i l_i(u) >= s`` — often well above ``s``, so the next trial is
    just above it (a Dinkelbach step); otherwise internal forces that re-check lower the upper
    end to ``s``; otherwise ``s`` is within the solvers' resolution of ``mu*`` and the search
    stops.  Trials double until an upper end is found, then bisect.
    """
    lower, witness = 0.0, None
    for w in _pair_witnesses(g):
        b = g.contacts[w["through"]] - g.contacts[w["anchor"]]
        value = min(_axis_limit(g, w["anchor"], b, lam), mu_max)
        if value > lower:
            proven = _certify_lower(g, w, value, lam)
            if proven > lower:
                lower, witness = proven, w
    upper, forces = math.inf, None
    reasons: list[str] = []
    steps = 0
    s = lower + 0.5 * tolerance_at(lower, tol, rtol) if lower > 0 else 1.0
    last_jump = math.inf
    zone_lo, zone_hi, unresolved = math.inf, -math.inf, 0
    while steps < MAX_STEPS and upper - lower > tolerance_at(lower, tol, rtol):
        steps += 1
        goal = tolerance_at(lower, tol, rtol)
        raised, start = False, lower
        outcome, u = _separating(frames, weights, s)
        candidates = [u] if outcome == "separated" else []
        strict = _strict_separation(frames, weights, s) if outcome != "closed" else None
        if strict is not None:
            candidates.append(strict)
        for u in candidates:
            value = min(float(np.min(contact_limits(frames, weights, u))), mu_max)
            if value > lower:
                candidate = _float_witness(u)
                proven = _certify_lower(g, candidate, value, lam)
                if proven > lower:
                    lower, witness, raised = proven, candidate, proven >= s
        if lower >= mu_max:
            break
        ambiguous = False
        if not raised:
            found = _closure(g, s, lam)
            if found is not None:
                upper, forces = s, found
            else:
                # neither end moved: s is within the solvers' resolution of mu*; the trials
                # go on either side of the unresolved zone [zone_lo, zone_hi]
                ambiguous, unresolved = True, unresolved + 1
                zone_lo, zone_hi = min(zone_lo, s), max(zone_hi, s)
                if unresolved > MAX_UNRESOLVED:
                    reasons.append(
                        f"between mu = {zone_lo:.9g} and {zone_hi:.9g} neither a witness nor "
                        "internal forces re-checked (the solvers' resolution of the minimum "
                        "friction)"
                    )
                    break
        if raised:
            # Dinkelbach's jumps shrink geometrically near mu* (linearly convergent): Aitken's
            # extrapolation of the last two, a little beyond, is the next trial; after a first
            # jump, just above the lower end
            jump = lower - start
            guess = lower + 0.5 * goal
            if 0 < jump < last_jump:
                rho = jump / last_jump
                guess = max(guess, lower + 1.5 * jump * rho / (1.0 - rho))
            last_jump = jump
            s = min(guess, 0.5 * (lower + upper), mu_max)
        elif not np.isfinite(upper):
            s = min(max(2.0 * s, lower + 0.5 * goal), mu_max)
        else:
            s = 0.5 * (lower + upper)
        if np.isfinite(zone_lo) and (ambiguous or zone_lo <= s <= zone_hi):
            below, above = zone_lo - lower, upper - zone_hi
            if not np.isfinite(upper):  # no upper end yet: keep doubling past the zone
                s = min(max(2.0 * zone_hi, zone_hi + goal), mu_max)
            else:
                s = lower + 0.5 * below if below >= above else zone_hi + 0.5 * above
        if not (np.isfinite(s) and 0.0 < s <= mu_max) or (s == mu_max and ambiguous):
            reasons.append(f"no trial friction left below mu_max = {mu_max:g}")
            break
    return lower, witness, upper, forces, steps, reasons


def _closure(g: Grasp, s: float, lam: float) -> tuple[np.ndarray, np.ndarray | None] | None:
    """Internal forces proving force closure at friction ``s w`` (the force-closure SOCP,
    projected onto ``G x = 0``), if they re-check; else None."""
    gs = with_friction(g, s)
    result = socp.force_closure_margin(gs, torque_scale=lam)
    if result.forces is None:
        return None
    tau = soft_moments(gs, result.extra.get("moments"))
    G, cols = wrench_matrix(gs.as_batch(), Model("L1", lam))
    G = G[0]
    F = np.asarray(result.forces, dtype=float)
    x = force_vector(F, moment_vector(g, tau), cols)
    # the solver's G x is ~1e-9: project onto the null space of G so that only round-off remains
    x = x - np.linalg.pinv(G) @ (G @ x)
    F = x[: 3 * g.m].reshape(g.m, 3)
    if tau is not None:
        tau = np.zeros(g.m)
        tau[cols] = x[3 * g.m :]
    if forces_hold(g, F, tau, s, lam):
        return F, tau
    return None


def tolerance_at(lower: float, tol: float, rtol: float) -> float:
    """The bracket width aimed at for a lower end ``lower``: ``max(tol, rtol * lower)``."""
    return max(tol, rtol * lower) if math.isfinite(lower) else tol


def min_friction(
    g: Grasp, tol: float = TOLERANCE, *, rtol: float = 0.0, mu_max: float = MU_MAX
) -> MinFriction:
    """The minimum friction for force closure, bracketed to ``tol`` with evidence (module doc).

    ``lower <= mu* < upper`` for the friction ``mu_i = s w_i`` (``friction_weights``); the
    evidence re-checks without a solver (``verify_min_friction``).  A solver failure or a step
    that does not re-check leaves the bracket wider (``undecided``, with the reason), never a
    bound without evidence.

    ``rtol`` (default 0) relaxes the width to ``max(tol, rtol * lower)``: the solvers resolve
    ``mu*`` to a few 1e-8 of its value, so a large ``mu*`` (above ~50) does not close to an
    absolute 1e-6, while ``rtol = 1e-6`` does.  The result's ``tolerance`` is that width, the
    one its status and ``verify_min_friction(..., tol=)`` go by.

    Like ``certify``, it starts from fresh SOCP solvers (``socp.reset_solvers``), so the result
    does not depend on what this thread solved before (a reused solver's answer differs in the
    last digits).

    Parameters
    ----------
    g : Grasp
        The grasp; its ``mu`` gives only the weights ``w_i = mu_i / max_j mu_j`` (its scale is
        what is found), its ``torsion`` is kept.
    tol : float, optional
        The absolute width ``> 0`` of the bracket aimed at (default ``1e-6``).
    rtol : float, optional
        Keyword only: a relative width in ``[0, 1)`` (see above); default 0.
    mu_max : float, optional
        Keyword only: the largest friction ``> 0`` searched (default ``1e4``); beyond it the
        result is ``undecided`` with ``upper = inf``.

    Returns
    -------
    MinFriction
        The bracket ``lower <= mu* < upper`` with its evidence, status and reason;
        ``verify_min_friction(g, result)`` is True.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        ``tol`` or ``mu_max`` not a finite number ``> 0``, or ``rtol`` not one number in
        ``[0, 1)``.

    See Also
    --------
    verify_min_friction : Re-check a result without a solver.

    Notes
    -----
    The lower end is a direction ``u`` with ``max_i h_i(u) <= 0`` at ``s = lower``, ``h_i`` the
    closed-form support function of contact ``i`` (Lemma 3.5 of the paper): the origin is not
    interior to the wrench set at that friction or any smaller one.  The upper end is internal
    forces strictly inside the cones of ``s = upper`` with ``G F = 0`` and ``rank G = 6``:
    force closure.  The iteration between them is Dinkelbach's for the generalised fractional
    program ``mu* = max_u min_i l_i(u)`` ([2]_); ``docs/theory.md``, "Minimum friction".

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013.
    .. [2] J. P. Crouzeix, J. A. Ferland and S. Schaible, "An algorithm for generalized
       fractional programs", Journal of Optimization Theory and Applications 47, 1985.

    Examples
    --------
    Two soft fingers whose normals make an angle ``atan(0.2)`` with the line through them:
    ``mu* = 0.2``.

    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> n = np.array([[-1.0, 0.2, 0.0], [1.0, 0.0, 0.0]])
    >>> n /= np.linalg.norm(n, axis=1, keepdims=True)
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], n, mu=0.5, torsion=0.1)
    >>> result = gv.min_friction(g, tol=1e-3)
    >>> result.status, round(result.lower, 2), round(result.upper, 2)
    ('bracketed', 0.2, 0.2)

    Two hard contacts are never force closure:

    >>> pinch = gv.Grasp(g.contacts, [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], mu=0.5)
    >>> gv.min_friction(pinch).status
    'infinite'
    """
    if not isinstance(g, Grasp):
        raise InvalidGraspError("grasp", f"expected a Grasp, got {type(g).__name__}")
    tol = float(validate.number("tol", tol, positive=True))
    relative = validate.number("rtol", rtol, nonnegative=True)
    if relative.ndim or not relative < 1.0:
        raise InvalidArgumentError("rtol", f"must be one number in [0, 1), got {rtol!r}")
    rtol = float(relative)
    mu_max = float(validate.number("mu_max", mu_max, positive=True))
    socp.reset_solvers()
    weights = friction_weights(g)
    lam = normalising_scale(g)
    evidence: dict[str, Any] = {"witness": None, "forces": None, "moments": None}
    evidence["torque_scale"] = lam
    why = _structural(g)
    if why is not None:
        return _result(g, math.inf, math.inf, tol, "infinite", why, weights, evidence, 0)
    frames = _frames(g, lam)
    lower, witness, upper, closure, steps, reasons = _search(
        g, frames, weights, lam, tol, mu_max, rtol
    )
    goal = tolerance_at(lower, tol, rtol)  # the width stated as the result's tolerance
    evidence["witness"] = witness
    if closure is not None:
        evidence["forces"], evidence["moments"] = closure
    width = upper - lower
    if closure is None:
        reasons.append(
            f"no force closure was confirmed up to mu = {mu_max:g}"
            + (" (a witness proves none below it)" if lower >= mu_max else "")
        )
    elif width > goal:
        reasons.append(
            f"the bracket's width {width:.3g} did not reach {goal:g}: between them neither a "
            "witness nor internal forces re-checked"
        )
    status: Status = "bracketed" if width <= goal else "undecided"
    if status == "bracketed":
        reasons.insert(
            0,
            ("mu* >= 0" if lower == 0 else f"not force closure at mu = {lower:.9g}")
            + " ("
            + ("a witness u separates the origin" if witness else "mu* >= 0 needs no evidence")
            + f"), force closure at mu = {upper:.9g} (internal forces strictly inside the cones)",
        )
    result = _result(g, lower, upper, goal, status, "; ".join(reasons), weights, evidence, steps)
    checks = check_min_friction(g, result)
    if not all(checks.values()):  # never seen: each end was checked as it was found
        failed = ", ".join(name for name, ok in checks.items() if not ok)
        evidence.update(witness=None, forces=None, moments=None)
        reason = f"evidence did not re-check ({failed}): no bound is stated"
        result = _result(g, 0.0, math.inf, tol, "undecided", reason, weights, evidence, steps)
    return result


def check_min_friction(g: Grasp, result: MinFriction) -> dict[str, bool]:
    """Every check of ``result`` against ``g``, by name -> passed; no solver is called.

    Parameters
    ----------
    g : Grasp
        The grasp the result claims to be about.
    result : MinFriction
        The result to re-check.

    Returns
    -------
    dict of str to bool
        Check name -> passed: the same grasp, the weights, ``0 <= lower <= upper``, the lower
        end's witness (in exact rational arithmetic), the upper end's internal forces, the
        width and status.  Unreadable evidence is a failed ``"evidence readable (...)"``
        entry, never an exception.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> n = np.array([[-1.0, 0.2, 0.0], [1.0, 0.0, 0.0]])
    >>> n /= np.linalg.norm(n, axis=1, keepdims=True)
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], n, mu=0.5, torsion=0.1)
    >>> result = gv.min_friction(g, tol=1e-3)
    >>> from graspq_verify.minimum_friction import check_min_friction
    >>> result.lower = 0.3  # a tampered lower end, above the upper one
    >>> for name, ok in check_min_friction(g, result).items():
    ...     if not ok:
    ...         print(name)
    0 <= lower <= upper
    lower end: a witness separates the origin (exact)
    width and status recomputed
    """
    checks: dict[str, bool] = {}
    try:
        checks["same grasp"] = same_grasp(g, result.grasp)
        if not checks["same grasp"]:
            return checks
        checks["weights recomputed"] = bool(
            np.array_equal(np.asarray(result.weights, dtype=float), friction_weights(g))
        )
        if not isinstance(result.evidence, dict):
            raise TypeError("evidence must be a mapping")
        tolerance = result.tolerance
        if (
            isinstance(tolerance, bool)
            or not isinstance(tolerance, (int, float))
            or not (math.isfinite(tolerance) and tolerance > 0)
        ):
            raise ValueError("tolerance must be a positive finite number")
        lam = result.evidence.get("torque_scale")
        if isinstance(lam, bool) or not isinstance(lam, (int, float)) or not lam > 0:
            raise ValueError("torque_scale must be a positive number")
        lower, upper = float(result.lower), float(result.upper)
        if result.status == "infinite":
            checks["no friction suffices (the number of contacts)"] = bool(
                _structural(g) is not None
                and lower == upper == result.width == math.inf
                and result.converged is False
            )
        else:
            checks["0 <= lower <= upper"] = bool(0.0 <= lower <= upper)
            if lower > 0:
                witness = result.evidence.get("witness")
                checks["lower end: a witness separates the origin (exact)"] = bool(
                    witness is not None and witness_separates(g, witness, lower, float(lam))
                )
            if np.isfinite(upper):
                ev = result.evidence
                checks["upper end: internal forces strictly inside the cones"] = forces_hold(
                    g, ev.get("forces"), ev.get("moments"), upper, float(lam)
                )
            width = upper - lower if np.isfinite(upper) else math.inf
            checks["width and status recomputed"] = bool(
                result.width == width
                and result.converged == bool(width <= result.tolerance)
                and result.status
                == (
                    "bracketed" if width <= result.tolerance and np.isfinite(upper) else "undecided"
                )
            )
    except (
        ValueError,
        TypeError,
        KeyError,
        InvalidArgumentError,
        IndexError,
        OverflowError,
        AttributeError,
    ) as exc:
        checks[f"evidence readable ({type(exc).__name__})"] = False
    return checks


def verify_min_friction(g: Grasp, result: MinFriction, tol: float | None = None) -> bool:
    """True when every check of ``check_min_friction`` passes; with ``tol``, a bracket issued
    at a larger tolerance is refused too.

    Parameters
    ----------
    g : Grasp
        The grasp the result claims to be about.
    result : MinFriction
        The result to re-check (e.g. ``MinFriction.from_json`` of a file).
    tol : float, optional
        The largest ``result.tolerance`` accepted (``> 0``); default: any.

    Returns
    -------
    bool
        Whether every check passes.

    Raises
    ------
    InvalidArgumentError
        ``g`` is not a ``Grasp`` or ``result`` not a ``MinFriction`` (field ``min_friction``),
        or ``tol`` is not a finite number ``> 0``.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> n = np.array([[-1.0, 0.2, 0.0], [1.0, 0.0, 0.0]])
    >>> n /= np.linalg.norm(n, axis=1, keepdims=True)
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], n, mu=0.5, torsion=0.1)
    >>> result = gv.min_friction(g, tol=1e-3)
    >>> gv.verify_min_friction(g, result), gv.verify_min_friction(g, result, tol=1e-6)
    (True, False)
    """
    if not isinstance(g, Grasp) or not isinstance(result, MinFriction):
        raise InvalidArgumentError(
            "min_friction", "verify_min_friction takes a Grasp and a MinFriction"
        )
    if tol is not None and result.tolerance > float(validate.number("tol", tol, positive=True)):
        return False
    return all(check_min_friction(g, result).values())


def _result(
    g: Grasp,
    lower: float,
    upper: float,
    tol: float,
    status: Status,
    reason: str,
    weights: np.ndarray,
    evidence: dict[str, Any],
    steps: int,
) -> MinFriction:
    from .certify import package_versions

    width = upper - lower if np.isfinite(upper) else math.inf
    return MinFriction(
        lower=float(lower),
        upper=float(upper),
        tolerance=tol,
        width=float(width),
        converged=bool(width <= tol),
        status=status,
        reason=reason,
        weights=[float(w) for w in weights],
        evidence=jsonable(evidence),
        grasp=g.to_dict(),
        steps=steps,
        versions=package_versions(),
    )
