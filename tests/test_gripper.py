"""Grippers and dataset poses (``objects/gripper.py``): the presets' numbers as their sources
state them, with a closing axis perpendicular to the approach axis; ``jaw_from_pose`` of a pose
built from a known jaw centre and closing axis is ``parallel_jaw`` at that centre and axis, bit
for bit, on the YCB cracker box and on a box whose contacts are known in closed form; float32
poses (as the datasets store them) pass; bad poses, widths, depths and grippers are refused
naming the field.  Needs the objects extra (skipped without it).
"""

from __future__ import annotations

import numpy as np
import pytest

from graspq_verify import GraspBatch, InvalidArgumentError

trimesh = pytest.importorskip("trimesh")

from graspq_verify.objects import (  # noqa: E402
    GRIPPERS,
    ContactError,
    GraspObject,
    Gripper,
    jaw_from_pose,
    load_object,
    parallel_jaw,
    sample_antipodal,
)

#: The presets' numbers as cited in their ``source``: approach, closing, offset, max opening.
STATED = {
    "franka_panda": ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.1034, 0.08),
    "graspnet": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), None, 0.1),
    "dexnet": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.0, 0.05),
}


@pytest.fixture(scope="module")
def cracker() -> GraspObject:
    return load_object("ycb:003_cracker_box")


@pytest.fixture(scope="module")
def small_box() -> GraspObject:
    """3 x 4 x 5 cm, centred at the origin: narrower than Dex-Net's 5 cm opening."""
    return load_object(trimesh.creation.box(extents=(0.03, 0.04, 0.05)))


def pose_for(gripper: Gripper, center: np.ndarray, axis: np.ndarray, depth: float = 0.0):
    """The pose whose jaw centre is ``center`` and closing axis ``axis`` (``(n, 3)`` each):
    ``R`` maps the gripper's (approach, closing, approach x closing) onto (a world approach
    perpendicular to ``axis``, ``axis``, their cross product), ``p = center - d R a``."""
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    helper = np.eye(3)[np.argmin(np.abs(axis), axis=1)]
    approach = np.cross(axis, helper)
    approach /= np.linalg.norm(approach, axis=1, keepdims=True)
    world = np.stack([approach, axis, np.cross(approach, axis)], axis=2)
    a, b = np.array(gripper.approach), np.array(gripper.closing)
    local = np.stack([a, b, np.cross(a, b)], axis=1)
    poses = np.tile(np.eye(4), (len(center), 1, 1))
    poses[:, :3, :3] = world @ local.T
    d = gripper.offset if gripper.offset is not None else depth
    poses[:, :3, 3] = center - d * approach
    return poses


def test_presets_are_their_sources_numbers() -> None:
    assert set(GRIPPERS) == set(STATED)
    for name, (approach, closing, offset, width) in STATED.items():
        g = GRIPPERS[name]
        assert g.name == name and g.approach == approach and g.closing == closing
        assert g.offset == offset and g.max_width == width
        assert np.dot(g.approach, g.closing) == 0.0  # perpendicular, exactly
        assert np.linalg.norm(g.approach) == np.linalg.norm(g.closing) == 1.0
        assert "/" in g.source and ".py" in g.source and "commit" in g.source


def test_a_gripper_is_checked() -> None:
    ok = dict(name="g", approach=(0, 0, 1), closing=(1, 0, 0), offset=0.1, max_width=0.08)
    assert Gripper(**ok, source="").offset == 0.1
    bad = [
        ("approach", {"approach": (0, 0, 2)}),
        ("closing", {"closing": (0, 0.6, 0.8)}),  # not perpendicular to the approach
        ("closing", {"closing": (1, 0)}),
        ("max_width", {"max_width": 0.0}),
        ("max_width", {"max_width": float("nan")}),
        ("offset", {"offset": float("inf")}),
        ("name", {"name": ""}),
    ]
    for field, change in bad:
        with pytest.raises(InvalidArgumentError) as err:
            Gripper(**{**ok, **change}, source="")  # type: ignore[arg-type]
        assert err.value.field == field


def test_jaw_from_pose_is_parallel_jaw_at_the_poses_centre(cracker: GraspObject) -> None:
    """Antipodal jaws of the cracker box (seeded) as Franka and GraspNet poses: the grasps equal
    ``parallel_jaw`` at ``p + d R a`` and ``R b`` bit for bit (contacts, normals, friction,
    torsion, which poses failed), and that centre is the one the pose was built from to
    round-off."""
    jaws = sample_antipodal(cracker, 6, mu=0.5, seed=0)
    keep = jaws.meta["width"] <= 0.08
    center, axis = jaws.meta["center"][keep], jaws.meta["axis"][keep]
    width = jaws.meta["width"][keep]
    assert len(width) >= 3
    for name, depth in (("franka_panda", None), ("graspnet", 0.02)):
        g = GRIPPERS[name]
        poses = pose_for(g, center, axis, depth or 0.0)
        got = jaw_from_pose(cracker, poses, width, name, torsion=0.005, depth=depth)
        a = np.einsum("kij,j->ki", poses[:, :3, :3], g.approach)
        at = poses[:, :3, 3] + (g.offset if depth is None else depth) * a
        assert np.allclose(at, center, atol=1e-15, rtol=0)
        want = parallel_jaw(cracker, at, poses[:, :3, 1 if name == "graspnet" else 0], width,
                            torsion=0.005)  # fmt: skip
        assert isinstance(got, GraspBatch) and isinstance(want, GraspBatch)
        for field in ("contacts", "normals", "mu", "torsion", "center_of_mass"):
            assert np.array_equal(getattr(got, field), getattr(want, field)), (name, field)
        assert np.array_equal(got.meta["index"], want.meta["index"])
        assert got.meta["invalid"] == want.meta["invalid"]
        one = jaw_from_pose(cracker, poses[0], width[0], g, torsion=0.005, depth=depth)
        assert np.array_equal(one.contacts, got.contacts[0])


