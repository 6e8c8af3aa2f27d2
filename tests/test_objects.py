"""The objects layer: meshes (trimesh, YCB), contacts by ray casting, samplers, torque scales.

Answers known in closed form on meshes from ``trimesh.creation`` (boxes, cylinders, spheres),
two YCB objects (a watertight box and the mustard bottle, which is not watertight), and every
kind of bad input.  Everything is seeded.
"""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from dataclasses import fields

import numpy as np
import pytest
import trimesh

from graspq_verify import Grasp, GraspBatch, InvalidArgumentError, InvalidGraspError
from graspq_verify import quality_lower as q_lower
from graspq_verify.errors import GraspqError, MissingExtraError
from graspq_verify.objects import (
    ContactError,
    GraspObject,
    ObjectError,
    ObjectWarning,
    cast_rays,
    finger_rays,
    load_object,
    parallel_jaw,
    sample_antipodal,
    sample_surface_grasps,
    ycb_names,
)

EXTENTS = (2.0, 4.0, 6.0)
SHIFT = np.array([0.5, -1.0, 2.0])


def box(extents=EXTENTS, shift=(0.0, 0.0, 0.0)) -> GraspObject:
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(shift)
    return load_object(mesh)


@pytest.fixture(scope="module")
def sphere() -> GraspObject:
    return load_object(trimesh.creation.icosphere(subdivisions=3, radius=1.0))


@pytest.fixture(scope="module")
def cracker() -> GraspObject:
    return load_object("ycb:003_cracker_box")


@pytest.fixture(scope="module")
def mustard() -> GraspObject:
    with pytest.warns(ObjectWarning, match="not watertight"):
        return load_object("ycb:006_mustard_bottle")


def on_faces(obj: GraspObject, points: np.ndarray, faces: np.ndarray, atol: float) -> bool:
    """Whether each point lies on its face: on the face's plane and inside the triangle."""
    tri = obj.triangles[faces.ravel()]
    p = points.reshape(-1, 3)
    normal = obj.face_normals[faces.ravel()]
    plane = np.abs(np.einsum("ij,ij->i", p - tri[:, 0], normal))
    bary = trimesh.triangles.points_to_barycentric(tri, p)
    return bool(np.all(plane <= atol) and np.all(bary >= -1e-9))


def cone_ok(batch: GraspBatch, mu: float) -> np.ndarray:
    """Nguyen's antipodal condition at both contacts of every two-contact grasp."""
    axis = batch.contacts[:, 1] - batch.contacts[:, 0]
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    cos = 1.0 / np.sqrt(1.0 + mu**2)
    at0 = np.einsum("ij,ij->i", batch.normals[:, 0], axis)
    at1 = np.einsum("ij,ij->i", batch.normals[:, 1], -axis)
    return (at0 >= cos - 1e-12) & (at1 >= cos - 1e-12)


# --- closed forms on generated meshes -------------------------------------------------------


def test_inward_normals_on_each_face_of_a_box() -> None:
    obj = box()
    half = np.array(EXTENTS) / 2
    offsets = np.array([0.3, 0.2, 0.1])  # off the faces' diagonals
    origins, directions, expected = [], [], []
    for i in range(3):
        for s in (1.0, -1.0):
            e = np.eye(3)[i]
            start = offsets * (1 - e) + 10 * s * e
            origins.append(start)
            directions.append(-s * e)
            expected.append(offsets * (1 - e) + s * half[i] * e)
    g = finger_rays(obj, origins, directions)
    assert isinstance(g, Grasp) and g.m == 6
    np.testing.assert_allclose(g.contacts, expected, atol=1e-12)
    np.testing.assert_allclose(g.normals, directions, atol=1e-15)  # minus the outward normals
    assert g.meta["finger"] == list(range(6)) and g.meta["object"] == "mesh"


