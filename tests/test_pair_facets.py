"""Two soft fingers in closed form (``pair_facets``; ``docs/theory.md``, C.2) against Qhull.

C.2 claims that every facet of ``conv(P_1 ∪ P_2)`` is among the closed form's candidates, so
that their least support value is the least facet distance.  The reference is scipy's Qhull on
the 2 N points directly.  Both are computed from the same points in floating point, so they are
compared to ``1e-12`` relative or ``1e-15`` of the points' largest norm (the round-off of the
points themselves: a Q that small is below the points' last bits), whichever is larger.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from graspq_verify import GraspBatch, evaluate, quality_lower, quality_outer
from graspq_verify import pair_facets as pf
from graspq_verify.model import (
    Model,
    contact_maps,
    contact_points,
    soft_pairs,
    unit_inradius,
    unit_points,
)

from .strategies import examples, points_in_ball, unit_vectors

RELATIVE, ABSOLUTE = 1e-12, 1e-15


@st.composite
def soft_pairs_of(draw) -> GraspBatch:
    """A batch of one two-finger grasp: a jaw (normals exactly opposite along the line, the
    rank-5 case) or two contacts with drawn normals (rank 6), torsion and ``mu`` per contact,
    ``z`` off the line."""
    axis = draw(unit_vectors())
    width = draw(st.floats(0.02, 2.0))
    centre = draw(points_in_ball(0.5))
    contacts = np.stack([centre - 0.5 * width * axis, centre + 0.5 * width * axis])
    if draw(st.booleans()):
        normals = np.stack([axis, -axis])
    else:
        tilt = np.stack([draw(points_in_ball(0.8)), draw(points_in_ball(0.8))])
        normals = np.stack([axis, -axis]) + tilt
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    mu = np.array([draw(st.floats(0.2, 1.5)), draw(st.floats(0.2, 1.5))])
    torsion = np.array([draw(st.floats(1e-3, 0.5)), draw(st.floats(1e-3, 0.5))])
    z = centre + draw(points_in_ball(0.3))
    return GraspBatch(contacts[None], normals[None], mu[None], z[None], torsion[None])


def _qhull(points: np.ndarray) -> tuple[float, float]:
    """``max(0, min_k lambda_k)`` by scipy's Qhull (0 for a flat set) and the points' scale."""
    scale = float(np.max(np.linalg.norm(points, axis=1)))
    try:
        hull = ConvexHull(points)
    except QhullError:
        return 0.0, scale
    return max(0.0, float(np.min(-hull.equations[:, -1]))), scale


def _close(got: float, want: float, scale: float) -> bool:
    return abs(got - want) <= max(RELATIVE * want, ABSOLUTE * scale)


@settings(max_examples=examples(40), deadline=None)
@given(
    batch=soft_pairs_of(),
    edges=st.sampled_from([4, 8, 12]),
    torque=st.sampled_from([1.0, 0.3, 5.0]),
    outer=st.booleans(),
)
def test_closed_form_equals_the_full_hull(batch, edges, torque, outer) -> None:
    """C.2: ``|Q_pair - Q_hull| <= max(1e-12 Q_hull, 1e-15 scale)`` for ``Q_l^-`` (inscribed)
    and ``Q_l^+`` (circumscribed samples), under any torque scale; the value came from the
    closed form (method ``pair``) whenever the map had rank 5 or 6."""
    model = Model(torque_scale=torque)
    points = contact_points(batch, model, edges, circumscribed=outer).reshape(-1, 6)
    want, scale = _qhull(points)
    value = (quality_outer if outer else quality_lower)(batch, edges, torque_scale=torque)
    assert _close(float(value[0]), want, scale), (float(value[0]), want)


@settings(max_examples=examples(40), deadline=None)
@given(batch=soft_pairs_of(), edges=st.sampled_from([4, 8]), seed=st.integers(0, 2**32 - 1))
def test_every_candidate_value_is_a_support_value(batch, edges, seed) -> None:
    """Where the closed form's value ``d`` is positive it is the least support value: ``d <=
    h_P(u) + 1e-12`` for 2000 seeded unit ``u`` fails if ``d`` exceeds it (a missed facet), and
    ``d`` equals Qhull's (C.2's tolerance); where it is ``<= 0``, Qhull finds the origin not
    interior either (a facet distance ``<= 0`` exists; it is not the least support value then,
    which may be lower)."""
    e, maps, _ = contact_maps(batch, Model(), edges)
    points = contact_points(batch, Model(), edges).reshape(1, -1, 6)
    found = pf.pair_margins(e, maps, points, pf.unit_faces(edges))
    if not found.solved[0]:
        return
    u = np.random.default_rng(seed).normal(size=(2000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    least = float(np.min(np.max(points[0] @ u.T, axis=0)))
    d = float(found.value[0])
    want, scale = _qhull(points[0])
    if d > ABSOLUTE * scale:  # the origin is interior: d is the least support value
        assert d <= least + 1e-12 * (1.0 + abs(least))
        assert _close(d, want, scale)
    else:  # the least facet distance is <= 0 (not the least support value, which is lower)
        assert want <= ABSOLUTE * scale


def test_contact_maps_give_the_contact_points() -> None:
    """``contact_points = e_i + s M_i^T`` to round-off (the maps the closed form uses)."""
    rng = np.random.default_rng(4)
    normals = rng.normal(size=(20, 2, 3))
    batch = GraspBatch(
        rng.normal(size=(20, 2, 3)),
        normals / np.linalg.norm(normals, axis=-1, keepdims=True),
        rng.uniform(0.2, 1.5, (20, 2)),
        rng.normal(size=(20, 3)),
        rng.uniform(0.01, 0.5, (20, 2)),
    )
    for outer in (False, True):
        model = Model(torque_scale=0.7)
        e, maps, s = contact_maps(batch, model, 8, outer)
        again = e[:, :, None, :] + np.einsum("nmij,kj->nmki", maps, s)
        np.testing.assert_allclose(
            again, contact_points(batch, model, 8, outer), rtol=0, atol=1e-14
        )
        scale = 1.0 / unit_inradius(8, True) if outer else 1.0
        np.testing.assert_allclose(s, np.array(unit_points(8, True)) * scale, rtol=1e-15)
    hard = GraspBatch(batch.contacts, batch.normals, batch.mu, batch.center_of_mass)
    assert contact_maps(hard, Model(), 8) is None


def test_jaw_grasps_are_decided_in_closed_form() -> None:
    """``evaluate`` takes two soft fingers to the closed form (``decided_by == "pair"``) with no
    rejection, and its values are the naive path's and, to C.2's tolerance, Qhull's."""
    rng = np.random.default_rng(5)
    axis = rng.normal(size=(60, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    contacts = np.stack([-0.04 * axis, 0.04 * axis], axis=1)
    normals = np.stack([axis, -axis], axis=1)
    batch = GraspBatch(contacts, normals, 0.5, rng.normal(scale=0.01, size=(60, 3)), 0.005)
    assert np.all(soft_pairs(batch))
    fast, naive = evaluate(batch, 8), evaluate(batch, 8, method="naive")
    assert set(fast.decided_by) == {"pair"}
    np.testing.assert_array_equal(fast.values, naive.values)
    points = contact_points(batch, Model(), 8).reshape(60, -1, 6)
    for got, p in zip(fast.values, points):
        want, scale = _qhull(p)
        assert _close(float(got), want, scale)
    assert np.mean(fast.values > 0) > 0.5


@pytest.mark.parametrize("edges", [3, 4, 5, 8, 12, 16])
def test_unit_faces_are_the_sampled_balls(edges) -> None:
    """The facets hold every sample on or inside (``<nu_k, s> <= c_k``), each has 3 or 4 of
    them, and the edges satisfy Euler's ``V - E + F = 2``."""
    faces = pf.unit_faces(edges)
    s = np.array(unit_points(edges, True))
    assert np.all(s @ faces.normals.T <= faces.offsets + 1e-12)
    on = np.abs(s @ faces.normals.T - faces.offsets) <= 1e-9
    assert set(on.sum(axis=0)) <= {3, 4}
    assert len(s) - len(faces.edges) + len(faces.normals) == 2


def test_a_large_batch_is_taken_in_chunks(monkeypatch) -> None:
    """Chunks of a few grasps give the values of one pass (``CHUNK_ELEMENTS``)."""
    rng = np.random.default_rng(6)
    axis = rng.normal(size=(9, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    batch = GraspBatch(
        np.stack([-0.05 * axis, 0.05 * axis], axis=1),
        np.stack([axis, -axis], axis=1),
        0.7,
        rng.normal(scale=0.01, size=(9, 3)),
        0.01,
    )
    whole = quality_lower(batch, 8)
    monkeypatch.setattr(pf, "CHUNK_ELEMENTS", 1)  # one grasp a chunk
    np.testing.assert_array_equal(quality_lower(batch, 8), whole)
    assert np.any(whole > 0)


def test_many_edges_go_to_qhull() -> None:
    """Beyond ``MOST_EDGES`` the candidates (the square of the ball's facets) cost more than
    Qhull: two soft fingers at l = 20 are hulled (``applies`` is False)."""
    assert pf.applies(2, pf.MOST_EDGES) and not pf.applies(2, pf.MOST_EDGES + 1)
    assert not pf.applies(3, 8)
