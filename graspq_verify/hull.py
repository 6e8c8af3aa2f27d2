"""The classical quality ``Q_l^-`` (Ferrari–Canny) by Qhull on the ``m * l`` edge wrenches.

``S_l^-(g) = conv{w_i(f_ij)}`` (Section II).  scipy's Qhull writes each facet ``k`` as
``normal_k . x + offset_k <= 0`` with a unit normal, so ``lambda_k = -offset_k`` (Eq. 3) and

    Q_l^-(g) = max(0, min_k lambda_k)          (signed variant: min_k lambda_k).

The circumscribed polygons (``mu / cos(pi / l)``) give an outer polytope ``S_l^+ ⊇ S`` and,
through the same code, ``Q_l^+ >= Q`` (Lemma 3.1's counterpart); its signed value is ``>= q``.

Degenerate input is handled before Qhull sees it: a wrench set of affine rank < 6 (one or two
contacts, an antipodal pinch) has no interior, so ``Q_l^- = 0``; its signed value is computed
inside its affine hull.  A Qhull error on near-degenerate input is retried with other options
and never reaches the caller.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable, TypeVar, overload

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from . import validate
from .cones import check_edges, friction_edges
from .errors import HullError
from .grasp import AnyGrasp, Grasp, GraspBatch, as_batch
from .tolerances import tol
from .wrench import wrenches

#: Affine rank: singular values of the centred wrench points below this fraction of the
#: largest count as zero.  A set that flat has an inscribed radius of at most its smallest
#: singular value (``<= RANK_TOLERANCE * s_max``), so calling it ``Q = 0`` errs by no more.
RANK_TOLERANCE = tol.rank
#: Facet distances within this fraction of the largest wrench norm (as Qhull sees it, after
#: ``wrench_scaling``: ``roundoff_scale``) are Qhull round-off
#: (a pinch with ``q = 0`` otherwise comes out as ``+-1e-16``) and are reported as 0.
ROUNDOFF = tol.roundoff
#: Option sets tried in turn; scipy's default for 6-D input is "Qx" (and "Qt" always).
QHULL_OPTIONS: Sequence[str | None] = (None, "Qx Q12", "Qx Q12 C-0", "QJ")

T = TypeVar("T")


@dataclass(frozen=True)
class HullResult:
    """Per-grasp facet margin ``min_k lambda_k`` (or its positive part) and how it was obtained.

    ``rank`` is the affine rank of the wrench points; ``method`` is ``"qhull"`` (default
    options), ``"qhull:<options>"`` after a retry, or ``"flat"`` (rank < 6: no Qhull call in
    6-D, ``Q = 0``).
    """

    value: np.ndarray
    rank: np.ndarray
    method: np.ndarray


def polytope_wrenches(g: AnyGrasp, edges: int, circumscribed: bool = False) -> np.ndarray:
    """The vertices ``w_i(f_ij)`` of ``S_l^-`` (or of the outer ``S_l^+``), ``(n, m * l, 6)``."""
    batch = as_batch(g)
    f = friction_edges(batch.normals, batch.mu, edges, circumscribed)  # (n, m, l, 3)
    w = wrenches(batch.offsets, f)
    return w.reshape(len(batch), -1, 6)


def wrench_scaling(points: np.ndarray) -> np.ndarray:
    """Diagonal ``D`` (``(..., 6)``) that brings torques to the scale of forces for Qhull.

    With contacts at ``1e9`` (or ``1e-9``) the torque coordinates dwarf (or vanish beside) the
    forces and Qhull loses the small directions.  The hull of ``P D`` is the image of the hull
    of ``P``, so facets computed there and mapped back (``scaled_equations``) are the same
    hyperplanes.  Scaling is applied only when the ratio leaves ``[1e-3, 1e3]``, so ordinary
    input goes to Qhull unchanged.
    """
    force = np.linalg.norm(points[..., :3], axis=-1).max(axis=-1)
    torque = np.linalg.norm(points[..., 3:], axis=-1).max(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(force > 0, torque / force, 1.0)
    ratio = np.where((ratio > 1e3) | ((ratio < 1e-3) & (ratio > 0)), ratio, 1.0)
    diag = np.ones(np.shape(ratio) + (6,))
    diag[..., 3:] = 1.0 / ratio[..., None]
    return diag


def roundoff_scale(points: np.ndarray, diag: np.ndarray | None = None) -> np.ndarray:
    """The largest norm of the wrench points as Qhull sees them (after ``wrench_scaling``).

    One value per grasp.  Facet distances within ``ROUNDOFF`` times this are round-off.  Measured
    before scaling, the rule would erase real margins of grasps with contacts at ``1e12`` (torques
    of that size).
    """
    diag = wrench_scaling(points) if diag is None else diag
    return np.linalg.norm(points * diag[..., None, :], axis=-1).max(axis=-1)


def scaled_equations(equations: np.ndarray, diag: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Facets ``n'.x' + o' <= 0`` of ``conv(P D)`` as unit normals and distances for ``conv(P)``.

    Returns ``(normals, lambda)``: the facets ``normals . x <= lambda`` of ``conv(P)``.
    """
    normals = equations[:, :-1] * diag
    length = np.linalg.norm(normals, axis=1)
    return normals / length[:, None], -equations[:, -1] / length