def test_parallel_jaw_across_a_box_hits_both_faces_exactly() -> None:
    obj = box()
    g = parallel_jaw(obj, [0.1, 0.2, 0.3], [2.0, 0.0, 0.0], 3.0, mu=0.7, torsion=0.05)
    np.testing.assert_allclose(g.contacts, [[-1, 0.2, 0.3], [1, 0.2, 0.3]], atol=1e-12)
    np.testing.assert_allclose(g.normals, [[1, 0, 0], [-1, 0, 0]], atol=1e-15)
    assert g.mu == 0.7 and g.torsion == 0.05
    np.testing.assert_array_equal(g.center_of_mass, obj.center_of_mass)
    assert g.meta == {
        "object": "mesh",
        "finger": [0, 1],
        "center": [0.1, 0.2, 0.3],
        "axis": [1.0, 0.0, 0.0],
        "width": 3.0,
    }
    # an oblique axis: the line c + s a meets x = -1 and x = +1 at s = (-+1 - c_x) / a_x
    c, a = np.array([0.1, 0.2, 0.3]), np.array([1.0, 0.5, -0.25]) / np.sqrt(1.3125)
    g = parallel_jaw(obj, c, a, 4.0)
    expected = [c + (x - c[0]) / a[0] * a for x in (-1.0, 1.0)]
    np.testing.assert_allclose(g.contacts, expected, atol=1e-12)
    np.testing.assert_allclose(g.normals, [[1, 0, 0], [-1, 0, 0]], atol=1e-15)
    assert g.mu == obj.mu == 0.5


def test_two_hard_contacts_are_never_force_closure_soft_ones_are() -> None:
    g = parallel_jaw(box(), [0, 0, 0], [1, 0, 0], 3.0)
    assert q_lower(g, edges=8) == 0.0
    soft = parallel_jaw(box(), [0, 0, 0], [1, 0, 0], 3.0, torsion=0.1)
    assert q_lower(soft, edges=8) > 0.0


def test_center_of_mass_of_a_translated_box_and_the_hull_fallback() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a watertight box loads without a warning
        obj = box(shift=SHIFT)
    assert obj.watertight and obj.center_of_mass_from == "mass properties"
    np.testing.assert_allclose(obj.center_of_mass, SHIFT, atol=1e-12)
    mesh = trimesh.creation.box(extents=EXTENTS)
    mesh.update_faces(np.arange(1, 12))  # one triangle removed: no longer closed
    mesh.apply_translation(SHIFT)
    assert not mesh.is_watertight
    assert np.linalg.norm(mesh.center_mass - SHIFT) > 0.1  # what mass properties would say
    with pytest.warns(ObjectWarning, match="not watertight.*convex hull"):
        open_box = load_object(mesh)
    assert not open_box.watertight and open_box.center_of_mass_from == "convex hull"
    np.testing.assert_allclose(open_box.center_of_mass, SHIFT, atol=1e-12)


def test_inside_out_box_is_inverted_with_a_warning() -> None:
    mesh = trimesh.creation.box(extents=EXTENTS)
    mesh.invert()
    with pytest.warns(ObjectWarning, match="inside out"):
        obj = load_object(mesh)
    assert obj.mesh.volume > 0
    g = sample_surface_grasps(obj, 50, m=2, seed=3)
    assert np.all(obj.mesh.contains((g.contacts + 1e-3 * g.normals).reshape(-1, 3)))


def test_torque_scales_of_a_box() -> None:
    obj = box(shift=SHIFT)
    assert obj.max_radius == pytest.approx(np.sqrt(14.0), rel=1e-12)  # half the diagonal
    scales = obj.torque_scales
    assert scales["unit"] == 1.0
    assert scales["graspit"] == pytest.approx(1 / np.sqrt(14.0), rel=1e-12)
    assert scales["dexnet"] == pytest.approx(1 / 4.0, rel=1e-12)  # median extent
    assert obj.torque_scale("dexnet") == scales["dexnet"]
    with pytest.raises(InvalidArgumentError) as info:
        obj.torque_scale("mujoco")
    assert info.value.field == "torque_scale"


def test_cylinder_jaw_grasps_through_its_axis() -> None:
    sections = 16
    obj = load_object(trimesh.creation.cylinder(radius=1.0, height=2.0, sections=sections))
    # across the axis, towards the middle of a side face: the apothem cos(pi / sections)
    phi = np.pi / sections
    a = np.array([np.cos(phi), np.sin(phi), 0.0])
    center = np.array([0.0, 0.0, 0.3])
    g = parallel_jaw(obj, center, a, 3.0, torsion=0.01)
    apothem = np.cos(np.pi / sections)
    np.testing.assert_allclose(g.contacts, [center - apothem * a, center + apothem * a], atol=1e-12)
    np.testing.assert_allclose(g.normals, [a, -a], atol=1e-12)
    # along the axis, cap to cap
    g = parallel_jaw(obj, [0.2, 0.1, 0.0], [0, 0, -1], 2.5)
    np.testing.assert_allclose(g.contacts, [[0.2, 0.1, 1.0], [0.2, 0.1, -1.0]], atol=1e-12)
    np.testing.assert_allclose(g.normals, [[0, 0, -1], [0, 0, 1]], atol=1e-15)


