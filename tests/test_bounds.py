"""Err(r, l), the Lipschitz constant and the grasp distance of Theorem 3.6."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given

from graspq_verify import Grasp, contact_radius, error_bound, grasp_distance, lipschitz_constant

from .strategies import grasps


def test_error_bound_formula_and_the_papers_figure() -> None:
    """``Err(r, l) = mu (1 + r)(1 - cos(pi / l))``; the paper quotes Err(2, 20) = 0.037 and
    Err(2, 40) = 0.0092."""
    assert error_bound(2.0, 20, 1.0) == pytest.approx(3 * (1 - np.cos(np.pi / 20)))
    assert round(error_bound(2.0, 20, 1.0), 3) == 0.037
    assert round(error_bound(2.0, 40, 1.0), 4) == 0.0092
    np.testing.assert_allclose(
        error_bound(np.array([1.0, 2.0]), 8, 0.5),
        0.5 * np.array([2.0, 3.0]) * (1 - np.cos(np.pi / 8)),
    )


def test_lipschitz_constant() -> None:
    assert lipschitz_constant(2.0, 1.0) == 6.0
    assert lipschitz_constant(0.0, 0.2) == pytest.approx(1.2)


@given(grasps(m=3), grasps(m=3), grasps(m=3))
def test_grasp_distance_is_a_pseudometric(a: Grasp, b: Grasp, c: Grasp) -> None:
    assert grasp_distance(a, a) == 0.0
    assert grasp_distance(a, b) == pytest.approx(grasp_distance(b, a))
    assert grasp_distance(a, c) <= grasp_distance(a, b) + grasp_distance(b, c) + 1e-12


def test_distance_ignores_a_common_translation() -> None:
    g = Grasp([[1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [0, -1, 0]], 0.5)
    moved = Grasp(g.contacts + 3.0, g.normals, 0.5, g.center_of_mass + 3.0)
    assert grasp_distance(g, moved) == 0.0
    assert contact_radius(g) == 1.0


def test_the_models_bounds_are_the_papers_on_the_papers_model() -> None:
    """``model.error_bounds`` and ``model.lipschitz_constants`` on hard contacts, one ``mu``, L1
    and torque scale 1 equal Lemma 3.2's ``mu (1 + r)(1 - cos(pi / l))`` and Theorem 3.6's
    ``(1 + mu)(1 + r)`` of ``bounds`` (``r`` the contact radius), to 1e-15 relative."""
    from graspq_verify import GraspBatch, Model, error_bounds, lipschitz_constants, sample_grasps

    batch = sample_grasps(50, seed=7)
    assert isinstance(batch, GraspBatch)
    r = contact_radius(batch)
    for edges in (4, 8, 20):
        np.testing.assert_allclose(
            error_bounds(batch, Model(), edges), error_bound(r, edges, batch.mu), rtol=1e-15
        )
    np.testing.assert_allclose(
        lipschitz_constants(batch, Model()), lipschitz_constant(r, batch.mu), rtol=1e-15
    )
