"""
Torque conventions change a ranking
===================================

A contact force ``f`` at ``c`` exerts the wrench ``(f, lambda (c - z) x f)``: forces and torques
have different units, and every implementation picks the torque scale ``lambda`` its own way.
The paper takes ``lambda = 1`` (torques in the units of the contacts: metres for a YCB mesh);
GraspIt! divides torques by the object's largest vertex radius; Dex-Net, when its configuration
sets none, by a median size of the bounding box (here ``"dexnet"`` is one over the median extent;
``graspq_verify.conventions`` says how that relates to Dex-Net's code). ``obj.torque_scale(name)``
gives each, and every function takes it as ``torque_scale=``.

Force closure does not depend on ``lambda``, but ``Q`` does, and not by one common factor: a grasp
limited by the torques it resists gains more from a larger ``lambda`` than one limited by forces.
So the *ranking* of grasps, what a planner uses, changes with the convention. This example ranks
soft-finger jaw grasps of the YCB cracker box under the three conventions.
"""

# %%
# Grasps and their quality under each convention
# ----------------------------------------------
import warnings

import matplotlib.pyplot as plt
import numpy as np
from scipy.stats import spearmanr

from graspq_verify import evaluate
from graspq_verify.objects import ObjectWarning, load_object, sample_antipodal

with warnings.catch_warnings():
    warnings.simplefilter("ignore", ObjectWarning)  # not watertight: the hull's centre of mass
    obj = load_object("ycb:cracker_box", mu=0.5)
jaws = sample_antipodal(obj, 16, seed=0, torsion=0.005)
scales = obj.torque_scales  # {"unit": 1.0, "graspit": ..., "dexnet": ...}
values = {}
for name, lam in scales.items():
    values[name] = evaluate(jaws, edges=8, torque_scale=lam).values
    stable = values[name] > 0
    print(
        f"{name:>8}: lambda = {lam:6.3f}, {stable.sum()} of {len(jaws)} force closure, "
        f"best Q_8^- = {values[name].max():.5f}"
    )

# %%
# How much the rankings agree
# ---------------------------
# Spearman's rank correlation between conventions, on the grasps that are force closure (the
# same grasps under every ``lambda``), and the overlap of the five best grasps.
stable = values["unit"] > 0
names = list(scales)
rho = np.array(
    [[spearmanr(values[a][stable], values[b][stable]).statistic for b in names] for a in names]
)
top = {name: set(np.argsort(-values[name])[:5].tolist()) for name in names}
for a in names:
    print(f"{a:>8}: top 5 {sorted(top[a])}, shared with unit: {len(top[a] & top['unit'])}")

fig, ax1 = plt.subplots(figsize=(5, 4.2))
image = ax1.imshow(rho, vmin=min(0.5, rho.min()), vmax=1.0, cmap="viridis")
ax1.set_xticks(range(len(names)), names)
ax1.set_yticks(range(len(names)), names)
for i in range(len(names)):
    for j in range(len(names)):
        ax1.text(j, i, f"{rho[i, j]:.2f}", ha="center", va="center", color="w")
ax1.set_title("Spearman rank correlation")
fig.colorbar(image, ax=ax1, shrink=0.8)
fig.tight_layout()

# %%
# The ranks themselves
# --------------------
# Each line is a grasp: its rank (1 = best) under each convention.
fig, ax2 = plt.subplots(figsize=(7, 4.2))
ranks = {n: np.argsort(np.argsort(-values[n][stable])) + 1 for n in names}
for k in range(int(stable.sum())):
    path = [ranks[n][k] for n in names]
    highlight = path[0] <= 5 or path[1] <= 5
    ax2.plot(
        range(len(names)),
        path,
        "o-",
        ms=4,
        alpha=0.9 if highlight else 0.25,
        linewidth=2 if highlight else 1,
    )
ax2.set_xticks(range(len(names)), [f"{n}\nlambda = {scales[n]:.2f}" for n in names])
ax2.invert_yaxis()
ax2.set_ylabel("rank by Q_8^-")
ax2.set_title("grasp ranks under each torque convention")
fig.tight_layout()
plt.show()
