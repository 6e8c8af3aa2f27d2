"""Friction-cone edges: R(n) is a rotation taking e3 to n, and the edges lie on (or around) C(n)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from graspq_verify import (
    Grasp,
    InvalidArgumentError,
    friction_edges,
    quality_lower,
    rotation_to_normal,
)

from .reference import rotation as reference_rotation
from .strategies import unit_vectors


@given(unit_vectors())
def test_rotation_is_proper_and_takes_e3_to_n(n: np.ndarray) -> None:
    R = rotation_to_normal(n)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(R[:, 2], n, atol=1e-12)


@given(unit_vectors(min_z=-0.999))
def test_rotation_equals_the_matrix_exponential(n: np.ndarray) -> None:
    """``R(n) = exp(arccos(n_z) xi_(e3 x n / |e3 x n|))`` (the paper's screw form)."""
    np.testing.assert_allclose(rotation_to_normal(n), reference_rotation(n), atol=1e-9)


def test_rotation_at_the_poles() -> None:
    np.testing.assert_array_equal(rotation_to_normal(np.array([0.0, 0.0, 1.0])), np.eye(3))
    np.testing.assert_array_equal(
        rotation_to_normal(np.array([0.0, 0.0, -1.0])), np.diag([1.0, -1.0, -1.0])
    )


@given(
    st.floats(0.0, 2.0 * np.pi),
    st.floats(5e-324, 1e-60, allow_subnormal=True),
)
def test_rotation_next_to_the_south_pole(phi: float, eps: float) -> None:
    """Within 1e-60 of ``-e3`` (down to the smallest subnormal, where ``n_x^2 + n_y^2``
    underflows), ``R(n)`` is finite, orthogonal, takes ``e3`` to ``n`` and equals the limit along
    its direction: the half turn ``2 a a^T - I`` about ``a``, the unit ``e3 x n`` (to 1e-12).
    Found by the thorough profile: a normal ``(3.6e-157, 0, -1)`` made the edges NaN and Qhull's
    rank test raise ``LinAlgError``."""
    n = np.array([eps * np.cos(phi), eps * np.sin(phi), -1.0])
    R = rotation_to_normal(n)
    assert np.all(np.isfinite(R))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(R[:, 2], n, atol=1e-12)
    if n[0] or n[1]:  # the direction survives rounding (subnormals: scaled to 1 first)
        a = np.array([-n[1], n[0], 0.0]) / max(abs(n[0]), abs(n[1]))
        a /= np.linalg.norm(a)
        np.testing.assert_allclose(R, 2.0 * np.outer(a, a) - np.eye(3), atol=1e-12)


def test_classical_value_next_to_the_south_pole() -> None:
    """The grasp the thorough profile found (14 contacts at the origin but one at 3.6e-162, all
    normals e1 but one at ``(3.6e-157, 0, -1)``, mu = 0.001): ``Q_l^-`` is a number (0: every
    contact sits at the same point, no torque can be resisted), not a ``LinAlgError``."""
    contacts = np.zeros((14, 3))
    contacts[11, 0] = 3.64724349e-162
    normals = np.tile([1.0, 0.0, 0.0], (14, 1))
    normals[11] = [3.64724349e-157, 0.0, -1.0]
    assert quality_lower(Grasp(contacts, normals, 0.001), 8) == 0.0


@given(unit_vectors())
def test_edges_lie_on_the_friction_circle(n: np.ndarray) -> None:
    """Inscribed edges: ``<f, n> = 1``, ``|f - n| = mu``; circumscribed:
    ``|f - n| = mu / cos(pi / l)``."""
    mu, l = 0.7, 7
    for circumscribed, radius in ((False, mu), (True, mu / np.cos(np.pi / l))):
        f = friction_edges(n[None, None], np.array([mu]), l, circumscribed)[0, 0]
        np.testing.assert_allclose(f @ n, 1.0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(f - n, axis=1), radius, atol=1e-12)
        # consecutive edges are 2 pi / l apart on the circle
        chord = np.linalg.norm(np.diff(f, axis=0, append=f[:1]), axis=1)
        np.testing.assert_allclose(chord, 2 * radius * np.sin(np.pi / l), atol=1e-12)


def test_standard_disc_matches_the_paper() -> None:
    """For ``n = e3``: ``f_j = (mu cos(2 pi j / l), mu sin(2 pi j / l), 1)``, ``j = 1..l``."""
    l, mu = 5, 0.5
    j = np.arange(1, l + 1)
    expected = np.stack(
        [mu * np.cos(2 * np.pi * j / l), mu * np.sin(2 * np.pi * j / l), np.ones(l)], axis=1
    )
    np.testing.assert_allclose(
        friction_edges(np.array([[[0.0, 0.0, 1.0]]]), np.array([mu]), l)[0, 0], expected, atol=1e-15
    )


@pytest.mark.parametrize("edges", [2, 0, -3, 2.5, True])
def test_edge_count_is_validated(edges) -> None:
    with pytest.raises(InvalidArgumentError, match="^edges"):
        friction_edges(np.array([[[0.0, 0.0, 1.0]]]), np.array([1.0]), edges)