def test_dexnet_pose_on_a_box_has_the_closed_form_contacts(small_box: GraspObject) -> None:
    """Dex-Net's grasp frame is centred on the jaws (offset 0): the pose's translation is the
    centre and its y column the axis, exactly; on the box the contacts are ``(-+0.015, y, z)``
    with normals ``(+-1, 0, 0)`` into the box."""
    center = np.array([[0.0, 0.005, -0.01], [0.002, -0.012, 0.02]])
    axis = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    g = GRIPPERS["dexnet"]
    poses = pose_for(g, center, axis)
    assert np.array_equal(poses[:, :3, 3], center) and np.array_equal(poses[:, :3, 1], axis)
    got = jaw_from_pose(small_box, poses, 0.05, "dexnet", torsion=0.002)
    want = parallel_jaw(small_box, center, axis, 0.05, torsion=0.002)
    assert np.array_equal(got.contacts, want.contacts)
    assert np.array_equal(got.normals, want.normals)
    x = np.array([[-0.015], [0.015]]) * np.array([[1.0], [-1.0]])[:, None]  # finger 0 first
    assert np.allclose(got.contacts[:, :, 0], x[:, :, 0], atol=1e-15)
    assert np.allclose(got.contacts[:, :, 1:], center[:, None, 1:], atol=1e-15)
    assert np.allclose(got.normals[:, :, 0], -np.sign(x[:, :, 0]), atol=1e-15)
    with pytest.raises(ContactError) as err:  # the box is wider than a 2 cm opening
        jaw_from_pose(small_box, poses[0], 0.02, "dexnet")
    assert err.value.field == "finger 0"


def test_float32_poses_and_widths_are_accepted(small_box: GraspObject) -> None:
    """A rotation and a width clipped to 0.1 stored in float32 (off by ~1e-7 and 1.5e-9):
    within ``tol.rigid`` and ``tol.opening``; a width 1e-4 above the maximum is not."""
    from scipy.spatial.transform import Rotation

    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_rotvec([0.3, -1.2, 0.5]).as_matrix()
    single = pose.astype(np.float32)
    clipped = np.float32(0.1)  # a width clipped to GraspNet's maximum and stored in float32
    assert float(clipped) > 0.1
    g = jaw_from_pose(small_box, single, clipped, "graspnet", depth=0.0)
    assert g.contacts.shape == (2, 3)
    with pytest.raises(InvalidArgumentError) as err:
        jaw_from_pose(small_box, single, 0.1001, "graspnet", depth=0.0)
    assert err.value.field == "width"


def test_bad_poses_are_refused_naming_the_field(small_box: GraspObject) -> None:
    pose = pose_for(GRIPPERS["franka_panda"], np.zeros((1, 3)), np.array([[1.0, 0, 0]]))[0]
    scaled, sheared, mirrored, last = pose.copy(), pose.copy(), pose.copy(), pose.copy()
    scaled[:3, :3] *= 1.01
    sheared[0, 1] += 0.01
    mirrored[:3, 0] *= -1
    last[3, 0] = 0.5
    nan = pose.copy()
    nan[1, 3] = np.nan
    cases = [
        ("pose", scaled, 0.06, {}),
        ("pose", sheared, 0.06, {}),
        ("pose", mirrored, 0.06, {}),
        ("pose", last, 0.06, {}),
        ("pose", nan, 0.06, {}),
        ("pose", pose[:3], 0.06, {}),
        ("pose", np.zeros((0, 4, 4)), 0.06, {}),
        ("pose", np.zeros((2, 3, 4, 4)), 0.06, {}),
        ("width", pose, 0.081, {}),  # above the Franka hand's 0.08
        ("width", pose, 0.0, {}),
        ("width", pose, [0.05, 0.06], {}),  # one pose, two widths
        ("width", np.stack([pose] * 3), [0.05, 0.06], {}),
        ("gripper", pose, 0.06, {"gripper": "panda"}),
        ("depth", pose, 0.06, {"gripper": "graspnet"}),  # GraspNet stores it per grasp
        ("depth", np.stack([pose] * 2), 0.06, {"gripper": "graspnet", "depth": [0.01] * 3}),
    ]
    for field, p, w, kw in cases:
        with pytest.raises(InvalidArgumentError) as err:
            jaw_from_pose(small_box, p, w, **{"gripper": "franka_panda", **kw})
        assert err.value.field == field, (field, err.value)
    batch = np.stack([pose, scaled, pose])
    with pytest.raises(InvalidArgumentError) as err:
        jaw_from_pose(small_box, batch, 0.06, "franka_panda")
    assert err.value.field == "pose" and err.value.index == (1,)
    with pytest.raises(InvalidArgumentError) as err:
        jaw_from_pose(small_box, np.stack([pose] * 3), [0.05, 0.09, 0.05], "franka_panda")
    assert err.value.field == "width" and err.value.index == (1,)
