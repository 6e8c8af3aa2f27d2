"""Exact second-order-cone formulations over the true circular friction cones.

With ``K_i = {F : ||F - <F, n_i> n_i|| <= mu <F, n_i>}``, ``G`` the ``6 x 3m`` grasp matrix and
``S = {G F : F in prod K_i, sum_i <F_i, n_i> = 1}`` (DESIGN.md, "Exact convex formulations"):

===========================  ================================================  =====================
function                     program                                           certifies
===========================  ================================================  =====================
``support_function(g, u)``   max ``<u, G F>`` over ``S``                       Lemma 3.5 cross-check
``contains_wrench(g, w)``    min ``||G F - w||`` over ``S``                    membership
                             (or over ``conv({0} ∪ S)``)
``ray_length(g, u)``         max ``t``: ``t u`` in ``conv({0} ∪ S)``           ``Q <= rho(u)``
``force_closure_margin(g)``  max ``s``: ``G F = 0``,                           sign of ``q``
                             ``||F_t|| <= mu F_n - s``                         (with rank G)
``distance_to_wrench_set``   min ``||G F||`` over ``S``                        ``q = -dist``
                                                                               if ``q <= 0``
``contains_ball(g, r, P)``   points of ``S`` whose hull holds ``B(0, r)``      ``Q >= r``
===========================  ================================================  =====================

Each function has two paths: ``path="cvxpy"`` builds a readable cvxpy model solved by Clarabel
(the reference), and ``path="fast"`` (default) hands the same program to Clarabel's own API
with conic data assembled directly by numpy.  Both return an ``SocpResult`` carrying the
solver status, the contact forces and, where one exists, the dual certificate; a status other
than optimal is reported as such and its ``value`` is ``None`` — never a silent number.

This module shares no code with ``hull`` or ``subgradient``: agreement between them means
something.
"""

from __future__ import annotations

import threading
from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from . import validate, wrench
from .cones import rotation_to_normal
from .errors import InvalidArgumentError, InvalidGraspError
from .grasp import Grasp
from .tolerances import tol
from .wrench import grasp_matrix

if TYPE_CHECKING:
    import cvxpy as cp

__all__ = [
    "SocpResult",
    "support_function",
    "contains_wrench",
    "ray_length",
    "force_closure_margin",
    "distance_to_wrench_set",
    "contains_ball",
    "circle_wrenches",
    "grasp_matrix_rank",
    "grasp_matrix",
    "reset_solvers",
]

#: Clarabel tolerances: gaps and feasibility to 1e-9, ten times tighter than Clarabel's
#: default, so that distances and margins are accurate well below the 1e-6 of a certificate.
#: (At 1e-10, about 2% of the distance programs on D(2) end "AlmostSolved".)
SETTINGS = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9, "max_iter": 200}
#: Tried in turn when a solve does not end "Solved": Clarabel's own defaults (1e-8), then
#: the same without equilibration.  Every attempt's status is kept in ``SocpResult.attempts``.
RETRY_SETTINGS = ({"max_iter": 200}, {"max_iter": 400, "equilibrate_enable": False})
#: Membership: a wrench is taken to lie in the set when its SOCP distance is at most this.
#: A zero distance sits at the apex of the distance cone, where Clarabel at 1e-9 tolerances
#: returns up to ~1e-8 (7.5e-9 measured on the vertices of S_5^- of 22 grasps).
MEMBERSHIP_TOL = tol.membership
#: Force-closure margins within this of zero do not decide the sign of ``q``.
MARGIN_TOL = tol.margin
#: ``rank G`` counts singular values above this fraction of the largest.
RANK_TOL = tol.grasp_rank
PATHS = ("fast", "cvxpy")
#: The two solution paths of every program (``PATHS``).
SolverPath = Literal["fast", "cvxpy"]


