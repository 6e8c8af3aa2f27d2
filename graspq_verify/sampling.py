"""The paper's distribution D(r) = B(r)^m x (S^2)^m x {0} of random grasps (Section IV)."""

from __future__ import annotations

import numpy as np

from . import validate
from .grasp import Grasp, GraspBatch


def unit_vectors(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Directions uniform on the sphere ``S^2``: normalised Gaussians, shape ``shape + (3,)``."""
    while True:
        x = rng.standard_normal(shape + (3,))
        norm = np.linalg.norm(x, axis=-1, keepdims=True)
        if np.all(norm > 1e-12):
            return x / norm


def points_in_ball(rng: np.random.Generator, shape: tuple[int, ...], r: float) -> np.ndarray:
    """Points uniform in the ball ``B(r)`` of R^3: a direction times ``r U^(1/3)``."""
    return unit_vectors(rng, shape) * (r * rng.random(shape) ** (1.0 / 3.0))[..., None]


def sample_grasps(n: int, m: int = 3, r: float = 2.0, mu: float = 1.0, seed: int = 0) -> GraspBatch:
    """``n`` grasps drawn from D(r): contacts uniform in ``B(r)``, normals uniform on ``S^2``.

    The centre of mass is the origin (``z = 0``).  The draw is determined by ``seed`` (numpy's
    ``default_rng``).

    Parameters
    ----------
    n : int
        The number of grasps, ``>= 1``.
    m : int, optional
        Contacts per grasp, ``>= 1`` (default 3, as in the paper's experiments).
    r : float, optional
        The radius ``> 0`` of the ball the contacts are drawn in (the grasps' length unit;
        default 2).
    mu : float, optional
        The friction coefficient ``> 0`` of every contact (default 1).
    seed : int, optional
        The seed ``>= 0`` of ``numpy.random.default_rng`` (default 0).

    Returns
    -------
    GraspBatch
        ``n`` grasps of ``m`` contacts: arrays of shape ``(n, m, 3)``.

    Raises
    ------
    InvalidArgumentError
        ``n`` or ``m`` not an integer ``>= 1``, ``seed`` not an integer ``>= 0``, ``r`` not a
        finite number ``> 0``.
    InvalidGraspError
        ``mu`` not a finite number ``> 0``.

    Notes
    -----
    Contacts are a uniform direction times ``r U^(1/3)`` with ``U`` uniform on [0, 1] (uniform
    in the ball), normals normalised Gaussian vectors (uniform on the sphere), drawn
    independently of the contacts (no object surface): the paper's distribution for comparing
    the algorithms, not a model of real grasps.

    References
    ----------
    .. [1] F. T. Pokorny and D. Kragic, "Classical Grasp Quality Evaluation: New Algorithms and
       Theory", IEEE/RSJ IROS, 2013, Section IV.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> batch = gv.sample_grasps(5, m=4, r=0.1, mu=0.5, seed=1)
    >>> len(batch), batch.contacts.shape
    (5, (5, 4, 3))
    >>> bool(np.linalg.norm(batch.contacts, axis=-1).max() <= 0.1)
    True
    >>> again = gv.sample_grasps(5, m=4, r=0.1, mu=0.5, seed=1)
    >>> bool(np.array_equal(batch.normals, again.normals))
    True
    """
    n, m = validate.integer("n", n), validate.integer("m", m)
    r = float(validate.number("r", r, positive=True))
    rng = np.random.default_rng(validate.integer("seed", seed, least=0))
    contacts = points_in_ball(rng, (n, m), r)
    normals = unit_vectors(rng, (n, m))
    return GraspBatch(contacts, normals, mu)


def perturb(g: Grasp, step: float, rng: np.random.Generator) -> Grasp:
    """A grasp near ``g``: contacts moved by ``step`` times a Gaussian, normals tilted likewise.

    The tilted normals are normalised again; friction and torsion are kept.
    """
    normals = g.normals + step * rng.standard_normal(g.normals.shape)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    contacts = g.contacts + step * rng.standard_normal(g.contacts.shape)
    return Grasp(contacts, normals, g.mu, g.center_of_mass, g.torsion)


def fig3_grasp(eps: float, theta: float, mu: float = 1.0) -> Grasp:
    """The paper's Fig. 3: two fixed contacts on the unit sphere, a third near the north pole.

    ``c_3(eps, theta) = (-sin eps cos theta, -sin eps sin theta, cos eps)``, normals ``n_j = -c_j``.
    """
    a, b = 2 * np.pi / 3 - 0.6, 4 * np.pi / 3 - 0.6
    c = np.array(
        [
            [0.0, -np.sin(a), np.cos(a)],
            [0.0, -np.sin(b), np.cos(b)],
            [-np.sin(eps) * np.cos(theta), -np.sin(eps) * np.sin(theta), np.cos(eps)],
        ]
    )
    return Grasp(c, -c, mu)
