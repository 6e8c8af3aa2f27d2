"""The cvxpy back-end: every program as a readable cvxpy model solved by Clarabel (the reference).

Its variables are the forces ``F`` ``(m, 3)`` and the soft fingers' moments ``tau`` themselves
(the fast path scales them); each contact's cone is written in an orthonormal basis of its
normal's plane from the SVD, not the fast path's ``R(n_i)``: the two paths share no code beyond
``GraspSetup``, so their agreement means something.  A handle is the cvxpy constraint.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .program import RETRY_SETTINGS, SETTINGS, Outcome, Program, SolverPath
from .setup import GraspSetup

if TYPE_CHECKING:
    import cvxpy as cp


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


class CvxpyProgram(Program):
    """The readable model: variables ``F`` ``(m, 3)``, the soft moments ``tau`` ``(s,)`` and the
    ``extra`` scalars."""

    path: SolverPath = "cvxpy"

    def __init__(self, setup: GraspSetup, extra: int) -> None:
        import cvxpy as cp

        super().__init__(setup, extra)
        self.F = cp.Variable((setup.m, 3))
        moments = setup.n_x - 3 * setup.m  # x = (F, tau): one moment per soft contact
        self.tau = cp.Variable(moments) if moments else None
        self.t = [cp.Variable() for _ in range(extra)]
        self.constraints: list[Any] = []
        self.objective: Any = None
        self.problem: Any = None

    def wrench_of(self, G: np.ndarray | None = None) -> cp.Expression:
        """``G x`` (``G`` the setup's unless given, e.g. with rescaled torque rows)."""
        import cvxpy as cp

        G = self.setup.G if G is None else G
        if self.tau is None:
            return G @ cp.vec(self.F, order="C")
        k = 3 * self.setup.m
        return G[:, :k] @ cp.vec(self.F, order="C") + G[:, k:] @ self.tau

    def cone_list(self, slack: cp.Variable | None = None) -> list[cp.Constraint]:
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

    def total_normal(self, with_origin: bool) -> Any:
        g = self.setup.g
        total = sum(self.F[i] @ g.normals[i] for i in range(g.m))
        con = total <= 1 if with_origin else total == 1
        self.constraints.append(con)
        return con

    def each_normal(self) -> Any:
        import cvxpy as cp

        g = self.setup.g
        con = cp.sum(cp.multiply(self.F, g.normals), axis=1) <= 1
        self.constraints.append(con)
        return con

    def cones(self, slack: int | None = None) -> None:
        self.constraints.extend(self.cone_list(None if slack is None else self.t[slack]))

    def distance_ball(self, t: int, w: np.ndarray) -> Any:
        import cvxpy as cp

        ball = cp.SOC(self.t[t], self.wrench_of() - w)
        self.constraints.append(ball)
        return ball

    def along(self, t: int, u: np.ndarray) -> None:
        self.constraints.append(self.wrench_of() == self.t[t] * u)

    def balanced(self, G: np.ndarray) -> None:
        self.constraints.append(self.wrench_of(G) == 0)
        self.total_normal(False)

    def maximise_wrench(self, u: np.ndarray) -> None:
        import cvxpy as cp

        c = self.setup.G.T @ u  # <u, G x> = <G^T u, x>
        k = 3 * self.setup.m
        objective = c[:k] @ cp.vec(self.F, order="C")
        if self.tau is not None:
            objective = objective + c[k:] @ self.tau
        self.objective = cp.Maximize(objective)

    def minimise(self, t: int) -> None:
        import cvxpy as cp

        self.objective = cp.Minimize(self.t[t])

    def maximise(self, t: int) -> None:
        import cvxpy as cp

        self.objective = cp.Maximize(self.t[t])

    def solve(self, key: tuple[Any, ...] | None = None) -> Outcome:
        import cvxpy as cp

        self.problem = cp.Problem(self.objective, self.constraints)
        status, ok, attempts = _cvxpy_solve(self.problem)
        return Outcome(status, ok, status == cp.INFEASIBLE, attempts)

    def objective_value(self) -> float:
        return float(self.problem.value)

    def scalar(self, t: int) -> float:
        return float(_solved(self.t[t]))

    def solution(self) -> tuple[np.ndarray, np.ndarray]:
        """The forces and the moments ``(m,)`` after an optimal solve."""
        forces = np.asarray(_solved(self.F), dtype=float)
        tau = np.zeros(0) if self.tau is None else np.asarray(_solved(self.tau), dtype=float)
        return forces, self.setup.moments(tau.ravel())

    def wrench(self) -> np.ndarray:
        forces, moments = self.solution()
        return np.asarray(self.setup.G @ np.concatenate([forces.ravel(), moments[self.setup.soft]]))

    def dual(self, handle: Any) -> np.ndarray:
        return np.atleast_1d(handle.dual_value).astype(float)

    def ball_direction(self, handle: Any) -> np.ndarray:
        return np.asarray(handle.dual_value[1], dtype=float).ravel()


def _solved(variable: cp.Variable) -> np.ndarray:
    """The value of a cvxpy variable after an optimal solve (cvxpy types it as optional)."""
    value = variable.value
    assert value is not None  # only read when the solve was optimal
    return value
