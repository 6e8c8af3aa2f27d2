"""Q_l^- by Qhull: agreement with an independent implementation, degenerate input, retries."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.spatial

from graspq_verify import (
    Grasp,
    HullError,
    hull_quality,
    quality_lower,
    quality_outer,
    sample_grasps,
)
from graspq_verify import qhull as qhull_module

from . import reference


@pytest.mark.parametrize("edges, n", [(8, 150), (20, 40)])
def test_values_equal_an_independent_implementation(edges: int, n: int) -> None:
    """Same definitions, written independently (tests/reference.py): equal to 1e-7 on random
    grasps."""
    batch = sample_grasps(n, seed=21, mu=1.0)
    ours = quality_lower(batch, edges)
    theirs = np.array(
        [reference.q_lower(batch.contacts[i], batch.normals[i], 1.0, edges) for i in range(n)]
    )
    np.testing.assert_allclose(ours, theirs, atol=1e-7, rtol=0)
    assert np.sum(ours > 0) >= 3


def test_independent_implementation_with_offset_centre_and_low_friction() -> None:
    rng = np.random.default_rng(4)
    for _ in range(20):
        c = rng.uniform(-1, 1, (4, 3))
        n = -c / np.linalg.norm(c, axis=1, keepdims=True) + 0.3 * rng.standard_normal((4, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        z = rng.uniform(-0.2, 0.2, 3)
        ours = quality_lower(Grasp(c, n, 0.4, z), 8)
        assert ours == pytest.approx(reference.q_lower(c, n, 0.4, 8, z), abs=1e-7)


def test_batch_equals_single_grasps_and_threads_do_not_change_values() -> None:
    batch = sample_grasps(40, seed=9)
    serial = quality_lower(batch, 6, workers=1)
    np.testing.assert_array_equal(quality_lower(batch, 6, workers=2), serial)
    np.testing.assert_array_equal([quality_lower(g, 6) for g in batch], serial)


def test_signed_variant_agrees_in_sign() -> None:
    batch = sample_grasps(200, seed=3)
    plain = quality_lower(batch, 8)
    signed = quality_lower(batch, 8, signed=True)
    np.testing.assert_array_equal(np.maximum(signed, 0.0), plain)
    assert np.any(signed < 0)


def _refuse_calls(*args, **kwargs):
    raise AssertionError("Qhull must not be called on flat input")


@pytest.mark.parametrize(
    "contacts, normals",
    [
        ([[0, 0, 1]], [[0, 0, -1]]),  # one contact
        ([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]]),  # antipodal pinch
        ([[1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [0, -1, 0]]),  # two contacts, any
    ],
)
def test_low_rank_wrench_sets_give_zero_without_qhull(monkeypatch, contacts, normals) -> None:
    """One or two contacts span at most 5 dimensions of wrench space: no interior, ``Q_l^- = 0``."""
    g = Grasp(contacts, normals, 0.8)
    monkeypatch.setattr(qhull_module, "ConvexHull", _refuse_calls)
    result = hull_quality(g, 8)
    assert result.value[0] == 0.0
    assert result.rank[0] < 6
    assert result.method[0] == "flat"
    assert quality_outer(g, 8) == 0.0


def test_signed_value_of_flat_sets() -> None:
    """A pinch holds the origin in ``S`` (``q = 0``): signed value 0.  One contact:
    ``-dist(0, aff S) < 0``."""
    pinch = Grasp([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5)
    assert quality_lower(pinch, 8, signed=True) == 0.0
    single = Grasp([[0, 0, 1]], [[0, 0, -1]], 0.5)
    # for c = e3, n = -e3 the wrenches (f, c x f) with <f, n> = 1 fill the plane
    # {(x, y, -1, -y, x, 0)}, which passes at distance 1 from the origin
    assert quality_lower(single, 8, signed=True) == pytest.approx(-1.0, abs=1e-12)


def test_qhull_errors_are_retried_and_never_leak(monkeypatch) -> None:
    g = sample_grasps(1, seed=0)[0]
    expected = quality_lower(g, 8)
    real = scipy.spatial.ConvexHull
    calls = []

    def flaky(points, qhull_options=None):
        calls.append(qhull_options)
        if len(calls) == 1:
            raise scipy.spatial.QhullError("QH6271 qhull topology error (qh_check_dupridge)")
        return real(points, qhull_options=qhull_options)

    monkeypatch.setattr(qhull_module, "ConvexHull", flaky)
    result = hull_quality(g, 8)
    assert calls[:2] == [None, "Qx C-0"]  # qhull.OPTIONS: exact option sets come first
    assert result.method[0] == "qhull:Qx C-0"
    assert result.value[0] == pytest.approx(expected, abs=1e-12)

    def broken(points, qhull_options=None):
        raise scipy.spatial.QhullError("QH6271 qhull topology error")

    monkeypatch.setattr(qhull_module, "ConvexHull", broken)
    with pytest.raises(HullError, match="every option set"):
        quality_lower(g, 8)


def test_qhull_flat_report_counts_as_flat(monkeypatch) -> None:
    g = sample_grasps(1, seed=0)[0]

    def flat(points, qhull_options=None):
        raise scipy.spatial.QhullError("QH6154 Qhull precision error: initial simplex is flat")

    monkeypatch.setattr(qhull_module, "ConvexHull", flat)
    result = hull_quality(g, 8)
    assert result.value[0] == 0.0 and result.method[0] == "flat"


def test_near_degenerate_pinch_is_robust() -> None:
    """Nearly antipodal contacts: no exception, and the value respects the lower/outer order."""
    rng = np.random.default_rng(0)
    for scale in (1e-12, 1e-9, 1e-6):
        tilt = scale * rng.standard_normal((2, 3))
        c = np.array([[1.0, 0, 0], [-1.0, 0, 0]]) + tilt
        n = -np.array([[1.0, 0, 0], [-1.0, 0, 0]]) + tilt
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        g = Grasp(np.vstack([c, [[0, 0, 1.0]]]), np.vstack([n, [[0, 0, -1.0]]]), 0.5)
        assert 0.0 <= quality_lower(g, 8) <= quality_outer(g, 8) + 1e-9