@pytest.mark.parametrize("name", ["sphere", "box"])
def test_antipodal_samples_satisfy_both_cones_and_reproduce(name: str, sphere) -> None:
    obj = sphere if name == "sphere" else box()
    batch = sample_antipodal(obj, 150, mu=0.4, seed=7, torsion=0.02)
    assert len(batch) == 150 and batch.m == 2
    assert np.all(cone_ok(batch, 0.4))
    assert on_faces(obj, batch.contacts, batch.meta["faces"], atol=1e-12)
    # the contacts are where the jaws of the recorded pose touch
    np.testing.assert_allclose(
        np.einsum("nij,nj->ni", batch.contacts - batch.meta["center"][:, None], batch.meta["axis"]),
        np.outer(np.linalg.norm(batch.contacts[:, 1] - batch.contacts[:, 0], axis=1), [-0.5, 0.5]),
        atol=1e-9,
    )
    np.testing.assert_allclose(batch.torsion, 0.02)
    again = sample_antipodal(obj, 150, mu=0.4, seed=7, torsion=0.02)
    for key in ("contacts", "normals", "mu", "torsion", "center_of_mass"):
        np.testing.assert_array_equal(getattr(again, key), getattr(batch, key))
    for key in ("center", "axis", "width", "faces"):
        np.testing.assert_array_equal(again.meta[key], batch.meta[key])
    other = sample_antipodal(obj, 150, mu=0.4, seed=8, torsion=0.02)
    assert not np.array_equal(other.contacts, batch.contacts)
    if name == "box":  # only opposite faces are antipodal on a box: normals exactly opposed
        np.testing.assert_allclose(batch.normals[:, 0], -batch.normals[:, 1], atol=1e-15)


def test_antipodal_max_width() -> None:
    batch = sample_antipodal(box(), 40, seed=1, max_width=3.0)
    widths = np.linalg.norm(batch.contacts[:, 1] - batch.contacts[:, 0], axis=1)
    assert np.all(widths <= 3.0 + 1e-12)
    np.testing.assert_allclose(np.abs(batch.normals[:, 0, 0]), 1.0)  # only across x fits
    with pytest.raises(ContactError, match="no antipodal grasp"):
        sample_antipodal(box(), 5, seed=1, max_width=1.5, max_rounds=2)


