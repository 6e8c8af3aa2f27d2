"""The fast back-end: every program handed to Clarabel's own API, its conic data assembled by numpy.

A persistent Clarabel solver per program structure and thread (``_persistent_solve``) takes new
data without a new set-up or symbolic factorisation; the retries (``RETRY_SETTINGS``) start
fresh solvers.
"""

from __future__ import annotations

import threading
from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from ..cones import rotation_to_normal
from .program import RETRY_SETTINGS, SETTINGS, Outcome, Program, SolverPath
from .setup import GraspSetup


@lru_cache(maxsize=64)
def _zero_matrix(n: int) -> sp.csc_matrix:
    """The (empty) quadratic term ``P`` of a linear conic program with ``n`` variables."""
    return sp.csc_matrix((n, n))


class FastProgram(Program):
    """Assembles ``min 1/2 x'Px + q'x  s.t.  A x + s = b, s in K`` row block by row block.

    Variables are the ``3m`` contact forces, the ``s`` scaled moments ``sigma`` of the soft
    contacts (``sigma_i = (mu_i / gamma_i) tau_i``: the cone ``(mu_i <F_i, n_i>, <F_i, t1_i>,
    <F_i, t2_i>, sigma_i) in SOC(4)`` has no large coefficient when ``gamma_i`` is small), then
    the ``extra`` scalars.  ``G`` is the wrench matrix in these variables.  A handle is the
    ``(first, last + 1)`` rows of a constraint.
    """

    path: SolverPath = "fast"

    def __init__(self, setup: GraspSetup, extra: int) -> None:
        super().__init__(setup, extra)
        self.g, self.m = setup.g, setup.m
        self.n_x = setup.n_x
        self.n_var = setup.n_x + extra
        self.G = setup.scaled_G()
        self.rows: list[np.ndarray] = []
        self.rhs: list[np.ndarray] = []
        self.cones_: list[Any] = []  # clarabel's cone objects
        self.n_rows = 0
        self.q = np.zeros(self.n_var)
        self.objective: tuple[str, Any] = ("none", None)
        self.x = self.z = np.zeros(0)

    def add(
        self, kind: Literal["zero", "nonneg", "soc"], a: np.ndarray, b: npt.ArrayLike
    ) -> tuple[int, int]:
        import clarabel

        self.rows.append(np.atleast_2d(a))
        self.rhs.append(np.atleast_1d(b))
        size = self.rows[-1].shape[0]
        self.cones_.append(
            {
                "zero": clarabel.ZeroConeT,
                "nonneg": clarabel.NonnegativeConeT,
                "soc": clarabel.SecondOrderConeT,
            }[kind](size)
        )
        start = self.n_rows
        self.n_rows += size
        return start, self.n_rows

    def cones(self, slack: int | None = None) -> None:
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
            rows[start, self.n_x + slack] = 1.0
        self.rows.append(rows)
        self.rhs.append(np.zeros(len(rows)))
        self.cones_.extend(clarabel.SecondOrderConeT(int(k)) for k in sizes)
        self.n_rows += len(rows)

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

    def total_normal(self, with_origin: bool) -> tuple[int, int]:
        return self.add("nonneg" if with_origin else "zero", self.normal_sum(), 1.0)

    def each_normal(self) -> tuple[int, int]:
        return self.add("nonneg", self.normal_rows(), np.ones(self.m))

    def distance_ball(self, t: int, w: np.ndarray) -> tuple[int, int]:
        a = np.zeros((7, self.n_var))
        a[0, self.n_x + t] = -1.0
        a[1:, : self.n_x] = -self.G
        return self.add("soc", a, np.concatenate([[0.0], -w]))

    def along(self, t: int, u: np.ndarray) -> None:
        a = np.zeros((6, self.n_var))
        a[:, : self.n_x] = self.G
        a[:, self.n_x + t] = -u
        self.add("zero", a, np.zeros(6))

    def balanced(self, G: np.ndarray) -> None:
        G = G.copy()  # in the variables (F, sigma)
        G[:, 3 * self.m :] *= self.setup.moment_factor()
        a = np.zeros((7, self.n_var))
        a[:6, : self.n_x] = G
        a[6] = self.normal_sum()
        self.add("zero", a, np.concatenate([np.zeros(6), [1.0]]))

    def maximise_wrench(self, u: np.ndarray) -> None:
        self.q = -(self.G.T @ u)  # <u, G x> = <G^T u, x>
        self.objective = ("wrench", u)

    def minimise(self, t: int) -> None:
        self.q = np.zeros(self.n_var)
        self.q[self.n_x + t] = 1.0
        self.objective = ("scalar", t)

    def maximise(self, t: int) -> None:
        self.q = np.zeros(self.n_var)
        self.q[self.n_x + t] = -1.0
        self.objective = ("scalar", t)

    def solve(self, key: tuple[Hashable, ...] | None = None) -> Outcome:
        """Solve with ``SETTINGS``, then with each of ``RETRY_SETTINGS`` until it is "Solved".

        With a ``key`` naming the program's structure, the first attempt reuses a persistent
        Clarabel solver for that structure (``A`` stored dense, so its sparsity never changes)
        and only updates ``q``, ``A`` and ``b``: no new set-up or symbolic factorisation.  The
        key is completed here with the grasp's ``GraspSetup.structure`` (``m`` and the soft
        contacts); the caller names the program and its metric-dependent rows.
        """
        import clarabel

        dense = np.vstack(self.rows)
        b = np.concatenate(self.rhs)
        P = _zero_matrix(self.n_var)
        q = np.asarray(self.q, dtype=float)
        if key is not None:
            key = key + self.setup.structure
        attempts = []
        for k, options in enumerate((SETTINGS,) + tuple(RETRY_SETTINGS)):
            if k == 0 and key is not None:
                solution = _persistent_solve(key, P, q, dense, b, self.cones_)
            else:
                solution = clarabel.DefaultSolver(
                    P, q, _csc(dense), b, self.cones_, settings_of(options)
                ).solve()
            status = str(solution.status).split(".")[-1]
            attempts.append(status)
            if status in ("Solved", "PrimalInfeasible"):
                break
        self.x, self.z = np.asarray(solution.x), np.asarray(solution.z)
        return Outcome(status, status == "Solved", status == "PrimalInfeasible", tuple(attempts))

    def objective_value(self) -> float:
        kind, value = self.objective
        if kind == "wrench":
            return float(value @ (self.G @ self.x[: self.n_x]))
        return self.scalar(int(value))

    def scalar(self, t: int) -> float:
        return float(self.x[self.n_x + t])

    def solution(self) -> tuple[np.ndarray, np.ndarray]:
        """The forces ``(m, 3)`` and the moments ``tau`` ``(m,)`` of the solution vector."""
        k = 3 * self.m
        forces = np.asarray(self.x[:k], dtype=float).reshape(self.m, 3)
        sigma = np.asarray(self.x[k : self.n_x], dtype=float)
        return forces, self.setup.moments(self.setup.moment_factor() * sigma)

    def wrench(self) -> np.ndarray:
        return np.asarray(self.G @ self.x[: self.n_x])

    def dual(self, handle: tuple[int, int]) -> np.ndarray:
        return np.asarray(self.z[handle[0] : handle[1]])

    def ball_direction(self, handle: tuple[int, int]) -> np.ndarray:
        return np.asarray(self.z[handle[0] + 1 : handle[1]])


