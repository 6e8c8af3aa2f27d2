"""The paper's D(r): seeded, contacts in B(r), unit normals, z = 0."""

from __future__ import annotations

import numpy as np
import pytest

from graspq_verify import InvalidArgumentError, InvalidGraspError, sample_grasps


@pytest.mark.parametrize("m", [1, 3, 8])
def test_samples_lie_in_the_ball_with_unit_normals(m: int) -> None:
    batch = sample_grasps(2000, m=m, r=2.0, seed=7)
    assert batch.contacts.shape == (2000, m, 3)
    assert np.all(np.linalg.norm(batch.contacts, axis=-1) <= 2.0)
    np.testing.assert_allclose(np.linalg.norm(batch.normals, axis=-1), 1.0, atol=1e-12)
    assert np.all(batch.center_of_mass == 0.0)


def test_seeded_and_uniform() -> None:
    a, b = sample_grasps(20000, seed=5), sample_grasps(20000, seed=5)
    np.testing.assert_array_equal(a.contacts, b.contacts)
    assert not np.array_equal(a.contacts, sample_grasps(20000, seed=6).contacts)
    # uniform in the ball: P(|c| <= r/2) = 1/8; uniform on the sphere: E[n] = 0, E[n_z^2] = 1/3.
    # With 60 000 draws the standard errors are 0.0014, 0.0024 and 0.0012;
    # the tolerances are 5 of them.
    inner = np.mean(np.linalg.norm(a.contacts, axis=-1) <= 1.0)
    assert inner == pytest.approx(1 / 8, abs=5 * 0.0014)
    assert np.all(np.abs(a.normals.reshape(-1, 3).mean(axis=0)) < 5 * 0.0024)
    assert np.mean(a.normals[..., 2] ** 2) == pytest.approx(1 / 3, abs=5 * 0.0012)


def test_bad_parameters() -> None:
    with pytest.raises(InvalidArgumentError, match="^n"):
        sample_grasps(0)
    with pytest.raises(InvalidGraspError, match="^mu"):
        sample_grasps(3, mu=0.0)
