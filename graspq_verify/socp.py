"""Exact second-order-cone formulations over the true friction cones, for every contact model.

The contact model (``model.py``) gives each contact ``i`` a cone and the metric a normalisation.
A hard contact (``torsion`` ``gamma_i = 0``) has the circular cone ``K_i = {F : ||F - <F, n_i>
n_i|| <= mu_i <F, n_i>}``; a soft finger (``gamma_i > 0``) also transmits a moment ``tau_i``
about ``n_i``, with ``|F_t|^2 / mu_i^2 + tau_i^2 / gamma_i^2 <= <F_i, n_i>^2``.  ``G`` is the
model's wrench matrix (``model.wrench_matrix``: the torque rows multiplied by ``torque_scale``
``lambda``, one more column ``(0, lambda n_i)`` per soft contact), ``x = (F, tau)`` and

- ``metric="L1"`` (default): ``S = {G x : x in prod K_i, sum_i <F_i, n_i> = 1}`` (the paper's);
- ``metric="Linf"``: ``S_inf = {G x : x in prod K_i, <F_i, n_i> <= 1 for every i}``, with
  ``h_inf(u) = sum_i max(0, h_i(u))``; ``0 in S_inf`` always and ``S ⊆ S_inf``.

(``docs/theory.md`` states what each program certifies; with the defaults, hard contacts and
one ``mu``, every matrix is the one of the first round.)

===========================  ================================================  =====================
function                     program                                           certifies
===========================  ================================================  =====================
``support_function(g, u)``   max ``<u, G x>`` over the set                     the closed forms
``contains_wrench(g, w)``    min ``||G x - w||`` over the set                  membership
                             (or over ``conv({0} ∪ S)``)
``ray_length(g, u)``         max ``t``: ``t u`` in ``conv({0} ∪ set)``         ``Q <= rho(u)``
``force_closure_margin(g)``  max ``s``: ``G x = 0``, ``sum <F_i, n_i> = 1``,   sign of ``q``
                             cones shrunk by ``s``                             (with rank G)
``distance_to_wrench_set``   min ``||G x||`` over ``S`` (the L1 set, for       ``q = -dist``
                             either metric)                                    if ``q <= 0``
``contains_ball(g, r, P)``   points of the set whose hull holds ``B(0, r)``    ``Q >= r``
===========================  ================================================  =====================

Every program takes the keyword arguments ``metric`` (``"L1"`` or ``"Linf"``) and
``torque_scale`` (``lambda > 0``); a bad value raises ``InvalidArgumentError`` naming the field.
Force closure (the margin and ``rank G``) does not depend on the metric, and neither do the sign
of ``q`` nor ``dist(0, S)``: ``distance_to_wrench_set(metric="Linf")`` returns the L1 distance
(see there).

Each function has two paths: ``path="cvxpy"`` builds a readable cvxpy model solved by Clarabel
(the reference), and ``path="fast"`` (default) hands the same program to Clarabel's own API
with conic data assembled directly by numpy.  The fast path's soft-finger variable is the
scaled moment ``sigma_i = (mu_i / gamma_i) tau_i``, so that its cone is ``(mu_i <F_i, n_i>,
<F_i, t1_i>, <F_i, t2_i>, sigma_i) in SOC(4)`` with no large coefficient when ``gamma_i`` is
small; the cvxpy path writes ``tau_i`` itself.  Both return an ``SocpResult`` carrying the
solver status, the contact forces (and moments), and, where one exists, the dual certificate;
a status other than optimal is reported as such and its ``value`` is ``None`` — never a silent
number.

This module shares no code with ``hull`` or ``subgradient``: agreement between them means
something.  (It asks ``model`` for the wrench matrix only, never for a support function.)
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

from . import model as contact_model
from . import qhull, validate
from .cones import rotation_to_normal
from .errors import HullError, InvalidArgumentError, InvalidGraspError
from .grasp import Grasp
from .model import Model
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
    solver attempt (both paths retry a failed solve with ``RETRY_SETTINGS``).

    Whenever ``forces`` are given, ``extra["moments"]`` ``(m,)`` holds the soft fingers'
    moments ``tau_i`` about their normals (0 for a hard contact), so that the primal point is
    ``G x`` with ``x = (F, tau)``: the wrench of contact ``i`` is ``(F_i, lambda ((c_i - z) x
    F_i + tau_i n_i))``.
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


# --- the grasp under the model -----------------------------------------------------------------


class _Setup:
    """One grasp under one model: the wrench matrix and each contact's cone data.

    ``G`` ``(6, 3m + s)`` is ``model.wrench_matrix`` (a soft contact's column per unit moment
    ``tau``), ``soft`` the soft contacts' indices ``(s,)``; ``mu``, ``gamma`` are per contact.
    """

    def __init__(self, g: Grasp, model: Model) -> None:
        self.g, self.model, self.m = g, model, g.m
        # per contact (a grasp stores a number as a float: np.full is cheaper than the broadcast)
        mu, torsion = g.mu, g.torsion
        self.mu = np.full(g.m, mu) if isinstance(mu, float) else np.asarray(mu, dtype=float)
        self.gamma = (
            np.full(g.m, torsion) if isinstance(torsion, float) else np.asarray(torsion, float)
        )
        self.G, self.soft = contact_model.grasp_wrench_matrix(g, model, self.gamma)
        self.n_x = 3 * g.m + len(self.soft)  # forces, then one moment per soft contact

    @property
    def metric(self) -> contact_model.Metric:
        return self.model.metric

    @property
    def rule(self) -> contact_model.MetricRule:
        return self.model.rule

    @property
    def structure(self) -> tuple[Hashable, ...]:
        """What fixes the fast path's conic structure besides the program: m and the soft set."""
        return (self.m, tuple(int(i) for i in self.soft))

    def moment_factor(self) -> np.ndarray:
        """``tau_j / sigma_j = gamma_j / mu_j`` for the soft contacts (the fast path's scaling)."""
        return self.gamma[self.soft] / self.mu[self.soft]

    def scaled_G(self) -> np.ndarray:
        """``G`` in the fast path's variables ``(F, sigma)``: moment columns times ``gamma/mu``."""
        G = self.G.copy()
        G[:, 3 * self.m :] *= self.moment_factor()
        return G

    def moments(self, tau: np.ndarray) -> np.ndarray:
        """The moments ``(m,)`` of every contact from the soft ones' ``tau`` ``(s,)``."""
        out = np.zeros(self.m)
        out[self.soft] = tau
        return out


