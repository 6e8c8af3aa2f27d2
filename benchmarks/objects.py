"""Grasps on a real object: sampling and ray casting against the quality evaluation.

    python benchmarks/objects.py [--quick] [--object ycb:006_mustard_bottle] [--seed S]
                                 [--torque graspit|dexnet|unit] [--torsion GAMMA]

On one YCB object, ``n`` = 10 000 grasps (1000 with ``--quick``) of each kind:

(a) antipodal parallel jaws (``sample_antipodal``, Dex-Net's sampler) with soft fingers
    (``--torsion``, in metres: two hard contacts are never force closure);
(b) three contacts drawn on the surface (``sample_surface_grasps``), then recovered by casting
    one finger ray per contact from outside (``finger_rays``: the general ``m``-finger form).

For each: the time of the sampling, of the ray casting alone (the poses turned into contacts
again: ``parallel_jaw`` on the sampled jaw poses, ``finger_rays`` on the finger rays), of
``evaluate(batch, edges=8, torque_scale=...)`` (the object's ``--torque`` convention), the time
per grasp end to end (sampling + evaluation) and the ratio evaluate / ray casting, all measured
in this run.  (c) compares the ray engines on the same lines: this package's grid against
trimesh's ``RayMeshIntersector`` (rtree), which is why the grid exists.  The machine is shared
and noisy: compare ratios, not seconds.
"""

from __future__ import annotations

import argparse
import time
import warnings
from typing import Any, Callable, TypeVar

import numpy as np
import trimesh

from graspq_verify import Evaluation, evaluate
from graspq_verify.objects import (
    ObjectWarning,
    cast_rays,
    finger_rays,
    load_object,
    parallel_jaw,
    sample_antipodal,
    sample_surface_grasps,
)

T = TypeVar("T")


def timed(f: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[T, float]:
    start = time.perf_counter()
    out = f(*args, **kwargs)
    return out, time.perf_counter() - start


def row(label: str, seconds: float, n: int, extra: str = "") -> None:
    print(f"  {label:<44} {seconds:>8.2f} s {1e3 * seconds / n:>9.3f} ms/grasp  {extra}")


def report(n: int, sample_s: float, cast_s: float, result: Evaluation, extra: str) -> None:
    eval_s = result.timings["total"]
    row("sampling" + extra, sample_s, n)
    row("ray casting alone", cast_s, n)
    stable = 100 * np.mean(result.values > 0)
    row("evaluate (edges 8)", eval_s, n, f"stable {stable:.1f} %  {result.counts}")
    row("end to end (sampling + evaluate)", sample_s + eval_s, n)
    print(f"  {'ratio evaluate / ray casting':<44} {eval_s / cast_s:>8.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1000 grasps instead of 10 000")
    parser.add_argument("--object", default="ycb:006_mustard_bottle")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--torque", default="graspit", choices=("unit", "graspit", "dexnet"))
    parser.add_argument("--torsion", type=float, default=0.005)
    args = parser.parse_args()
    n = 1000 if args.quick else 10_000
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ObjectWarning)
        obj, load_s = timed(load_object, args.object)
    scale = obj.torque_scale(args.torque)
    print(
        f"{obj.source}: {len(obj.mesh.faces)} faces, "
        f"{'watertight' if obj.watertight else 'not watertight'}, centre of mass from the "
        f"{obj.center_of_mass_from}, loaded in {load_s:.2f} s; {n} grasps of each kind; "
        f"torque scale {args.torque} = {scale:.4g}"
    )
    for w in caught:
        print(f"  (warning: {w.message})")

    print(f"\n(a) antipodal parallel jaws, mu {obj.mu:g}, torsion {args.torsion:g}")
    jaws, sample_s = timed(sample_antipodal, obj, n, seed=args.seed, torsion=args.torsion)
    meta = jaws.meta
    again, cast_s = timed(
        parallel_jaw, obj, meta["center"], meta["axis"], meta["width"], torsion=args.torsion
    )
    same = np.array_equal(again.contacts, jaws.contacts)
    result = evaluate(jaws, edges=8, torque_scale=scale)
    extra = f" ({meta['candidates']} candidates, casts included)"
    report(n, sample_s, cast_s, result, extra)
    print(f"  the poses cast again give the same contacts: {same}")

    print(f"\n(b) 3 contacts on the surface, mu {obj.mu:g}, hard contacts")
    surface, sample_s = timed(sample_surface_grasps, obj, n, m=3, seed=args.seed)
    reach = 0.05 * obj.scale
    origins = surface.contacts - reach * surface.normals  # outside, along the outward normal
    fingers, cast_s = timed(finger_rays, obj, origins, surface.normals)
    found = np.isin(np.arange(n), fingers.meta["index"])
    close = np.all(
        np.linalg.norm(fingers.contacts - surface.contacts[found], axis=2) < 1e-9, axis=1
    )
    result = evaluate(surface, edges=8, torque_scale=scale)
    report(n, sample_s, cast_s, result, f" (then {3 * n} finger rays cast)")
    print(
        f"  finger rays from {reach * 1e3:.1f} mm outside: {len(fingers)} grasps found, "
        f"{int(close.sum())} on the sampled contacts (others first meet another part)"
    )

    k = 100 if args.quick else 300
    lines = jaws.meta["center"][:k]
    axes = jaws.meta["axis"][:k]
    grid_hits, grid_s = timed(cast_rays, obj, lines, axes, min_distance=-np.inf)
    tm_hits, tm_s = timed(cast_rays, obj, lines, axes, min_distance=-np.inf, engine="trimesh")
    agree = np.array_equal(grid_hits.face, tm_hits.face) and np.allclose(
        grid_hits.distance, tm_hits.distance, rtol=0, atol=1e-12
    )
    engine = "embree" if trimesh.ray.has_embree else "rtree"
    print(
        f"\n(c) ray engines on {k} jaw lines: grid {1e3 * grid_s / k:.3f} ms/line, trimesh "
        f"({engine}) {1e3 * tm_s / k:.3f} ms/line, ratio {tm_s / grid_s:.0f}; same hits: {agree}"
    )


if __name__ == "__main__":
    main()
