"""Grasps on a real object, end to end: a YCB mesh, sampled grasps, Q, a certificate and the
certified minimum friction.

Run it from the repository (about 10-30 s; needs the ``objects`` extra):

    pip install -e ".[objects]"
    python examples/objects.py                      # the mustard bottle
    python examples/objects.py ycb:025_mug          # any YCB name, or a mesh file trimesh reads

What it does:

1. loads the object (``load_object``): its mesh, centre of mass (mass properties if the mesh is
   watertight, else its convex hull's, with a warning) and friction ``mu = 0.5``;
2. samples 200 antipodal parallel-jaw grasps (``sample_antipodal``, Dex-Net's sampler) with
   soft fingers and 500 grasps of three hard contacts on the surface (``sample_surface_grasps``).
   The jaw's fingers need torsional friction (``torsion``, in metres): two hard contacts are
   never force closure, since nothing resists a torque about the line through them;
3. evaluates the Ferrari-Canny quality ``Q_8^-`` of every grasp (``evaluate``), with torques
   scaled GraspIt!'s way (``obj.torque_scale("graspit")`` = 1 / the largest radius);
4. certifies the best jaw grasp (``certify``: a verdict with ``q`` bracketed to 1e-6 and
   evidence that ``verify_certificate`` re-checks with closed forms and Qhull only);
5. computes its certified minimum friction (``min_friction``): the least ``mu`` at which it is
   force closure, bracketed to 1e-6 with evidence at both ends (``verify_min_friction``).
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np

from graspq_verify import (
    GraspqError,
    certify,
    evaluate,
    min_friction,
    verify_certificate,
    verify_min_friction,
)
from graspq_verify.objects import (
    MissingExtraError,
    ObjectWarning,
    load_object,
    sample_antipodal,
    sample_surface_grasps,
)

MU = 0.5  # the object's friction coefficient
TORSION = 0.005  # the jaw's soft fingers: 5 mm, a pad of about 1.5 cm radius at mu = 0.5
EDGES = 8  # the l of Q_l^-: 8 edges per friction cone


def main(source: str = "ycb:006_mustard_bottle") -> int:
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ObjectWarning)
        obj = load_object(source, mu=MU)
    for w in caught:
        print(f"note: {w.message}")
    lam = obj.torque_scale("graspit")
    print(
        f"{obj.name}: {len(obj.triangles)} faces, watertight: {obj.watertight}, centre of mass "
        f"{np.round(obj.center_of_mass, 4)} m (from its {obj.center_of_mass_from})"
    )
    print(
        "torque scales: "
        + ", ".join(f"{name} {value:.3g}" for name, value in obj.torque_scales.items())
    )

    jaw = sample_antipodal(obj, 200, mu=MU, seed=0, torsion=TORSION)
    three = sample_surface_grasps(obj, 500, m=3, mu=MU, seed=0)
    values = {}
    for label, batch in (
        ("parallel jaw (soft fingers)", jaw),
        ("3 contacts on the surface", three),
    ):
        result = evaluate(batch, edges=EDGES, torque_scale=lam)
        values[label] = result.values
        stable = result.values > 0
        print(
            f"{label}: {len(batch)} grasps, {stable.sum()} stable (Q_{EDGES}^- > 0, "
            f"{100 * stable.mean():.0f}%), best Q = {result.values.max():.4g}, "
            f"median of the stable {np.median(result.values[stable]) if stable.any() else 0:.4g}"
            f"  [{result.timings['total']:.1f} s]"
        )

    k = int(np.argmax(values["parallel jaw (soft fingers)"]))
    best = jaw[k]
    width = float(np.asarray(jaw.meta["width"])[k])
    print(f"\nthe best jaw grasp (#{k}): opening {100 * width:.1f} cm, contacts (m):")
    for c, n in zip(best.contacts, best.normals):
        print(f"  at {np.round(c, 4)}, inward normal {np.round(n, 3)}")

    cert = certify(best, torque_scale=lam)
    print(
        f"certificate: {cert.verdict}, {cert.q_lower:.6g} <= q <= {cert.q_upper:.6g} "
        f"(width {cert.width:.2g}, converged: {cert.converged}); "
        f"re-checks: {verify_certificate(best, cert)}"
    )
    mf = min_friction(best)
    print(
        f"minimum friction: {mf.lower:.6g} <= mu* < {mf.upper:.6g} ({mf.status}); "
        f"re-checks: {verify_min_friction(best, mf)}"
    )
    print(
        f"so the grasp holds for any mu above {mf.upper:.4g}; at the object's mu = {MU:g} it "
        f"{'holds' if mf.upper <= MU else 'does not hold' if mf.lower >= MU else 'is undecided'}"
    )
    print(f"\ndone in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(*sys.argv[1:2]))
    except MissingExtraError as err:
        print(err, file=sys.stderr)
        sys.exit(1)
    except GraspqError as err:  # a bad path or YCB name: one line, no traceback
        print(err, file=sys.stderr)
        sys.exit(2)
