"""Quality functions to audit: three deliberately flawed ones and the project's own.

Each has the signature ``audit_callable`` drives, ``fn(contacts, normals, mu, center_of_mass) ->
Q`` (``(m, 3)`` arrays, inward normals, one ``mu``), uses the paper's 8-edge cones (so that with
``edges=8`` only its flaw differs from ``Q_8^-``) and reproduces one documented failure mode of
published Ferrari-Canny code (PEERS.md, DESIGN.md).  They are written here, small on purpose; none
is third-party code.

* ``minnorm_inside``: the origin counts as inside the wrench polytope when its min-norm point is
  within 1e-3 (an absolute threshold), and the value is then the distance from the origin to the
  polytope's boundary: grasps whose polytope misses the origin by up to 1e-3 (near-critical
  friction, pinches that the polytope misses by a hair) get a small positive ``Q``.
* ``joggled_qhull``: Qhull with joggle (``QJ``) instead of exact facets, and no affine-rank test:
  flat wrench sets (pinches) get a tiny positive ``Q`` that grows with the units (1e-10 of the
  wrench scale).
* ``signed_magnitude``: the magnitude of the signed facet margin, ``|min_k lambda_k|``: every
  grasp outside force closure gets a positive ``Q``.
* ``project_quality``: ``graspq_verify.quality_lower(g, 8)``, the clean one.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from graspq_verify import Grasp, quality_lower
from graspq_verify.classical import polytope_wrenches

EDGES = 8
#: The absolute threshold of ``minnorm_inside``.
INSIDE = 1e-3


def _wrenches(contacts, normals, mu, center_of_mass) -> np.ndarray:
    """The ``m * 8`` edge wrenches of the paper's inscribed cones, ``(8 m, 6)``."""
    return polytope_wrenches(Grasp(contacts, normals, mu, center_of_mass), EDGES)[0]


def _min_norm(points: np.ndarray) -> float:
    """``dist(0, conv(points))`` by Wolfe's min-norm-point algorithm (affine minimisers over a
    growing corral of points, with line searches back into the simplex)."""
    corral = [int(np.argmin(np.einsum("ij,ij->i", points, points)))]
    weights = np.array([1.0])
    scale = float(np.max(np.einsum("ij,ij->i", points, points)))
    for _ in range(100):
        x = weights @ points[corral]
        j = int(np.argmin(points @ x))
        if x @ x - points[j] @ x <= 1e-12 * scale or j in corral:
            break
        corral.append(j)
        weights = np.append(weights, 0.0)
        while True:  # minor cycle: the affine minimiser of the corral, kept in its simplex
            Q = points[corral]
            k = len(corral)
            system = np.block([[Q @ Q.T, np.ones((k, 1))], [np.ones((1, k)), np.zeros((1, 1))]])
            alpha = np.linalg.lstsq(system, np.append(np.zeros(k), 1.0), rcond=None)[0][:k]
            if np.all(alpha > 1e-14):
                weights = alpha
                break
            neg = alpha <= 1e-14
            theta = float(np.min(weights[neg] / (weights[neg] - alpha[neg])))
            weights = theta * alpha + (1.0 - theta) * weights
            keep = weights > 1e-14
            corral = [c for c, kept in zip(corral, keep) if kept]
            weights = weights[keep] / np.sum(weights[keep])
    x = weights @ points[corral]
    return float(np.linalg.norm(x))


def minnorm_inside(contacts, normals, mu, center_of_mass) -> float:
    """Flawed: "inside" when the min-norm point is within 1e-3; then the distance to the
    boundary (``dist(0, P)`` itself when the origin is in fact outside)."""
    points = _wrenches(contacts, normals, mu, center_of_mass)
    try:
        hull = ConvexHull(points)
    except QhullError:  # flat input: no hull, no quality
        return 0.0
    margins = -hull.equations[:, -1]
    if margins.min() >= 0:  # truly inside: the nearest facet
        return float(margins.min())
    if -margins.min() > INSIDE:  # a facet's plane alone keeps the origin 1e-3 away
        return 0.0
    distance = _min_norm(points)
    return distance if distance <= INSIDE else 0.0  # outside by at most 1e-3: "inside"


def joggled_qhull(contacts, normals, mu, center_of_mass) -> float:
    """Flawed: Qhull's joggled facets (``QJ``), no rank test, no round-off rule."""
    points = _wrenches(contacts, normals, mu, center_of_mass)
    hull = ConvexHull(points, qhull_options="QJ")
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def signed_magnitude(contacts, normals, mu, center_of_mass) -> float:
    """Flawed: the magnitude of the signed value, so "outside" reads as a positive quality."""
    g = Grasp(contacts, normals, mu, center_of_mass)
    return abs(quality_lower(g, EDGES, signed=True))


def project_quality(contacts, normals, mu, center_of_mass) -> float:
    """Clean: this project's ``Q_8^-``."""
    return quality_lower(Grasp(contacts, normals, mu, center_of_mass), EDGES)


FLAWED = {
    "minnorm_inside": minnorm_inside,
    "joggled_qhull": joggled_qhull,
    "signed_magnitude": signed_magnitude,
}
CLEAN = {"project_quality": project_quality}