def test_antipodal_on_a_tetrahedron_needs_mu_above_one_over_root_two() -> None:
    # inward normals of two faces make 180 - 109.47 = 70.53 degrees with the line between the
    # contacts at best: both cones contain it only when atan(mu) >= 35.26 deg, mu >= 1 / sqrt(2)
    corners = [[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]
    tetra = load_object(trimesh.Trimesh(corners, [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]))
    with pytest.raises(ContactError, match="no antipodal grasp"):
        sample_antipodal(tetra, 10, mu=0.69, seed=1)
    with pytest.warns(ObjectWarning, match="only .* of 100"):
        few = sample_antipodal(tetra, 100, mu=0.75, seed=1, max_rounds=1)
    assert 0 < len(few) < 100 and np.all(cone_ok(few, 0.75))


@pytest.mark.parametrize("name", ["sphere", "box"])
def test_surface_samples_lie_on_the_surface_with_inward_unit_normals(name: str, sphere) -> None:
    obj = sphere if name == "sphere" else box(shift=SHIFT)
    batch = sample_surface_grasps(obj, 100, m=3, seed=5, torsion=[0.0, 0.1, 0.2])
    assert len(batch) == 100 and batch.m == 3
    assert on_faces(obj, batch.contacts, batch.meta["faces"], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(batch.normals, axis=2), 1.0, atol=1e-15)
    inside = obj.mesh.contains((batch.contacts + 1e-3 * batch.normals).reshape(-1, 3))
    outside = obj.mesh.contains((batch.contacts - 1e-3 * batch.normals).reshape(-1, 3))
    assert inside.all() and not outside.any()
    np.testing.assert_array_equal(batch.torsion, np.tile([0.0, 0.1, 0.2], (100, 1)))
    assert batch.meta["object"] == "mesh" and batch.meta["faces"].shape == (100, 3)
    again = sample_surface_grasps(obj, 100, m=3, seed=5, torsion=[0.0, 0.1, 0.2])
    np.testing.assert_array_equal(again.contacts, batch.contacts)


def test_grid_and_trimesh_casts_agree(sphere) -> None:
    rng = np.random.default_rng(11)
    origins = rng.uniform(-2, 2, (200, 3))
    directions = rng.standard_normal((200, 3))
    grid = cast_rays(sphere, origins, directions, min_distance=-np.inf)
    tm = cast_rays(sphere, origins, directions, min_distance=-np.inf, engine="trimesh")
    np.testing.assert_array_equal(grid.ray, tm.ray)
    np.testing.assert_array_equal(grid.face, tm.face)
    np.testing.assert_allclose(grid.distance, tm.distance, atol=1e-12)
    assert grid.count().max() == 2 and np.all(grid.count() % 2 == 0)  # a convex solid


# --- YCB objects ----------------------------------------------------------------------------


def test_ycb_by_full_and_short_name(cracker) -> None:
    assert len(ycb_names()) == 78
    assert cracker.name == "003_cracker_box" and cracker.source == "ycb:003_cracker_box"
    assert cracker.watertight and cracker.center_of_mass_from == "mass properties"
    short = load_object("ycb:cracker_box", mu=0.8)
    assert short.name == cracker.name and short.mu == 0.8
    np.testing.assert_array_equal(short.center_of_mass, cracker.center_of_mass)
    assert 0.1 < cracker.max_radius < 0.2  # metres
    assert all(np.isfinite(v) and v > 0 for v in cracker.torque_scales.values())


def test_ycb_not_watertight_warns(mustard) -> None:
    assert not mustard.watertight and mustard.center_of_mass_from == "convex hull"
    assert load_object(mustard) is mustard  # a GraspObject is returned as it is


@pytest.mark.parametrize("which", ["cracker", "mustard"])
def test_ycb_antipodal_samples(which: str, cracker, mustard) -> None:
    obj = cracker if which == "cracker" else mustard
    batch = sample_antipodal(obj, 300, seed=2, torsion=0.005, max_width=0.12)
    assert len(batch) == 300
    assert on_faces(obj, batch.contacts, batch.meta["faces"], atol=1e-12)
    assert np.all(cone_ok(batch, obj.mu))
    widths = np.linalg.norm(batch.contacts[:, 1] - batch.contacts[:, 0], axis=1)
    assert np.all((widths > 0) & (widths <= 0.12 + 1e-12))
    assert batch.meta["object"] == obj.name and batch.meta["candidates"] >= 300
    surface = sample_surface_grasps(obj, 200, seed=2)
    assert on_faces(obj, surface.contacts, surface.meta["faces"], atol=1e-12)
    # the two ray engines find the same first contacts
    rng = np.random.default_rng(3)
    o = obj.center_of_mass + 0.3 * rng.standard_normal((60, 3))
    d = obj.center_of_mass - o + 0.02 * rng.standard_normal((60, 3))
    grid, tm = cast_rays(obj, o, d), cast_rays(obj, o, d, engine="trimesh")
    fg, ft = grid.first(), tm.first()
    np.testing.assert_array_equal(fg >= 0, ft >= 0)
    np.testing.assert_allclose(grid.points[fg[fg >= 0]], tm.points[ft[ft >= 0]], atol=1e-12)


def test_source_strings_in_place_of_objects(tmp_path) -> None:
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=EXTENTS).export(path)
    g = parallel_jaw(str(path), [0, 0, 0], [0, 1, 0], 5.0)
    np.testing.assert_allclose(g.contacts, [[0, -2, 0], [0, 2, 0]], atol=1e-12)
    assert g.meta["object"] == "box"
    assert len(sample_surface_grasps(path, 4, seed=0)) == 4
    scene = trimesh.Scene(
        [trimesh.creation.box(), trimesh.creation.box().apply_translation([3, 0, 0])]
    )
    scene.export(tmp_path / "two.glb")
    two = load_object(tmp_path / "two.glb")
    assert len(two.mesh.faces) == 24  # the scene's meshes concatenated
    np.testing.assert_allclose(two.center_of_mass, [1.5, 0, 0], atol=1e-12)


# --- batches and metadata -------------------------------------------------------------------


