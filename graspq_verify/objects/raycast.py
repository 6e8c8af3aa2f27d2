"""Ray casting against a triangle mesh, vectorised over all rays: a uniform grid of triangles,
walked by every ray at once, and a plane-and-barycentric test on the (ray, triangle) pairs found.

Why not trimesh's ``RayMeshIntersector`` (rtree): it bounds each ray by the box the ray sweeps
through the whole mesh's bounding box and loops over rays in Python, so a ray crossing a
16 384-face YCB mesh diagonally gets thousands of candidate triangles (measured with trimesh
5.2.5: 49 s for 10 000 random rays through ``006_mustard_bottle``, 26 million candidates; this
module: about 0.4 s).  Here the triangles are binned once into cubic cells about two edge
lengths wide (``TriangleGrid``); each ray walks the cells it crosses by the 3-D DDA of
Amanatides & Woo (*A fast voxel traversal algorithm for ray tracing*, 1987), one numpy step for
all rays at a time; the triangles of those cells are tested on all pairs at once: the distance
to the triangle's plane, then the hit point's barycentric coordinates from two vectors
precomputed per triangle (dot products only, no cross product per pair; the hits are Möller &
Trumbore's).  ``cast_rays(..., engine="trimesh")`` runs trimesh's own intersector instead
(embree when installed, else rtree): the tests compare the two.

A ray is ``o + t d`` with ``d`` of unit length, so ``t`` is a signed distance; a cast reports every
hit with ``t_min <= t <= t_max`` (``t_min = -inf`` casts the whole line).  A hit within
``tol.barycentric`` of a triangle's edge counts, so a ray through a shared edge or vertex
hits both triangles (at the same ``t``) and never slips between them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ..errors import InvalidArgumentError
from ..tolerances import tol
from .optional import require

#: Cell width in mean triangle-edge lengths: each cell then holds a handful of triangles.
CELL_EDGES = 2.0
#: At most this many cells (the CSR start array has one int64 per cell).
MAX_CELLS = 1 << 21
#: At most this many (cell, triangle) entries per triangle on average; beyond (meshes whose
#: triangles differ wildly in size), cells are widened.
MAX_ENTRIES_PER_FACE = 27
#: A hit this far (in barycentric units) outside a triangle still counts: rays through shared
#: edges hit both triangles instead of neither (``tol.barycentric``).
BARYCENTRIC_SLACK = tol.barycentric
#: A ray whose direction makes ``|cos| <= PARALLEL`` with a triangle's plane misses it (it
#: grazes the plane; the neighbouring triangles catch a ray along a crease): ``tol.parallel``.
PARALLEL = tol.parallel
#: (ray, triangle) pairs tested at a time: small enough for the arrays to stay in cache.
PAIRS_PER_CHUNK = 1 << 16

Engine = Literal["grid", "trimesh"]
ENGINES = ("grid", "trimesh")


@dataclass(frozen=True)
class RayHits:
    """Every hit of ``n_rays`` rays, sorted by ray, then by distance, then by face.

    ``ray[k]``, ``distance[k]`` (signed, along the unit direction), ``face[k]`` and
    ``points[k]`` (``origin + distance * direction``) describe hit ``k``.  A ray through a
    shared edge hits both faces at the same distance; ``surfaces`` merges such hits.

    Parameters
    ----------
    n_rays : int
        The number of rays cast.
    ray : numpy.ndarray of int, shape (k,)
        The ray of each hit.
    distance : numpy.ndarray, shape (k,)
        Its signed distance along the ray's unit direction.
    face : numpy.ndarray of int, shape (k,)
        The face hit.
    points : numpy.ndarray, shape (k, 3)
        The hit points.

    Examples
    --------
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]))
    >>> hits = objects.cast_rays(box, [[0.0, -1.0, 0.0]], [[0.0, 1.0, 0.0]]).surfaces(1e-9)
    >>> hits.count().tolist(), hits.first().tolist()
    ([2], [0])
    """

    n_rays: int
    ray: np.ndarray
    distance: np.ndarray
    face: np.ndarray
    points: np.ndarray

    def first(self) -> np.ndarray:
        """For each ray, the index of its first hit (smallest distance), or -1: shape
        ``(n_rays,)``."""
        out = np.full(self.n_rays, -1, dtype=np.int64)
        if len(self.ray):
            starts = np.flatnonzero(np.r_[True, self.ray[1:] != self.ray[:-1]])
            out[self.ray[starts]] = starts
        return out

    def last(self) -> np.ndarray:
        """For each ray, the index of its last hit (largest distance), or -1."""
        out = np.full(self.n_rays, -1, dtype=np.int64)
        if len(self.ray):
            ends = np.flatnonzero(np.r_[self.ray[1:] != self.ray[:-1], True])
            out[self.ray[ends]] = ends
        return out

    def subset(self, keep: np.ndarray) -> RayHits:
        """The hits selected by the mask ``keep`` (order kept)."""
        return RayHits(
            self.n_rays, self.ray[keep], self.distance[keep], self.face[keep], self.points[keep]
        )

    def surfaces(self, tol: float) -> RayHits:
        """One hit per surface crossing: hits of a ray within ``tol`` of the one before it (the
        two faces of an edge, the fan of a vertex) are merged into the first."""
        if not len(self.ray):
            return self
        same = (self.ray[1:] == self.ray[:-1]) & (np.diff(self.distance) <= tol)
        return self.subset(np.r_[True, ~same])

    def count(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Hits per ray (of those selected by ``mask``), shape ``(n_rays,)``."""
        rays = self.ray if mask is None else self.ray[mask]
        return np.bincount(rays, minlength=self.n_rays)