@dataclass(frozen=True)
class SocpResult:
    """Outcome of one second-order-cone program.

    ``value`` is the optimal value when ``optimal`` (else ``None``); ``status`` is the
    solver's own word (Clarabel's ``Solved``, ``AlmostSolved``, ``PrimalInfeasible``,
    ``InsufficientProgress``, ``NumericalError``, ``MaxIterations`` ... or cvxpy's
    ``optimal``, ``optimal_inaccurate``, ``infeasible`` ...).  ``forces`` are the contact
    forces ``F`` ``(m, 3)`` of the primal solution, ``dual`` the certificate (see each
    function), ``extra`` problem-specific fields; ``attempts`` lists the status of every
    solver attempt (the fast path retries a failed solve with ``RETRY_SETTINGS``).
    """

    value: float | None
    status: str
    optimal: bool
    forces: np.ndarray | None
    dual: np.ndarray | None
    path: SolverPath
    extra: dict[str, Any] = field(default_factory=dict)
    attempts: tuple[str, ...] = ()


def _check(g: object, path: str) -> Grasp:
    if not isinstance(g, Grasp):
        raise InvalidGraspError(
            "grasp", f"expected a Grasp, got {type(g).__name__} (loop over a batch)"
        )
    if path not in PATHS:
        raise InvalidArgumentError("path", f"must be one of {PATHS}, got {path!r}")
    return g


def _vector(value: npt.ArrayLike, field_name: str, size: int, nonzero: bool = False) -> np.ndarray:
    arr = validate.number(field_name, value)
    if arr.shape != (size,):
        raise validate.error(field_name, f"must be {size} finite numbers, got shape {arr.shape}")
    if nonzero and not np.any(arr):
        raise validate.error(field_name, "must be a non-zero direction")
    return arr


# --- conic data shared by the fast path ------------------------------------------------------


@lru_cache(maxsize=64)
def _zero_matrix(n: int) -> sp.csc_matrix:
    """The (empty) quadratic term ``P`` of a linear conic program with ``n`` variables."""
    return sp.csc_matrix((n, n))


class _Conic:
    """Assembles ``min 1/2 x'Px + q'x  s.t.  A x + s = b, s in K`` row block by row block.

    Variables are the ``3m`` contact forces followed by ``extra`` scalars.
    """

    def __init__(self, g: Grasp, extra: int) -> None:
        self.g, self.m = g, g.m
        self.n_var = 3 * g.m + extra
        self.rows: list[np.ndarray] = []
        self.rhs: list[np.ndarray] = []
        self.cones: list[Any] = []  # clarabel's cone objects

    def add(self, kind: Literal["zero", "nonneg", "soc"], a: np.ndarray, b: npt.ArrayLike) -> None:
        import clarabel

        self.rows.append(np.atleast_2d(a))
        self.rhs.append(np.atleast_1d(b))
        size = self.rows[-1].shape[0]
        self.cones.append(
            {
                "zero": clarabel.ZeroConeT,
                "nonneg": clarabel.NonnegativeConeT,
                "soc": clarabel.SecondOrderConeT,
            }[kind](size)
        )

    def friction_cones(self, slack: int | None = None) -> None:
        """``(mu <F_i, n_i> - s, <F_i, t1_i>, <F_i, t2_i>) in SOC(3)`` for every contact."""
        import clarabel

        g, m = self.g, self.m
        rot = rotation_to_normal(g.normals)  # columns t1, t2, n
        block = np.zeros((m, 3, m, 3))
        idx = np.arange(m)
        block[idx, 0, idx] = -g.mu * g.normals
        block[idx, 1, idx] = -rot[:, :, 0]
        block[idx, 2, idx] = -rot[:, :, 1]
        rows = np.zeros((3 * m, self.n_var))
        rows[:, : 3 * m] = block.reshape(3 * m, 3 * m)
        if slack is not None:
            rows[0::3, slack] = 1.0
        self.rows.append(rows)
        self.rhs.append(np.zeros(3 * m))
        self.cones.extend(clarabel.SecondOrderConeT(3) for _ in range(m))

    def normal_sum(self) -> np.ndarray:
        """The row ``sum_i <F_i, n_i>``."""
        row = np.zeros(self.n_var)
        row[: 3 * self.m] = self.g.normals.ravel()
        return row

    def solve(
        self, q: np.ndarray, key: tuple[Hashable, ...] | None = None
    ) -> tuple[str, bool, np.ndarray, np.ndarray, tuple[str, ...]]:
        """Solve with ``SETTINGS``, then with each of ``RETRY_SETTINGS`` until it is "Solved".

        With a ``key`` naming the program's structure, the first attempt reuses a persistent
        Clarabel solver for that structure (``A`` stored dense, so its sparsity never changes)
        and only updates ``q``, ``A`` and ``b``: no new set-up or symbolic factorisation.
        Returns ``(status, ok, x, z, attempts)``.
        """
        import clarabel

        dense = np.vstack(self.rows)
        b = np.concatenate(self.rhs)
        P = _zero_matrix(self.n_var)
        q = np.asarray(q, dtype=float)
        attempts = []
        for k, options in enumerate((SETTINGS,) + tuple(RETRY_SETTINGS)):
            if k == 0 and key is not None:
                solution = _persistent_solve(key, P, q, dense, b, self.cones)
            else:
                solution = clarabel.DefaultSolver(
                    P, q, _csc(dense), b, self.cones, _settings(options)
                ).solve()
            status = str(solution.status).split(".")[-1]
            attempts.append(status)
            if status in ("Solved", "PrimalInfeasible"):
                break
        return (
            status,
            status == "Solved",
            np.asarray(solution.x),
            np.asarray(solution.z),
            tuple(attempts),
        )


