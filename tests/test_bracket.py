"""The certified bracket: it contains the classical values, agrees with the exact layer, and closes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

from graspq_verify import (
    Grasp,
    GraspBatch,
    InvalidGraspError,
    exact_bracket,
    quality_lower,
    sample_grasps,
    socp,
    support_function,
    upper_bound,
)
from graspq_verify.bracket import into_cones

from .strategies import inward_batch, pinch_grasps

HULL_ATOL = 1e-9


@pytest.fixture(scope="module")
def bracketed() -> tuple:
    batch = GraspBatch.from_grasps(
        list(sample_grasps(16, seed=60)) + list(inward_batch(14, mu=0.8, noise=0.2, seed=61))
    )
    return batch, [exact_bracket(g) for g in batch]


def test_brackets_close_to_the_tolerance(bracketed) -> None:
    batch, brackets = bracketed
    assert all(b.converged and b.width <= 1e-6 for b in brackets), [
        b.reason for b in brackets if not b.converged
    ]
    assert sum(b.lower > 0 for b in brackets) >= 5 and sum(b.upper < 0 for b in brackets) >= 5


def test_bracket_contains_the_classical_values(bracketed) -> None:
    """``Q_l^- <= max(0, upper)`` for every ``l`` (Lemma 3.1) and ``max(0, lower) <= Q^+`` (Algorithm 2)."""
    batch, brackets = bracketed
    plus = upper_bound(batch, restarts=3, iters=300).Q_upper
    for l in (3, 4, 8, 12):
        lower_l = quality_lower(batch, l)
        for k, b in enumerate(brackets):
            assert lower_l[k] <= max(0.0, b.upper) + HULL_ATOL, (l, k)
    for k, b in enumerate(brackets):
        assert max(0.0, b.lower) <= plus[k] + 1e-12, k


def test_bracket_sign_agrees_with_the_force_closure_margin(bracketed) -> None:
    batch, brackets = bracketed
    for g, b in zip(batch, brackets):
        sign = socp.force_closure_margin(g).extra["sign"]
        if b.lower > 1e-6:
            assert sign == "positive"
        if b.upper < -1e-6:
            assert sign == "negative"


def test_bracket_evidence(bracketed) -> None:
    """The direction attains the upper bound; forces or inner points attain the lower bound."""
    batch, brackets = bracketed
    for g, b in zip(batch, brackets):
        assert support_function(g, b.direction) == pytest.approx(b.upper, abs=1e-12)
        if b.lower <= 0:
            F = b.forces
            fn = np.sum(F * g.normals, axis=1)
            assert np.all(np.linalg.norm(F - fn[:, None] * g.normals, axis=1) <= g.mu * fn + 1e-12)
            assert -np.linalg.norm(socp.grasp_matrix(g) @ F.ravel()) == pytest.approx(
                b.lower, abs=1e-15
            )
        else:
            assert b.inner_contact.shape == b.inner_angle.shape and b.inner_contact.size >= 7


def test_marginal_and_flat_grasps() -> None:
    pinch = Grasp.load("examples/pinch_marginal.json")
    b = exact_bracket(pinch)
    assert b.converged and -1e-6 <= b.lower <= 0 <= b.upper <= 1e-6


def test_into_cones_moves_forces_inside() -> None:
    g = sample_grasps(1, seed=3)[0]
    F = np.random.default_rng(0).standard_normal((3, 3))
    F[:, :] += 2 * g.normals  # a positive normal part
    G = into_cones(g, F)
    fn = np.sum(G * g.normals, axis=1)
    assert np.all(np.linalg.norm(G - fn[:, None] * g.normals, axis=1) <= g.mu * fn + 1e-15)
    assert np.sum(fn) == pytest.approx(1.0, abs=1e-15)


def test_bad_arguments() -> None:
    with pytest.raises(InvalidGraspError, match="^tol"):
        exact_bracket(sample_grasps(1)[0], tol=0.0)
    with pytest.raises(InvalidGraspError, match="^grasp"):
        exact_bracket(sample_grasps(2))


@settings(max_examples=40)
@given(pinch_grasps(extra=1))
def test_pinch_brackets(g) -> None:
    """A pinch has ``q >= 0``: its bracket's upper end is never negative and the exact layer never
    calls it unstable.  When the closed-form supporting direction closes it (method "pinch"),
    ``-1e-12 <= q <= tol``; a force-closure sign then needs ``upper > 0`` (q tiny but positive)."""
    b = exact_bracket(g)
    assert b.upper >= -1e-12
    sign = socp.force_closure_margin(g).extra["sign"]
    assert sign != "negative"
    if b.method == "pinch":
        assert b.converged and -1e-12 <= b.lower <= b.upper <= 1e-6
        if sign == "positive":
            assert b.upper > 0


def test_dupridge_point_sets_still_close() -> None:
    """Grasps of D(2), mu = 1, found by the soak, whose refined inner polytopes stop Qhull's
    default options with QH6271 (a wide merge at a duplicated ridge): numbers 1718 and 1878 of
    2000 with seed 0 (finished by ``C-0``, ``Qs`` or ``Q14``) and 3769 of 20 000 with seed 1 (only
    by ``Q9`` or the 1e-12 pre-merge).  The bracket closes to 1e-6 and its lower bound is
    positive and below the upper one."""
    for n, seed, k in ((2000, 0, 1718), (2000, 0, 1878), (20000, 1, 3769)):
        b = exact_bracket(sample_grasps(n, mu=1.0, seed=seed)[k])
        assert b.converged and 0 < b.lower <= b.upper <= b.lower + 1e-6


def test_a_stalled_bracket_stops_early_and_says_why() -> None:
    """The exactly symmetric example closes its gap by only about 3x per 10 rounds: the bracket stops
    at round 20 (``STALL_AFTER``), not 60, with the rate in its reason; its lower bound is still
    positive and below the upper one (``q > 0`` is proven)."""
    from pathlib import Path

    from graspq_verify.bracket import STALL_AFTER

    g = Grasp.load(Path(__file__).resolve().parents[1] / "examples" / "three_finger_symmetric.json")
    b = exact_bracket(g)
    assert not b.converged and b.rounds == STALL_AFTER and "shrank only" in b.reason
    assert 0 < b.lower < b.upper
