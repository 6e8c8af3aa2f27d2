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
    """A batch of one two-finger grasp: a jaw (normals exactly opposite along the line) or two
    contacts with drawn normals, torsion and ``mu`` per contact, ``z`` off the line.  Both have
    a rank-5 map ``L`` (``docs/theory.md`` C.2: two soft fingers always do): the jaws' moment
    columns are parallel, the tilted ones have the kernel ``(f, n_1 x n_2)``."""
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


@settings(max_examples=examples(40), deadline=None)
@given(
    batch=soft_pairs_of(),
    sizes=st.tuples(st.integers(6, 40), st.integers(6, 40)),
    seed=st.integers(0, 2**32 - 1),
    torque=st.sampled_from([1.0, 0.3, 5.0]),
)
def test_two_different_ball_samples_equal_the_full_hull(batch, sizes, seed, torque) -> None:
    """C.2 for two different 3-polytopes ``U_1, U_2`` (the bracket's inner polytope: each
    finger's own points on its ellipsoid, ``union_facets``): the least candidate value equals
    Qhull's least facet distance, ``|d - d_hull| <= max(1e-12 d_hull, 1e-15 scale)``, where the
    origin is interior, and is ``<= 1e-15 scale`` where Qhull's least distance is ``<= 0``;
    every returned value is the support value of its normal (``<= max_j <p_j, n_k>`` to 1e-12
    of the scale, equal except the refitted first), ascending.  The least value may lie below
    Qhull's by twice the points' round-off distance from the images, which ``union_facets``
    subtracts (a lower bound must not rise by it)."""
    model = Model(torque_scale=torque)
    e, maps, _ = contact_maps(batch, model, 3)
    rng = np.random.default_rng(seed)
    parts, contact = [], []
    for i, k in enumerate(sizes):
        s = rng.normal(size=(k, 3))
        s /= np.linalg.norm(s, axis=1, keepdims=True)
        parts.append(e[0, i] + s @ maps[0, i].T)
        contact.append(np.full(k, i))
    points = np.concatenate(parts)
    found = pf.union_facets(e[0], maps[0], points, np.concatenate(contact))
    if found is None:  # the rank test failed: the caller runs Qhull
        return
    value, normal = found
    scale = float(np.max(np.linalg.norm(points, axis=1)))
    assert np.all(np.diff(value) >= -1e-12 * scale)
    support = np.max(points @ normal.T, axis=0)
    assert np.all(value <= support + 1e-12 * scale)
    np.testing.assert_allclose(value[1:], support[1:], rtol=0, atol=1e-12 * scale)
    for options in (None, "Qx C-0", "Qs", "Q12"):  # the reference's own retries
        try:
            hull = ConvexHull(points, qhull_options=options)
            break
        except QhullError:
            continue
    else:
        raise AssertionError("scipy's Qhull failed on the points under every option set")
    want = float(np.min(-hull.equations[:, -1]))
    # union_facets lowers the least value by twice the points' distance from the images (the
    # round-off of recovering s, a few 1e-15 of the scale here)
    delta = max(
        float(np.max(np.linalg.norm(part - _recovered(part, e[0, i], maps[0, i]), axis=1)))
        for i, part in enumerate(parts)
    )
    if want > 0:
        assert -2 * delta - ABSOLUTE * scale <= float(value[0]) - want
        assert float(value[0]) - want <= max(RELATIVE * want, ABSOLUTE * scale)
    else:
        assert float(value[0]) <= ABSOLUTE * scale


def _recovered(part: np.ndarray, e: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``e + M s`` for the least-squares ``s`` of ``part - e = s M^T`` (as ``union_facets``)."""
    return e + np.linalg.lstsq(m, (part - e).T, rcond=None)[0].T @ m.T


def test_union_facets_refuses_points_that_are_not_the_fingers_images() -> None:
    """A point off ``e_i + M_i R^3`` (or a flat ``U_i``, or the closed form switched off)
    gives None: the bracket then runs Qhull."""
    jaws = GraspBatch([[[0, 0.03, 0], [0, -0.03, 0]]], [[[0, -1, 0], [0, 1, 0]]], 0.5, torsion=0.01)
    e, maps, _ = contact_maps(jaws, Model(), 3)
    s = np.array(unit_points(4, True))
    points = np.concatenate([e[0, 0] + s @ maps[0, 0].T, e[0, 1] + s @ maps[0, 1].T])
    contact = np.repeat([0, 1], len(s))
    assert pf.union_facets(e[0], maps[0], points, contact) is not None
    off = points.copy()
    off[0, 0] += 1e-3
    assert pf.union_facets(e[0], maps[0], off, contact) is None
    flat = s.copy()
    flat[:, 2] = 0.0
    flat_points = np.concatenate([e[0, 0] + flat @ maps[0, 0].T, points[len(s) :]])
    assert pf.union_facets(e[0], maps[0], flat_points, contact) is None
    pf_enabled = pf.ENABLED
    try:
        pf.ENABLED = False
        assert pf.union_facets(e[0], maps[0], points, contact) is None
    finally:
        pf.ENABLED = pf_enabled


@settings(max_examples=examples(40), deadline=None)
@given(batch=soft_pairs_of(), torque=st.sampled_from([1.0, 0.3, 5.0]))
def test_two_soft_fingers_always_have_a_rank_5_map(batch, torque) -> None:
    """C.2's remark: ``rank L <= 5`` for two soft fingers, ``L u = (M_1^T u, M_2^T u)``:
    ``sigma_6 <= 1e-12 sigma_1`` (parallel moment columns for a jaw, else the kernel
    ``(f, n_1 x n_2)``)."""
    _, maps, _ = contact_maps(batch, Model(torque_scale=torque), 3)
    sv = np.linalg.svd(np.concatenate([maps[0, 0], maps[0, 1]], axis=1), compute_uv=False)
    assert sv[-1] <= 1e-12 * sv[0]


@settings(max_examples=examples(30), deadline=None)
@given(batch=soft_pairs_of(), seed=st.integers(0, 2**32 - 1))
def test_points_near_the_images_give_a_lower_value(batch, seed) -> None:
    """Points moved off ``e_i + M_i R^3`` by up to ``delta = 5e-13`` of the scale (accepted:
    below ``tol.roundoff``): the least value, lowered by ``2 delta``, is at most the inscribed
    radius of the moved points (Qhull) + 1e-15 of the scale; moved by 1e-9, they are refused."""
    e, maps, _ = contact_maps(batch, Model(), 3)
    rng = np.random.default_rng(seed)
    s = rng.normal(size=(24, 3))
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    points = np.concatenate([e[0, i] + s[12 * i : 12 * i + 12] @ maps[0, i].T for i in (0, 1)])
    contact = np.repeat([0, 1], 12)
    scale = float(np.max(np.linalg.norm(points, axis=1)))
    step = rng.normal(size=points.shape)
    step *= 5e-13 * scale / np.linalg.norm(step, axis=1, keepdims=True)
    found = pf.union_facets(e[0], maps[0], points + step, contact)
    if found is None:
        return
    try:
        want = float(np.min(-ConvexHull(points + step).equations[:, -1]))
    except QhullError:
        return
    if want > 0:
        assert float(found[0][0]) <= want + ABSOLUTE * scale
    assert pf.union_facets(e[0], maps[0], points + 2000 * step, contact) is None