def _settings(options: Mapping[str, Any], persistent: bool = False) -> Any:
    """Clarabel settings (a ``clarabel.DefaultSettings``) with ``options`` applied."""
    import clarabel

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    for name, value in options.items():
        setattr(settings, name, value)
    if persistent:  # data updates need the problem kept exactly as given
        settings.presolve_enable = False
        settings.input_sparse_dropzeros = False
    return settings


_LOCAL = threading.local()


def _csc(dense: np.ndarray, structural: bool = False) -> sp.csc_matrix:
    """A small dense matrix in compressed-sparse-column form, built directly.

    ``structural=True`` stores every entry (zeros too), so that the sparsity pattern never
    changes and a persistent solver can take new values; otherwise only the nonzeros are kept,
    which the fresh solves of the retries need (with explicit zeros the retries of a distance
    program at coordinates of 1e6 all ended NumericalError).
    """
    if structural:
        rows, cols = dense.shape
        return sp.csc_matrix(
            (dense.T.ravel(), np.tile(np.arange(rows), cols), np.arange(0, rows * cols + 1, rows)),
            shape=dense.shape,
        )
    cols, rows = np.nonzero(dense.T)
    indptr = np.zeros(dense.shape[1] + 1, dtype=np.int64)
    np.cumsum(np.bincount(cols, minlength=dense.shape[1]), out=indptr[1:])
    return sp.csc_matrix((dense.T[cols, rows], rows.astype(np.int64), indptr), shape=dense.shape)


def reset_solvers() -> None:
    """Drop this thread's persistent Clarabel solvers (the next solve of each sets up anew)."""
    _LOCAL.solvers = {}


def _persistent_solve(
    key: tuple[Hashable, ...],
    P: sp.csc_matrix,
    q: np.ndarray,
    dense: np.ndarray,
    b: np.ndarray,
    cones: list[Any],
) -> Any:
    """Solve on this thread's persistent solver for ``key``, creating it on first use.

    Returns Clarabel's solution object.
    """
    import clarabel

    cache = getattr(_LOCAL, "solvers", None)
    if cache is None:
        cache = _LOCAL.solvers = {}
    solver = cache.get(key)
    if solver is None:
        solver = cache[key] = clarabel.DefaultSolver(
            P, q, _csc(dense, structural=True), b, cones, _settings(SETTINGS, persistent=True)
        )
    else:
        solver.update(q=q, A=dense.T.ravel().copy(), b=b)
    return solver.solve()


