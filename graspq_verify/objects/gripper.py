"""Gripper poses as the grasp datasets store them: a 4x4 transform per grasp and an opening width
(``Gripper``, the presets ``GRIPPERS``), turned into the parallel-jaw form (jaw centre, closing
axis, width) and cast on the mesh by ``contacts.parallel_jaw`` (``jaw_from_pose``).

A pose ``T = [[R, p], [0, 0, 0, 1]]`` maps gripper coordinates into the object's.  With the
gripper's approach axis ``a``, closing axis ``b`` (unit and perpendicular, in the gripper frame)
and contact offset ``d`` (how far along ``a`` from the pose's origin the fingers' contact line
lies), the jaw centre is ``p + d R a`` and the closing axis ``R b``; the jaws open ``width``
about the centre along ``R b`` and close towards it (``parallel_jaw``).

Each preset's numbers are read from its public source, cited in its ``source``; none is
guessed.  The fingers' extent along the approach axis (their depth) is not part of a preset:
contacts are cast on the one line through the jaw centre, as ``parallel_jaw`` (and Dex-Net's
``close_fingers``) does, so no computation would read it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Union

import numpy as np
import numpy.typing as npt

from .. import validate
from ..errors import InvalidArgumentError
from ..tolerances import tol
from .contacts import AnyGrasp, as_object, parallel_jaw
from .mesh import ObjectSource


def _axis(field: str, value: Any) -> tuple[float, float, float]:
    """A unit 3-vector (within ``tol.rigid``) as a tuple of floats."""
    arr = validate.number(field, value)
    if arr.shape != (3,):
        raise InvalidArgumentError(field, f"must be a 3-vector, got shape {arr.shape}")
    if abs(float(np.linalg.norm(arr)) - 1.0) > tol.rigid:
        raise InvalidArgumentError(field, f"must be a unit vector (within {tol.rigid:g})")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass(frozen=True)
class Gripper:
    """A parallel-jaw gripper in the frame its grasp poses are stored in.

    - ``name``: the preset's key in ``GRIPPERS``;
    - ``approach``: the unit approach axis ``a`` in the gripper frame (from the palm towards the
      object);
    - ``closing``: the unit closing axis ``b`` (the line the fingers move on), perpendicular to
      ``a`` (within ``tol.rigid``);
    - ``offset``: ``d``, the distance along ``a`` from the pose's origin to the fingers' contact
      line (the jaw centre is ``origin + d a``); ``None`` when the dataset stores it per grasp
      (GraspNet-1Billion's ``depth``), given to ``jaw_from_pose`` as ``depth=``;
    - ``max_width``: the largest opening (in the units of the poses, metres for the presets);
    - ``source``: where the numbers come from (repository, file, what it states).

    Parameters
    ----------
    name : str
        Non-empty.
    approach, closing : tuple of float
        Unit 3-vectors, perpendicular.
    offset : float or None
        ``d`` (the poses' units).
    max_width : float
        ``> 0`` (the poses' units).
    source : str
        Where the numbers come from.

    Raises
    ------
    InvalidArgumentError
        An empty name, axes that are not unit or not perpendicular, a bad offset or width.

    Examples
    --------
    >>> from graspq_verify import objects
    >>> panda = objects.GRIPPERS["franka_panda"]
    >>> panda.approach, panda.closing, panda.offset, panda.max_width
    ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.1034, 0.08)
    """

    name: str
    approach: tuple[float, float, float]
    closing: tuple[float, float, float]
    offset: float | None
    max_width: float
    source: str

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidArgumentError("name", f"must be a non-empty string, got {self.name!r}")
        if not isinstance(self.source, str):
            raise InvalidArgumentError("source", f"must be a string, got {self.source!r}")
        a, b = _axis("approach", self.approach), _axis("closing", self.closing)
        if abs(float(np.dot(a, b))) > tol.rigid:
            raise InvalidArgumentError(
                "closing",
                f"must be perpendicular to the approach axis (|a.b| = {abs(np.dot(a, b)):.3g})",
            )
        object.__setattr__(self, "approach", a)
        object.__setattr__(self, "closing", b)
        if self.offset is not None:
            d = validate.number("offset", self.offset)
            if d.ndim:
                raise InvalidArgumentError("offset", f"must be one number, got shape {d.shape}")
            object.__setattr__(self, "offset", float(d))
        w = validate.number("max_width", self.max_width, positive=True)
        if w.ndim:
            raise InvalidArgumentError("max_width", f"must be one number, got shape {w.shape}")
        object.__setattr__(self, "max_width", float(w))


#: The Franka Emika Panda hand as ACRONYM stores its grasps and Contact-GraspNet predicts them.
FRANKA_PANDA = Gripper(
    name="franka_panda",
    approach=(0.0, 0.0, 1.0),
    closing=(1.0, 0.0, 0.0),
    offset=0.1034,
    max_width=0.08,
    source=(
        "NVlabs/contact_graspnet (commit 7217060): contact_graspnet/contact_graspnet.py "
        "build_6d_grasp, a pose's x column the closing ('base') direction, z the approach, "
        "translation = contact + width / 2 x - gripper_depth z with gripper_depth = 0.1034 "
        "('distance from gripper coordinate frame to gripper baseline'); "
        "gripper_control_points/panda_gripper_coords.yml, the finger pads' centres at "
        "(+-0.0399, 0, 0.1034); contact_graspnet/config.yaml DATA.gripper_width 0.08 and "
        "contact_graspnet/mesh_utils.py PandaGripper.joint_limits [0.0, 0.04] per finger. "
        "NVlabs/acronym (commit d02f58f): acronym_tools/acronym.py create_gripper_marker draws "
        "the same frame (fingers at x = +-0.041 along z, 0.066 to 0.11217); Contact-GraspNet "
        "trains on ACRONYM's grasps"
    ),
)

#: GraspNet-1Billion's gripper (graspnetAPI): the grasp point is the pose's translation and the
#: contact line lies ``depth`` (stored per grasp) along the approach axis.
GRASPNET = Gripper(
    name="graspnet",
    approach=(1.0, 0.0, 0.0),
    closing=(0.0, 1.0, 0.0),
    offset=None,
    max_width=0.1,
    source=(
        "graspnet/graspnetAPI (commit bd6783c): graspnetAPI/grasp.py, a grasp is [score, width, "
        "height, depth, rotation_matrix(9), translation(3), object_id]; "
        "graspnetAPI/utils/eval_utils.py collision_detection, the fingers at y = +-width / 2 "
        "between x = -depth_base and x = depth, and the Dex-Net grasp it evaluates centred at "
        "R (depth, 0, 0) + translation with axis R's y column; graspnetAPI/graspnet_eval.py "
        "eval_scene(max_width=0.1), 'the maximum gripper width in evaluation', to which widths "
        "are clipped"
    ),
)

#: Dex-Net's parallel jaw: its grasp frame (``ParallelJawPtGrasp3D.T_grasp_obj``), centred on the
#: jaws, with the opening of the ABB YuMi gripper its GQ-CNN datasets use.
DEXNET = Gripper(
    name="dexnet",
    approach=(1.0, 0.0, 0.0),
    closing=(0.0, 1.0, 0.0),
    offset=0.0,
    max_width=0.05,
    source=(
        "BerkeleyAutomation/dex-net (commit cccf933): src/dexnet/grasping/grasp.py "
        "ParallelJawPtGrasp3D.T_grasp_obj, 'X-axis along approach direction, Y axis pointing "
        "between the jaws', 'translation vector is the grasp center'; "
        "data/grippers/yumi_metal_spline/params.json max_width 0.05, the gripper of "
        "cfg/tools/generate_gqcnn_dataset.yaml"
    ),
)

#: The presets by name.
GRIPPERS: Mapping[str, Gripper] = MappingProxyType(
    {g.name: g for g in (FRANKA_PANDA, GRASPNET, DEXNET)}
)

#: What ``jaw_from_pose`` takes as its gripper: a ``Gripper`` or a preset's name.
GripperSource = Union[Gripper, str]


def as_gripper(gripper: Any) -> Gripper:
    """``gripper`` itself, or the preset of that name (``InvalidArgumentError`` naming
    ``gripper`` otherwise)."""
    if isinstance(gripper, Gripper):
        return gripper
    if isinstance(gripper, str) and gripper in GRIPPERS:
        return GRIPPERS[gripper]
    raise InvalidArgumentError(
        "gripper", f"must be a Gripper or one of {', '.join(GRIPPERS)}, got {gripper!r}"
    )


def check_poses(pose: Any) -> tuple[np.ndarray, bool]:
    """The poses as ``(k, 4, 4)`` floats and whether a batch was given (``(n, 4, 4)``; ``(4,
    4)`` is one pose).

    Refused, naming ``pose`` (with the index of the first bad one): NaN or infinity, another
    shape, a last row other than ``(0, 0, 0, 1)``, a rotation block ``R`` with ``max |R^T R -
    I| > tol.rigid`` (scaled, sheared) or ``det R < 0`` (a reflection).
    """
    arr = validate.number("pose", pose)
    if arr.ndim not in (2, 3) or arr.shape[-2:] != (4, 4) or (arr.ndim == 3 and not len(arr)):
        raise InvalidArgumentError(
            "pose", f"must have shape (4, 4) or (n, 4, 4) with n >= 1, got {arr.shape}"
        )
    batch = arr.ndim == 3
    poses = arr if batch else arr[None]
    last = np.max(np.abs(poses[:, 3, :] - (0.0, 0.0, 0.0, 1.0)), axis=1)
    rot = poses[:, :3, :3]
    gram = np.einsum("kji,kjl->kil", rot, rot) - np.eye(3)
    off = np.max(np.abs(gram), axis=(1, 2))
    for bad, what in (
        (last > tol.rigid, "its last row must be (0, 0, 0, 1)"),
        (
            off > tol.rigid,
            f"its rotation block is not orthonormal (max |R^T R - I| > {tol.rigid:g})",
        ),
        (np.linalg.det(rot) <= 0, "its rotation block is a reflection (det R < 0)"),
    ):
        if np.any(bad):
            k = int(np.argmax(bad))
            raise InvalidArgumentError(
                "pose", f"not a rigid transform: {what}", (k,) if batch else None
            )
    return poses, batch


def per_pose(field: str, value: Any, k: int, batch: bool, positive: bool = False) -> np.ndarray:
    """A number, or one per pose (``(k,)``, batches only), as ``(k,)`` floats; refused naming
    ``field`` otherwise (NaN, infinity, another shape; ``positive``: a value ``<= 0``)."""
    arr = validate.number(field, value, positive=positive)
    if arr.ndim == 0:
        return np.full(k, float(arr))
    if not batch or arr.shape != (k,):
        expected = f"a number or one per pose, ({k},)" if batch else "one number"
        raise InvalidArgumentError(field, f"must be {expected}; got shape {arr.shape}")
    return arr


def contact_offsets(gripper: Gripper, depth: Any, k: int, batch: bool) -> np.ndarray:
    """The contact offset ``d`` of each of ``k`` poses: ``depth`` (a number or one per pose) or
    the gripper's ``offset``; refused naming ``depth`` when neither is given."""
    if depth is not None:
        return per_pose("depth", depth, k, batch)
    if gripper.offset is None:
        raise InvalidArgumentError(
            "depth",
            f"the {gripper.name} gripper's contact line lies depth along its approach axis, "
            "stored per grasp: pass depth=",
        )
    return np.full(k, gripper.offset)


def jaw_centers(
    gripper: Gripper, poses: np.ndarray, widths: np.ndarray, depth: Any, batch: bool
) -> tuple[np.ndarray, np.ndarray]:
    """The jaw centres ``p + d R a`` and closing axes ``R b`` of checked ``(k, 4, 4)`` poses,
    after refusing widths above the gripper's maximum times ``1 + tol.opening`` (naming
    ``width``) and a missing or bad ``depth`` (``contact_offsets``)."""
    over = widths > gripper.max_width * (1.0 + tol.opening)
    if np.any(over):
        i = int(np.argmax(over))
        raise InvalidArgumentError(
            "width",
            f"{widths[i]:g} is above the {gripper.name} gripper's maximum opening "
            f"{gripper.max_width:g}",
            (i,) if batch else None,
        )
    d = contact_offsets(gripper, depth, len(poses), batch)
    rot = poses[:, :3, :3]
    centers = poses[:, :3, 3] + d[:, None] * np.einsum("kij,j->ki", rot, gripper.approach)
    axes = np.einsum("kij,j->ki", rot, gripper.closing)
    return centers, axes


def jaw_from_pose(
    obj: ObjectSource,
    pose: npt.ArrayLike,
    width: npt.ArrayLike,
    gripper: GripperSource,
    mu: npt.ArrayLike | None = None,
    torsion: npt.ArrayLike = 0.0,
    depth: npt.ArrayLike | None = None,
) -> AnyGrasp:
    """The grasp of a gripper pose as the datasets store it: ``parallel_jaw(obj, p + d R a, R b,
    width, mu, torsion)`` for the pose ``T = [[R, p], [0, 1]]`` (module doc).

    ``pose`` is a 4x4 transform from the gripper frame to the object's (``(4, 4)``: a ``Grasp``,
    or a ``ContactError`` naming the finger when the jaws give none) or one per grasp (``(n, 4,
    4)``: a ``GraspBatch`` of the poses that give a grasp, ``meta["index"]`` and
    ``meta["invalid"]`` as in ``parallel_jaw``).  ``width`` is the opening (a number, or one per
    pose), ``gripper`` a ``Gripper`` or a preset's name (``GRIPPERS``: ``"franka_panda"`` for
    ACRONYM and Contact-GraspNet, ``"graspnet"`` for GraspNet-1Billion, ``"dexnet"``), ``depth``
    the contact offset ``d`` per grasp (a number or one per pose; GraspNet-1Billion's ``depth``,
    required for a gripper whose ``offset`` is None; default the gripper's ``offset``).  ``mu``
    and ``torsion`` are ``parallel_jaw``'s (default ``obj.mu``; jaws need ``torsion > 0`` for
    force closure).  Vectorised: every pose is cast in one call.

    Refused with ``InvalidArgumentError`` naming the field: a pose that is not a rigid transform
    or not of shape ``(4, 4)`` / ``(n, 4, 4)`` (``check_poses``), NaN or infinity, a width that
    is not positive or above the gripper's ``max_width`` (a width up to ``max_width (1 +
    tol.opening)`` passes: float32 storage), a ``width`` or ``depth`` of another shape, an
    unknown gripper.

    Parameters
    ----------
    obj : GraspObject, trimesh.Trimesh, str or path
        The object, or a source for ``load_object`` (a mesh file, ``"ycb:<name>"``).
    pose : array_like, shape (4, 4) or (n, 4, 4)
        Rigid transforms from the gripper frame to the object's (translations in metres).
    width : float or array_like, shape (n,)
        The opening (metres), ``0 < width <= gripper.max_width``.
    gripper : Gripper or str
        A ``Gripper`` or a preset's name.
    mu : float or array_like, shape (2,), optional
        The fingers' friction (default ``obj.mu``).
    torsion : float or array_like, shape (2,), optional
        The fingers' torsional friction ``>= 0``.
    depth : float or array_like, shape (n,), optional
        The contact offset ``d`` (metres; default the gripper's ``offset``).

    Returns
    -------
    Grasp or GraspBatch
        As ``parallel_jaw`` returns.

    Raises
    ------
    InvalidArgumentError
        As above, naming the field.
    ContactError
        A single pose whose jaws give no grasp.

    Examples
    --------
    Dex-Net's frame is centred on the jaws, its ``y`` axis the closing axis:

    >>> import numpy as np
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> g = objects.jaw_from_pose(box, np.eye(4), 0.05, "dexnet", torsion=0.005)
    >>> g.contacts.round(3).tolist()
    [[0.0, -0.02, 0.0], [0.0, 0.02, 0.0]]
    """
    g = as_gripper(gripper)
    obj = as_object(obj)
    poses, batch = check_poses(pose)
    k = len(poses)
    widths = per_pose("width", width, k, batch, positive=True)
    centers, axes = jaw_centers(g, poses, widths, depth, batch)
    if batch:
        return parallel_jaw(obj, centers, axes, widths, mu=mu, torsion=torsion)
    return parallel_jaw(obj, centers[0], axes[0], float(widths[0]), mu=mu, torsion=torsion)
