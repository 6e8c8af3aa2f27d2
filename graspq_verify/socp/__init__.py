"""Exact second-order-cone formulations over the true friction cones, for every contact model.

The contact model (``model/``) gives each contact ``i`` a cone and the metric a normalisation.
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

Each function has two paths, one module each: ``path="cvxpy"`` (``cvxpy_model``) builds a
readable cvxpy model solved by Clarabel (the reference), and ``path="fast"`` (``fast``, the
default) hands the same program to Clarabel's own API with conic data assembled directly by
numpy.  Each program is written once (``programs``) against the back-end interface
(``program.Program``: constraints, objective, solve, solution), as qpsolvers and cvxpy do.
The fast path's soft-finger variable is the scaled moment ``sigma_i = (mu_i / gamma_i)
tau_i``, so that its cone is ``(mu_i <F_i, n_i>,
<F_i, t1_i>, <F_i, t2_i>, sigma_i) in SOC(4)`` with no large coefficient when ``gamma_i`` is
small; the cvxpy path writes ``tau_i`` itself.  Both return an ``SocpResult`` carrying the
solver status, the contact forces (and moments), and, where one exists, the dual certificate;
a status other than optimal is reported as such and its ``value`` is ``None`` — never a silent
number.

This package shares no code with ``classical`` or ``rejection``: agreement between them means
something.  (It asks ``model`` for the wrench matrix only, never for a support function.)
"""

from __future__ import annotations

from ..wrench import grasp_matrix
from .fast import reset_solvers, settings_of
from .program import (
    MARGIN_TOL,
    MEMBERSHIP_TOL,
    PATHS,
    RANK_TOL,
    RETRY_SETTINGS,
    SETTINGS,
    Outcome,
    Program,
    SocpResult,
    SolverPath,
)
from .programs import (
    BACKENDS,
    circle_wrenches,
    contains_ball,
    contains_wrench,
    distance_to_wrench_set,
    force_closure_margin,
    grasp_matrix_rank,
    program,
    ray_length,
    support_function,
)
from .setup import GraspSetup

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
    # the back-end interface and its settings
    "BACKENDS",
    "GraspSetup",
    "MARGIN_TOL",
    "MEMBERSHIP_TOL",
    "Outcome",
    "PATHS",
    "Program",
    "RANK_TOL",
    "RETRY_SETTINGS",
    "SETTINGS",
    "SolverPath",
    "program",
    "settings_of",
]
