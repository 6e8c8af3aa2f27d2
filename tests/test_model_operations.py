"""The model's operations one by one (``graspq_verify.model``), where a slip would not move the
regression fixture: the metric's margins from the L1 ones, the soft cones' margins and
excesses the certificate checks rely on, and the evidence's shape check.

Each test states the equality or inequality it checks; a planted mutation of each operation
(the review of the redesign) makes its test fail.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspq_verify as gv
from graspq_verify import Grasp, Model
from graspq_verify.model import (
    RULES,
    cone_excess,
    cone_margins,
    evidence_matches,
    frames_of,
    wrench_matrix,
)

from .strategies import examples, inward_batch


def test_linf_margins_are_never_below_the_l1_ones() -> None:
    """``S ⊆ S_inf``: ``Linf.own_margins`` is the element-wise ``max(own, l1)`` (Qhull's own
    margin may fall below the L1 one by round-off), and over force-closure grasps
    ``Q_inf,l^- >= Q_1,l^-`` exactly, with no tolerance."""
    rule = RULES["Linf"]
    own, l1 = np.array([0.1, -0.2, 0.5]), np.array([0.3, 0.1, 0.2])
    np.testing.assert_array_equal(rule.own_margins(own, l1, signed=True), [0.3, 0.1, 0.5])
    batch = inward_batch(12, mu=0.8, seed=41)
    q1 = gv.quality_lower(batch, 4)
    qinf = gv.quality_lower(batch, 4, metric="Linf")
    assert np.any(q1 > 0)
    assert np.all(qinf >= q1)


def test_unsigned_values_are_the_positive_part_of_the_signed_ones() -> None:
    """For every metric, ``quality_lower(signed=False) == max(0, quality_lower(signed=True))``
    grasp by grasp; three contacts pushing the same way (not force closure) give 0 unsigned and
    a negative signed value under Linf too (``Linf.from_l1``)."""
    push = Grasp([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1]] * 3, mu=0.3)
    for metric in ("L1", "Linf"):
        assert gv.quality_lower(push, 8, metric=metric) == 0.0
        assert gv.quality_lower(push, 8, signed=True, metric=metric) < 0.0
        batch = inward_batch(10, mu=0.5, noise=0.8, seed=42)
        signed = gv.quality_lower(batch, 4, signed=True, metric=metric)
        unsigned = gv.quality_lower(batch, 4, metric=metric)
        assert np.any(signed < 0)
        np.testing.assert_array_equal(unsigned, np.maximum(signed, 0.0))


def _two_soft(mu: float, gamma: float) -> Grasp:
    return Grasp([[-1, 0, 0], [1, 0, 0]], [[1, 0, 0], [-1, 0, 0]], mu=mu, torsion=gamma)


def _in_cone(fn: float, ft: float, tau: float, mu: float, gamma: float) -> bool:
    return bool(np.hypot(ft / mu, tau / gamma) <= fn)


@settings(max_examples=examples(40), deadline=None)
@given(
    mu=st.floats(0.1, 3.0),
    gamma=st.floats(0.05, 3.0),
    ft=st.floats(0.0, 0.9),
    tau=st.floats(-0.9, 0.9),
    seed=st.integers(0, 2**31 - 1),
)
def test_a_soft_cone_margin_is_at_most_the_distance_to_the_cone(mu, gamma, ft, tau, seed) -> None:
    """``cone_margins`` of a soft finger is at most the Euclidean distance from ``(F, tau)`` to
    the boundary of ``|F_t|^2 / mu^2 + tau^2 / gamma^2 <= f_n^2``: every point within
    ``0.999 margin`` of it (in ``(F, tau)``) is still in the cone.  Checked toward the nearest
    boundary points of the pure normal force, ``min(mu / sqrt(1 + mu^2), gamma / sqrt(1 +
    gamma^2))`` away, and along 200 random directions."""
    g = _two_soft(mu, gamma)
    fn = 1.0
    scale = 1.0 / max(1.0, np.hypot(ft, tau) + 1e-9)  # E = hypot(ft, tau) scale <= 1: inside
    F = np.array([[fn, ft * mu * scale, 0.0], [-fn, 0.0, 0.0]])
    moments = np.array([tau * gamma * scale, 0.0])
    margin = cone_margins(g, F, moments)
    assert margin is not None
    if ft == 0.0 and tau == 0.0:
        exact = min(mu / np.sqrt(1 + mu * mu), gamma / np.sqrt(1 + gamma * gamma))
        assert margin[0] <= exact * (1 + 1e-12)
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(200, 4))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    step = 0.999 * max(margin[0], 0.0)
    for dF0, dF1, dF2, dtau in d:
        f = F[0] + step * np.array([dF0, dF1, dF2])
        assert _in_cone(f[0], float(np.hypot(f[1], f[2])), moments[0] + step * dtau, mu, gamma)


@settings(max_examples=examples(40), deadline=None)
@given(
    mu=st.floats(0.1, 2.0),
    gamma=st.floats(0.05, 1.0),
    ft=st.floats(0.0, 3.0),
    tau=st.floats(-3.0, 3.0),
    lam=st.sampled_from([1.0, 0.3, 4.0]),
)
def test_the_cone_excess_bounds_how_far_the_wrench_moves(mu, gamma, ft, tau, lam) -> None:
    """``cone_excess``: scaling a soft finger's ``(F_t, tau)`` by ``f_n / E`` (``E = |(F_t / mu,
    tau / gamma)|`` when ``E > f_n``) moves its wrench ``(F, lambda (r x F + tau n))`` by at most
    the excess, ``(1 - f_n / E)(|F_t| (1 + lambda r) + lambda |tau|)`` (to 1e-12)."""
    g = _two_soft(mu, gamma)
    F = np.array([[1.0, ft, 0.0], [-1.0, 0.0, 0.0]])
    moments = np.array([tau, 0.0])
    fn = np.sum(F * g.normals, axis=1)
    excess = cone_excess(g, F, fn, moments, lam)
    E = np.hypot(np.array([ft, 0.0]) / mu, moments / gamma)
    shrink = np.where(E > fn, fn / np.where(E > 0, E, 1.0), 1.0)
    moved_F = F.copy()
    moved_F[:, 1:] *= shrink[:, None]
    moved_tau = moments * shrink
    G, cols = wrench_matrix(g.as_batch(), Model("L1", lam))
    before = G[0] @ np.concatenate([F.ravel(), moments[cols]])
    after = G[0] @ np.concatenate([moved_F.ravel(), moved_tau[cols]])
    assert np.linalg.norm(before - after) <= float(np.sum(excess)) + 1e-12
    if ft == 0.0 and E[0] > 1.0:  # a moment alone: the excess is its share, lambda |tau| (1 - 1/E)
        assert excess[0] == pytest.approx(lam * abs(tau) * (1 - 1 / E[0]), rel=1e-12)


def test_evidence_fields_must_match_the_model() -> None:
    """``evidence_matches``: elevations exactly with soft fingers, groups exactly with a grouped
    metric (Linf); and a soft or Linf certificate whose elevations or groups are deleted does
    not verify."""
    hard = Grasp.load("examples/three_finger_stable.json")
    soft = Grasp(hard.contacts, hard.normals, hard.mu, hard.center_of_mass, torsion=0.2)
    k = np.zeros(3)
    for g, metric, elevation, group, ok in [
        (hard, "L1", None, None, True),
        (hard, "L1", k, None, False),
        (soft, "L1", None, None, False),
        (soft, "L1", k, None, True),
        (hard, "Linf", None, k, True),
        (hard, "Linf", None, None, False),
        (hard, "L1", None, k, False),
    ]:
        frames = frames_of(g.as_batch(), Model(metric))
        assert evidence_matches(frames, elevation, group) is ok, (metric, elevation, group)
    quick = inward_batch(8, mu=0.8, seed=41)  # grasps 4 and 1: stable and quickly certified
    q_soft, q_linf = quick[4], quick[1]
    q_soft = Grasp(q_soft.contacts, q_soft.normals, q_soft.mu, q_soft.center_of_mass, torsion=0.05)
    for g, metric, key in [(q_soft, "L1", "inner_elevation"), (q_linf, "Linf", "inner_group")]:
        cert = gv.certify(g, metric=metric, classical=False)
        assert cert.verdict == "stable" and gv.verify_certificate(g, cert)
        assert cert.evidence.get(key) is not None
        cert.evidence[key] = None
        assert not gv.verify_certificate(g, cert), key
