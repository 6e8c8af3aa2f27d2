"""Hypothesis strategies for grasps, built by construction (no heavy filtering)."""

from __future__ import annotations

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

from graspq_verify import Grasp, GraspBatch

# the package's own strategies (audit_callable draws from them): one definition of each
from graspq_verify.audit.strategies import points_in_ball, unit_vectors

__all__ = ["points_in_ball", "unit_vectors"]  # re-exported for the test modules

#: Examples per test under the ``dev`` and ``thorough`` profiles (registered in conftest.py).
DEV_EXAMPLES, THOROUGH_EXAMPLES = 60, 1000


def examples(n: int) -> int:
    """A test's own example count ``n`` (a slow test sets one below the profile's), scaled like
    the active profile: ``n`` under ``dev`` and ``ci``, ``n * 1000 / 60`` under ``thorough``.

    (A test's ``@settings(max_examples=n)`` overrides the profile; without this the thorough
    profile would run such tests no more often than the default.)
    """
    if settings.get_current_profile_name() == "thorough":
        return max(n, round(n * THOROUGH_EXAMPLES / DEV_EXAMPLES))
    return n


@st.composite
def directions(draw, dim: int = 6) -> np.ndarray:
    """A unit vector in R^dim (normalised box draw, rejecting the tiny ones)."""
    x = np.array(draw(st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=dim, max_size=dim)))
    if np.linalg.norm(x) < 1e-3:
        x = np.eye(dim)[0]
    return x / np.linalg.norm(x)


_FRICTION = st.floats(0.1, 2.0, allow_nan=False)


@st.composite
def grasps(draw, m: int = 3, r: float = 2.0, mu=_FRICTION) -> Grasp:
    """A grasp of ``m`` contacts in ``B(r)`` with unit normals, ``z`` in ``B(r / 4)`` and friction
    ``mu``."""
    contacts = np.array([draw(points_in_ball(r)) for _ in range(m)])
    normals = np.array([draw(unit_vectors()) for _ in range(m)])
    z = draw(points_in_ball(r / 4))
    mu_value = draw(mu) if isinstance(mu, st.SearchStrategy) else float(mu)
    return Grasp(contacts + z, normals, mu_value, z)


def inward_batch(
    n: int, m: int = 3, mu: float = 0.5, noise: float = 0.4, seed: int = 0
) -> GraspBatch:
    """Seeded grasps that are often force-closure: contacts at radius in ``[0.5, 2]``, normals
    pointing roughly at the centre (``-c/|c|`` plus Gaussian noise of scale ``noise``), ``z = 0``.

    D(2) at low friction is almost never stable; these keep the ``Q > 0`` branch of a claim tested.
    """
    rng = np.random.default_rng(seed)
    direction = rng.standard_normal((n, m, 3))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    contacts = direction * rng.uniform(0.5, 2.0, (n, m, 1))
    normals = -direction + noise * rng.standard_normal((n, m, 3))
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    return GraspBatch(contacts, normals, mu)


@st.composite
def pinch_grasps(draw, extra: int = 1, mu: float = 0.5) -> Grasp:
    """A grasp holding an antipodal pinch: two contacts squeezing along their joining line.

    The pinch forces ``f`` and ``-f`` along the line lie in both cones and cancel, so ``0 in S``
    and ``q >= 0``; with nothing else the origin is on the boundary (``q = 0``).
    """
    axis = draw(unit_vectors())
    centre = draw(points_in_ball(1.0))
    half = draw(st.floats(0.2, 1.0))
    contacts = [centre + half * axis, centre - half * axis]
    normals = [-axis, axis]
    for _ in range(extra):
        contacts.append(draw(points_in_ball(2.0)))
        normals.append(draw(unit_vectors()))
    return Grasp(np.array(contacts), np.array(normals), mu)