def _cvxpy_solve(problem: cp.Problem) -> tuple[str, bool]:
    import cvxpy as cp

    try:
        problem.solve(solver=cp.CLARABEL, **SETTINGS)
    except cp.error.SolverError as exc:
        return f"solver_error: {exc}", False
    return str(problem.status), problem.status == cp.OPTIMAL


def _cvxpy_cones(g: Grasp, F: cp.Variable, slack: cp.Variable | None = None) -> list[cp.Constraint]:
    import cvxpy as cp

    cons = []
    for i in range(g.m):
        n = g.normals[i]
        tangential = F[i] - (F[i] @ n) * n
        rhs = g.mu * (F[i] @ n) if slack is None else g.mu * (F[i] @ n) - slack
        cons.append(cp.norm(tangential) <= rhs)
    return cons


def _forces(x: np.ndarray, m: int) -> np.ndarray:
    return np.asarray(x[: 3 * m], dtype=float).reshape(m, 3)


def _solved(variable: cp.Variable) -> np.ndarray:
    """The value of a cvxpy variable after an optimal solve (cvxpy types it as optional)."""
    value = variable.value
    assert value is not None  # only read when the solve was optimal
    return value


# --- the programs ------------------------------------------------------------------------------


def support_function(g: Grasp, u: npt.ArrayLike, path: SolverPath = "fast") -> SocpResult:
    """``h_S(u) = max <u, G F>`` over ``F in prod K_i``, ``sum <F_i, n_i> = 1`` (checks Lemma 3.5).

    ``dual`` is the multiplier of the normalisation ``sum <F_i, n_i> = 1``.
    """
    g = _check(g, path)
    u = _vector(u, "u", 6)
    G = grasp_matrix(g)
    if path == "cvxpy":
        import cvxpy as cp

        F = cp.Variable((g.m, 3))
        cons = _cvxpy_cones(g, F) + [sum(F[i] @ g.normals[i] for i in range(g.m)) == 1]
        problem = cp.Problem(cp.Maximize((G.T @ u) @ cp.vec(F, order="C")), cons)
        status, ok = _cvxpy_solve(problem)
        dual = None if not ok else np.atleast_1d(cons[-1].dual_value).astype(float)
        return SocpResult(
            float(problem.value) if ok else None,
            status,
            ok,
            np.asarray(F.value) if ok else None,
            dual,
            path,
            attempts=(status,),
        )
    conic = _Conic(g, extra=0)
    conic.add("zero", conic.normal_sum(), 1.0)
    conic.friction_cones()
    status, ok, x, z, attempts = conic.solve(-(G.T @ u), key=("support", g.m))
    forces = _forces(x, g.m)
    return SocpResult(
        float(u @ (G @ forces.ravel())) if ok else None,
        status,
        ok,
        forces if ok else None,
        z[:1] if ok else None,
        path,
        attempts=attempts,
    )


