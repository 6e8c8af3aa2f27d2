"""
The minimum friction across an object
=====================================

How much friction does a grasp need? ``min_friction(g)`` brackets the least ``mu*`` at which
``g`` is force closure, ``lower <= mu* < upper``, with evidence at both ends that
``verify_min_friction`` re-checks without a solver: a direction separating the origin from the
wrench set at ``lower`` and internal forces strictly inside the friction cones at ``upper``.

This example draws grasps of three hard contacts uniformly on the surface of the YCB banana
(``sample_surface_grasps``, the surface analogue of the paper's ``D(r)``), brackets each one's
minimum friction, and shows how the share of grasps that hold grows with ``mu``, and where on the
banana the grasps that need little friction lie. ``rtol=1e-6`` closes large ``mu*`` to a relative
width (the solvers resolve them to a few 1e-8 of their value, not to an absolute 1e-6).
"""

# %%
# Grasps on the banana
# --------------------
import warnings

import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from graspq_verify import min_friction, verify_min_friction
from graspq_verify.objects import ObjectWarning, load_object, sample_surface_grasps

with warnings.catch_warnings():
    warnings.simplefilter("ignore", ObjectWarning)  # not watertight: the hull's centre of mass
    obj = load_object("ycb:banana", mu=0.5)
batch = sample_surface_grasps(obj, 30, m=3, seed=0)
results = [min_friction(batch[k], rtol=1e-6) for k in range(len(batch))]
lower = np.array([r.lower for r in results])
upper = np.array([r.upper for r in results])
status = [r.status for r in results]
print(f"{len(batch)} grasps of 3 contacts on {obj.name}")
for s in sorted(set(status)):
    print(f"  {s}: {status.count(s)}")
finite = np.isfinite(upper)
print(f"median mu* = {np.median(upper[finite]):.3f}, least = {upper.min():.4f}")
k = int(np.argmin(upper))
print(
    f"grasp {k}: {lower[k]:.7f} <= mu* < {upper[k]:.7f}, re-checks: "
    f"{verify_min_friction(batch[k], results[k])}"
)
for r in results:
    if r.status == "undecided":
        print(f"  undecided: {r.reason}")

# %%
# The share of grasps that hold, against mu
# -----------------------------------------
# At a friction ``mu`` a grasp is proven force closure when ``upper <= mu`` and proven not when
# ``lower >= mu``; between the two curves lie the brackets that contain ``mu`` (none, for these
# widths, except the undecided grasps).
mus = np.logspace(-2, 2, 400)
holds = np.array([(upper <= m).mean() for m in mus])
fails = np.array([(lower >= m).mean() for m in mus])
fig, ax = plt.subplots(figsize=(6.5, 4))
ax.semilogx(mus, holds, label="proven force closure (upper <= mu)")
ax.semilogx(mus, 1 - fails, "--", label="not proven unstable (lower < mu)")
ax.fill_between(mus, holds, 1 - fails, color="0.8", label="undecided")
ax.axvline(obj.mu, color="k", linewidth=0.8)
ax.text(obj.mu * 1.08, 0.05, f"mu = {obj.mu:g}", fontsize=8)
ax.set_xlabel("friction coefficient mu")
ax.set_ylabel("share of grasps")
ax.set_title(f"{obj.name}: minimum friction of {len(batch)} surface grasps")
ax.legend(fontsize=8, loc="upper left")
fig.tight_layout()
print(f"share proven force closure at mu = {obj.mu:g}: {(upper <= obj.mu).mean():.3f}")

# %%
# Where the low-friction grasps are
# ---------------------------------
# Every contact is coloured by ``log10 mu*`` of its grasp; the three grasps that need the least
# friction are drawn as the triangles of their contacts.
fig = plt.figure(figsize=(7, 6))
ax = fig.add_subplot(projection="3d")
ax.add_collection3d(Poly3DCollection(obj.triangles, facecolor="0.7", linewidths=0, alpha=0.12))
norm = plt.Normalize(np.log10(upper[finite]).min(), np.log10(upper[finite]).max())
for g, mu_star in zip(batch, upper):
    colour = plt.cm.plasma(norm(np.log10(mu_star))) if np.isfinite(mu_star) else "0.5"
    ax.scatter(*g.contacts.T, color=colour, s=14, depthshade=False)
for k in np.argsort(upper)[:3]:
    closed = np.vstack([batch[int(k)].contacts, batch[int(k)].contacts[:1]])
    ax.plot(*closed.T, color=plt.cm.plasma(norm(np.log10(upper[k]))), linewidth=2)
    print(f"grasp {k}: mu* < {upper[k]:.4f}")
points = obj.triangles.reshape(-1, 3)
mid = (points.min(axis=0) + points.max(axis=0)) / 2
half = (points.max(axis=0) - points.min(axis=0)).max() / 2
ax.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half))
ax.set_zlim(mid[2] - half, mid[2] + half)
ax.set_box_aspect((1, 1, 1), zoom=1.3)
ax.view_init(elev=55, azim=-70)
ax.set_axis_off()
fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="plasma"), ax=ax, shrink=0.6, label="log10 mu*")
ax.set_title("contacts coloured by their grasp's minimum friction")
plt.show()
