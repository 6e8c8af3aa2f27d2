"""Friction-cone edges: R(n) is a rotation taking e3 to n, and the edges lie on (or around) C(n)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given

from graspq_verify import (
    InvalidArgumentError,
    friction_edges,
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