def _distance(g: Grasp, w: np.ndarray, with_origin: bool, path: SolverPath) -> SocpResult:
    """``min t``: ``(t, G F - w) in SOC(7)``, ``F`` in the cones, ``sum <F_i, n_i> = 1``.

    With ``with_origin`` the sum is ``<= 1`` instead (the distance to ``W = conv({0} ∪ S)``).

    ``dual`` is the unit vector of the SOC multiplier's vector part: the separating direction
    ``u`` with ``h(u) = <u, w> - dist`` (more accurate than the direction of the residual).
    """
    G = grasp_matrix(g)
    if path == "cvxpy":
        import cvxpy as cp

        F, t = cp.Variable((g.m, 3)), cp.Variable()
        total = sum(F[i] @ g.normals[i] for i in range(g.m))
        ball = cp.SOC(t, G @ cp.vec(F, order="C") - w)
        cons = _cvxpy_cones(g, F) + [total <= 1 if with_origin else total == 1, ball]
        problem = cp.Problem(cp.Minimize(t), cons)
        status, ok = _cvxpy_solve(problem)
        forces = np.asarray(F.value) if ok else None
        multiplier = np.asarray(ball.dual_value[1], dtype=float).ravel() if ok else None
        attempts: tuple[str, ...] = (status,)
    else:
        conic = _Conic(g, extra=1)
        k = 3 * g.m  # the variable t
        conic.add("nonneg" if with_origin else "zero", conic.normal_sum(), 1.0)
        a = np.zeros((7, conic.n_var))
        a[0, k] = -1.0
        a[1:, :k] = -G
        conic.add("soc", a, np.concatenate([[0.0], -w]))
        conic.friction_cones()
        q = np.zeros(conic.n_var)
        q[k] = 1.0
        status, ok, x, z, attempts = conic.solve(q, key=("distance", g.m, with_origin))
        forces = _forces(x, g.m) if ok else None
        multiplier = z[2:8] if ok else None
    if not ok:
        return SocpResult(None, status, False, None, None, path, attempts=attempts)
    assert forces is not None and multiplier is not None  # both set when ok
    point = G @ forces.ravel()
    dist = float(np.linalg.norm(point - w))
    size = np.linalg.norm(multiplier)
    direction = multiplier / size if size > 0 else None
    return SocpResult(dist, status, True, forces, direction, path, {"point": point}, attempts)


def distance_to_wrench_set(g: Grasp, path: SolverPath = "fast") -> SocpResult:
    """``dist(0, S) = min ||G F||`` over ``S``; ``q = -dist`` when ``q <= 0`` (Theorem 3.6's ``q``).

    ``extra["point"] = G F`` is a point of ``S`` (so ``q >= -|G F|``); ``dual`` is the unit
    separating direction from the SOC multiplier: ``h_S(dual)``, evaluated in closed form,
    bounds ``q`` from above (``= -dist`` at the optimum).
    """
    return _distance(_check(g, path), np.zeros(6), False, path)


def contains_wrench(
    g: Grasp, w: npt.ArrayLike, with_origin: bool = False, path: SolverPath = "fast"
) -> SocpResult:
    """Is ``w`` in ``S`` (``with_origin``: in ``W = conv({0} ∪ S)``)?  By ``min ||G F - w||``.

    ``extra["contained"]`` is True when the distance is at most ``MEMBERSHIP_TOL``, False
    beyond it, ``None`` when the solver did not succeed.  ``dual`` is the unit separating
    direction ``u``: ``h(u) = <u, w> - dist`` at the optimum.
    """
    g = _check(g, path)
    res = _distance(g, _vector(w, "w", 6), with_origin, path)
    contained = None if not res.optimal or res.value is None else bool(res.value <= MEMBERSHIP_TOL)
    return SocpResult(
        res.value,
        res.status,
        res.optimal,
        res.forces,
        res.dual,
        path,
        {**res.extra, "contained": contained},
        res.attempts,
    )


