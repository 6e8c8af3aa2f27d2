"""The programs, each written once against the back-end interface (``program.Program``)."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .. import model as contact_model
from .. import qhull, validate
from ..errors import HullError, InvalidArgumentError, InvalidGraspError
from ..grasp import Grasp
from ..model import Model
from ..tolerances import tol
from .cvxpy_model import CvxpyProgram
from .fast import FastProgram
from .program import (
    MARGIN_TOL,
    MEMBERSHIP_TOL,
    PATHS,
    RANK_TOL,
    Program,
    SocpResult,
    SolverPath,
    failed,
)
from .setup import GraspSetup

#: The back-end of each path.
BACKENDS: dict[str, type[Program]] = {"fast": FastProgram, "cvxpy": CvxpyProgram}


def program(setup: GraspSetup, path: SolverPath, extra: int = 0) -> Program:
    """A new program of ``setup`` on the back-end of ``path`` with ``extra`` scalars.

    Parameters
    ----------
    setup : GraspSetup
        The grasp under its model.
    path : {"fast", "cvxpy"}
        The back-end (``BACKENDS``).
    extra : int, optional
        Scalar variables besides ``x = (F, tau)``, numbered from 0.

    Returns
    -------
    Program
        An empty program: add constraints, one objective, then ``solve``.

    Examples
    --------
    The support function in the direction ``+f_x``, built by hand as ``support_function``
    builds it:

    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> g = gv.Grasp([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
    ...              mu=0.5, torsion=0.1)  # two soft fingers
    >>> setup = socp.GraspSetup(g, gv.Model("L1", 1.0))
    >>> prog = socp.program(setup, "fast")
    >>> norm = prog.normalisation(setup.rule)
    >>> prog.cones()
    >>> prog.maximise_wrench(np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    >>> outcome = prog.solve(key=("example",))
    >>> outcome.ok, round(prog.objective_value(), 6)
    (True, 1.0)
    """
    return BACKENDS[path](setup, extra)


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


def support_function(
    g: Grasp,
    u: npt.ArrayLike,
    path: SolverPath = "fast",
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    model: Model | None = None,
) -> SocpResult:
    """``h(u) = max <u, G x>`` over the model's set (checks the closed forms of ``model``).

    L1: ``h_S(u) = max_i h_i(u)`` over ``sum <F_i, n_i> = 1`` (Lemma 3.5 for hard contacts);
    Linf: ``h_inf(u) = sum_i max(0, h_i(u))`` over ``<F_i, n_i> <= 1`` (0 when every
    ``h_i <= 0``: the unsigned support function of ``S_inf``, not the signed extension).
    ``dual`` holds the normalisation's multipliers: one for L1 (``= h_S(u)``), one per contact
    for Linf (``= max(0, h_i(u))``).  ``extra["moments"]``: see ``SocpResult``.

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    u : array_like, shape (6,)
        A wrench-space direction ``(force, torque)``.
    path : {"fast", "cvxpy"}, optional
        The back-end: Clarabel's own API (default) or a cvxpy model solved by Clarabel.
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    SocpResult
        ``value`` is ``h(u)``; ``forces`` the maximising contact forces ``(m, 3)``.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword or vector argument, naming it.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> u = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    >>> res = socp.support_function(g, u)
    >>> res.status, bool(abs(res.value - gv.support_function(g, u)) < 1e-7)
    ('Solved', True)
    """
    g = _check(g, path)
    u = _vector(u, "u", 6)
    setup = GraspSetup(g, contact_model.model_from(model, metric, torque_scale))
    prog = program(setup, path)
    norm = prog.normalisation(setup.rule)
    prog.cones()
    prog.maximise_wrench(u)
    outcome = prog.solve(key=("support", setup.metric))
    if not outcome.ok:
        return failed(outcome, path)
    forces, moments = prog.solution()
    return SocpResult(
        prog.objective_value(),
        outcome.status,
        True,
        forces,
        prog.dual(norm),
        path,
        {"moments": moments},
        outcome.attempts,
    )


def _distance(setup: GraspSetup, w: np.ndarray, with_origin: bool, path: SolverPath) -> SocpResult:
    """``min t``: ``(t, G x - w) in SOC(7)``, ``x`` in the cones, normalised by the metric.

    L1: ``sum <F_i, n_i> = 1``, and with ``with_origin`` ``<= 1`` instead (the distance to
    ``W = conv({0} ∪ S)``); Linf: ``<F_i, n_i> <= 1`` (``S_inf`` holds the origin already, so
    ``with_origin`` changes nothing).

    ``dual`` is the unit vector of the SOC multiplier's vector part: the separating direction
    ``u`` with ``h(u) = <u, w> - dist`` (more accurate than the direction of the residual).
    """
    metric = setup.metric
    with_origin = with_origin and not setup.rule.holds_origin
    prog = program(setup, path, extra=1)
    prog.normalisation(setup.rule, with_origin)
    ball = prog.distance_ball(0, w)
    prog.cones()
    prog.minimise(0)
    outcome = prog.solve(key=("distance", metric, with_origin))
    if not outcome.ok:
        return failed(outcome, path)
    forces, moments = prog.solution()
    multiplier = prog.ball_direction(ball)
    point = prog.wrench()
    dist = float(np.linalg.norm(point - w))
    size = np.linalg.norm(multiplier)
    direction = multiplier / size if size > 0 else None
    extra = {"point": point, "moments": moments, "set": metric}
    return SocpResult(dist, outcome.status, True, forces, direction, path, extra, outcome.attempts)


def distance_to_wrench_set(
    g: Grasp,
    path: SolverPath = "fast",
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    model: Model | None = None,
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

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    path : {"fast", "cvxpy"}, optional
        The back-end: Clarabel's own API (default) or a cvxpy model solved by Clarabel.
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    SocpResult
        ``value`` is ``dist(0, S)``, ``dual`` the unit separating direction.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword or vector argument, naming it.

    Examples
    --------
    Three fingers that only press down: the origin is 1 away from ``S``, so ``q = -1``.

    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> g = gv.Grasp([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]],
    ...              [[0.0, 0.0, -1.0]] * 3, mu=0.5)
    >>> res = socp.distance_to_wrench_set(g)
    >>> round(res.value, 6), round(float(res.dual[2]), 3)  # dual: the direction +f_z
    (1.0, 1.0)
    """
    g = _check(g, path)
    model = contact_model.model_from(model, metric, torque_scale)
    return _distance(GraspSetup(g, model.l1), np.zeros(6), False, path)


def contains_wrench(
    g: Grasp,
    w: npt.ArrayLike,
    with_origin: bool = False,
    path: SolverPath = "fast",
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    model: Model | None = None,
) -> SocpResult:
    """Is ``w`` in the model's set (``with_origin``: in ``conv({0} ∪ set)``)?  By ``min ||G x -
    w||``.

    L1: ``S`` (or ``W = conv({0} ∪ S)``); Linf: ``S_inf``, which holds the origin already
    (``with_origin`` changes nothing).  ``value`` is the distance from ``w`` to that set.
    ``extra["contained"]`` is True when the distance is at most ``MEMBERSHIP_TOL``, False
    beyond it, ``None`` when the solver did not succeed.  ``dual`` is the unit separating
    direction ``u``: ``h(u) = <u, w> - dist`` at the optimum, ``h`` the set's support function.

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    w : array_like, shape (6,)
        The wrench ``(force, torque)``.
    with_origin : bool, optional
        Whether to test ``conv({0} U S)`` instead of ``S`` (L1 only).
    path : {"fast", "cvxpy"}, optional
        The back-end: Clarabel's own API (default) or a cvxpy model solved by Clarabel.
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    SocpResult
        ``value`` is the distance, ``extra["contained"]`` the answer.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword or vector argument, naming it.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> socp.contains_wrench(g, np.zeros(6)).extra["contained"]  # force closure
    True
    >>> far = socp.contains_wrench(g, [0.0, 0.0, 5.0, 0.0, 0.0, 0.0])
    >>> far.extra["contained"], round(far.value, 1)
    (False, 4.5)
    """
    g = _check(g, path)
    w = _vector(w, "w", 6)
    setup = GraspSetup(g, contact_model.model_from(model, metric, torque_scale))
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
    model: Model | None = None,
) -> SocpResult:
    """``rho(u) = max {t : t u in conv({0} ∪ S)}``; for a unit ``u``, ``Q <= rho(u)``.

    Linf: ``max {t : t u in S_inf}`` (``<F_i, n_i> <= 1`` each), and ``Q_inf <= rho(u)``.

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    u : array_like, shape (6,)
        A non-zero direction (``rho`` scales with ``1 / |u|``).
    path : {"fast", "cvxpy"}, optional
        The back-end: Clarabel's own API (default) or a cvxpy model solved by Clarabel.
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    SocpResult
        ``value`` is ``rho(u)``.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword or vector argument, naming it.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> rho = socp.ray_length(g, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]).value
    >>> round(rho, 3), bool(gv.quality_lower(g, 8) <= rho)
    (0.49, True)
    """
    g = _check(g, path)
    u = _vector(u, "u", 6, nonzero=True)
    setup = GraspSetup(g, contact_model.model_from(model, metric, torque_scale))
    prog = program(setup, path, extra=1)
    prog.along(0, u)
    prog.normalisation(setup.rule, with_origin=True)
    prog.cones()
    prog.maximise(0)
    outcome = prog.solve(key=("ray", setup.metric))
    if not outcome.ok:
        return failed(outcome, path)
    forces, moments = prog.solution()
    return SocpResult(
        prog.scalar(0),
        outcome.status,
        True,
        forces,
        None,
        path,
        {"moments": moments},
        outcome.attempts,
    )


def grasp_matrix_rank(
    g: Grasp, *, metric: Any = "L1", torque_scale: Any = 1.0, model: Model | None = None
) -> int:
    """``rank G`` of the model's wrench matrix (``model.wrench_matrix``: with a column per soft
    finger's moment), singular values below ``RANK_TOL`` of the largest counted as zero.

    The metric does not enter; the torque scale multiplies rows, which leaves the rank alone
    (it is accepted so that the rank is taken of exactly the matrix the programs use).

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    int
        The rank, at most 6 (force closure needs 6).

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword or vector argument, naming it.

    Examples
    --------
    Two hard contacts cannot resist a torque about the line through them; soft fingers can:

    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> contacts, normals = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    >>> socp.grasp_matrix_rank(gv.Grasp(contacts, normals, mu=0.5))
    5
    >>> socp.grasp_matrix_rank(gv.Grasp(contacts, normals, mu=0.5, torsion=0.1))
    6
    """
    g = _check(g, "fast")
    setup = GraspSetup(g, contact_model.model_from(model, metric, torque_scale))
    sv = np.linalg.svd(setup.G, compute_uv=False)
    return int(np.sum(sv > RANK_TOL * sv[0]))


def force_closure_margin(
    g: Grasp,
    path: SolverPath = "fast",
    *,
    metric: Any = "L1",
    torque_scale: Any = 1.0,
    model: Model | None = None,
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

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    path : {"fast", "cvxpy"}, optional
        The back-end: Clarabel's own API (default) or a cvxpy model solved by Clarabel.
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    SocpResult
        ``value`` is ``s`` (None when infeasible or failed), ``extra["rank"]`` and
        ``extra["sign"]`` (``"positive"``, ``"zero"``, ``"negative"`` or ``"undecided"``).

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword or vector argument, naming it.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> res = socp.force_closure_margin(g)
    >>> res.extra["sign"], res.extra["rank"], round(res.value, 3)
    ('positive', 6, 0.166)
    """
    g = _check(g, path)
    setup = GraspSetup(g, contact_model.model_from(model, metric, torque_scale))
    G = setup.G
    sv = np.linalg.svd(G, compute_uv=False)
    rank = int(np.sum(sv > RANK_TOL * sv[0]))
    # G x = 0 is unchanged by scaling its torque rows: bring them to the forces' scale when the
    # contacts are very far from (or very near) the centre, so the solver stays well conditioned
    reach = float(np.max(np.linalg.norm(g.offsets, axis=1))) * setup.model.torque_scale
    if reach > tol.torque_ratio_max or 0 < reach < tol.torque_ratio_min:
        G = G.copy()
        G[3:] /= reach
    prog = program(setup, path, extra=1)
    prog.balanced(G)
    prog.cones(slack=0)
    prog.maximise(0)
    outcome = prog.solve(key=("margin",))
    ok = outcome.ok
    value = prog.scalar(0) if ok else None
    forces, moments = prog.solution() if ok else (None, None)
    if outcome.infeasible:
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
    return SocpResult(value, outcome.status, ok, forces, None, path, extra, outcome.attempts)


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
    model: Model | None = None,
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

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    contact : array_like of int, shape (k,)
        Contact indices in ``[0, m)``.
    angle : array_like, shape (k,)
        Azimuths ``a`` on the friction circle, in radians.
    elevation : array_like, shape (k,), optional
        Polar angles ``theta`` (radians) for soft fingers.
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    numpy.ndarray, shape (k, 6)
        The wrenches.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword or vector argument, naming it.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> w = socp.circle_wrenches(g, [0, 1, 2], [0.0, 1.0, 2.0])
    >>> w.shape  # one wrench (force, torque) per atom
    (3, 6)
    >>> bool(np.allclose(np.sum(w[:, :3] * g.normals, axis=1), 1.0))  # unit normal force
    True
    """
    g = _check(g, "fast")
    model = contact_model.model_from(model, metric, torque_scale)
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
    model: Model | None = None,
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

    Parameters
    ----------
    g : Grasp
        One grasp (loop over a batch).
    r : float
        The radius to certify: one finite number (a negative one is compared with the hull's
        signed radius as it is).
    points : array_like, shape (k, 6)
        At least 7 points of R^6.
    contact : array_like of int, shape (k,), optional
        Atom labels: the contact of each point (then ``angle`` too).
    angle : array_like, shape (k,), optional
        The atoms' azimuths (radians).
    path : {"fast", "cvxpy"}, optional
        The back-end: Clarabel's own API (default) or a cvxpy model solved by Clarabel.
    elevation : array_like, shape (k,), optional
        Keyword only: the atoms' elevations (soft fingers).
    group : array_like of int, shape (k,), optional
        Keyword only, Linf: the group of each atom (its points are sums per group).
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric, i.e. the set (module doc).
    torque_scale : float or "unit", optional
        Keyword only: ``lambda > 0``, multiplying the torque rows.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    SocpResult
        ``value`` is the inscribed radius of ``conv(points)`` about the origin,
        ``extra["contained"]`` whether ``B(0, r)`` is proven inside ``S``,
        ``extra["members"]`` which points were shown to lie in the set.

    Raises
    ------
    InvalidGraspError
        ``g`` is not a ``Grasp``.
    InvalidArgumentError
        A bad ``path``, model keyword, ``r`` (not one finite number) or vector argument, naming
        it.

    Notes
    -----
    ``docs/theory.md``, section 2: if every point lies in ``S`` then so does their hull, and a
    hull whose facets are all at least ``r`` from the origin holds ``B(0, r)``; hence
    ``h_S(u) >= r`` for every unit ``u`` and ``Q >= r``.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import socp
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> k = np.repeat(np.arange(3), 8)
    >>> a = np.tile(np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False), 3)
    >>> points = socp.circle_wrenches(g, k, a)
    >>> res = socp.contains_ball(g, 0.1, points, contact=k, angle=a)
    >>> res.extra["contained"], round(res.value, 3)
    (True, 0.266)
    """
    g = _check(g, path)
    model = contact_model.model_from(model, metric, torque_scale)
    radius_asked = validate.number("r", r)
    if radius_asked.ndim:
        raise InvalidArgumentError("r", f"must be one number, got shape {radius_asked.shape}")
    r = float(radius_asked)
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
        members = np.linalg.norm(exact - pts, axis=1) <= tol.atom_match * scale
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
