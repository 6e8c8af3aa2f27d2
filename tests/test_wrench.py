"""Wrench map, grasp matrix, support function and its subgradient (the support point)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given

from graspq_verify import (
    Grasp,
    InvalidGraspError,
    grasp_matrix,
    sample_grasps,
    support_function,
    support_subgradient,
)
from graspq_verify.hull import polytope_wrenches

from .strategies import directions, grasps


@given(grasps(m=4))
def test_grasp_matrix_sums_the_contact_wrenches(g: Grasp) -> None:
    """``G F = sum_i (F_i, (c_i - z) x F_i)``."""
    F = np.arange(12, dtype=float).reshape(4, 3) - 5.0
    expected = np.concatenate([F.sum(axis=0), np.cross(g.offsets, F).sum(axis=0)])
    np.testing.assert_allclose(grasp_matrix(g) @ F.ravel(), expected, atol=1e-12)


@given(grasps(m=3), directions())
def test_support_function_bounds_every_edge_wrench(g: Grasp, u: np.ndarray) -> None:
    """The edge wrenches lie in ``S``, so ``<u, w_ij> <= h_S(u)``."""
    w = polytope_wrenches(g, 16)[0]
    assert np.max(w @ u) <= support_function(g, u) + 1e-12


@given(grasps(m=3), directions())
def test_subgradient_is_a_point_of_s_attaining_h(g: Grasp, u: np.ndarray) -> None:
    """The returned subgradient ``s = (x, (c_i - z) x x)`` has ``<s, u> = h_S(u)`` with ``x`` in the disc ``D(n_i)``,
    hence ``h_S(u') >= <s, u'>`` for every ``u'`` (the subgradient inequality of a support function)."""
    s = support_subgradient(g, u)
    assert s @ u == pytest.approx(support_function(g, u), abs=1e-12)
    other = np.random.default_rng(0).standard_normal((32, 6))
    assert np.all(support_function(g, other) >= other @ s - 1e-12)


def test_batch_shapes() -> None:
    batch = sample_grasps(5, seed=2)
    u = np.random.default_rng(1).standard_normal((5, 7, 6))
    h = support_function(batch, u)
    assert h.shape == (5, 7)
    assert support_function(batch, u[:, 0]).shape == (5,)
    assert support_subgradient(batch, u).shape == (5, 7, 6)
    for i in range(5):
        np.testing.assert_allclose(support_function(batch[i], u[i]), h[i], atol=1e-15)
    with pytest.raises(InvalidGraspError, match="^u"):
        support_function(batch, u[0])
    with pytest.raises(InvalidGraspError, match="^u"):
        support_function(batch[0], np.full(6, np.nan))


def test_support_function_is_positively_homogeneous() -> None:
    g = sample_grasps(1, seed=4)[0]
    u = np.random.default_rng(3).standard_normal((10, 6))
    np.testing.assert_allclose(
        support_function(g, 3.5 * u), 3.5 * support_function(g, u), rtol=1e-12
    )


def test_support_point_when_v_is_nearly_parallel_to_n() -> None:
    """Found by Hypothesis: ``v`` within 1e-6 of ``n`` made the tangent lose orthogonality to ``n``."""
    n = np.array([[1, 0, 0], [1, 0, 0], [1, 1e-6, 0.0]])
    g = Grasp(np.zeros((3, 3)), n / np.linalg.norm(n, axis=1, keepdims=True), 1.0)
    u = np.eye(6)[0]
    s = support_subgradient(g, u)
    assert s @ u == pytest.approx(support_function(g, u), abs=1e-15)
