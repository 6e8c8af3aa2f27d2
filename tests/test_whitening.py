"""The whitened direction coordinates of the min-norm search (``whitening.py``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given

from graspq_verify import Grasp, GraspBatch, reject_unstable, sample_grasps
from graspq_verify.whitening import whiten
from graspq_verify.wrench import contact_frames, frame_support

from .strategies import directions, grasps


def _whitened(g) -> tuple:
    batch = g.as_batch() if isinstance(g, Grasp) else g
    frames = contact_frames(batch.offsets, batch.normals)
    white, w = whiten(frames, batch.offsets)
    return batch, frames, white, w


@given(grasps(m=3), directions())
def test_whitened_support_function_is_h_at_B_u(g: Grasp, u: np.ndarray) -> None:
    """``h_{B^T S}(u') = h_S(B u')`` to round-off (``1e-12`` of the scale
    ``|B u'| (1 + mu)(1 + r)``), and the whitened support point is ``B^T`` times the original
    one."""
    batch, frames, white, w = _whitened(g)
    h_white, s_white = frame_support(white, batch.mu, u[None])
    bu = w.B[0] @ u
    h, s = frame_support(frames, batch.mu, bu[None])
    r = np.linalg.norm(g.offsets, axis=1).max()
    scale = np.linalg.norm(bu) * (1 + g.mu) * (1 + r)
    assert abs(h_white[0] - h[0]) <= 1e-12 * scale + 1e-15
    np.testing.assert_allclose(
        s_white[0], w.B[0].T @ s[0], atol=1e-12 * (1 + np.abs(s[0]).max()) * np.abs(w.B[0]).max()
    )


@given(grasps(m=3))
def test_whitened_frames_are_orthonormal(g: Grasp) -> None:
    """``(M B)^T (M B) = I`` for the stacked frames ``M``, to ``1e-6``, on grasps whose contacts are
    far from collinear (inertia ``J`` about their centroid with ``lambda_min >= 1e-3 trace``: the
    ``1e-9`` ridge then moves the torque block by at most ``3.3e-7``) and that ``whiten`` does not
    leave alone (spread within ``SPREAD_RANGE``, centroid within ``FAR`` spreads)."""
    from graspq_verify.whitening import FAR, SPREAD_RANGE

    p = g.offsets.mean(axis=0)
    rc = g.offsets - p
    spread = float(np.sum(rc * rc))
    J = spread * np.eye(3) - rc.T @ rc
    assume(np.linalg.eigvalsh(J)[0] >= 1e-3 * np.trace(J) and np.trace(J) > 0)
    assume(SPREAD_RANGE[0] <= np.sqrt(spread / g.m) <= SPREAD_RANGE[1] and p @ p <= FAR**2 * spread)
    _, _, white, w = _whitened(g)
    M = white[0].reshape(-1, 6)
    np.testing.assert_allclose(M.T @ M, np.eye(6), atol=1e-6)


def test_point_scale_is_the_frobenius_norm_of_B_inverse_transpose() -> None:
    """``point_scale = |B^{-T}|_F`` (the closed form against numpy's inverse), to 1e-12."""
    batch = sample_grasps(300, m=4, seed=21)
    _, _, _, w = _whitened(batch)
    binv_t = np.linalg.inv(w.B).transpose(0, 2, 1)
    np.testing.assert_allclose(w.point_scale, np.linalg.norm(binv_t, axis=(1, 2)), rtol=1e-12)


def test_whitening_loses_no_rejection_at_any_scale() -> None:
    """Scaling every contact and ``z`` by ``s`` scales the torques of ``S``
    (``S_s = diag(I, s I) S``), so a witness exists at every scale; the rejection's margin is in the
    original units.  Over ``s = 1e-20 .. 1e20`` (whitened between 1e-4 and 1e4) the search rejects
    at least as many of 300 seeded grasps as the search in the original coordinates (``B = I``
    patched in)."""
    import graspq_verify.rejection as subgradient
    from graspq_verify.whitening import Whitening

    base = sample_grasps(300, seed=5)
    for s in (1e-20, 1e-6, 1e-3, 0.1, 10.0, 1e3, 1e6, 1e20):
        batch = GraspBatch(base.contacts * s, base.normals, base.mu, base.center_of_mass * s)
        whitened = reject_unstable(batch).unstable
        real = subgradient.whiten
        subgradient.whiten = lambda frames, offsets: (
            frames,
            Whitening(
                np.broadcast_to(np.eye(6), (len(frames), 6, 6)), np.full(len(frames), np.sqrt(6.0))
            ),
        )
        try:
            plain = reject_unstable(batch).unstable
        finally:
            subgradient.whiten = real
        assert whitened.sum() >= plain.sum() > 0


def test_degenerate_grasps_keep_the_identity() -> None:
    """Coincident contacts (``J = 0``) and contacts far from ``z`` beside their spread keep
    ``B = I``; the rejection then behaves as without whitening and its witnesses still re-check."""
    rng = np.random.default_rng(5)
    normals = rng.standard_normal((3, 3, 3))
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    same = np.zeros((3, 3))
    far = np.array([[1e7, 0.0, 0.0], [1e7 + 1e-3, 0.0, 0.0], [1e7, 1e-3, 0.0]])
    spread_out = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    batch = GraspBatch(np.stack([same, far, spread_out]), normals, 0.5)
    _, _, white, w = _whitened(batch)
    assert np.array_equal(w.B[0], np.eye(6)) and np.array_equal(w.B[1], np.eye(6))
    assert not np.array_equal(w.B[2], np.eye(6))
    assert np.all(np.isfinite(white)) and np.all(np.isfinite(w.point_scale))
    result = reject_unstable(batch)
    for k in np.flatnonzero(result.unstable):
        assert np.linalg.norm(result.witness[k]) <= 1 + 1e-12
        assert (
            frame_support(
                contact_frames(batch.offsets[k : k + 1], batch.normals[k : k + 1]),
                batch.mu[k : k + 1],
                result.witness[k : k + 1],
            )[0][0]
            < 0
        )


def test_whitening_shortens_the_search(monkeypatch) -> None:
    """On 400 seeded grasps of D(2) (mu = 1), the whitened min-norm search rejects the same grasps
    as the search in the original coordinates (``B = I``, patched in) and spends fewer evaluations
    of ``h_S`` on them, on average."""
    import graspq_verify.rejection as subgradient
    from graspq_verify.whitening import Whitening

    batch = sample_grasps(400, seed=33)
    whitened = reject_unstable(batch, max_iter=400)

    def identity(frames, offsets):
        n = len(frames)
        return frames, Whitening(np.broadcast_to(np.eye(6), (n, 6, 6)), np.full(n, np.sqrt(6.0)))

    monkeypatch.setattr(subgradient, "whiten", identity)
    plain = reject_unstable(batch, max_iter=400)
    assert np.array_equal(whitened.unstable, plain.unstable)
    rows = whitened.unstable
    assert whitened.iterations[rows].mean() < plain.iterations[rows].mean()


@pytest.mark.parametrize("torque_scale", [0.3, 3.0])
def test_whitening_carries_the_models_frames(torque_scale: float) -> None:
    """Under a contact model (per-contact ``mu``, soft fingers on some contacts, torque scale 0.3
    or 3), ``B`` is built from the model's moment arms and the twist rows are mapped by the same
    ``B`` (``Whitening.rows``): ``h_{B^T S}(u') = h_S(B u')`` for both metrics to ``1e-12`` of
    ``|B u'| L`` (``L = model.wrench_scale``), the support points are ``B^T`` times the original
    ones, and the frame rows are whitened as for hard contacts at ``z + lambda (c_i - z)``."""
    from graspq_verify.model import arms, frames_of, model_of, wrench_scale
    from graspq_verify.rejection import _whitened as whitened_frames

    base = sample_grasps(200, seed=17)
    rng = np.random.default_rng(17)
    torsion = rng.uniform(0.05, 0.5, (200, 3)) * (rng.random((200, 3)) < 0.6)
    batch = GraspBatch(
        base.contacts, base.normals, rng.uniform(0.3, 1.2, (200, 3)), torsion=torsion
    )
    moved = GraspBatch(torque_scale * base.contacts, base.normals, 1.0)
    _, _, white_moved, w_moved = _whitened(moved)
    u = rng.standard_normal((200, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    for metric in ("L1", "Linf"):
        model = model_of(metric, torque_scale)
        frames = frames_of(batch, model)
        rows, w = whiten(frames.rows, arms(batch, model))
        np.testing.assert_array_equal(w.B, w_moved.B)
        np.testing.assert_allclose(rows, white_moved, rtol=0.0, atol=1e-12)
        white = whitened_frames(frames, rows, w)
        h_white, s_white = white.support(u)
        bu = np.einsum("kij,kj->ki", w.B, u)
        h, s = frames.support(bu)
        scale = np.linalg.norm(bu, axis=1) * wrench_scale(batch, model)
        assert np.all(np.abs(h_white - h) <= 1e-12 * scale)
        expected = np.einsum("kji,kj->ki", w.B, s)  # B^T s
        size = np.abs(s).max(axis=1) * np.abs(w.B).max(axis=(1, 2))
        assert np.all(np.abs(s_white - expected).max(axis=1) <= 1e-12 * (1.0 + size))
