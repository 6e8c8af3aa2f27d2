"""
Antipodal grasps on a YCB object, coloured by certified Q
=========================================================

With the ``objects`` extra, a grasp comes from a mesh: ``load_object("ycb:mustard_bottle")``
loads the YCB mustard bottle (in metres, Calli et al., CC BY 4.0) with its centre of mass and
friction, and ``sample_antipodal`` draws parallel-jaw grasps by Dex-Net's antipodal sampler: a
surface point, a closing axis inside its friction cone, the far side found by ray casting, kept
when the axis lies inside both friction cones.

Two hard contacts never resist a torque about the line through them, so the jaws get soft
fingers: ``torsion=0.005`` lets each pad transmit a moment of up to 5 mm times its normal force.
Each grasp is then certified (``certify``) with torques scaled GraspIt!'s way
(``obj.torque_scale("graspit")``, one over the object's largest vertex radius) and drawn on the
mesh, coloured by its certified ``Q``.
"""

# %%
# The object and its grasps
# -------------------------
import warnings
from collections import Counter

import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from graspq_verify import certify, verify_certificate
from graspq_verify.objects import ObjectWarning, load_object, sample_antipodal

with warnings.catch_warnings():
    # the YCB scan is not watertight: its centre of mass is its convex hull's (a warning says so)
    warnings.simplefilter("ignore", ObjectWarning)
    obj = load_object("ycb:mustard_bottle", mu=0.5)
lam = obj.torque_scale("graspit")
print(
    f"{obj.name}: {len(obj.triangles)} triangles, centre of mass from its {obj.center_of_mass_from}"
)
print(f"torque scale (GraspIt!, 1 / max radius): {lam:.3f} per metre")

jaws = sample_antipodal(obj, 8, mu=0.5, seed=0, torsion=0.005)

# %%
# Certify each grasp
# ------------------
# ``tol=1e-4`` brackets ``Q`` to a width of 1e-4 (soft fingers take more cutting-plane rounds
# than hard contacts; the default 1e-6 costs about twice as much). The verdict says what is
# proven whatever the width, and every certificate re-checks with closed forms and Qhull only.
certs = [certify(jaws[k], tol=1e-4, torque_scale=lam, classical=False) for k in range(len(jaws))]
q = np.array([c.Q_lower for c in certs])
print(f"{len(jaws)} grasps, verdicts: {dict(Counter(c.verdict for c in certs))}")
widest = max(c.width for c in certs)
print(f"certified Q from {q.min():.5f} to {q.max():.5f}, widest bracket {widest:.2g}")
best = int(np.argmax(q))
print(f"best grasp #{best} re-checks: {verify_certificate(jaws[best], certs[best])}")

# %%
# A picture of the mesh and the contacts
# --------------------------------------
# The triangles are shaded by how much they face a light; each grasp is the segment between its
# two contacts, coloured by its certified ``Q``.
tri = obj.triangles
normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
light = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])
shade = 0.35 + 0.6 * np.clip(normal @ light, 0.0, 1.0)

fig = plt.figure(figsize=(7, 7))
ax = fig.add_subplot(projection="3d")
mesh = Poly3DCollection(tri, facecolors=plt.cm.Greys(0.2 + 0.5 * shade), linewidths=0, alpha=0.35)
ax.add_collection3d(mesh)
norm = plt.Normalize(q.min(), q.max())
for k in range(len(jaws)):
    c = jaws[k].contacts
    colour = plt.cm.viridis(norm(q[k]))
    ax.plot(*c.T, color=colour, linewidth=2.5)
    ax.scatter(*c.T, color=colour, s=25, depthshade=False)
ax.scatter(*obj.center_of_mass, color="red", marker="x", s=60, label="centre of mass")
lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
mid, half = (lo + hi) / 2, (hi - lo).max() / 2
ax.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half))
ax.set_zlim(mid[2] - half, mid[2] + half)
ax.set_box_aspect((1, 1, 1), zoom=1.5)
ax.view_init(elev=20, azim=-60)
ax.set_axis_off()
fig.colorbar(
    plt.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=ax, shrink=0.6, label="certified Q"
)
ax.set_title(f"{obj.name}: {len(jaws)} antipodal soft-finger grasps")
_ = ax.legend(loc="lower left")

# %%
# The certified values with their brackets
# ----------------------------------------
order = np.argsort(q)
fig, ax = plt.subplots(figsize=(7, 3))
lower = np.array([certs[k].Q_lower for k in order])
upper = np.array([certs[k].Q_upper for k in order])
ax.bar(range(len(order)), upper, color=plt.cm.viridis(norm(lower)))
ax.set_xticks(range(len(order)), [str(k) for k in order])
ax.set_xlabel("grasp")
ax.set_ylabel("certified Q (upper end)")
ax.set_title("grasps ranked by certified Q")
fig.tight_layout()
plt.show()