@dataclass(frozen=True)
class TriangleGrid:
    """Triangles binned into a uniform grid of cubic cells of width ``cell``.

    Cell ``(i, j, k)`` spans ``lo + cell * [i, i + 1] x [j, j + 1] x [k, k + 1]``; its triangles
    (those whose bounding box meets it) are ``triangles[starts[c]:starts[c + 1]]`` with
    ``c = (i * ny + j) * nz + k``.  ``planes`` ``(13, F)`` holds per triangle (a column)
    ``(v0, n, b1, b2, |n|)``: its first corner, ``n = e1 x e2`` (``e1 = v1 - v0``,
    ``e2 = v2 - v0``) and the vectors ``b1 = (e2 x n) / |n|^2``, ``b2 = (n x e1) / |n|^2``, whose
    dot products with ``p - v0`` are the barycentric coordinates ``u, v`` of a point ``p`` of the
    plane (``p - v0 = u e1 + v e2``).
    """

    planes: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    cell: float
    shape: np.ndarray
    starts: np.ndarray
    triangles: np.ndarray

    @classmethod
    def build(cls, triangles: np.ndarray) -> TriangleGrid:
        """The grid of ``triangles`` (``(F, 3, 3)``): cells ``CELL_EDGES`` mean edge lengths
        wide, widened until there are at most ``MAX_CELLS`` cells and ``MAX_ENTRIES_PER_FACE``
        entries per triangle."""
        tri = np.asarray(triangles, dtype=float)
        t_lo, t_hi = tri.min(axis=1), tri.max(axis=1)
        lo, hi = t_lo.min(axis=0), t_hi.max(axis=0)
        diag = float(np.linalg.norm(hi - lo))
        pad = tol.grid_pad * diag + tol.tiny
        lo, hi = lo - pad, hi + pad
        span = hi - lo
        edges = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)
        cell = max(CELL_EDGES * float(np.mean(edges)), float(np.prod(span) / MAX_CELLS) ** (1 / 3))
        cell = max(cell, float(np.max(span)) / 1024)
        # a triangle is binned by its bounding box, widened a little so that one lying on a
        # cell boundary is in both cells
        slack = tol.grid_slack * diag
        while True:
            shape = np.maximum(1, np.ceil(span / cell)).astype(np.int64)
            i_lo = np.clip(np.floor((t_lo - slack - lo) / cell), 0, shape - 1).astype(np.int64)
            i_hi = np.clip(np.floor((t_hi + slack - lo) / cell), 0, shape - 1).astype(np.int64)
            sizes = i_hi - i_lo + 1
            counts = np.prod(sizes, axis=1)
            if counts.sum() <= MAX_ENTRIES_PER_FACE * len(tri) or np.all(shape == 1):
                break
            cell *= 1.5
        owner = np.repeat(np.arange(len(tri)), counts)
        local = np.arange(owner.size) - np.repeat(np.cumsum(counts) - counts, counts)
        sy, sz = sizes[owner, 1], sizes[owner, 2]
        ijk = i_lo[owner] + np.stack([local // (sy * sz), (local // sz) % sy, local % sz], axis=1)
        cells = (ijk[:, 0] * shape[1] + ijk[:, 1]) * shape[2] + ijk[:, 2]
        order = np.argsort(cells, kind="stable")
        n_cells = int(np.prod(shape))
        starts = np.zeros(n_cells + 1, dtype=np.int64)
        np.cumsum(np.bincount(cells, minlength=n_cells), out=starts[1:])
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        normal = np.cross(e1, e2)
        size2 = np.einsum("ij,ij->i", normal, normal)
        inv2 = np.divide(1.0, size2, out=np.zeros_like(size2), where=size2 > 0)[:, None]
        return cls(
            planes=np.ascontiguousarray(
                np.hstack(
                    [
                        tri[:, 0],
                        normal,
                        np.cross(e2, normal) * inv2,
                        np.cross(normal, e1) * inv2,
                        np.sqrt(size2)[:, None],
                    ]
                ).T
            ),
            lo=lo,
            hi=hi,
            cell=cell,
            shape=shape,
            starts=starts,
            triangles=owner[order],
        )

    def cells_crossed(
        self, origins: np.ndarray, directions: np.ndarray, t_min: np.ndarray, t_max: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The non-empty cells each ray crosses for ``t_min <= t <= t_max``: parallel arrays
        ``(ray, cell)`` (Amanatides & Woo's DDA, all rays stepped together)."""
        o, d = origins, directions
        zero = d == 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            ta, tb = (self.lo - o) / d, (self.hi - o) / d
        in_slab = (o >= self.lo) & (o <= self.hi)
        near = np.where(zero, np.where(in_slab, -np.inf, np.inf), np.minimum(ta, tb))
        far = np.where(zero, np.where(in_slab, np.inf, -np.inf), np.maximum(ta, tb))
        t0 = np.maximum(near.max(axis=1), t_min)
        t1 = np.minimum(far.min(axis=1), t_max)
        live = np.flatnonzero(t0 <= t1)
        o, d, t0, t1 = o[live], d[live], t0[live], t1[live]
        zero = zero[live]
        start = o + t0[:, None] * d
        ijk = np.clip(np.floor((start - self.lo) / self.cell), 0, self.shape - 1).astype(np.int64)
        step = np.sign(d).astype(np.int64)
        boundary = self.lo + (ijk + (d > 0)) * self.cell
        with np.errstate(divide="ignore", invalid="ignore"):
            t_next = np.where(zero, np.inf, (boundary - o) / d)
            t_delta = np.where(zero, np.inf, self.cell / np.abs(d))
        occupied = np.diff(self.starts) > 0
        rays: list[np.ndarray] = []
        cells: list[np.ndarray] = []
        ny, nz = int(self.shape[1]), int(self.shape[2])
        while len(live):
            c = (ijk[:, 0] * ny + ijk[:, 1]) * nz + ijk[:, 2]
            full = occupied[c]
            rays.append(live[full])
            cells.append(c[full])
            rows = np.arange(len(live))
            axis = np.argmin(t_next, axis=1)
            t_exit = t_next[rows, axis]
            ijk[rows, axis] += step[rows, axis]
            t_next[rows, axis] += t_delta[rows, axis]
            moved = ijk[rows, axis]
            keep = (t_exit <= t1) & (moved >= 0) & (moved < self.shape[axis])
            live, ijk, t_next, t_delta, step, t1 = (
                a[keep] for a in (live, ijk, t_next, t_delta, step, t1)
            )
        if not rays:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        return np.concatenate(rays), np.concatenate(cells)

    def intersect(
        self, origins: np.ndarray, directions: np.ndarray, t_min: np.ndarray, t_max: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every (ray, face, t) with ``t_min <= t <= t_max`` (unit ``directions``), unsorted."""
        ray_of, cell_of = self.cells_crossed(origins, directions, t_min, t_max)
        first, count = self.starts[cell_of], np.diff(self.starts)[cell_of]
        total = int(count.sum())
        pair_ray = np.repeat(ray_of, count)
        pair_tri = self.triangles[
            np.repeat(first - (np.cumsum(count) - count), count) + np.arange(total)
        ]
        ray_rows = np.ascontiguousarray(np.hstack([origins, directions]).T)
        out_ray, out_tri, out_t = [], [], []
        for lo in range(0, total, PAIRS_PER_CHUNK):
            r = pair_ray[lo : lo + PAIRS_PER_CHUNK]
            f = pair_tri[lo : lo + PAIRS_PER_CHUNK]
            t, hit = self._hit_test(ray_rows[:, r], f)
            hit &= (t >= t_min[r]) & (t <= t_max[r])
            out_ray.append(r[hit])
            out_tri.append(f[hit])
            out_t.append(t[hit])
        if not out_ray:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty.copy(), np.zeros(0)
        return np.concatenate(out_ray), np.concatenate(out_tri), np.concatenate(out_t)

    def _hit_test(self, rays: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance ``t`` along each ray (``rays`` ``(6, k)``: origin, unit direction) to
        its face's plane, and whether the ray meets the triangle there (barycentric ``u, v >=
        0``, ``u + v <= 1``, within the slack).  Component-wise on contiguous rows."""
        v0x, v0y, v0z, nx, ny, nz, b1x, b1y, b1z, b2x, b2y, b2z, size = self.planes[:, faces]
        ox, oy, oz, dx, dy, dz = rays
        wx, wy, wz = v0x - ox, v0y - oy, v0z - oz
        nd = nx * dx + ny * dy + nz * dz
        ok = np.abs(nd) > tol.parallel * size
        t = (nx * wx + ny * wy + nz * wz) / np.where(ok, nd, 1.0)
        qx, qy, qz = t * dx - wx, t * dy - wy, t * dz - wz
        u = qx * b1x + qy * b1y + qz * b1z
        v = qx * b2x + qy * b2y + qz * b2z
        slack = tol.barycentric
        return t, ok & (u >= -slack) & (v >= -slack) & (u + v <= 1.0 + slack)


def unit_directions(directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``directions / |directions|`` and the lengths (a zero direction stays zero)."""
    norms = np.linalg.norm(directions, axis=-1)
    positive = norms[..., None] > 0
    unit = np.divide(directions, norms[..., None], out=np.zeros_like(directions), where=positive)
    return unit, norms


def sorted_hits(
    n_rays: int,
    origins: np.ndarray,
    directions: np.ndarray,
    ray: np.ndarray,
    face: np.ndarray,
    t: np.ndarray,
) -> RayHits:
    """``RayHits`` from unsorted (ray, face, t), sorted and with repeated (ray, face) dropped."""
    order = np.lexsort((face, t, ray))
    ray, face, t = ray[order], face[order], t[order]
    if len(ray):
        # a face binned into several cells on a ray's path is found once per cell
        fresh = np.r_[True, (ray[1:] != ray[:-1]) | (face[1:] != face[:-1])]
        ray, face, t = ray[fresh], face[fresh], t[fresh]
    points = origins[ray] + t[:, None] * directions[ray]
    return RayHits(n_rays, ray, t, face, points)


def cast_with_grid(
    grid: TriangleGrid,
    origins: np.ndarray,
    directions: np.ndarray,
    t_min: np.ndarray,
    t_max: np.ndarray,
) -> RayHits:
    """Every hit of the rays ``origins + t directions`` (unit ``directions``) with
    ``t_min <= t <= t_max``, through ``grid``."""
    ray, face, t = grid.intersect(origins, directions, t_min, t_max)
    return sorted_hits(len(origins), origins, directions, ray, face, t)


def cast_with_trimesh(
    mesh: Any,
    origins: np.ndarray,
    directions: np.ndarray,
    t_min: np.ndarray,
    t_max: np.ndarray,
) -> RayHits:
    """The same hits through trimesh's intersector (``mesh.ray``: embree when installed, else
    ``trimesh.ray.ray_triangle.RayMeshIntersector`` with rtree).

    trimesh's rays start at their origin, so rays with ``t_min < 0`` start from a point behind
    the mesh's bounding sphere instead, and their distances are shifted back.
    """
    if not require("trimesh").ray.has_embree:
        require("rtree")
    center = np.asarray(mesh.bounds, dtype=float).mean(axis=0)
    radius = float(np.linalg.norm(np.asarray(mesh.extents, dtype=float))) + 1.0
    reach = np.linalg.norm(origins - center, axis=1) + radius
    back = np.where(t_min < 0, np.minimum(reach, -t_min), 0.0)
    start = origins - back[:, None] * directions
    if len(origins) == 0:
        return sorted_hits(0, origins, directions, *(np.zeros(0, dtype=np.int64),) * 2, np.zeros(0))
    face, ray, location = mesh.ray.intersects_id(
        start, directions, return_locations=True, multiple_hits=True
    )
    face, ray = np.asarray(face, dtype=np.int64), np.asarray(ray, dtype=np.int64)
    location = np.asarray(location, dtype=float).reshape(-1, 3)
    t = np.einsum("ij,ij->i", location - start[ray], directions[ray]) - back[ray]
    keep = (t >= t_min[ray]) & (t <= t_max[ray])
    return sorted_hits(len(origins), origins, directions, ray[keep], face[keep], t[keep])


def check_engine(engine: Any) -> Engine:
    """``engine`` if it names a ray engine, else ``InvalidArgumentError`` naming ``engine``."""
    if engine not in ENGINES:
        raise InvalidArgumentError("engine", f"must be one of {ENGINES}, got {engine!r}")
    return engine