def test_parallel_jaw_batch_marks_invalid_rows() -> None:
    obj = box()
    centers = [[0, 0, 0], [5, 0, 0], [0, 0, np.nan], [0, 0, 0], [-1.2, 0, 0], [0, 1, 0]]
    axes = [[1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0]]
    widths = [3.0, 10.0, 3.0, 3.0, 1.0, -2.0]
    batch = parallel_jaw(obj, centers, axes, widths, torsion=[0.01, 0.02])
    assert isinstance(batch, GraspBatch) and len(batch) == 1
    np.testing.assert_array_equal(batch.meta["index"], [0])
    np.testing.assert_array_equal(batch.torsion, [[0.01, 0.02]])
    invalid = {row["index"]: (row["field"], row["reason"]) for row in batch.meta["invalid"]}
    assert invalid[1] == ("finger 0", "finger 0 misses the object (the jaws close on nothing)")
    assert invalid[2][0] == "center" and "NaN" in invalid[2][1]
    assert invalid[3] == ("axis", "axis is zero")
    assert invalid[4][0] == "finger 1" and "starts inside" in invalid[4][1]
    assert invalid[5] == ("width", "width must be > 0")
    g = batch[0]
    assert g.meta["index"] == 0 and g.meta["center"] == [0.0, 0.0, 0.0]
    assert g.meta["invalid"] == batch.meta["invalid"]
    json.dumps(g.to_dict())  # plain JSON
    with pytest.raises(ContactError) as info:
        parallel_jaw(obj, [[5, 0, 0], [6, 0, 0]], [0, 1, 0], 1.0)
    assert info.value.field == "finger 0"


def test_finger_rays_batch_and_max_distance() -> None:
    obj = box()
    origins = np.array([[[-5, 0, 0], [5, 0, 0], [0, 5, 0]], [[-5, 0, 0], [5, 9, 0], [0, 5, 0]]])
    directions = np.array([[[1, 0, 0], [-1, 0, 0], [0, -1, 0]]] * 2, dtype=float)
    batch = finger_rays(obj, origins, directions, mu=[0.5, 0.6, 0.7])
    assert len(batch) == 1 and batch.meta["invalid"][0]["field"] == "finger 1"
    np.testing.assert_allclose(batch.contacts[0], [[-1, 0, 0], [1, 0, 0], [0, 2, 0]], atol=1e-12)
    np.testing.assert_array_equal(batch.mu, [[0.5, 0.6, 0.7]])
    np.testing.assert_array_equal(batch.meta["origins"], origins[:1])
    with pytest.raises(ContactError) as info:
        finger_rays(obj, origins[0], directions[0], max_distance=3.5)
    assert info.value.field == "finger 0" and "misses" in str(info.value)


def test_meta_survives_npz_and_json(tmp_path) -> None:
    batch = sample_antipodal(box(), 12, seed=4, torsion=0.01)
    for suffix in (".npz", ".json"):
        path = tmp_path / f"b{suffix}"
        batch.save(path)
        back = GraspBatch.load(path)
        for key in ("center", "axis", "width", "faces"):
            np.testing.assert_array_equal(back.meta[key], batch.meta[key])
        for key in ("object", "finger", "sampler", "seed", "candidates"):
            assert back.meta[key] == batch.meta[key]
    with np.load(tmp_path / "b.npz") as npz:
        assert {"meta.center", "meta.faces", "meta.json"} <= set(npz.files)


# --- bad input ------------------------------------------------------------------------------


def _write(tmp_path, name: str, content: bytes) -> str:
    path = tmp_path / name
    path.write_bytes(content)
    return str(path)


NAN_STL = b"""solid x
facet normal 0 0 1
outer loop
vertex nan 0 0
vertex 1 0 0
vertex 0 1 0
endloop
endfacet
endsolid x
"""

FLAT_OBJ = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n"


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda tmp: str(tmp / "absent.stl"), "no such file"),
        (lambda tmp: str(tmp), "is not a file"),
        (lambda tmp: "006_mustard_bottle", "for the YCB object write ycb:006_mustard_bottle"),
        (lambda tmp: _write(tmp, "empty.stl", b""), "empty"),
        (lambda tmp: _write(tmp, "solid.stl", b"solid x\nendsolid x\n"), "empty"),
        (
            lambda tmp: _write(tmp, "garbage.stl", np.random.default_rng(0).bytes(400)),
            "cannot read",
        ),
        (lambda tmp: _write(tmp, "mesh.foo", b"x"), "cannot read"),
        (lambda tmp: _write(tmp, "nan.stl", NAN_STL), "NaN"),
        (lambda tmp: _write(tmp, "flat.obj", FLAT_OBJ), "degenerate.*plane"),
        (lambda tmp: "ycb:mustard_botle", "close names: .*mustard_bottle"),
        (lambda tmp: "ycb:marbles", "ambiguous: one of 063-a_marbles, 063-b_marbles"),
        (lambda tmp: 42, "expected a GraspObject"),
    ],
)
def test_bad_objects_name_the_field(tmp_path, make, match: str) -> None:
    with pytest.raises(ObjectError, match=match) as info:
        load_object(make(tmp_path))
    assert info.value.field == "object" and str(info.value).startswith("object: ")
    assert isinstance(info.value, InvalidArgumentError)