def _min_facet_distance(
    points: np.ndarray, origin: np.ndarray, diag: np.ndarray | None = None
) -> tuple[float | None, str]:
    """``min_k lambda_k`` of ``conv(points)`` seen from ``origin``, retrying Qhull options.

    ``diag`` (6-D wrench points only) runs Qhull on ``points * diag`` (``wrench_scaling``).
    Returns ``(value, method)``, or ``(None, "flat")`` when Qhull finds the input flat.
    """
    errors = []
    for opts in QHULL_OPTIONS:
        try:
            hull = ConvexHull(points if diag is None else points * diag, qhull_options=opts)
        except QhullError as exc:
            message = str(exc)
            if "QH6154" in message:  # initial simplex is flat
                return None, "flat"
            errors.append(f"{opts or 'default'}: {message.splitlines()[0] if message else 'error'}")
            continue
        eq = hull.equations
        if diag is None:
            lam = -(eq[:, :-1] @ origin + eq[:, -1])
        else:
            normals, offsets = scaled_equations(eq, diag)
            lam = offsets - normals @ origin
        return float(lam.min()), "qhull" if opts is None else f"qhull:{opts}"
    raise HullError("Qhull failed under every option set: " + "; ".join(errors))


def _flat_signed_distance(points: np.ndarray, rank: int) -> float:
    """Signed facet margin of a polytope of affine rank < 6, computed inside its affine hull.

    In R^6 the polytope is bounded by its facets within the affine hull ``A`` and by the two
    sides of ``A`` itself; the latter contribute ``-dist(0, A)``.  The result is ``<= 0``.
    """
    mean = points.mean(axis=0)
    if rank == 0:
        return -float(np.linalg.norm(mean))
    _, _, vt = np.linalg.svd(points - mean, full_matrices=False)
    basis = vt[:rank]
    local = (points - mean) @ basis.T
    origin = -mean @ basis.T
    off_plane = float(np.linalg.norm(-mean - origin @ basis))
    inner: float | None
    if rank == 1:
        inner = float(min(origin[0] - local[:, 0].min(), local[:, 0].max() - origin[0]))
    else:
        inner, method = _min_facet_distance(local, origin)
        if inner is None:  # flatter than our rank estimate: one dimension less
            return _flat_signed_distance(points, rank - 1)
    return min(inner, -off_plane)


def _affine_ranks(points: np.ndarray) -> np.ndarray:
    sv = np.linalg.svd(points - points.mean(axis=1, keepdims=True), compute_uv=False)
    return np.sum(sv > RANK_TOLERANCE * sv[:, :1], axis=1)