def ray_length(g: Grasp, u: npt.ArrayLike, path: SolverPath = "fast") -> SocpResult:
    """``rho(u) = max {t : t u in conv({0} ∪ S)}``; for a unit ``u``, ``Q <= rho(u)``."""
    g = _check(g, path)
    u = _vector(u, "u", 6, nonzero=True)
    G = grasp_matrix(g)
    if path == "cvxpy":
        import cvxpy as cp

        F, t = cp.Variable((g.m, 3)), cp.Variable()
        cons = _cvxpy_cones(g, F) + [
            G @ cp.vec(F, order="C") == t * u,
            sum(F[i] @ g.normals[i] for i in range(g.m)) <= 1,
        ]
        problem = cp.Problem(cp.Maximize(t), cons)
        status, ok = _cvxpy_solve(problem)
        return SocpResult(
            float(_solved(t)) if ok else None,
            status,
            ok,
            np.asarray(F.value) if ok else None,
            None,
            path,
            attempts=(status,),
        )
    conic = _Conic(g, extra=1)
    k = 3 * g.m
    a = np.zeros((6, conic.n_var))
    a[:, :k] = G
    a[:, k] = -u
    conic.add("zero", a, np.zeros(6))
    conic.add("nonneg", conic.normal_sum(), 1.0)
    conic.friction_cones()
    q = np.zeros(conic.n_var)
    q[k] = -1.0
    status, ok, x, _, attempts = conic.solve(q, key=("ray", g.m))
    return SocpResult(
        float(x[k]) if ok else None,
        status,
        ok,
        _forces(x, g.m) if ok else None,
        None,
        path,
        attempts=attempts,
    )


def grasp_matrix_rank(g: Grasp) -> int:
    """``rank G`` with singular values below ``RANK_TOL`` of the largest counted as zero."""
    sv = np.linalg.svd(grasp_matrix(g), compute_uv=False)
    return int(np.sum(sv > RANK_TOL * sv[0]))


def force_closure_margin(g: Grasp, path: SolverPath = "fast") -> SocpResult:
    """The force-closure margin: ``max s`` with ``G F = 0`` and ``sum <F_i, n_i> = 1`` in cones
    shrunk by ``s``, ``||F_i - <F_i, n_i> n_i|| <= mu <F_i, n_i> - s``.

    With ``rank G`` it decides the sign of ``q`` (``extra["sign"]``): ``s > 0`` and rank 6:
    internal forces strictly inside the cones, force closure, ``q > 0``; ``s > 0`` with rank
    < 6: the origin is in the flat ``S``, ``q = 0``; ``s < 0`` or an infeasible program: the
    origin is not in ``S``, ``q < 0``.  ``|s| <= MARGIN_TOL`` or a failed solve: ``"undecided"``.
    ``forces`` are the internal forces (a certificate of force closure when ``s > 0``).
    """
    g = _check(g, path)
    G = grasp_matrix(g)
    rank = grasp_matrix_rank(g)
    # G F = 0 is unchanged by scaling its torque rows: bring them to the forces' scale when the
    # contacts are very far from (or very near) the centre, so the solver stays well conditioned
    reach = float(np.max(np.linalg.norm(g.offsets, axis=1)))
    if reach > 1e3 or 0 < reach < 1e-3:
        G = G.copy()
        G[3:] /= reach
    if path == "cvxpy":
        import cvxpy as cp

        F, s = cp.Variable((g.m, 3)), cp.Variable()
        cons = _cvxpy_cones(g, F, slack=s) + [
            G @ cp.vec(F, order="C") == 0,
            sum(F[i] @ g.normals[i] for i in range(g.m)) == 1,
        ]
        problem = cp.Problem(cp.Maximize(s), cons)
        status, ok = _cvxpy_solve(problem)
        infeasible = problem.status == cp.INFEASIBLE
        value = float(_solved(s)) if ok else None
        forces = np.asarray(F.value) if ok else None
        attempts: tuple[str, ...] = (status,)
    else:
        conic = _Conic(g, extra=1)
        k = 3 * g.m
        a = np.zeros((7, conic.n_var))
        a[:6, :k] = G
        a[6] = conic.normal_sum()
        conic.add("zero", a, np.concatenate([np.zeros(6), [1.0]]))
        conic.friction_cones(slack=k)
        q = np.zeros(conic.n_var)
        q[k] = -1.0
        status, ok, x, _, attempts = conic.solve(q, key=("margin", g.m))
        infeasible = status == "PrimalInfeasible"
        value = float(x[k]) if ok else None
        forces = _forces(x, g.m) if ok else None
    if infeasible:
        sign = "negative"
    elif not ok or value is None or abs(value) <= MARGIN_TOL:
        sign = "undecided"
    elif value < 0:
        sign = "negative"
    else:
        sign = "positive" if rank == 6 else "zero"
    return SocpResult(value, status, ok, forces, None, path, {"rank": rank, "sign": sign}, attempts)