# --- conic data shared by the fast path ------------------------------------------------------


@lru_cache(maxsize=64)
def _zero_matrix(n: int) -> sp.csc_matrix:
    """The (empty) quadratic term ``P`` of a linear conic program with ``n`` variables."""
    return sp.csc_matrix((n, n))


class _Conic:
    """Assembles ``min 1/2 x'Px + q'x  s.t.  A x + s = b, s in K`` row block by row block.

    Variables are the ``3m`` contact forces, the ``s`` scaled moments ``sigma`` of the soft
    contacts, then ``extra`` scalars.  ``G`` is the wrench matrix in these variables.
    """

    def __init__(self, setup: _Setup, extra: int) -> None:
        self.setup, self.g, self.m = setup, setup.g, setup.m
        self.n_x = setup.n_x
        self.n_var = setup.n_x + extra
        self.G = setup.scaled_G()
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
        """``(mu_i <F_i, n_i> - s, <F_i, t1_i>, <F_i, t2_i>) in SOC(3)`` for a hard contact,
        ``(mu_i <F_i, n_i> - s, <F_i, t1_i>, <F_i, t2_i>, sigma_i) in SOC(4)`` for a soft one."""
        import clarabel

        g, m, soft = self.g, self.m, self.setup.soft
        rot = rotation_to_normal(g.normals)  # columns t1, t2, n
        block = np.zeros((m, 3, m, 3))
        idx = np.arange(m)
        block[idx, 0, idx] = -self.setup.mu[:, None] * g.normals
        block[idx, 1, idx] = -rot[:, :, 0]
        block[idx, 2, idx] = -rot[:, :, 1]
        sizes = np.full(m, 3)
        sizes[soft] = 4
        start = np.concatenate([[0], np.cumsum(sizes)[:-1]])  # each contact's first row
        rows = np.zeros((int(sizes.sum()), self.n_var))
        rows[(start[:, None] + np.arange(3)).ravel(), : 3 * m] = block.reshape(3 * m, 3 * m)
        rows[start[soft] + 3, 3 * m + np.arange(len(soft))] = -1.0
        if slack is not None:
            rows[start, slack] = 1.0
        self.rows.append(rows)
        self.rhs.append(np.zeros(len(rows)))
        self.cones.extend(clarabel.SecondOrderConeT(int(k)) for k in sizes)

    def normal_sum(self) -> np.ndarray:
        """The row ``sum_i <F_i, n_i>``."""
        row = np.zeros(self.n_var)
        row[: 3 * self.m] = self.g.normals.ravel()
        return row

    def normal_rows(self) -> np.ndarray:
        """The rows ``<F_i, n_i>``, one per contact ``(m, n_var)``."""
        rows = np.zeros((self.m, self.n_var))
        idx = np.arange(self.m)
        rows[idx[:, None], 3 * idx[:, None] + np.arange(3)] = self.g.normals
        return rows

    def normalisation(self, rule: contact_model.MetricRule, with_origin: bool = False) -> int:
        """The metric's constraint on the normal forces (``MetricRule.normalise``); returns its
        number of rows."""
        return int(rule.normalise(self, with_origin))

    def total_normal(self, with_origin: bool) -> int:
        """``sum_i <F_i, n_i> = 1`` (``<= 1`` with the origin): one row."""
        self.add("nonneg" if with_origin else "zero", self.normal_sum(), 1.0)
        return 1

    def each_normal(self) -> int:
        """``<F_i, n_i> <= 1`` for every ``i`` (the cones give ``>= 0``): ``m`` rows."""
        self.add("nonneg", self.normal_rows(), np.ones(self.m))
        return self.m

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The forces ``(m, 3)`` and the moments ``tau`` ``(m,)`` of a solution vector."""
        k = 3 * self.m
        forces = np.asarray(x[:k], dtype=float).reshape(self.m, 3)
        if self.n_x == k:
            return forces, np.zeros(self.m)
        sigma = np.asarray(x[k : self.n_x], dtype=float)
        return forces, self.setup.moments(self.setup.moment_factor() * sigma)

    def solve(
        self, q: np.ndarray, key: tuple[Hashable, ...] | None = None
    ) -> tuple[str, bool, np.ndarray, np.ndarray, tuple[str, ...]]:
        """Solve with ``SETTINGS``, then with each of ``RETRY_SETTINGS`` until it is "Solved".

        With a ``key`` naming the program's structure, the first attempt reuses a persistent
        Clarabel solver for that structure (``A`` stored dense, so its sparsity never changes)
        and only updates ``q``, ``A`` and ``b``: no new set-up or symbolic factorisation.  The
        key is completed here with the grasp's ``_Setup.structure`` (``m`` and the soft
        contacts); the caller names the program and its metric-dependent rows.
        Returns ``(status, ok, x, z, attempts)``.
        """
        import clarabel

        dense = np.vstack(self.rows)
        b = np.concatenate(self.rhs)
        P = _zero_matrix(self.n_var)
        q = np.asarray(q, dtype=float)
        if key is not None:
            key = key + self.setup.structure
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


# --- the cvxpy path ----------------------------------------------------------------------------


def _cvxpy_solve(problem: cp.Problem) -> tuple[str, bool, tuple[str, ...]]:
    """Solve with ``SETTINGS``, then with each of ``RETRY_SETTINGS`` until it is optimal (or
    infeasible), as the fast path does.  Returns ``(status, ok, attempts)``.

    (The retries matter for soft fingers: about 2% of their distance programs end
    ``optimal_inaccurate`` at 1e-9, while hard contacts' all end optimal; a retry at
    Clarabel's defaults is then optimal.)
    """
    import cvxpy as cp

    attempts = []
    for options in (SETTINGS,) + tuple(RETRY_SETTINGS):
        try:
            problem.solve(solver=cp.CLARABEL, **options)
            status = str(problem.status)
        except cp.error.SolverError as exc:
            status = f"solver_error: {exc}"
        attempts.append(status)
        if status in (cp.OPTIMAL, cp.INFEASIBLE):
            break
    return status, status == cp.OPTIMAL, tuple(attempts)


class _CvxpyModel:
    """The readable model: variables ``F`` ``(m, 3)`` and the soft moments ``tau`` ``(s,)``."""

    def __init__(self, setup: _Setup) -> None:
        import cvxpy as cp

        self.setup = setup
        self.F = cp.Variable((setup.m, 3))
        moments = setup.n_x - 3 * setup.m  # x = (F, tau): one moment per soft contact
        self.tau = cp.Variable(moments) if moments else None

    def wrench(self, G: np.ndarray | None = None) -> cp.Expression:
        """``G x`` (``G`` the setup's unless given, e.g. with rescaled torque rows)."""
        import cvxpy as cp

        G = self.setup.G if G is None else G
        if self.tau is None:
            return G @ cp.vec(self.F, order="C")
        k = 3 * self.setup.m
        return G[:, :k] @ cp.vec(self.F, order="C") + G[:, k:] @ self.tau

    def cones(self, slack: cp.Variable | None = None) -> list[cp.Constraint]:
        """``||F_t|| <= mu_i F_n - s`` (hard) and ``||(F_t, (mu_i / gamma_i) tau_i)|| <= mu_i F_n
        - s`` (soft: ``|F_t|^2 / mu_i^2 + tau_i^2 / gamma_i^2 <= F_n^2`` at ``s = 0``), ``s`` the
        margin (or none)."""
        import cvxpy as cp

        g, setup = self.setup.g, self.setup
        position = {int(i): j for j, i in enumerate(setup.soft)}
        scalar_mu = not isinstance(g.mu, np.ndarray)
        cons: list[cp.Constraint] = []
        for i in range(g.m):
            n = g.normals[i]
            mu = g.mu if scalar_mu else setup.mu[i]
            tangential = self.F[i] - (self.F[i] @ n) * n
            rhs = mu * (self.F[i] @ n) if slack is None else mu * (self.F[i] @ n) - slack
            if i in position and self.tau is not None:
                # (mu_i F_n - s, F_t in an orthonormal basis of n_i's plane, (mu_i / gamma_i)
                # tau_i) in SOC(4); the basis is the SVD's, not the fast path's R(n_i).  (With
                # the 3-vector F_t stacked on tau_i, Clarabel ended 1 solve in 12 inexact.)
                j = position[i]
                plane = np.linalg.svd(n[None, :])[2][1:]  # (2, 3), rows orthogonal to n
                moment = (setup.mu[i] / setup.gamma[i]) * self.tau[j : j + 1]
                cons.append(cp.SOC(rhs, cp.hstack([plane @ self.F[i], moment])))
            else:
                cons.append(cp.norm(tangential) <= rhs)
        return cons

    def normalisation(self, rule: contact_model.MetricRule, with_origin: bool = False) -> Any:
        """The metric's constraint on the normal forces (``MetricRule.normalise``)."""
        return rule.normalise(self, with_origin)

    def total_normal(self, with_origin: bool) -> Any:
        """``sum_i <F_i, n_i> = 1`` (``<= 1`` with the origin)."""
        g = self.setup.g
        total = sum(self.F[i] @ g.normals[i] for i in range(g.m))
        return total <= 1 if with_origin else total == 1

    def each_normal(self) -> Any:
        """``<F_i, n_i> <= 1`` for every contact."""
        import cvxpy as cp

        g = self.setup.g
        return cp.sum(cp.multiply(self.F, g.normals), axis=1) <= 1

    def solution(self) -> tuple[np.ndarray, np.ndarray]:
        """The forces and the moments ``(m,)`` after an optimal solve."""
        forces = np.asarray(_solved(self.F), dtype=float)
        tau = np.zeros(0) if self.tau is None else np.asarray(_solved(self.tau), dtype=float)
        return forces, self.setup.moments(tau.ravel())


def _solved(variable: cp.Variable) -> np.ndarray:
    """The value of a cvxpy variable after an optimal solve (cvxpy types it as optional)."""
    value = variable.value
    assert value is not None  # only read when the solve was optimal
    return value


# --- the programs ------------------------------------------------------------------------------


def support_function(
    g: Grasp,
    u: npt.ArrayLike,
    path: SolverPath = "fast",
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
) -> SocpResult:
    """``h(u) = max <u, G x>`` over the model's set (checks the closed forms of ``model``).

    L1: ``h_S(u) = max_i h_i(u)`` over ``sum <F_i, n_i> = 1`` (Lemma 3.5 for hard contacts);
    Linf: ``h_inf(u) = sum_i max(0, h_i(u))`` over ``<F_i, n_i> <= 1`` (0 when every
    ``h_i <= 0``: the unsigned support function of ``S_inf``, not the signed extension).
    ``dual`` holds the normalisation's multipliers: one for L1 (``= h_S(u)``), one per contact
    for Linf (``= max(0, h_i(u))``).  ``extra["moments"]``: see ``SocpResult``.
    """
    g = _check(g, path)
    u = _vector(u, "u", 6)
    setup = _Setup(g, contact_model.model_from_keywords(metric, torque_scale))
    if path == "cvxpy":
        import cvxpy as cp

        mod = _CvxpyModel(setup)
        cons = mod.cones() + [mod.normalisation(setup.rule)]
        c = setup.G.T @ u  # <u, G x> = <G^T u, x>
        objective = c[: 3 * g.m] @ cp.vec(mod.F, order="C")
        if mod.tau is not None:
            objective = objective + c[3 * g.m :] @ mod.tau
        problem = cp.Problem(cp.Maximize(objective), cons)
        status, ok, attempts = _cvxpy_solve(problem)
        if not ok:
            return SocpResult(None, status, False, None, None, path, attempts=attempts)
        forces, moments = mod.solution()
        dual = np.atleast_1d(cons[-1].dual_value).astype(float)
        return SocpResult(
            float(problem.value), status, ok, forces, dual, path, {"moments": moments}, attempts
        )
    conic = _Conic(setup, extra=0)
    rows = conic.normalisation(setup.rule)
    conic.friction_cones()
    status, ok, x, z, attempts = conic.solve(-(conic.G.T @ u), key=("support", setup.metric))
    if not ok:
        return SocpResult(None, status, False, None, None, path, attempts=attempts)
    forces, moments = conic.split(x)
    return SocpResult(
        float(u @ (conic.G @ x[: conic.n_x])),
        status,
        ok,
        forces,
        z[:rows],
        path,
        {"moments": moments},
        attempts,
    )


def _distance(setup: _Setup, w: np.ndarray, with_origin: bool, path: SolverPath) -> SocpResult:
    """``min t``: ``(t, G x - w) in SOC(7)``, ``x`` in the cones, normalised by the metric.

    L1: ``sum <F_i, n_i> = 1``, and with ``with_origin`` ``<= 1`` instead (the distance to
    ``W = conv({0} ∪ S)``); Linf: ``<F_i, n_i> <= 1`` (``S_inf`` holds the origin already, so
    ``with_origin`` changes nothing).

    ``dual`` is the unit vector of the SOC multiplier's vector part: the separating direction
    ``u`` with ``h(u) = <u, w> - dist`` (more accurate than the direction of the residual).
    """
    metric = setup.metric
    with_origin = with_origin and not setup.rule.holds_origin
    if path == "cvxpy":
        import cvxpy as cp

        mod = _CvxpyModel(setup)
        t = cp.Variable()
        ball = cp.SOC(t, mod.wrench() - w)
        cons = mod.cones() + [mod.normalisation(setup.rule, with_origin), ball]
        problem = cp.Problem(cp.Minimize(t), cons)
        status, ok, attempts = _cvxpy_solve(problem)
        if not ok:
            return SocpResult(None, status, False, None, None, path, attempts=attempts)
        forces, moments = mod.solution()
        multiplier = np.asarray(ball.dual_value[1], dtype=float).ravel()
        point = mod.setup.G @ np.concatenate([forces.ravel(), moments[setup.soft]])
    else:
        conic = _Conic(setup, extra=1)
        k = conic.n_x  # the variable t
        rows = conic.normalisation(setup.rule, with_origin)
        a = np.zeros((7, conic.n_var))
        a[0, k] = -1.0
        a[1:, :k] = -conic.G
        conic.add("soc", a, np.concatenate([[0.0], -w]))
        conic.friction_cones()
        q = np.zeros(conic.n_var)
        q[k] = 1.0
        status, ok, x, z, attempts = conic.solve(q, key=("distance", metric, with_origin))
        if not ok:
            return SocpResult(None, status, False, None, None, path, attempts=attempts)
        forces, moments = conic.split(x)
        multiplier = z[rows + 1 : rows + 7]
        point = conic.G @ x[:k]
    dist = float(np.linalg.norm(point - w))
    size = np.linalg.norm(multiplier)
    direction = multiplier / size if size > 0 else None
    extra = {"point": point, "moments": moments, "set": metric}
    return SocpResult(dist, status, True, forces, direction, path, extra, attempts)


def distance_to_wrench_set(
    g: Grasp, path: SolverPath = "fast", *, metric: Any = "L1", torque_scale: Any = 1.0
) -> SocpResult:
    """``dist(0, S) = min ||G x||`` over the L1 set ``S``; ``q = -dist`` when ``q <= 0``.

    ``extra["point"] = G x`` is a point of ``S`` (so ``q >= -|G x|``); ``dual`` is the unit
    separating direction from the SOC multiplier: ``h_S(dual)``, evaluated in closed form,
    bounds ``q`` from above (``= -dist`` at the optimum).

    ``metric="Linf"`` returns the same number, the distance to the **L1** set under the given
    ``torque_scale`` (``extra["set"]`` says ``"L1"``): ``S_inf`` always holds the origin, so
    ``dist(0, S_inf) = 0`` says nothing, whereas the signed Linf quality is ``q_1`` when
    ``q_1 <= 0`` (``model.signed_support``), i.e. ``-dist(0, S)`` here.  Force closure does not
    depend on the metric (``Q_inf > 0`` iff ``Q_1 > 0``).  At the optimum every ``h_i(dual)``
    is at most ``-dist < 0``, so the signed Linf support at ``dual`` is ``-dist`` as well.  The
    distance from a wrench to ``S_inf`` itself is ``contains_wrench(g, w, metric="Linf")``.
    """
    g = _check(g, path)
    model = contact_model.model_from_keywords(metric, torque_scale)
    return _distance(_Setup(g, model.l1), np.zeros(6), False, path)


def contains_wrench(
    g: Grasp,
    w: npt.ArrayLike,
    with_origin: bool = False,
    path: SolverPath = "fast",
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
) -> SocpResult:
    """Is ``w`` in the model's set (``with_origin``: in ``conv({0} ∪ set)``)?  By ``min ||G x -
    w||``.

    L1: ``S`` (or ``W = conv({0} ∪ S)``); Linf: ``S_inf``, which holds the origin already
    (``with_origin`` changes nothing).  ``value`` is the distance from ``w`` to that set.
    ``extra["contained"]`` is True when the distance is at most ``MEMBERSHIP_TOL``, False
    beyond it, ``None`` when the solver did not succeed.  ``dual`` is the unit separating
    direction ``u``: ``h(u) = <u, w> - dist`` at the optimum, ``h`` the set's support function.
    """
    g = _check(g, path)
    w = _vector(w, "w", 6)
    setup = _Setup(g, contact_model.model_from_keywords(metric, torque_scale))
    res = _distance(setup, w, validate.flag("with_origin", with_origin), path)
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


def ray_length(
    g: Grasp,
    u: npt.ArrayLike,
    path: SolverPath = "fast",
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
) -> SocpResult:
    """``rho(u) = max {t : t u in conv({0} ∪ S)}``; for a unit ``u``, ``Q <= rho(u)``.

    Linf: ``max {t : t u in S_inf}`` (``<F_i, n_i> <= 1`` each), and ``Q_inf <= rho(u)``.
    """
    g = _check(g, path)
    u = _vector(u, "u", 6, nonzero=True)
    setup = _Setup(g, contact_model.model_from_keywords(metric, torque_scale))
    if path == "cvxpy":
        import cvxpy as cp

        mod = _CvxpyModel(setup)
        t = cp.Variable()
        cons = mod.cones() + [mod.wrench() == t * u, mod.normalisation(setup.rule, True)]
        problem = cp.Problem(cp.Maximize(t), cons)
        status, ok, attempts = _cvxpy_solve(problem)
        if not ok:
            return SocpResult(None, status, False, None, None, path, attempts=attempts)
        forces, moments = mod.solution()
        return SocpResult(
            float(_solved(t)), status, ok, forces, None, path, {"moments": moments}, attempts
        )
    conic = _Conic(setup, extra=1)
    k = conic.n_x
    a = np.zeros((6, conic.n_var))
    a[:, :k] = conic.G
    a[:, k] = -u
    conic.add("zero", a, np.zeros(6))
    conic.normalisation(setup.rule, with_origin=True)
    conic.friction_cones()
    q = np.zeros(conic.n_var)
    q[k] = -1.0
    status, ok, x, _, attempts = conic.solve(q, key=("ray", setup.metric))
    if not ok:
        return SocpResult(None, status, False, None, None, path, attempts=attempts)
    forces, moments = conic.split(x)
    return SocpResult(float(x[k]), status, ok, forces, None, path, {"moments": moments}, attempts)


def grasp_matrix_rank(g: Grasp, *, metric: Any = "L1", torque_scale: Any = 1.0) -> int:
    """``rank G`` of the model's wrench matrix (``model.wrench_matrix``: with a column per soft
    finger's moment), singular values below ``RANK_TOL`` of the largest counted as zero.

    The metric does not enter; the torque scale multiplies rows, which leaves the rank alone
    (it is accepted so that the rank is taken of exactly the matrix the programs use).
    """
    g = _check(g, "fast")
    setup = _Setup(g, contact_model.model_from_keywords(metric, torque_scale))
    sv = np.linalg.svd(setup.G, compute_uv=False)
    return int(np.sum(sv > RANK_TOL * sv[0]))


def force_closure_margin(
    g: Grasp, path: SolverPath = "fast", *, metric: Any = "L1", torque_scale: Any = 1.0
) -> SocpResult:
    """The force-closure margin: ``max s`` with ``G x = 0`` and ``sum <F_i, n_i> = 1`` in cones
    shrunk by ``s``: ``||F_i - <F_i, n_i> n_i|| <= mu_i <F_i, n_i> - s`` for a hard contact,
    ``||(F_i - <F_i, n_i> n_i, (mu_i / gamma_i) tau_i)|| <= mu_i <F_i, n_i> - s`` for a soft one.

    With ``rank G`` (``grasp_matrix_rank``, soft columns included) it decides the sign of ``q``
    (``extra["sign"]``): ``s > 0`` and rank 6: internal forces strictly inside the cones, force
    closure, ``q > 0``; ``s > 0`` with rank < 6: the origin is in the flat ``S``, ``q = 0``;
    ``s < 0`` or an infeasible program: the origin is not in ``S``, ``q < 0``.  ``|s| <=
    MARGIN_TOL`` or a failed solve: ``"undecided"``.  ``forces`` (and ``extra["moments"]``) are
    the internal forces (a certificate of force closure when ``s > 0``).

    Force closure is a property of the cones and ``G`` alone: the program is the same for both
    metrics (``metric`` is validated, then unused), and ``G x = 0`` does not change when the
    torque rows are scaled, so the margin does not depend on ``torque_scale`` either.
    """
    g = _check(g, path)
    setup = _Setup(g, contact_model.model_from_keywords(metric, torque_scale))
    G = setup.G
    sv = np.linalg.svd(G, compute_uv=False)
    rank = int(np.sum(sv > RANK_TOL * sv[0]))
    # G x = 0 is unchanged by scaling its torque rows: bring them to the forces' scale when the
    # contacts are very far from (or very near) the centre, so the solver stays well conditioned
    reach = float(np.max(np.linalg.norm(g.offsets, axis=1))) * setup.model.torque_scale
    if reach > 1e3 or 0 < reach < 1e-3:
        G = G.copy()
        G[3:] /= reach
    if path == "cvxpy":
        import cvxpy as cp

        mod = _CvxpyModel(setup)
        s = cp.Variable()
        cons = mod.cones(slack=s) + [mod.wrench(G) == 0, mod.total_normal(False)]
        problem = cp.Problem(cp.Maximize(s), cons)
        status, ok, attempts = _cvxpy_solve(problem)
        infeasible = status == cp.INFEASIBLE
        value = float(_solved(s)) if ok else None
        forces, moments = mod.solution() if ok else (None, None)
    else:
        conic = _Conic(setup, extra=1)
        k = conic.n_x
        G = G.copy()
        G[:, 3 * setup.m :] *= setup.moment_factor()
        a = np.zeros((7, conic.n_var))
        a[:6, :k] = G
        a[6] = conic.normal_sum()
        conic.add("zero", a, np.concatenate([np.zeros(6), [1.0]]))
        conic.friction_cones(slack=k)
        q = np.zeros(conic.n_var)
        q[k] = -1.0
        status, ok, x, _, attempts = conic.solve(q, key=("margin",))
        infeasible = status == "PrimalInfeasible"
        value = float(x[k]) if ok else None
        forces, moments = conic.split(x) if ok else (None, None)
    if infeasible:
        sign = "negative"
    elif not ok or value is None or abs(value) <= MARGIN_TOL:
        sign = "undecided"
    elif value < 0:
        sign = "negative"
    else:
        sign = "positive" if rank == 6 else "zero"
    extra: dict[str, Any] = {"rank": rank, "sign": sign}
    if moments is not None:
        extra["moments"] = moments
    return SocpResult(value, status, ok, forces, None, path, extra, attempts)


def _atoms(
    g: Grasp, contact: npt.ArrayLike, angle: npt.ArrayLike, elevation: npt.ArrayLike | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Validated atom labels: contact indices, azimuths and (optional) elevations, each ``(k,)``."""
    idx, angle = validate.number("contact", contact), validate.number("angle", angle)
    if idx.ndim != 1 or np.any(idx != np.round(idx)) or np.any((idx < 0) | (idx >= g.m)):
        raise InvalidArgumentError("contact", f"must be a list of contact indices in [0, {g.m})")
    if angle.shape != idx.shape:
        raise InvalidArgumentError(
            "angle", f"must be one angle per contact index, got shape {angle.shape}"
        )
    el = None
    if elevation is not None:
        el = validate.number("elevation", elevation)
        if el.shape != idx.shape:
            raise InvalidArgumentError(
                "elevation", f"must be one elevation per contact index, got shape {el.shape}"
            )
    return idx.astype(int), angle, el


def _frames(g: Grasp, model: Model) -> contact_model.Frames:
    batch = g.as_batch()
    contact_model.check_scale(batch, model)
    return contact_model.frames_of(batch, model)


def circle_wrenches(
    g: Grasp,
    contact: npt.ArrayLike,
    angle: npt.ArrayLike,
    elevation: npt.ArrayLike | None = None,
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
) -> np.ndarray:
    """``w_i(n_i + mu_i (cos a t1_i + sin a t2_i))``: points of the set on the friction circles.

    One wrench ``(k, 6)`` per pair of a contact index and an angle ``(k,)``, under the torque
    scale: ``(f, lambda (c_i - z) x f)``.  With ``elevation`` ``theta`` ``(k,)`` (soft fingers),
    the points of ``W_i``'s boundary ``e_i + mu_i sin theta (cos a T1_i + sin a T2_i) + gamma_i
    cos theta T3_i`` (a moment ``tau = gamma_i cos theta`` about ``n_i``; ``theta = pi / 2`` is
    the friction circle): the atoms of ``model.atom_points``, the evidence convention of
    ``bracket`` and ``certify``.  At a hard contact such a point lies inside the disc, still in
    ``W_i``.  Every ``W_i`` lies in ``S`` and in ``S_inf``, so the points do not depend on the
    metric (it is validated only).
    """
    g = _check(g, "fast")
    model = contact_model.model_from_keywords(metric, torque_scale)
    idx, angle, el = _atoms(g, contact, angle, elevation)
    return contact_model.atom_points(_frames(g, model), idx, angle, el)


def contains_ball(
    g: Grasp,
    r: float,
    points: npt.ArrayLike,
    contact: npt.ArrayLike | None = None,
    angle: Any = None,
    path: SolverPath = "fast",
    *,
    elevation: Any = None,
    group: Any = None,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
) -> SocpResult:
    """Certified ``B(0, r) ⊆ conv(points) ⊆ S`` (the model's set), hence ``Q >= r``.

    Each point is first shown to lie in the set: in closed form when it is given as atoms
    (``contact`` index, ``angle`` and for soft fingers ``elevation``: ``circle_wrenches``
    under the same ``torque_scale``; with Linf, ``group`` sums the atoms of each group, one
    atom per contact at most, as in ``model.evidence_points``; the point must equal that to
    1e-12), otherwise by SOCP membership (``contains_wrench`` with the same ``metric`` and
    ``torque_scale``).  Then Qhull's facets of the points give the inscribed radius about the
    origin.  ``value`` is that radius; ``extra["contained"]`` is True when every point is a
    member and the radius is ``>= r``, None when a membership or the hull could not be
    decided.  Linf: ``S_inf`` and ``Q_inf >= r``.
    """
    g = _check(g, path)
    model = contact_model.model_from_keywords(metric, torque_scale)
    pts = validate.number("points", points)
    if pts.ndim != 2 or pts.shape[1] != 6 or pts.shape[0] < 7:
        raise InvalidArgumentError(
            "points", f"need at least 7 finite points of R^6, got shape {pts.shape}"
        )
    members = np.zeros(len(pts), dtype=bool)
    statuses: list[str] = []
    if contact is not None:
        idx, angle, el = _atoms(g, contact, angle, elevation)
        labels = None
        if group is not None:
            labels = validate.number("group", group)
            if (
                not model.rule.grouped
                or labels.shape != idx.shape
                or np.any(labels != np.round(labels))
            ):
                raise InvalidArgumentError(
                    "group", "goes with metric='Linf': one integer group per contact index"
                )
        try:
            grouped = None if labels is None else labels.astype(np.int64)
            exact = contact_model.evidence_points(_frames(g, model), idx, angle, el, grouped)
        except ValueError as exc:  # a group repeats a contact, or a group index is bad
            raise InvalidArgumentError("group", str(exc)) from None
        if exact.shape != pts.shape:
            raise InvalidArgumentError(
                "contact", f"must label each of the {len(pts)} points, got {len(exact)}"
            )
        scale = 1.0 + np.linalg.norm(pts, axis=1)
        members = np.linalg.norm(exact - pts, axis=1) <= 1e-12 * scale
    for k in np.flatnonzero(~members):
        res = contains_wrench(g, pts[k], path=path, metric=model)
        statuses.append(res.status)
        if res.extra["contained"] is None:
            return SocpResult(
                None, res.status, False, None, None, path, {"contained": None, "members": members}
            )
        members[k] = res.extra["contained"]
    try:
        found = qhull.supporting(pts)  # the one Qhull wrapper: exact options, checked facets
    except HullError as exc:
        found, failure = None, str(exc).splitlines()[0] if str(exc) else "Qhull error"
    else:
        failure = "flat point set" if found is None else ""
    if found is None:
        return SocpResult(
            None,
            f"qhull: {failure}",
            False,
            None,
            None,
            path,
            {"contained": None, "members": members},
        )
    radius = float(np.min(found[0]))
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