def thread_map(
    fn: Callable[[int], T],
    n: int,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> list[T]:
    """``[fn(i) for i in range(n)]`` on a thread pool (Qhull releases the GIL).

    ``progress``, if given, is called with 1 as each item finishes (e.g. ``tqdm.update``).
    """
    workers = validate.workers(workers)
    workers = os.cpu_count() or 1 if workers is None else workers
    run = fn if progress is None else (lambda i: (fn(i), progress(1))[0])
    if workers <= 1 or n < 2:
        return [run(i) for i in range(n)]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run, range(n)))


def hull_quality(
    g: AnyGrasp,
    edges: int = 8,
    signed: bool = False,
    circumscribed: bool = False,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> HullResult:
    """Facet margins of ``S_l^-`` (or ``S_l^+``) for every grasp of a batch, rank and method."""
    edges = check_edges(edges)
    return facet_margins(polytope_wrenches(g, edges, circumscribed), signed, workers, progress)


def facet_margins(
    points: np.ndarray,
    signed: bool = False,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
    roundoff: bool = True,
) -> HullResult:
    """``min_k lambda_k`` of ``conv(points[i])`` for wrench point sets ``(n, N, 6)``.

    The core of ``hull_quality``.  ``roundoff=False`` keeps Qhull's raw value where it lies within
    ``ROUNDOFF`` of zero (what an implementation without that rule reports: a pinch's ``+-1e-16``);
    only the reports use it.
    """
    diag = wrench_scaling(points)
    ranks = _affine_ranks(points * diag[:, None, :])
    scaled = np.any(diag != 1.0, axis=1)
    scale = roundoff_scale(points, diag)
    origin = np.zeros(6)

    def one(i: int) -> tuple[float, str]:
        if ranks[i] >= 6:
            value, method = _min_facet_distance(points[i], origin, diag[i] if scaled[i] else None)
            if value is not None:
                return value, method
            rank, method = 5, "flat"
        else:
            rank, method = int(ranks[i]), "flat"
        return (_flat_signed_distance(points[i], rank) if signed else 0.0), method

    out = thread_map(one, len(points), workers, progress)
    value = np.array([v for v, _ in out], dtype=float)
    if roundoff:
        value[np.abs(value) <= ROUNDOFF * scale] = 0.0
    if not signed:
        value = np.maximum(value, 0.0)
    return HullResult(value, ranks, np.array([m for _, m in out], dtype=object))


def _scalar_or_array(g: AnyGrasp, values: np.ndarray) -> float | np.ndarray:
    return float(values[0]) if isinstance(g, Grasp) else values


@overload
def quality_lower(
    g: Grasp, edges: int = 8, signed: bool = False, workers: int | None = None
) -> float: ...


@overload
def quality_lower(
    g: GraspBatch, edges: int = 8, signed: bool = False, workers: int | None = None
) -> np.ndarray: ...


def quality_lower(
    g: AnyGrasp, edges: int = 8, signed: bool = False, workers: int | None = None
) -> float | np.ndarray:
    """``Q_l^-(g) = max(0, min_k lambda_k)`` over the inscribed l-edge cones (Section II, Eq. 3).

    ``signed=True`` returns ``min_k lambda_k`` (negative when the origin is outside
    ``S_l^-``; not a bound on ``q`` then).  Batches are evaluated on a thread pool.
    """
    return _scalar_or_array(
        g, hull_quality(g, edges, validate.flag("signed", signed), False, workers).value
    )


@overload
def quality_outer(
    g: Grasp, edges: int = 8, signed: bool = False, workers: int | None = None
) -> float: ...


@overload
def quality_outer(
    g: GraspBatch, edges: int = 8, signed: bool = False, workers: int | None = None
) -> np.ndarray: ...


def quality_outer(
    g: AnyGrasp, edges: int = 8, signed: bool = False, workers: int | None = None
) -> float | np.ndarray:
    """``Q_l^+ >= Q`` from the circumscribed cones (``mu / cos(pi / l)``), by the same Qhull code.

    ``S(g) ⊆ S_l^+(g)``, so the inscribed radius can only grow; the signed value is ``>= q``
    (outside, every facet margin is at least ``-dist(0, S_l^+) >= -dist(0, S)``).
    """
    return _scalar_or_array(
        g, hull_quality(g, edges, validate.flag("signed", signed), True, workers).value
    )
