"""The one Qhull wrapper: options and retries, wrench scaling, the supporting-facet check.

Every convex hull of the library is built here (``classical`` for ``Q_l^-``, ``bracket`` and
``certify`` for inner polytopes, ``solid_hull`` for the objects' 3-D mass properties).  One
retry policy (``OPTIONS``): scipy's default options, then option sets that keep facets exact or
merge within 1e-12, then (only for callers that accept approximate facets: ``exact=False``)
Qhull's wide merges ``Q12`` and the joggle ``QJ``.
A flat input (``QH6154``) is reported as ``None``, never as an error; a failure under every
allowed option set raises ``HullError``.

6-D wrench points are first brought to a common scale (``wrench_scaling``): the hull of ``P D``
is the image of the hull of ``P``, so the facets mapped back (``scaled_equations``) are the
same hyperplanes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .errors import HullError
from .tolerances import tol

#: Option sets whose facets are exact (or merged within 1e-12), tried in turn.
EXACT_OPTIONS: Sequence[str | None] = (None, "Qx C-0", "C-0", "Qs", "Qx Q14", "Q9", "Qx C-1e-12")
#: Tried after ``EXACT_OPTIONS`` by callers that accept approximate facets (``Q_l^-`` values):
#: wide merges and the joggle, which "succeed" on near-degenerate input with facets that may be
#: off by more than round-off.
APPROXIMATE_OPTIONS: Sequence[str | None] = ("Qx Q12", "Qx Q12 C-0", "QJ")
#: The retry policy: every option set, in order.
OPTIONS: Sequence[str | None] = tuple(EXACT_OPTIONS) + tuple(APPROXIMATE_OPTIONS)
#: A facet may miss a point by at most this fraction of ``1 + max |p|`` (``supporting``): an
#: alias of ``tol.support_slack``.
SUPPORT_SLACK = tol.support_slack


def solid_hull(points: np.ndarray) -> ConvexHull | None:
    """The convex hull of 3-D points under scipy's default options (``volume``, ``vertices``,
    ``simplices``), or None when Qhull finds none (a flat or degenerate point set): the mass
    properties of a mesh that is not watertight (``objects.mesh``)."""
    try:
        return ConvexHull(np.asarray(points, dtype=float))
    except (QhullError, ValueError):
        return None


@dataclass(frozen=True)
class Facets:
    """Facets ``normals . x <= offsets`` of ``conv(points)`` (unit normals, ``(k, d)`` and
    ``(k,)``), the Qhull options that produced them and whether those keep facets exact;
    ``neighbors`` ``(k, d)``: the facets across each ridge (Qhull's simplicial facets, so two
    neighbours may lie in one plane)."""

    normals: np.ndarray
    offsets: np.ndarray
    options: str | None
    exact: bool
    neighbors: np.ndarray | None = None

    @property
    def method(self) -> str:
        """``"qhull"`` for scipy's default options, ``"qhull:<options>"`` after a retry."""
        return "qhull" if self.options is None else f"qhull:{self.options}"


def wrench_scaling(points: np.ndarray) -> np.ndarray:
    """Diagonal ``D`` (``(..., 6)``) that brings torques to the scale of forces for Qhull.

    With contacts at ``1e9`` (or ``1e-9``) the torque coordinates dwarf (or vanish beside) the
    forces and Qhull loses the small directions.  Scaling is applied only when the ratio leaves
    ``[tol.torque_ratio_min, tol.torque_ratio_max]`` (``[1e-3, 1e3]``), so ordinary input goes to
    Qhull unchanged.
    """
    force = np.linalg.norm(points[..., :3], axis=-1).max(axis=-1)
    torque = np.linalg.norm(points[..., 3:], axis=-1).max(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(force > 0, torque / force, 1.0)
    low, high = tol.torque_ratio_min, tol.torque_ratio_max
    ratio = np.where((ratio > high) | ((ratio < low) & (ratio > 0)), ratio, 1.0)
    diag = np.ones(np.shape(ratio) + (6,))
    diag[..., 3:] = 1.0 / ratio[..., None]
    return diag


def roundoff_scale(points: np.ndarray, diag: np.ndarray | None = None) -> np.ndarray:
    """The largest norm of the wrench points as Qhull sees them (after ``wrench_scaling``).

    One value per grasp: facet distances within ``tol.roundoff`` times this are round-off.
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


def facets(
    points: np.ndarray, diag: np.ndarray | None = None, exact: bool = False
) -> Facets | None:
    """The facets of ``conv(points)`` under the retry policy (``OPTIONS``; ``EXACT_OPTIONS``
    only when ``exact``).

    ``diag`` runs Qhull on ``points * diag`` and maps the facets back.  Returns None when Qhull
    finds the input flat (``QH6154``); raises ``HullError`` when every allowed option set fails.
    """
    errors = []
    for opts in EXACT_OPTIONS if exact else OPTIONS:
        try:
            hull = ConvexHull(points if diag is None else points * diag, qhull_options=opts)
        except QhullError as exc:
            message = str(exc)
            if "QH6154" in message:  # initial simplex is flat
                return None
            errors.append(f"{opts or 'default'}: {message.splitlines()[0] if message else 'error'}")
            continue
        eq = hull.equations
        if diag is None:
            normals, offsets = eq[:, :-1], -eq[:, -1]
        else:
            normals, offsets = scaled_equations(eq, diag)
        return Facets(
            normals, offsets, opts, opts in EXACT_OPTIONS, getattr(hull, "neighbors", None)
        )
    kind = "exact option set" if exact else "option set"
    raise HullError(f"Qhull failed under every {kind}: " + "; ".join(errors))


def supporting(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Facet distances ``lambda_k`` and unit normals of ``conv(points)``, checked to support it.

    Exact option sets only (never ``Q12`` or ``QJ``).  Every facet is checked to be a supporting
    hyperplane: the largest ``<p_j, v_k> - lambda_k`` over all points and facets is subtracted
    from the distances (a facet that cuts into the points), and each distance is at most
    ``max_j <p_j, v_k>`` (a facet reported beyond every point), so that ``min_k lambda_k`` stays a
    lower bound of the inscribed radius as long as Qhull lists every facet.  Returns None for a
    flat point set; raises ``HullError`` if Qhull fails or a facet is off by more than
    ``tol.support_slack`` of the points' scale.
    """
    found = facets(points, wrench_scaling(points), exact=True)
    if found is None:
        return None
    normals, lam = found.normals, found.offsets
    support = np.max(points @ normals.T, axis=0)  # h_P(v_k)
    slack = float(np.max(support - lam))
    if slack > tol.support_slack * (1.0 + float(np.max(np.linalg.norm(points, axis=1)))):
        raise HullError(f"a Qhull facet misses a point by {slack:.3g}: the hull is not reliable")
    return np.minimum(lam - max(slack, 0.0), support), normals
