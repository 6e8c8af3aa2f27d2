"""
Certified robustness: how far can a grasp be off?
=================================================

A grasp that is force closure stays so under small errors of its contacts and normals, but how
small? ``robustness(g)`` brackets the *stability radius* ``rho*(g)``, the distance (Theorem 3.6's
``d(g, g') = sum_i |c_i - c'_i| + sum_i |n_i - n'_i|``, ``grasp_distance``) to the nearest grasp
that is not force closure: ``lower`` is certified (every grasp closer is force closure, proven
from an inner polytope of the Minkowski sum of the contacts' sets and the contacts' local
sensitivities, and re-checked by ``verify_certificate``), ``upper`` is attained by a
``counterexample`` whose own certificate says ``unstable``. Theorem 3.6 alone gives the much
smaller ``|q| / L`` (``global_radius``).

This example brackets the radius of one grasp of ``D(2)``, then perturbs the grasp at random and
plots the perturbed grasps' quality against their distance, with the bracket drawn in.
"""

# %%
# The radius of one grasp
# -----------------------
import matplotlib.pyplot as plt
import numpy as np

from graspq_verify import (
    GraspBatch,
    evaluate,
    expected_quality,
    grasp_distance,
    reject_unstable,
    robustness,
    sample_grasps,
    verify_certificate,
)

batch = sample_grasps(40, m=3, r=2.0, mu=1.0, seed=3)
index = 20
g = batch[index]
rb = robustness(g)
print(f"certified {rb.lower:.4f} <= rho* <= {rb.upper:.4f} (ratio {rb.ratio:.3f})")
print(f"Theorem 3.6's |q| / L = {rb.global_radius:.4f}, {rb.lower / rb.global_radius:.1f}x smaller")
print(f"the certificate, with the radius, re-checks: {verify_certificate(g, rb.certificate)}")
print(
    f"the counterexample at distance {grasp_distance(g, rb.counterexample):.4f} is "
    f"{rb.counterexample_certificate.verdict}"
)

# %%
# Random perturbations against the bracket
# ----------------------------------------
# Contacts and normals moved along random directions, scaled so that the distances cover
# ``[0, 2 upper]``. A perturbed grasp is proven force closure when ``Q_8^- > 0`` (the inscribed
# pyramids lie inside the cones) and proven unstable by a rejection witness (Lemma 3.7).
rng = np.random.default_rng(0)
n = 300
scale = rng.uniform(0.0, 1.0, n)
dc = rng.normal(size=(n, 3, 3))
dn = rng.normal(size=(n, 3, 3))
normals = g.normals + 0.15 * scale[:, None, None] * dn
normals /= np.linalg.norm(normals, axis=2, keepdims=True)
contacts = g.contacts + 0.08 * scale[:, None, None] * dc
mu, com = np.full(n, float(g.mu)), np.tile(g.center_of_mass, (n, 1))
moved = GraspBatch(contacts, normals, mu, com)
# grasp_distance compares batches of equal length: the grasp itself, n times
same = GraspBatch(np.tile(g.contacts, (n, 1, 1)), np.tile(g.normals, (n, 1, 1)), mu, com)
d = grasp_distance(moved, same)
q8 = evaluate(moved, edges=8).values
unstable = reject_unstable(moved).unstable
print(f"{n} perturbed grasps up to d = {d.max():.3f}: {unstable.sum()} proven unstable")
if unstable.any():
    print(f"the closest proven unstable is at d = {d[unstable].min():.4f}")
print(f"every grasp closer than lower is force closure: {bool(np.all(q8[d < rb.lower] > 0))}")

fig, ax = plt.subplots(figsize=(7, 4))
sel = ~unstable
ax.scatter(d[sel], q8[sel], s=10, color="tab:blue", label="perturbed grasp: Q_8^-")
sel = unstable
ax.scatter(d[sel], np.zeros(sel.sum()), s=14, color="tab:red", marker="x", label="proven unstable")
ax.axvspan(0, rb.lower, color="tab:green", alpha=0.15, label="certified: all force closure")
ax.axvline(rb.upper, color="tab:red", linewidth=1, label="upper")
ax.scatter([rb.upper], [0.0], color="tab:red", marker="*", s=120, label="the counterexample")
ax.axvline(rb.global_radius, color="k", linestyle=":", label="Theorem 3.6: |q| / L")
ax.set_xlabel("distance d(g, g') from the grasp")
ax.set_ylabel("Q_8^-")
ax.set_title(f"stability radius of grasp {index} of D(2)")
ax.legend(fontsize=8)
fig.tight_layout()

# %%
# Robust quality, as planners rank grasps
# ---------------------------------------
# ``expected_quality`` draws perturbed grasps from Gaussians (contacts moved, normals turned) and
# gives the Monte-Carlo mean of ``Q_4^-`` and the probability of force closure, with intervals.
for sigma in (0.02, 0.1):
    rq = expected_quality(g, samples=40, position_sigma=sigma, normal_sigma=sigma, edges=4, seed=0)
    lo, hi = rq.mean_Q_interval
    p_lo, p_hi = rq.p_interval
    print(
        f"sigma {sigma}: mean Q_4^- = {rq.mean_Q:.4f} [{lo:.4f}, {hi:.4f}], "
        f"P(force closure) = {rq.p_force_closure:.2f} [{p_lo:.2f}, {p_hi:.2f}]"
    )
plt.show()
