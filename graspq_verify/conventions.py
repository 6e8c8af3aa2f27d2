"""The peers' conventions, one definition each: torque scales, normals and negative values.

An implementation's ``Q`` means something only under its conventions; three differ between
GraspIt!, Dex-Net and this project, and each is defined here once, for ``model`` (the names
``torque_scale=`` knows), ``objects`` (an object's torque scales), ``audit`` (the presets a
claim is read through) and the command line.  This module sits low in the layers: it imports
only the standard library and numpy.

**Torque scale** ``lambda`` (the wrench of a contact force ``f`` at ``c`` is ``(f, lambda
(c - z) x f)``, ``z`` the centre of mass), ``TORQUE_CONVENTIONS``:

- ``"unit"``: 1, the paper's convention (torques in the units of the contacts);
- ``"graspit"``: ``1 / max_radius``, ``max_radius`` the largest distance of a *vertex* of the
  object's mesh from its centre of mass.  GraspIt! divides every contact torque by the body's
  ``maxRadius`` (``Contact::wrenchFromFrictionEdge`` in ``contact.cpp``), which
  ``DynamicBody::computeDefaultMaxRadius`` in ``body.cpp`` sets to the largest distance of a
  vertex from the centre of gravity: read in the GraspIt! sources.  It is the object's number,
  which a grasp's contacts do not give: they lie on the surface, so their largest distance from
  the centre of mass is at most ``max_radius`` and usually less, and one over it is a *larger*
  ``lambda`` than GraspIt's;
- ``"dexnet"``: ``1 / median(extents)``, the median side of the mesh's axis-aligned bounding
  box.  Dex-Net's ``PointGraspMetrics3D.grasp_quality`` (``quality.py``) sets, when the config
  gives no ``torque_scaling`` and the metric is ``ferrari_canny_L1``, ``torque_scaling = 1 /
  np.median(mx)`` with ``mn, mx = obj.mesh.bounding_box()``: the median coordinate of the box's
  *maximum corner*.  Dex-Net's meshes are re-centred on their bounding box (and turned onto
  their principal axes) when imported, so there ``mx`` is half the extents and its value is
  ``2 / median(extents)`` of the principal-axis box; on a mesh that is not centred ``mx``
  depends on where the origin is.  This convention takes the origin-free ``1 / median(extents)``
  (the conventions table of ``docs/guide/conventions.md``); multiply by 2 for Dex-Net's literal
  number on a centred mesh.  Dex-Net's configs mostly set ``torque_scaling`` themselves (0.01),
  a number to pass as it is.

``"graspit"`` and ``"dexnet"`` are ``OBJECT_CONVENTIONS``: their number comes from the object
(``GraspObject.torque_scale(name)``), and an API given a grasp alone refuses the name, saying
so (``object_scale_message``).

**Normals** (``NORMALS``): ``"inward"``, pointing into the object (this project, GraspIt!), or
``"outward"`` (Dex-Net's ``contacts.py``): outward normals are flipped before anything is
computed.

**Negative values** (``NEGATIVES``), what a negative number returned for ``Q`` means:
``"not_fc"``, a sentinel for "not force closure" read as ``Q = 0`` (GraspIt! returns ``-1``;
this project's signed values are negative there); ``"invalid"``, bad input, since the
implementation never returns one (Dex-Net returns ``0`` for not force closure); ``"signed"``,
the signed ``q = -dist(0, S)`` outside (not a peer's: the audit's ``signed`` preset).

``PEERS`` gathers each peer's three.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

#: The named torque-scale conventions (module doc), the names ``torque_scale=`` knows.
TORQUE_CONVENTIONS: tuple[str, ...] = ("unit", "graspit", "dexnet")
#: Those whose number is the object's (``GraspObject.torque_scale``), not the grasp's.
OBJECT_CONVENTIONS: tuple[str, ...] = ("graspit", "dexnet")

#: Which way a peer's normals point.
Normals = Literal["inward", "outward"]
NORMALS: tuple[Normals, ...] = ("inward", "outward")
#: What a negative value returned for ``Q`` means (module doc).
Negative = Literal["not_fc", "invalid", "signed"]
NEGATIVES: tuple[Negative, ...] = ("not_fc", "invalid", "signed")


@dataclass(frozen=True)
class Peer:
    """One implementation's conventions: its normals, what a negative value means, the value
    it returns for "not force closure" and its torque-scale convention (a name of
    ``TORQUE_CONVENTIONS``)."""

    name: str
    normals: Normals
    negative: Negative
    not_fc: float
    torque_scale: str
    description: str


PEERS: dict[str, Peer] = {
    "graspq": Peer(
        "graspq",
        "inward",
        "not_fc",
        0.0,
        "unit",
        "this project: Q = max(0, q) >= 0, 0 for not force closure (the signed q, negative "
        "there, with signed=True); inward normals; torques in the contacts' units",
    ),
    "graspit": Peer(
        "graspit",
        "inward",
        "not_fc",
        -1.0,
        "graspit",
        "GraspIt! QualEpsilon: inward normals, -1 for not force closure, torques divided by the "
        "object's maxRadius (the largest vertex distance from the centre of mass); L1 or Linf",
    ),
    "dexnet": Peer(
        "dexnet",
        "outward",
        "invalid",
        0.0,
        "dexnet",
        "Dex-Net ferrari_canny_L1: outward normals, 0 for not force closure (never negative), "
        "torques times its torque_scaling (its configs' 0.01, else 1 / median bounding-box "
        "extent)",
    ),
}


def max_radius(vertices: npt.ArrayLike, center_of_mass: npt.ArrayLike) -> float:
    """GraspIt!'s ``maxRadius``: the largest distance of a vertex (``(..., 3)``: every corner of
    every face will do) from the centre of mass (``DynamicBody::computeDefaultMaxRadius``)."""
    points = np.asarray(vertices, dtype=float).reshape(-1, 3)
    z = np.asarray(center_of_mass, dtype=float)
    return float(np.max(np.linalg.norm(points - z, axis=1)))


def extents(vertices: npt.ArrayLike) -> np.ndarray:
    """The side lengths of the vertices' axis-aligned bounding box, ``(3,)``."""
    return np.ptp(np.asarray(vertices, dtype=float).reshape(-1, 3), axis=0)


def torque_scales(radius: float, sides: npt.ArrayLike) -> dict[str, float]:
    """The torque scale of each of ``TORQUE_CONVENTIONS`` for an object whose ``max_radius`` is
    ``radius`` and whose bounding box has the side lengths ``sides`` (module doc)."""
    return {
        "unit": 1.0,
        "graspit": 1.0 / radius,
        "dexnet": 1.0 / float(np.median(np.asarray(sides, dtype=float))),
    }


#: What each object convention's number is, in the refusals' words.
OBJECT_SCALES: dict[str, str] = {
    "graspit": "1 / the largest distance of a mesh vertex from the centre of mass, GraspIt!'s "
    "maxRadius",
    "dexnet": "1 / the median side of the mesh's bounding box",
}


def object_scale_message(name: str) -> str:
    """Why a grasp alone cannot give the torque scale of the object convention ``name``, and
    what to pass instead (the text of an ``InvalidArgumentError`` on ``torque_scale``)."""
    return (
        f"{name!r} is an object's convention ({OBJECT_SCALES[name]}), and a grasp does not "
        f"know its object: pass torque_scale=obj.torque_scale({name!r}) with obj the "
        "GraspObject the grasp is on (graspq_verify.objects.load_object), or a number"
    )