def settings_of(options: Mapping[str, Any], persistent: bool = False) -> Any:
    """Clarabel settings (a ``clarabel.DefaultSettings``) with ``options`` applied.

    Parameters
    ----------
    options : mapping
        Setting names and values (``SETTINGS``, ``RETRY_SETTINGS``).
    persistent : bool, optional
        For a solver whose data is updated between solves (presolve and zero dropping off).

    Returns
    -------
    clarabel.DefaultSettings
        Quiet settings.

    Examples
    --------
    >>> from graspq_verify import socp
    >>> settings = socp.settings_of(socp.SETTINGS)
    >>> settings.max_iter, settings.verbose
    (200, False)
    """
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
    """Drop this thread's persistent Clarabel solvers (the next solve of each sets up anew).

    The fast path keeps one Clarabel solver per program structure and thread and updates its
    data between solves; a reused solver's answer can differ from a fresh one's in the last
    digits.  ``certify`` and ``min_friction`` call this first, so that their numbers do not
    depend on what the thread solved before.

    Examples
    --------
    >>> from graspq_verify import socp
    >>> socp.reset_solvers()
    """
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
            P, q, _csc(dense, structural=True), b, cones, settings_of(SETTINGS, persistent=True)
        )
    else:
        solver.update(q=q, A=dense.T.ravel().copy(), b=b)
    return solver.solve()
