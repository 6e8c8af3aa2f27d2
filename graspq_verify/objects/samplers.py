"""Seeded grasp samplers on an object's surface: Dex-Net's antipodal parallel-jaw grasps
(``sample_antipodal``) and ``m`` contacts drawn on the surface (``sample_surface_grasps``).

Both draw from a ``numpy.random.Generator`` seeded by ``seed`` (no global state): the same seed
gives the same batch.  Surface points are area-weighted: a face with probability proportional
to its area, then a uniform point of that triangle (``GraspObject.sample_surface``).
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import validate
from ..errors import InvalidArgumentError
from ..grasp import GraspBatch
from ..tolerances import tol
from .contacts import as_object, jaw_contacts
from .errors import ContactError, ObjectWarning
from .mesh import ObjectSource

#: The default clearance of ``sample_antipodal``'s jaws beyond the two surface points, as a
#: fraction of the object's largest radius (1 mm for a 10 cm object).
CLEARANCE = 0.01
#: A ray cast from a surface point ignores hits closer than this times the object's size (its
#: own face): ``tol.self_hit``.
SELF_HIT = tol.self_hit


def _generator(seed: Any) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise InvalidArgumentError("seed", f"must be an integer or a numpy Generator, got {seed!r}")
    return np.random.default_rng(int(seed))


def _friction(field: str, value: Any, default: float) -> float:
    if value is None:
        return default
    arr = validate.number(field, value, positive=True)
    if arr.ndim:
        raise validate.error(field, f"must be one number here, got shape {arr.shape}")
    return float(arr)


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``t1, t2`` with ``(t1, t2, n)`` right-handed, for unit ``normals``
    ``(k, 3)``: ``t1`` is ``n`` crossed with the coordinate axis least aligned with it."""
    helper = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    t1 = np.cross(normals, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(normals, t1)


def cone_directions(normals: np.ndarray, mu: float, rng: np.random.Generator) -> np.ndarray:
    """One direction inside each friction cone of half-angle ``atan(mu)`` about ``normals``:
    Dex-Net's ``AntipodalGraspSampler.sample_from_cone``, ``n + r (cos theta t1 + sin theta
    t2)`` normalised, with ``theta`` uniform in ``[0, 2 pi)`` and ``r`` uniform in ``[0, mu)``."""
    t1, t2 = tangent_frames(normals)
    theta = 2.0 * np.pi * rng.random(len(normals))
    r = mu * rng.random(len(normals))
    v = normals + r[:, None] * (np.cos(theta)[:, None] * t1 + np.sin(theta)[:, None] * t2)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def sample_antipodal(
    obj: ObjectSource,
    n: int,
    mu: float | None = None,
    seed: int | np.random.Generator = 0,
    max_width: float | None = None,
    torsion: npt.ArrayLike = 0.0,
    clearance: float | None = None,
    max_rounds: int = 20,
) -> GraspBatch:
    """``n`` antipodal parallel-jaw grasps by Dex-Net's rejection sampler
    (``AntipodalGraspSampler``), seeded.

    Each candidate draws a surface point ``p1`` (area-weighted) and a closing axis inside the
    friction cone (half-angle ``atan(mu)``) about the inward normal at ``p1``
    (``cone_directions``), casts along it through the object to the far side ``p2`` (the first
    surface hit beyond ``p1``), and is kept when the axis lies within the friction cones at
    both ``p1`` and ``p2`` (Nguyen's antipodal condition, Dex-Net's ``force_closure`` test for two
    contacts) and ``|p2 - p1| <= max_width`` if given.  Its grasp is then
    ``parallel_jaw(center=(p1 + p2) / 2, axis, width=|p2 - p1| + 2 clearance)``: the contacts are
    where real jaws closing from outside touch (``p1`` and ``p2`` on a convex part; the first
    surfaces the jaws meet otherwise).  A pose whose jaw starts inside the object is dropped, and
    the cone condition is checked again on the contacts the jaws make, so every grasp returned
    satisfies it at both contacts.

    ``mu`` (default ``obj.mu``) is both the friction of the cones and the grasps'; ``torsion``
    makes the fingers soft (needed for ``Q > 0``: two hard contacts never are force closure);
    ``clearance`` defaults to ``CLEARANCE * obj.max_radius``.  Candidates are drawn in rounds
    sized by the acceptance rate so far; after ``max_rounds`` rounds it returns the grasps it
    has, fewer than ``n``, with an ``ObjectWarning``.  ``meta``: per grasp ``"center"``,
    ``"axis"``, ``"width"`` (the jaw pose) and ``"faces"`` (the faces of the contacts); shared
    ``"object"``, ``"finger": [0, 1]``, ``"sampler": "antipodal"``, ``"seed"``,
    ``"candidates"`` (how many were drawn).

    Parameters
    ----------
    obj : GraspObject, trimesh.Trimesh, str or path
        The object, or a source for ``load_object`` (a mesh file, ``"ycb:<name>"``).
    n : int
        How many grasps, ``>= 1``.
    mu : float, optional
        The friction ``> 0`` of the cones and of the grasps (default ``obj.mu``).
    seed : int or numpy.random.Generator, optional
        The seed (default 0), or a generator to draw from.
    max_width : float, optional
        The largest ``|p2 - p1|`` (the gripper's opening, the mesh's units).
    torsion : float or array_like, shape (2,), optional
        The fingers' torsional friction ``>= 0``.
    clearance : float, optional
        How far beyond the surface points the jaws start (``>= 0``, the mesh's units).
    max_rounds : int, optional
        Rounds of candidates before giving up (default 20).

    Returns
    -------
    GraspBatch
        Up to ``n`` grasps of two contacts.

    Raises
    ------
    ContactError
        No grasp at all was found (field ``"object"``).
    InvalidArgumentError
        A bad ``n``, ``max_rounds``, ``mu``, ``max_width``, ``clearance``, ``torsion`` or seed.

    Warns
    -----
    ObjectWarning
        Fewer than ``n`` grasps were found.

    References
    ----------
    .. [1] J. Mahler et al., "Dex-Net 2.0: Deep Learning to Plan Robust Grasps with Synthetic
       Point Clouds and Analytic Grasp Metrics", Robotics: Science and Systems, 2017.
    .. [2] V.-D. Nguyen, "Constructing force-closure grasps", International Journal of
       Robotics Research 7(3), 1988.

    Examples
    --------
    >>> import numpy as np
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> batch = objects.sample_antipodal(box, 4, seed=0, torsion=0.005)
    >>> len(batch), batch.m, batch.meta["sampler"]
    (4, 2, 'antipodal')
    >>> bool(np.all(batch.meta["width"] < 0.05))  # across the 4 cm faces
    True
    """
    obj = as_object(obj)
    n = validate.integer("n", n)
    max_rounds = validate.integer("max_rounds", max_rounds)
    mu_value = _friction("mu", mu, obj.mu)
    reach = np.inf
    if max_width is not None:
        reach = float(validate.number("max_width", max_width, positive=True))
    gap = CLEARANCE * obj.max_radius
    if clearance is not None:
        gap = float(validate.number("clearance", clearance, nonnegative=True))
    rng = _generator(seed)
    cos_cone = 1.0 / math.sqrt(1.0 + mu_value**2)
    self_hit = tol.self_hit * obj.scale
    kept: list[tuple[np.ndarray, ...]] = []
    got, drawn = 0, 0
    for _ in range(max_rounds):
        rate = got / drawn if drawn else 0.25
        k = int(min(max(64, math.ceil(1.3 * (n - got) / max(rate, 0.01))), 20 * n + 64))
        drawn += k
        p1, f1 = obj.sample_surface(k, rng)
        inward = -obj.face_normals[f1]
        axis = cone_directions(inward, mu_value, rng)
        hits = obj.cast(p1, axis, np.full(k, self_hit), np.full(k, reach))
        first = hits.first()
        cand = np.flatnonzero(first >= 0)
        far = first[cand]
        p2, a = hits.points[far], axis[cand]
        n2 = obj.face_normals[hits.face[far]]
        cone2 = np.abs(np.einsum("ij,ij->i", n2, a)) >= cos_cone
        cone1 = np.einsum("ij,ij->i", inward[cand], a) >= cos_cone
        cand, p1c, p2, a = (x[cone1 & cone2] for x in (cand, p1[cand], p2, a))
        if not len(cand):
            continue
        width = np.linalg.norm(p2 - p1c, axis=1) + 2.0 * gap
        centers = 0.5 * (p1c + p2)
        jaws = jaw_contacts(obj, centers, a, width)
        ok = jaws.valid.copy()
        c0, c1 = jaws.contacts[:, 0], jaws.contacts[:, 1]
        ok[ok] &= np.einsum("ij,ij->i", jaws.normals[ok, 0], a[ok]) >= cos_cone
        ok[ok] &= np.einsum("ij,ij->i", jaws.normals[ok, 1], -a[ok]) >= cos_cone
        ok[ok] &= np.linalg.norm(c1[ok] - c0[ok], axis=1) > tol.surface * obj.scale
        rows = np.flatnonzero(ok)[: n - got]
        kept.append(
            tuple(x[rows] for x in (jaws.contacts, jaws.normals, jaws.faces, centers, a, width))
        )
        got += len(rows)
        if got >= n:
            break
    if got == 0:
        raise ContactError(
            "object",
            f"no antipodal grasp found on {obj.name} in {drawn} candidates (mu = {mu_value:g}"
            + ("" if max_width is None else f", max_width = {reach:g}")
            + ")",
        )
    if got < n:
        warnings.warn(
            f"sample_antipodal: only {got} of {n} grasps on {obj.name} after {drawn} candidates "
            f"({max_rounds} rounds)",
            ObjectWarning,
            stacklevel=2,
        )
    contacts, normals, faces, centers, axes, widths = (np.concatenate(p) for p in zip(*kept))
    meta = {
        "center": centers,
        "axis": axes,
        "width": widths,
        "faces": faces,
        "object": obj.name,
        "finger": [0, 1],
        "sampler": "antipodal",
        "seed": seed if isinstance(seed, (int, np.integer)) else None,
        "candidates": drawn,
    }
    return GraspBatch(
        contacts, normals, mu_value, obj.center_of_mass, _torsion(torsion, 2, got), meta=meta
    )


def _torsion(torsion: Any, m: int, n: int) -> Any:
    arr = validate.number("torsion", torsion, nonnegative=True)
    if arr.ndim == 0:
        return float(arr)
    if arr.shape != (m,):
        raise validate.error(
            "torsion", f"must be a number or one value per contact, shape ({m},); got {arr.shape}"
        )
    return np.broadcast_to(arr, (n, m)).copy()


def sample_surface_grasps(
    obj: ObjectSource,
    n: int,
    m: int = 3,
    mu: float | None = None,
    seed: int | np.random.Generator = 0,
    torsion: npt.ArrayLike = 0.0,
) -> GraspBatch:
    """``n`` grasps of ``m`` contacts each, drawn independently and area-weighted on the surface,
    with inward normals (minus the outward face normals), seeded.

    The surface analogue of the paper's ``D(r)``: no gripper, no reachability, each contact a
    uniform point of the surface.  ``mu`` defaults to ``obj.mu``; ``meta``: per grasp
    ``"faces"`` ``(n, m)``, shared ``"object"``, ``"sampler": "surface"``, ``"seed"``.

    Parameters
    ----------
    obj : GraspObject, trimesh.Trimesh, str or path
        The object, or a source for ``load_object`` (a mesh file, ``"ycb:<name>"``).
    n : int
        How many grasps, ``>= 1``.
    m : int, optional
        Contacts per grasp, ``>= 1`` (default 3).
    mu : float, optional
        Their friction ``> 0`` (default ``obj.mu``).
    seed : int or numpy.random.Generator, optional
        The seed (default 0), or a generator to draw from.
    torsion : float or array_like, shape (m,), optional
        Torsional friction ``>= 0``.

    Returns
    -------
    GraspBatch
        ``n`` grasps of ``m`` contacts: ``(n, m, 3)`` arrays.

    Raises
    ------
    InvalidArgumentError
        A bad ``n``, ``m``, ``mu``, ``torsion`` or seed.

    Examples
    --------
    >>> import numpy as np
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> batch = objects.sample_surface_grasps(box, 3, m=4, seed=1)
    >>> batch.contacts.shape, batch.meta["faces"].shape, batch.meta["sampler"]
    ((3, 4, 3), (3, 4), 'surface')
    """
    obj = as_object(obj)
    n, m = validate.integer("n", n), validate.integer("m", m)
    mu_value = _friction("mu", mu, obj.mu)
    rng = _generator(seed)
    points, faces = obj.sample_surface(n * m, rng)
    meta = {
        "faces": faces.reshape(n, m),
        "object": obj.name,
        "sampler": "surface",
        "seed": seed if isinstance(seed, (int, np.integer)) else None,
    }
    return GraspBatch(
        points.reshape(n, m, 3),
        -obj.face_normals[faces].reshape(n, m, 3),
        mu_value,
        obj.center_of_mass,
        _torsion(torsion, m, n),
        meta=meta,
    )
