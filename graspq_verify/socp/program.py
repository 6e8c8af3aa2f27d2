"""What every second-order-cone program of ``socp`` is written against: ``Program``, one
back-end's model of one program, and the result type ``SocpResult``.

A program is built by calls in order -- constraints (``normalisation``, ``cones``,
``distance_ball``, ``along``, ``balanced``), one objective (``maximise_wrench``, ``minimise``,
``maximise``), ``solve`` -- and read back (``objective_value``, ``scalar``, ``solution``,
``wrench``, ``dual``, ``ball_direction``).  Its variables are ``x = (F, tau)``, the contact forces
and the soft fingers' moments (``GraspSetup``), and ``extra`` scalars numbered from 0.  Each
back-end is one module: ``fast`` (Clarabel's own API, conic data assembled by numpy) and
``cvxpy_model`` (a readable cvxpy model solved by Clarabel, the reference).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..model import MetricRule
from ..tolerances import tol
from .setup import GraspSetup

#: Clarabel tolerances: gaps and feasibility to 1e-9, ten times tighter than Clarabel's
#: default, so that distances and margins are accurate well below the 1e-6 of a certificate.
#: (At 1e-10, about 2% of the distance programs on D(2) end "AlmostSolved".)
SETTINGS = {
    "tol_gap_abs": tol.solver,
    "tol_gap_rel": tol.solver,
    "tol_feas": tol.solver,
    "max_iter": 200,
}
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
#: The names of the two back-ends (``SolverPath``).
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

    Parameters
    ----------
    value : float or None
        The optimal value (None unless ``optimal``).
    status : str
        The solver's status word.
    optimal : bool
        Whether the last attempt solved the program.
    forces : numpy.ndarray of shape (m, 3), or None
        The primal contact forces (per unit total normal force under L1).
    dual : numpy.ndarray or None
        The function's certificate (each function says which).
    path : {"fast", "cvxpy"}
        The back-end that solved it.
    extra : dict, optional
        Problem-specific fields (``moments``, ``contained``, ``sign``, ``rank``, ``point``).
    attempts : tuple of str, optional
        The status of every attempt.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> g = gv.Grasp([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]],
    ...              [[0.0, 0.0, -1.0]] * 3, mu=0.5)
    >>> res = socp.force_closure_margin(g)  # pressing down only: no internal forces exist
    >>> res.optimal, res.value, res.extra["sign"]
    (False, None, 'negative')
    """

    value: float | None
    status: str
    optimal: bool
    forces: np.ndarray | None
    dual: np.ndarray | None
    path: SolverPath
    extra: dict[str, Any] = field(default_factory=dict)
    attempts: tuple[str, ...] = ()


@dataclass(frozen=True)
class Outcome:
    """How a solve ended: the last attempt's status, whether it is optimal, whether the
    program was proven infeasible, and every attempt's status.

    Parameters
    ----------
    status : str
        The last attempt's status word.
    ok : bool
        Whether it is optimal.
    infeasible : bool
        Whether the program was proven infeasible.
    attempts : tuple of str
        Every attempt's status.

    Examples
    --------
    A solve that was optimal at the first attempt:

    >>> from graspq_verify.socp.program import Outcome
    >>> done = Outcome("optimal", True, False, ("optimal",))
    >>> done.ok and not done.infeasible, len(done.attempts)
    (True, 1)
    """

    status: str
    ok: bool
    infeasible: bool
    attempts: tuple[str, ...]


class Program:
    """One program of one grasp on one back-end (the interface; see the module docstring).

    A handle returned by a constraint names it for ``dual`` / ``ball_direction``.

    Parameters
    ----------
    setup : GraspSetup
        The grasp under its model.
    extra : int
        Scalar variables besides ``x = (F, tau)``.

    See Also
    --------
    program : Makes one on a back-end.

    Examples
    --------
    ``program`` makes one for a grasp on a back-end (its own example adds the constraints and
    solves):

    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
    ...              mu=0.5, torsion=0.1)
    >>> prog = socp.program(socp.GraspSetup(g, gv.Model("L1", 1.0)), "fast")
    >>> isinstance(prog, socp.Program), prog.path, prog.extra
    (True, 'fast', 0)
    """

    path: SolverPath

    def __init__(self, setup: GraspSetup, extra: int) -> None:
        self.setup, self.extra = setup, extra

    # constraints, in the order they are added
    def normalisation(self, rule: MetricRule, with_origin: bool = False) -> Any:
        """The metric's constraint on the normal forces (``MetricRule.normalise``)."""
        return rule.normalise(self, with_origin)

    def total_normal(self, with_origin: bool) -> Any:
        """``sum_i <F_i, n_i> = 1`` (``<= 1`` with the origin)."""
        raise NotImplementedError

    def each_normal(self) -> Any:
        """``<F_i, n_i> <= 1`` for every contact (the cones give ``>= 0``)."""
        raise NotImplementedError

    def cones(self, slack: int | None = None) -> None:
        """Every contact's cone, shrunk by the scalar ``slack`` when given: ``|F_t| <= mu_i
        <F_i, n_i> - s`` (hard), ``|(F_t, (mu_i / gamma_i) tau_i)| <= mu_i <F_i, n_i> - s``
        (soft)."""
        raise NotImplementedError

    def distance_ball(self, t: int, w: np.ndarray) -> Any:
        """``(t, G x - w) in SOC(7)``: the scalar ``t`` bounds the distance from ``w``."""
        raise NotImplementedError

    def along(self, t: int, u: np.ndarray) -> None:
        """``G x = t u``."""
        raise NotImplementedError

    def balanced(self, G: np.ndarray) -> None:
        """``G x = 0`` (``G`` the setup's up to a scaling of its torque rows) and
        ``sum_i <F_i, n_i> = 1``."""
        raise NotImplementedError

    # the objective
    def maximise_wrench(self, u: np.ndarray) -> None:
        """Maximise ``<u, G x>``."""
        raise NotImplementedError

    def minimise(self, t: int) -> None:
        raise NotImplementedError

    def maximise(self, t: int) -> None:
        raise NotImplementedError

    def solve(self, key: tuple[Any, ...]) -> Outcome:
        """Solve with ``SETTINGS``, then each of ``RETRY_SETTINGS`` until optimal or proven
        infeasible; ``key`` names the program's structure (the fast path keeps a persistent
        solver per structure)."""
        raise NotImplementedError

    # the solution (after an optimal solve)
    def objective_value(self) -> float:
        raise NotImplementedError

    def scalar(self, t: int) -> float:
        raise NotImplementedError

    def solution(self) -> tuple[np.ndarray, np.ndarray]:
        """The forces ``(m, 3)`` and every contact's moment ``(m,)`` (0 for a hard contact)."""
        raise NotImplementedError

    def wrench(self) -> np.ndarray:
        """``G x`` of the solution."""
        raise NotImplementedError

    def dual(self, handle: Any) -> np.ndarray:
        """The multipliers of a constraint."""
        raise NotImplementedError

    def ball_direction(self, handle: Any) -> np.ndarray:
        """The vector part of a ``distance_ball``'s multiplier."""
        raise NotImplementedError


def failed(outcome: Outcome, path: SolverPath) -> SocpResult:
    """The result of a solve that did not end optimal: no value, never a silent number."""
    return SocpResult(None, outcome.status, False, None, None, path, attempts=outcome.attempts)