def circle_wrenches(g: Grasp, contact: npt.ArrayLike, angle: npt.ArrayLike) -> np.ndarray:
    """``w_i(n_i + mu (cos a t1_i + sin a t2_i))``: points of ``S`` on the friction circles.

    One wrench ``(k, 6)`` per pair of a contact index and an angle ``(k,)``.
    """
    idx, angle = validate.number("contact", contact), validate.number("angle", angle)
    if idx.ndim != 1 or np.any(idx != np.round(idx)) or np.any((idx < 0) | (idx >= g.m)):
        raise InvalidArgumentError("contact", f"must be a list of contact indices in [0, {g.m})")
    if angle.shape != idx.shape:
        raise InvalidArgumentError(
            "angle", f"must be one angle per contact index, got shape {angle.shape}"
        )
    contact = idx.astype(int)
    return wrench.circle_wrenches(
        wrench.contact_frames(g.offsets[None], g.normals[None])[0], g.mu, contact, angle
    )


def contains_ball(
    g: Grasp,
    r: float,
    points: npt.ArrayLike,
    contact: npt.ArrayLike | None = None,
    angle: Any = None,
    path: SolverPath = "fast",
) -> SocpResult:
    """Certified ``B(0, r) ⊆ conv(points) ⊆ S``, hence ``Q >= r``.

    Each point is first shown to lie in ``S``: in closed form when it is given as a friction
    circle point (``contact`` index and ``angle``; it must equal ``circle_wrenches`` to 1e-12),
    otherwise by SOCP membership.  Then Qhull's facets of the points give the inscribed radius
    about the origin.  ``value`` is that radius; ``extra["contained"]`` is True when every point
    is a member and the radius is ``>= r``, None when a membership or the hull could not be
    decided.
    """
    from scipy.spatial import ConvexHull, QhullError

    g = _check(g, path)
    pts = validate.number("points", points)
    if pts.ndim != 2 or pts.shape[1] != 6 or pts.shape[0] < 7:
        raise InvalidArgumentError(
            "points", f"need at least 7 finite points of R^6, got shape {pts.shape}"
        )
    members = np.zeros(len(pts), dtype=bool)
    statuses: list[str] = []
    if contact is not None:
        exact = circle_wrenches(g, contact, angle)
        if exact.shape != pts.shape:
            raise InvalidArgumentError(
                "contact", f"must label each of the {len(pts)} points, got {len(exact)}"
            )
        scale = 1.0 + np.linalg.norm(pts, axis=1)
        members = np.linalg.norm(exact - pts, axis=1) <= 1e-12 * scale
    for k in np.flatnonzero(~members):
        res = contains_wrench(g, pts[k], path=path)
        statuses.append(res.status)
        if res.extra["contained"] is None:
            return SocpResult(
                None, res.status, False, None, None, path, {"contained": None, "members": members}
            )
        members[k] = res.extra["contained"]
    try:
        hull = ConvexHull(pts)
    except QhullError as exc:
        first = str(exc).splitlines()[0] if str(exc) else "Qhull error"
        return SocpResult(
            None,
            f"qhull: {first}",
            False,
            None,
            None,
            path,
            {"contained": None, "members": members},
        )
    radius = float(np.min(-hull.equations[:, -1]))
    contained = bool(np.all(members) and radius >= r)
    return SocpResult(
        radius,
        "Solved" if not statuses else statuses[-1],
        True,
        None,
        None,
        path,
        {"contained": contained, "members": members},
    )
