"""
Auditing a flawed quality implementation
========================================

``graspq_verify.audit`` referees the numbers another implementation returns. Each claim is
classified as *impossible* (a re-checked certificate contradicts it by more than ``tol``: a
positive ``Q`` on a grasp certified unstable, or a value above the certified upper bound),
*inconsistent* (with the stated discretisation ``edges=l``: more than ``tol`` from the robust
``Q_l^-``), *undetermined* or *consistent*. Most claims are settled by cheap stages (rejection
witnesses, the pipeline's ``Q_l^-``); only the rest are certified.

Here we write three small Ferrari-Canny functions of our own, each in the common shape
``fn(contacts, normals, mu, center_of_mass) -> Q`` with the paper's 8-edge pyramids and Qhull:

* ``honest``: the textbook computation;
* ``friction_angle``: reads ``mu`` as the cone's half-angle, so the pyramids have radius
  ``tan(mu)`` instead of ``mu`` (a unit mix-up);
* ``unsigned``: returns the distance to the nearest facet without its sign, so grasps whose
  polytope misses the origin get a positive ``Q``.
"""

# %%
# Three implementations
# ---------------------
import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial import ConvexHull

from graspq_verify import evaluate, friction_edges, sample_grasps
from graspq_verify.audit import audit


def _facet_offsets(contacts, normals, radius, center_of_mass, edges=8):
    """Signed distances from the origin to the facets of the l-edge wrench polytope."""
    f = friction_edges(normals[None], np.array([radius]), edges)[0]  # (m, l, 3), unit normal part
    f = f.reshape(-1, 3)
    arms = np.repeat(contacts - center_of_mass, edges, axis=0)
    hull = ConvexHull(np.hstack([f, np.cross(arms, f)]))
    return -hull.equations[:, -1]  # Qhull's facets are n.x + b <= 0 inside, |n| = 1


def honest(contacts, normals, mu, center_of_mass):
    return max(0.0, float(_facet_offsets(contacts, normals, mu, center_of_mass).min()))


def friction_angle(contacts, normals, mu, center_of_mass):
    return max(0.0, float(_facet_offsets(contacts, normals, np.tan(mu), center_of_mass).min()))


def unsigned(contacts, normals, mu, center_of_mass):
    return abs(float(_facet_offsets(contacts, normals, mu, center_of_mass).min()))


# %%
# Claims on grasps of D(2), refereed
# ----------------------------------
# ``edges=8`` states the claimants' discretisation, so inconsistent claims are sought as well.
batch = sample_grasps(50, m=3, r=2.0, mu=1.0, seed=1)
audits = {}
for fn in (honest, friction_angle, unsigned):
    claims = np.array([fn(g.contacts, g.normals, float(g.mu), g.center_of_mass) for g in batch])
    result = audit(batch, claims, edges=8)
    audits[fn.__name__] = result
    counts = ", ".join(f"{k} {v}" for k, v in result.counts.items())
    print(f"{fn.__name__:>15}: {counts}  [{result.timings['total']:.2f} s]")

# %%
# A finding carries its certificate
# ---------------------------------
# Every impossible claim comes with a certificate that ``verify_certificate`` accepts and that
# ``Finding.check`` re-reads: the contradiction needs no trust in the referee.
for name in ("friction_angle", "unsigned"):
    finding = audits[name].findings[0]
    print(f"{name}, grasp {finding.index}: {finding.message}")
    print(f"  rule {finding.rule}, excess {finding.excess:.4g}, re-checks: {finding.check()}")

# %%
# Claimed against certified
# -------------------------
# For the picture, every grasp is certified once (``evaluate(certified=True)``: each grasp's
# bracket on the signed ``q``, closed to 1e-6). A sound implementation of the 8-edge measure
# lies on or below the diagonal (``Q_8^- <= Q``), within Lemma 3.2's error of it.
truth = evaluate(batch, edges=8, certified=True)
Q = np.maximum(truth.upper, 0.0)
print(f"certified: {int(np.sum(truth.verdict == 'stable'))} of {len(batch)} grasps stable")
colours = {"impossible": "tab:red", "inconsistent": "tab:orange", "consistent": "tab:green"}
colours["undetermined"] = "tab:gray"
fig, axs = plt.subplots(1, 3, figsize=(13, 4.2), sharey=True)
for ax, (name, result) in zip(axs, audits.items()):
    top = 1.05 * max(Q.max(), result.claimed.max())
    ax.plot([0, top], [0, top], color="0.6", linewidth=0.8)
    for kind, colour in colours.items():
        hit = result.kind == kind
        if hit.any():
            ax.scatter(Q[hit], result.claimed[hit], color=colour, s=14, label=kind)
    ax.set_title(f"{name}: {result.counts['impossible']} impossible claims")
    ax.set_xlabel("certified Q")
    ax.legend(fontsize=8, loc="upper left")
axs[0].set_ylabel("claimed Q")
fig.tight_layout()
plt.show()
