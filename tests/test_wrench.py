"""Wrench map, grasp matrix, support function and its subgradient (the support point)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given

from graspq_verify import (
    Grasp,
    InvalidArgumentError,
    grasp_matrix,
    sample_grasps,
    support_function,
    support_subgradient,
)
from graspq_verify.classical import polytope_wrenches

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
    """The returned subgradient ``s = (x, (c_i - z) x x)`` has ``<s, u> = h_S(u)`` with ``x`` in the
    disc ``D(n_i)``, hence ``h_S(u') >= <s, u'>`` for every ``u'`` (the subgradient inequality of a
    support function)."""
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
    with pytest.raises(InvalidArgumentError, match="^u"):
        support_function(batch, u[0])
    with pytest.raises(InvalidArgumentError, match="^u"):
        support_function(batch[0], np.full(6, np.nan))


def test_support_function_is_positively_homogeneous() -> None:
    g = sample_grasps(1, seed=4)[0]
    u = np.random.default_rng(3).standard_normal((10, 6))
    np.testing.assert_allclose(
        support_function(g, 3.5 * u), 3.5 * support_function(g, u), rtol=1e-12
    )


def test_support_point_when_v_is_nearly_parallel_to_n() -> None:
    """Found by Hypothesis: ``v`` within 1e-6 of ``n`` made the tangent lose orthogonality to
    ``n``."""
    n = np.array([[1, 0, 0], [1, 0, 0], [1, 1e-6, 0.0]])
    g = Grasp(np.zeros((3, 3)), n / np.linalg.norm(n, axis=1, keepdims=True), 1.0)
    u = np.eye(6)[0]
    s = support_subgradient(g, u)
    assert s @ u == pytest.approx(support_function(g, u), abs=1e-15)


def test_wrench_map_against_hand_computed_torques() -> None:
    """``w(f) = (f, (c - z) x f)``, with ``a x b = (a2 b3 - a3 b2, a3 b1 - a1 b3, a1 b2 - a2 b1)``
    worked out by hand (exact in floating point; checked to 1e-15):

    * ``f = e1`` at ``r = (0, 1, 0)``: ``(1*0 - 0*0, 0*1 - 0*0, 0*0 - 1*1) = (0, 0, -1)``;
    * ``f = e2`` at ``r = (0, 0, 1)``: ``(0*0 - 1*1, 1*0 - 0*0, 0*1 - 0*0) = (-1, 0, 0)``;
    * ``f = (1, 2, 3)`` at ``c = (4, 5, 6)``, ``z = (1, 1, 1)``, ``r = (3, 4, 5)``:
      ``(4*3 - 5*2, 5*1 - 3*3, 3*2 - 4*1) = (2, -4, 2)``.

    The reflection ``f x (c - z)`` would negate every torque.  ``G F`` of the grasp with these
    three contacts and forces is the sum: force ``(2, 3, 3)``, torque
    ``(0 - 1 + 2, 0 + 0 - 4, -1 + 0 + 2) = (1, -4, 1)``."""
    from graspq_verify.wrench import wrenches

    z = np.array([1.0, 1.0, 1.0])
    r = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [3.0, 4.0, 5.0]])
    f = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 2.0, 3.0]])
    torque = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [2.0, -4.0, 2.0]])
    w = wrenches(r[None], f[None, :, None, :])  # (1, 3, 1, 6)
    np.testing.assert_allclose(w[0, :, 0, :3], f, rtol=0, atol=1e-15)
    np.testing.assert_allclose(w[0, :, 0, 3:], torque, rtol=0, atol=1e-15)
    normals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    g = Grasp(z + r, normals, 0.5, z)
    np.testing.assert_allclose(g.offsets, r, rtol=0, atol=1e-15)
    np.testing.assert_allclose(
        grasp_matrix(g) @ f.ravel(), [2.0, 3.0, 3.0, 1.0, -4.0, 1.0], rtol=0, atol=1e-14
    )


def test_support_function_and_frames_agree_with_the_hand_computed_wrench() -> None:
    """One contact at ``c = (0, 1, 0)``, ``z = 0``, inward normal ``n = e1``, ``mu = 1/2``;
    Lemma 3.5 with ``v = a + b x (c - z)``, ``h = <n, v> + mu |n x v|``, all by hand (checked to
    1e-15):

    * ``u = -e6`` (``a = 0``, ``b = (0, 0, -1)``): ``v = (0*0 - (-1)*1, (-1)*0 - 0*0, 0*1 - 0*0)
      = (1, 0, 0)``, so ``h = 1 + 0``; ``v`` is along ``n``: the (paper's) subgradient is the
      centre's wrench ``(n, r x n) = (1, 0, 0, 0, 0, -1)`` and ``<u, w> = 1 = h``;
    * ``u = e4`` (``b = (1, 0, 0)``): ``v = (0*0 - 0*1, 0*0 - 1*0, 1*1 - 0*0) = (0, 0, 1)``,
      ``n x v = (0*1 - 0*0, 0*0 - 1*1, 1*0 - 0*0) = (0, -1, 0)``, so ``h = 0 + 1/2``; the support
      force is ``n + mu e3 = (1, 0, 1/2)``, its torque ``(1*(1/2) - 0*0, 0*1 - 0*(1/2), 0*0 - 1*1)
      = (1/2, 0, -1)``, and ``<u, w> = 1/2 = h``.

    The frames: ``R(e1)`` turns by 90 degrees about ``e3 x e1 = e2``, so ``t1 = R e1 = (0, 0, -1)``
    and ``t2 = R e2 = e2``; the rows ``(n, r x n)``, ``(t1, r x t1)``, ``(t2, r x t2)`` are
    ``r x t1 = (1*(-1) - 0*0, 0*0 - 0*(-1), 0*0 - 1*0) = (-1, 0, 0)`` and ``r x t2 = 0``, and the
    circle point at angle 0 is ``n + mu t1 = (1, 0, -1/2)`` with torque
    ``(1*(-1/2) - 0*0, 0*1 - 0*(-1/2), 0*0 - 1*1) = (-1/2, 0, -1)``.  A flipped torque sign in any
    of the maps negates the torque parts and breaks these equalities."""
    from graspq_verify.wrench import circle_wrenches, contact_frames, frame_support

    g = Grasp([[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]], 0.5)
    u = np.array([[0.0, 0, 0, 0, 0, -1], [0.0, 0, 0, 1, 0, 0]])
    h_hand = np.array([1.0, 0.5])
    w_hand = np.array([[1.0, 0, 0, 0, 0, -1], [1.0, 0, 0.5, 0.5, 0, -1]])
    np.testing.assert_allclose(support_function(g, u), h_hand, rtol=0, atol=1e-15)
    np.testing.assert_allclose(support_subgradient(g, u), w_hand, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.sum(w_hand * u, axis=1), h_hand, rtol=0, atol=1e-15)
    frames = contact_frames(g.offsets[None], g.normals[None])
    frames_hand = np.array([[1.0, 0, 0, 0, 0, -1], [0.0, 0, -1, -1, 0, 0], [0.0, 1, 0, 0, 0, 0]])
    np.testing.assert_allclose(frames[0, 0], frames_hand, rtol=0, atol=1e-15)
    h, grad = frame_support(np.repeat(frames, 2, axis=0), np.full(2, 0.5), u, centre=True)
    np.testing.assert_allclose(h, h_hand, rtol=0, atol=1e-15)
    np.testing.assert_allclose(grad, w_hand, rtol=0, atol=1e-15)
    point = circle_wrenches(frames[0], 0.5, np.array([0]), np.array([0.0]))
    np.testing.assert_allclose(point, [[1.0, 0, -0.5, -0.5, 0, -1]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(
        grasp_matrix(g) @ np.array([1.0, 0.0, -0.5]), point[0], rtol=0, atol=1e-15
    )


def test_edge_wrenches_are_points_of_s_in_the_grasp_matrix_convention() -> None:
    """Every edge wrench ``w_ij = (f_ij, (c_i - z) x f_ij)`` of ``polytope_wrenches`` is ``G F``
    for the force vector ``F`` with ``f_ij`` at contact ``i`` and zero elsewhere (to 1e-12), and
    ``<u, w_ij> <= h_S(u) + 1e-12`` for seeded unit ``u``: the hull, the grasp matrix and the
    support function share one torque sign."""
    batch = sample_grasps(6, mu=0.6, seed=141)
    rng = np.random.default_rng(142)
    for g in batch:
        w = polytope_wrenches(g, 5)[0].reshape(g.m, 5, 6)
        G = grasp_matrix(g)
        for i in range(g.m):
            F = np.zeros((5, g.m, 3))
            F[:, i] = w[i, :, :3]
            np.testing.assert_allclose(F.reshape(5, -1) @ G.T, w[i], rtol=0, atol=1e-12)
        u = rng.standard_normal((20, 6))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        assert np.all(w.reshape(-1, 6) @ u.T <= support_function(g, u)[None, :] + 1e-12)


def test_subgradient_refuses_models_outside_the_paper() -> None:
    """A per-contact ``mu`` or a soft finger is refused naming the field (the closed form is the
    paper's hard-contact one; a soft finger's support point is elsewhere: no silent answer)."""
    from graspq_verify import GraspBatch, InvalidArgumentError, support_subgradient

    c = np.array([[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]])
    n = -c
    for kwargs, field in (
        ({"mu": np.array([[0.5, 0.6, 0.7]])}, "mu"),
        ({"torsion": 0.1}, "torsion"),
    ):
        batch = GraspBatch(
            c, n, kwargs.get("mu", 0.5), np.zeros((1, 3)), kwargs.get("torsion", 0.0)
        )
        with pytest.raises(InvalidArgumentError) as info:
            support_subgradient(batch, np.eye(6)[0][None])
        assert info.value.field == field
