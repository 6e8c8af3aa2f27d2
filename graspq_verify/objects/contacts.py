"""Contacts from gripper poses, by ray casting: the parallel-jaw form (``parallel_jaw``), a list
of finger rays (``finger_rays``) and the raw hits (``cast_rays``).

A contact is where a finger first meets the surface; its normal is the hit face's, oriented to
point into the object: for a consistently wound mesh that is minus the outward face normal, and
choosing the orientation that has a positive dot product with the finger's direction gives the
same normal on any mesh, whatever its winding.  Every pose of a batch is cast in one call
(``GraspObject.cast``); a pose that gives no grasp is a ``ContactError`` for a single pose and a
row of ``meta["invalid"]`` (``{"index", "field", "reason"}``) in a batch, whose ``GraspBatch`` holds
the valid rows (``meta["index"]`` says which).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Union

import numpy as np
import numpy.typing as npt

from ..errors import InvalidArgumentError, InvalidGraspError
from ..grasp import Grasp, GraspBatch
from ..tolerances import tol
from ..validate import number
from .errors import ContactError
from .mesh import GraspObject, ObjectSource, load_object
from .raycast import Engine, RayHits, check_engine, unit_directions

#: Hits of one line closer than this times the object's size are one surface crossing (the
#: faces of an edge), and a contact within it of a jaw counts as touching it (``tol.surface``).
SURFACE_TOL = tol.surface

AnyGrasp = Union[Grasp, GraspBatch]


def as_object(obj: ObjectSource) -> GraspObject:
    """``obj`` itself, or the object ``load_object`` makes of a source (path, ``"ycb:<name>"``)."""
    return obj if isinstance(obj, GraspObject) else load_object(obj)


def cast_rays(
    obj: ObjectSource,
    origins: npt.ArrayLike,
    directions: npt.ArrayLike,
    min_distance: float = 0.0,
    max_distance: float = np.inf,
    engine: Engine = "grid",
) -> RayHits:
    """Every hit of the rays ``origins + t d`` (``(k, 3)`` each, ``d`` the unit direction) with
    ``min_distance <= t <= max_distance`` (``-inf`` casts whole lines), sorted by ray and
    distance; ``engine="trimesh"`` uses trimesh's intersector instead of the grid
    (``raycast.py``).

    Parameters
    ----------
    obj : GraspObject, trimesh.Trimesh, str or path
        The object, or a source for ``load_object`` (a mesh file, ``"ycb:<name>"``).
    origins : array_like, shape (k, 3)
        The rays' origins (the mesh's units).
    directions : array_like, shape (k, 3)
        Their directions (normalised here; none may be zero).
    min_distance, max_distance : float, optional
        The range of ``t`` (default ``[0, inf]``).
    engine : {"grid", "trimesh"}, optional
        The ray caster.

    Returns
    -------
    RayHits
        Every hit, sorted by ray and distance.

    Raises
    ------
    InvalidArgumentError
        Origins or directions of other shapes, not finite or a zero direction;
        ``min_distance > max_distance``; an unknown engine.

    Examples
    --------
    >>> import numpy as np
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> hits = objects.cast_rays(box, [[0.0, -1.0, 0.0]], [[0.0, 1.0, 0.0]])
    >>> hits.n_rays, hits.surfaces(1e-9).distance.round(3).tolist()  # in at y = -0.02, out at 0.02
    (1, [0.98, 1.02])
    """
    obj = as_object(obj)
    o = _points("origins", origins, finite=True)
    d = _points("directions", directions, finite=True)
    if o.shape != d.shape or o.ndim != 2:
        raise InvalidArgumentError(
            "directions", f"must have the shape of origins (k, 3), got {d.shape} and {o.shape}"
        )
    unit, norms = unit_directions(d)
    if np.any(norms == 0):
        raise InvalidArgumentError("directions", "a direction is zero")
    lo, hi = _distance("min_distance", min_distance), _distance("max_distance", max_distance)
    if lo > hi:
        raise InvalidArgumentError(
            "max_distance", f"must be >= min_distance, got [{min_distance}, {max_distance}]"
        )
    k = len(o)
    return obj.cast(o, unit, np.full(k, lo), np.full(k, hi), check_engine(engine))


@dataclass(frozen=True)
class PoseContacts:
    """The contacts of ``k`` poses of ``m`` fingers each.

    ``contacts`` and ``normals`` (inward, unit) are ``(k, m, 3)`` and ``faces`` ``(k, m)``, valid
    where ``valid``; ``field[i]`` and ``reason[i]`` say why pose ``i`` gives no grasp (``None``
    for a valid pose).

    Parameters
    ----------
    valid : numpy.ndarray of bool, shape (k,)
        Which poses give a grasp.
    contacts, normals : numpy.ndarray, shape (k, m, 3)
        The contacts and inward unit normals.
    faces : numpy.ndarray of int, shape (k, m)
        The faces hit.
    field : list of str or None
        Per pose, the field that failed.
    reason : list of str or None
        Per pose, why.

    Examples
    --------
    Two jaw poses on a 4 cm box: one closes across it, one misses it:

    >>> import numpy as np
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> from graspq_verify.objects.contacts import jaw_contacts
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> found = jaw_contacts(box, np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.2]]),
    ...                      np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]]), np.array([0.06, 0.06]))
    >>> found.valid.tolist(), found.contacts[0].round(3).tolist(), found.field[1]
    ([True, False], [[0.0, -0.02, 0.0], [0.0, 0.02, 0.0]], 'finger 0')
    """

    valid: np.ndarray
    contacts: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    field: list[str | None]
    reason: list[str | None]

    def invalid(self) -> list[dict[str, Any]]:
        """``[{"index": i, "field": .., "reason": ..}]`` for every pose that failed."""
        return [
            {"index": int(i), "field": self.field[i], "reason": self.reason[i]}
            for i in np.flatnonzero(~self.valid)
        ]


class _Failures:
    """The first failure of each of ``k`` poses, recorded in the order the checks run."""

    def __init__(self, k: int) -> None:
        self.field: list[str | None] = [None] * k
        self.reason: list[str | None] = [None] * k

    def add(self, mask: np.ndarray, field: str, reason: str) -> None:
        for i in np.flatnonzero(mask):
            if self.field[i] is None:
                self.field[i], self.reason[i] = field, reason

    @property
    def ok(self) -> np.ndarray:
        return np.array([f is None for f in self.field], dtype=bool)


def _distance(field: str, value: Any) -> float:
    """A distance along a ray: a number, possibly infinite, not NaN."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise InvalidArgumentError(field, f"must be a number, got {value!r}") from None
    if np.isnan(out) or isinstance(value, bool):
        raise InvalidArgumentError(field, f"must be a number, got {value!r}")
    return out


