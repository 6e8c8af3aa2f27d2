"""An independent implementation of Q_l^- from the paper's formulas, for cross-checks only.

It follows the text literally: ``R(n) = exp(arccos(<e3, n>) xi_v)`` with ``v = e3 x n / |e3 x n|``
(matrix exponential), ``R(-e3) = diag(1, -1, -1)``, edges ``R(n)(mu cos, mu sin, 1)`` for
``j = 1..l``, wrenches ``(f, (c - z) x f)``, one Qhull call with scipy's defaults.  It shares
no code with the package.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm
from scipy.spatial import ConvexHull


def xi(v: np.ndarray) -> np.ndarray:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rotation(n: np.ndarray) -> np.ndarray:
    e3 = np.array([0.0, 0.0, 1.0])
    k = np.cross(e3, n)
    s = np.linalg.norm(k)
    if s == 0.0:
        return np.eye(3) if n[2] > 0 else np.diag([1.0, -1.0, -1.0])
    return expm(np.arccos(np.clip(n[2], -1.0, 1.0)) * xi(k / s))


def edge_wrenches(contacts, normals, mu, z, l: int) -> np.ndarray:
    rows = []
    for c, n in zip(np.asarray(contacts), np.asarray(normals)):
        R = rotation(n / np.linalg.norm(n))
        for j in range(1, l + 1):
            f = R @ np.array([mu * np.cos(2 * np.pi * j / l), mu * np.sin(2 * np.pi * j / l), 1.0])
            rows.append(np.concatenate([f, np.cross(c - z, f)]))
    return np.array(rows)


def q_lower(contacts, normals, mu, l: int, z=(0.0, 0.0, 0.0)) -> float:
    hull = ConvexHull(edge_wrenches(contacts, normals, mu, np.asarray(z, dtype=float), l))
    return max(0.0, float(np.min(-hull.equations[:, -1])))