def test_nan_and_degenerate_meshes_given_directly() -> None:
    nan_mesh = trimesh.Trimesh([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    with pytest.raises(ObjectError, match="NaN"):
        load_object(nan_mesh)
    dot = trimesh.Trimesh([[0, 0, 0]] * 3, [[0, 1, 2]], process=False)
    with pytest.raises(ObjectError, match="degenerate"):
        load_object(dot)
    with pytest.raises(InvalidGraspError) as info:
        load_object(trimesh.creation.box(), mu=0.0)
    assert info.value.field == "mu"


@pytest.mark.parametrize(
    "center, axis, width, field, match",
    [
        ([0, 0, 0], [1, 0, 0], 1.0, "finger 0", "starts inside"),  # box wider than the opening
        ([-1.2, 0, 0], [1, 0, 0], 1.0, "finger 1", "starts inside"),
        ([5, 0, 0], [0, 1, 0], 10.0, "finger 0", "misses the object"),
        ([np.nan, 0, 0], [1, 0, 0], 3.0, "center", "NaN"),
        ([0, 0, 0], [1, np.inf, 0], 3.0, "axis", "NaN or infinity"),
        ([0, 0, 0], [0, 0, 0], 3.0, "axis", "zero"),
        ([0, 0, 0], [1, 0, 0], np.nan, "width", "NaN"),
        ([0, 0, 0], [1, 0, 0], 0.0, "width", "> 0"),
    ],
)
def test_bad_poses_raise_contact_errors(center, axis, width, field: str, match: str) -> None:
    with pytest.raises(ContactError, match=match) as info:
        parallel_jaw(box(), center, axis, width)
    assert info.value.field == field and str(info.value).startswith(field)


def test_bad_arguments() -> None:
    obj = box()
    with pytest.raises(InvalidArgumentError) as info:
        parallel_jaw(obj, "here", [1, 0, 0], 1.0)
    assert info.value.field == "center"
    with pytest.raises(InvalidArgumentError) as info:
        parallel_jaw(obj, [[0, 0, 0]] * 3, [[1, 0, 0]] * 2, 1.0)
    assert info.value.field == "axis"
    with pytest.raises(InvalidGraspError) as info:
        parallel_jaw(obj, [0, 0, 0], [1, 0, 0], 3.0, mu=[0.5, 0.5, 0.5])
    assert info.value.field == "mu"
    with pytest.raises(InvalidArgumentError) as info:
        finger_rays(obj, [[0, 0, 5]], [[0, 0, -1], [0, 0, 1]])
    assert info.value.field == "directions"
    with pytest.raises(ContactError) as info:
        finger_rays(obj, [[0, 0, 5], [0, 0, -5]], [[0, 0, -1], [np.nan, 0, 1]])
    assert info.value.field == "finger 1"
    with pytest.raises(InvalidArgumentError) as info:
        sample_antipodal(obj, 0)
    assert info.value.field == "n"
    with pytest.raises(InvalidArgumentError) as info:
        sample_surface_grasps(obj, 3, seed=1.5)
    assert info.value.field == "seed"
    with pytest.raises(InvalidArgumentError) as info:
        cast_rays(obj, [[0, 0, 0]], [[1, 0, 0]], engine="embree")
    assert info.value.field == "engine"


def test_meta_field_is_not_compared() -> None:
    for cls in (Grasp, GraspBatch):
        meta = next(f for f in fields(cls) if f.name == "meta")
        assert meta.compare is False


def test_import_without_trimesh() -> None:
    code = """
import sys
sys.modules["trimesh"] = None
import graspq_verify, graspq_verify.objects
from graspq_verify.objects import load_object, parallel_jaw
try:
    load_object("ycb:mustard_bottle")
except ImportError as exc:
    print(type(exc).__name__, "|", exc)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert 'pip install "graspq-verify[objects]"' in out.stdout
    assert out.stdout.startswith("MissingExtraError | trimesh")
    assert issubclass(MissingExtraError, GraspqError) and issubclass(MissingExtraError, ImportError)