def _points(field: str, value: Any, finite: bool = False) -> np.ndarray:
    """``value`` as a float array with a last axis of 3 (NaN allowed unless ``finite``)."""
    if finite:
        arr = number(field, value)
    else:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidArgumentError(field, f"must be numbers, got {value!r}") from None
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise InvalidArgumentError(field, f"must have a last axis of length 3, got {arr.shape}")
    return arr


def _oriented(normals: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """``normals`` flipped where needed to have a positive dot product with ``directions``."""
    dots = np.einsum("...j,...j->...", normals, directions)
    return np.where((dots >= 0)[..., None], normals, -normals)


def jaw_contacts(
    obj: GraspObject, centers: np.ndarray, axes: np.ndarray, widths: np.ndarray
) -> PoseContacts:
    """The two contacts of each parallel-jaw pose (``(k, 3)``, ``(k, 3)``, ``(k,)``).

    The jaws start at ``center -/+ (width / 2) a`` (``a`` the unit axis) and close along ``a``
    towards each other; finger 0 moves along ``+a``, finger 1 along ``-a``.  One line per pose is
    cast through both jaws: the hits between the jaws give finger 0's contact (the first) and
    finger 1's (the last); an odd number of surface crossings beyond a jaw means that jaw starts
    inside the object (exact for a watertight mesh; a hole in the surface on that line can fool
    it).
    """
    k = len(centers)
    fail = _Failures(k)
    finite_c = np.all(np.isfinite(centers), axis=1)
    finite_a = np.all(np.isfinite(axes), axis=1)
    finite_w = np.isfinite(widths)
    fail.add(~finite_c, "center", "center contains NaN or infinity")
    fail.add(~finite_a, "axis", "axis contains NaN or infinity")
    fail.add(~finite_w, "width", "width is NaN or infinite")
    unit, norms = unit_directions(np.where(finite_a[:, None], axes, 0.0))
    fail.add(finite_a & (norms == 0), "axis", "axis is zero")
    fail.add(finite_w & ~(widths > 0), "width", "width must be > 0")
    contacts = np.full((k, 2, 3), np.nan)
    normals = np.full((k, 2, 3), np.nan)
    faces = np.full((k, 2), -1, dtype=np.int64)
    idx = np.flatnonzero(fail.ok)
    if len(idx):
        a, w = unit[idx], widths[idx]
        jaw0 = centers[idx] - 0.5 * w[:, None] * a
        near = tol.surface * obj.scale
        hits = obj.cast(jaw0, a, np.full(len(idx), -np.inf), np.full(len(idx), np.inf))
        hits = hits.surfaces(near)
        s, reach = hits.distance, w[hits.ray]
        before, after = s < -near, s > reach + near
        inside0 = np.zeros(k, dtype=bool)
        inside1 = np.zeros(k, dtype=bool)
        inside0[idx] = hits.count(before) % 2 == 1
        inside1[idx] = hits.count(after) % 2 == 1
        between = hits.subset(~before & ~after)
        first, last = between.first(), between.last()
        misses = np.zeros(k, dtype=bool)
        misses[idx] = first < 0
        reason = "starts inside the object (the object is wider than the opening)"
        fail.add(inside0, "finger 0", f"finger 0 {reason}")
        fail.add(inside1, "finger 1", f"finger 1 {reason}")
        fail.add(misses, "finger 0", "finger 0 misses the object (the jaws close on nothing)")
        found = first >= 0
        rows = idx[found]
        for finger, pick, sign in ((0, first[found], 1.0), (1, last[found], -1.0)):
            contacts[rows, finger] = between.points[pick]
            faces[rows, finger] = between.face[pick]
            normals[rows, finger] = _oriented(obj.face_normals[between.face[pick]], sign * a[found])
    valid = fail.ok
    return PoseContacts(valid, contacts, normals, faces, fail.field, fail.reason)


def ray_contacts(
    obj: GraspObject, origins: np.ndarray, directions: np.ndarray, max_distance: float
) -> PoseContacts:
    """The first hit of each finger ray (``(k, m, 3)`` origins and directions) within
    ``max_distance`` of its origin, normals oriented along the ray.  A ray that starts inside
    the object meets the surface from within; that is not checked."""
    k, m = origins.shape[:2]
    fail = _Failures(k)
    finite_o = np.all(np.isfinite(origins), axis=2)
    finite_d = np.all(np.isfinite(directions), axis=2)
    unit, norms = unit_directions(np.where(finite_d[..., None], directions, 0.0))
    for i in range(m):
        name = f"finger {i}"
        fail.add(~finite_o[:, i], name, f"{name}'s origin contains NaN or infinity")
        fail.add(~finite_d[:, i], name, f"{name}'s direction contains NaN or infinity")
        fail.add(finite_d[:, i] & (norms[:, i] == 0), name, f"{name}'s direction is zero")
    contacts = np.full((k, m, 3), np.nan)
    normals = np.full((k, m, 3), np.nan)
    faces = np.full((k, m), -1, dtype=np.int64)
    idx = np.flatnonzero(fail.ok)
    if len(idx):
        o, d = origins[idx].reshape(-1, 3), unit[idx].reshape(-1, 3)
        near = tol.surface * obj.scale
        hits = obj.cast(o, d, np.full(len(o), -near), np.full(len(o), max_distance))
        first = hits.first().reshape(len(idx), m)
        for i in range(m):
            missed = np.zeros(k, dtype=bool)
            missed[idx] = first[:, i] < 0
            fail.add(missed, f"finger {i}", f"finger {i} misses the object")
        found = np.all(first >= 0, axis=1)
        rows, pick = idx[found], first[found]
        contacts[rows] = hits.points[pick]
        faces[rows] = hits.face[pick]
        normals[rows] = _oriented(obj.face_normals[hits.face[pick]], unit[rows])
    return PoseContacts(fail.ok, contacts, normals, faces, fail.field, fail.reason)


def _contact_values(field: str, value: Any, m: int, n: int | None) -> Any:
    """A number, or one value per finger (``(m,)``) broadcast to ``(n, m)`` for a batch of
    ``n`` (``None``: one grasp)."""
    arr = number(field, value)
    if arr.ndim == 0:
        return float(arr)
    if arr.shape != (m,):
        raise InvalidGraspError(
            field, f"must be a number or one value per finger, shape ({m},); got {arr.shape}"
        )
    return arr if n is None else np.broadcast_to(arr, (n, m)).copy()


def _build(
    obj: GraspObject,
    found: PoseContacts,
    mu: Any,
    torsion: Any,
    batch: bool,
    single_meta: dict[str, Any],
    row_meta: dict[str, np.ndarray],
) -> AnyGrasp:
    """The ``Grasp`` of one pose (or its ``ContactError``), or the ``GraspBatch`` of the valid
    poses with their per-grasp metadata and the invalid ones listed."""
    m = found.contacts.shape[1]
    mu = obj.mu if mu is None else mu
    shared = {"object": obj.name, "finger": list(range(m))}
    if not batch:
        if not found.valid[0]:
            raise ContactError(str(found.field[0]), str(found.reason[0]))
        return Grasp(
            found.contacts[0],
            found.normals[0],
            _contact_values("mu", mu, m, None),
            obj.center_of_mass,
            _contact_values("torsion", torsion, m, None),
            meta={**shared, **single_meta},
        )
    idx = np.flatnonzero(found.valid)
    if not len(idx):
        first = found.invalid()[0]
        raise ContactError(
            str(first["field"]),
            f"no pose of the {len(found.valid)} gives a grasp; pose 0: {first['reason']}",
        )
    meta: dict[str, Any] = {"index": idx, **{k: v[idx] for k, v in row_meta.items()}}
    return GraspBatch(
        found.contacts[idx],
        found.normals[idx],
        _contact_values("mu", mu, m, len(idx)),
        obj.center_of_mass,
        _contact_values("torsion", torsion, m, len(idx)),
        meta={**meta, **shared, "invalid": found.invalid()},
    )


def parallel_jaw(
    obj: ObjectSource,
    center: npt.ArrayLike,
    axis: npt.ArrayLike,
    width: npt.ArrayLike,
    mu: npt.ArrayLike | None = None,
    torsion: npt.ArrayLike = 0.0,
) -> AnyGrasp:
    """The grasp of a parallel-jaw gripper pose: the Dex-Net / graspnet form (centre, closing
    axis, opening width).

    The two jaws start at ``center -/+ (width / 2) a`` (``a = axis / |axis|``) and close along
    the axis towards each other; each finger's contact is the first surface point on its way
    (at most ``width`` from its jaw), its normal the hit face's, pointing into the object.
    Returns a ``Grasp`` of two contacts, finger 0 (moving along ``+a``) then finger 1, with
    friction ``mu`` (default ``obj.mu``; a number or one per finger), torsion ``torsion``, the
    object's centre of mass and ``meta = {"object", "center", "axis" (unit), "width", "finger":
    [0, 1]}``.

    Two hard contacts are never force closure (nothing resists a moment about the line joining
    them: ``Q = 0``); pass ``torsion > 0`` (soft fingers, e.g. Dex-Net's ``soft_fingers``) for a
    meaningful ``Q``.

    Vectorised: ``center`` ``(n, 3)``, ``axis`` ``(n, 3)`` or ``(3,)``, ``width`` ``(n,)`` or a
    number give a ``GraspBatch`` of the valid poses, with per-grasp ``meta`` arrays ``"index"``
    (the pose's row), ``"center"``, ``"axis"``, ``"width"`` and shared ``meta["invalid"]``, one
    ``{"index", "field", "reason"}`` per pose that fails.  A single pose that fails raises
    ``ContactError`` naming ``"finger 0"`` / ``"finger 1"`` (a jaw that starts inside the object,
    i.e. the object is wider than the opening; jaws that close on nothing) or ``"center"``,
    ``"axis"``, ``"width"`` (NaN or infinity, a zero axis, a width that is not positive).
    ``obj`` may be a source for ``load_object`` instead of a ``GraspObject``.

    Parameters
    ----------
    obj : GraspObject, trimesh.Trimesh, str or path
        The object, or a source for ``load_object`` (a mesh file, ``"ycb:<name>"``).
    center : array_like, shape (3,) or (n, 3)
        The jaw centre (the mesh's units, metres for YCB).
    axis : array_like, shape (3,) or (n, 3)
        The closing axis (normalised here).
    width : float or array_like, shape (n,)
        The opening, ``> 0``.
    mu : float or array_like, shape (2,), optional
        The fingers' friction (default ``obj.mu``).
    torsion : float or array_like, shape (2,), optional
        The fingers' torsional friction ``gamma >= 0`` (a moment per unit normal force, in
        the mesh's length unit); default 0, hard contacts.

    Returns
    -------
    Grasp or GraspBatch
        A ``Grasp`` of two contacts for one pose; a ``GraspBatch`` of the valid poses for many.

    Raises
    ------
    ContactError
        A single pose that gives no grasp, naming the finger or field.
    InvalidArgumentError
        Arrays of the wrong shapes.

    See Also
    --------
    jaw_from_pose : The same from a gripper pose as the datasets store it.

    Examples
    --------
    >>> import numpy as np
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> g = objects.parallel_jaw(box, center=[0.0, 0.0, 0.0], axis=[0.0, 1.0, 0.0], width=0.06,
    ...                          torsion=0.005)
    >>> g.contacts.round(3).tolist(), g.normals[0].tolist()
    ([[0.0, -0.02, 0.0], [0.0, 0.02, 0.0]], [0.0, 1.0, 0.0])
    >>> try:
    ...     objects.parallel_jaw(box, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], width=0.03)
    ... except objects.ContactError as err:
    ...     print(err.field)
    finger 0
    """
    obj = as_object(obj)
    c, a = _points("center", center), _points("axis", axis)
    try:
        w = np.asarray(width, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgumentError("width", f"must be a number, got {width!r}") from None
    batch = c.ndim == 2 or a.ndim == 2 or w.ndim == 1
    for field, arr, ndim in (("center", c, 2), ("axis", a, 2), ("width", w, 1)):
        if arr.ndim > ndim:
            raise InvalidArgumentError(field, f"has too many dimensions: shape {arr.shape}")
    n = max(len(x) if x.ndim == d else 1 for x, d in ((c, 2), (a, 2), (w, 1))) if batch else 1
    try:
        c, a = np.broadcast_to(c, (n, 3)), np.broadcast_to(a, (n, 3))
    except ValueError:
        raise InvalidArgumentError(
            "axis", f"must have the shape of center, (n, 3) or (3,); got {a.shape}"
        ) from None
    try:
        w = np.broadcast_to(w, (n,))
    except ValueError:
        raise InvalidArgumentError(
            "width", f"must be a number or one per pose, ({n},); got {w.shape}"
        ) from None
    found = jaw_contacts(obj, c, a, w)
    unit, _ = unit_directions(np.where(np.isfinite(a), a, 0.0))
    single = {"center": c[0].tolist(), "axis": unit[0].tolist(), "width": float(w[0])}
    rows = {"center": np.array(c), "axis": unit, "width": np.array(w)}
    return _build(obj, found, mu, torsion, batch, single, rows)


def finger_rays(
    obj: ObjectSource,
    origins: npt.ArrayLike,
    directions: npt.ArrayLike,
    mu: npt.ArrayLike | None = None,
    torsion: npt.ArrayLike = 0.0,
    max_distance: float | None = None,
) -> AnyGrasp:
    """The grasp of ``m`` fingers, each moving from its origin along its direction until it
    meets the surface: the general form of ``parallel_jaw``.

    ``origins`` and ``directions`` ``(m, 3)`` give a ``Grasp`` (contacts the first hits, inward
    normals, friction ``mu``, default ``obj.mu``, torsion ``torsion``, the object's centre of
    mass, ``meta = {"object", "origins", "directions", "finger": [0 .. m-1]}``); ``(n, m, 3)``
    give a ``GraspBatch`` of the valid rows with per-grasp ``meta`` ``"index"``, ``"origins"``,
    ``"directions"`` and ``meta["invalid"]`` as in ``parallel_jaw``.  A finger that misses (no
    hit within ``max_distance``, default unbounded), a NaN in its ray or a zero direction
    fails its pose, naming ``"finger i"``.  A ray that starts inside the object meets the surface
    from within; unlike ``parallel_jaw``'s jaws, that is not checked.

    Parameters
    ----------
    obj : GraspObject, trimesh.Trimesh, str or path
        The object, or a source for ``load_object`` (a mesh file, ``"ycb:<name>"``).
    origins : array_like, shape (m, 3) or (n, m, 3)
        Where each finger starts (the mesh's units).
    directions : array_like, shape (m, 3) or (n, m, 3)
        Where it moves.
    mu : float or array_like, shape (m,), optional
        The fingers' friction (default ``obj.mu``).
    torsion : float or array_like, shape (m,), optional
        The fingers' torsional friction ``>= 0``.
    max_distance : float, optional
        How far a finger may move, ``> 0`` (default unbounded).

    Returns
    -------
    Grasp or GraspBatch
        One grasp for ``(m, 3)``; a batch of the valid rows for ``(n, m, 3)``.

    Raises
    ------
    ContactError
        A single pose that gives no grasp, naming the finger.
    InvalidArgumentError
        Arrays of other shapes, or a bad ``max_distance``.

    Examples
    --------
    >>> import numpy as np
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> g = objects.finger_rays(box, [[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
    ...                         [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])
    >>> g.m, g.contacts.round(3).tolist()
    (3, [[0.0, -0.02, 0.0], [0.0, 0.02, 0.0], [0.02, 0.0, 0.0]])
    """
    obj = as_object(obj)
    o, d = _points("origins", origins), _points("directions", directions)
    if o.shape != d.shape:
        raise InvalidArgumentError(
            "directions", f"must have the shape of origins {o.shape}, got {d.shape}"
        )
    if o.ndim not in (2, 3) or o.shape[-2] < 1:
        raise InvalidArgumentError(
            "origins", f"must have shape (m, 3) or (n, m, 3) with m >= 1, got {o.shape}"
        )
    reach = np.inf if max_distance is None else _distance("max_distance", max_distance)
    if not reach > 0:
        raise InvalidArgumentError("max_distance", f"must be > 0, got {max_distance!r}")
    batch = o.ndim == 3
    o3, d3 = (o, d) if batch else (o[None], d[None])
    found = ray_contacts(obj, o3, d3, reach)
    single = {"origins": o3[0].tolist(), "directions": d3[0].tolist()}
    return _build(obj, found, mu, torsion, batch, single, {"origins": o3, "directions": d3})
