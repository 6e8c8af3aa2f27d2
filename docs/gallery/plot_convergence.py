"""
Q_l^- converging to the certified Q
===================================

The classical Ferrari-Canny measure replaces every friction cone by a pyramid of ``l`` edges and
runs Qhull: ``Q_l^-`` (``quality_lower``) uses pyramids inscribed in the cones, so
``Q_l^- <= Q``, and ``Q_l^+`` (``quality_outer``) circumscribed ones, so ``Q_l^+ >= Q``. Both
converge to ``Q`` as ``l`` grows, and Lemma 3.2 of Pokorny & Kragic (2013) bounds the gap:
``Q - Q_l^- <= Err(r, l) = mu (1 + r) (1 - cos(pi / l))`` (``error_bound``).

``exact_bracket`` needs no discretisation at all: cutting planes on an inner polytope of exact
points of the wrench set bracket ``Q`` to 1e-6. This example plots both sequences against that
bracket for three grasps of the paper's distribution ``D(2)`` (``sample_grasps``), and the error
``Q - Q_l^-`` against Lemma 3.2's bound on a log scale.
"""

# %%
# Three stable grasps of D(2)
# ---------------------------
# ``evaluate`` runs the batch pipeline (``Q_8^-`` per grasp); we keep the first three grasps
# that are force closure and bracket each one's ``Q``.
import matplotlib.pyplot as plt
import numpy as np

from graspq_verify import (
    contact_radius,
    error_bound,
    evaluate,
    exact_bracket,
    quality_lower,
    quality_outer,
    sample_grasps,
)

batch = sample_grasps(40, m=3, r=2.0, mu=1.0, seed=3)
stable = np.flatnonzero(evaluate(batch, edges=8).values > 0)[:3]
grasps = [batch[int(k)] for k in stable]
brackets = [exact_bracket(g) for g in grasps]
for k, b in zip(stable, brackets):
    print(f"grasp {k}: {b.lower:.7f} <= Q <= {b.upper:.7f} ({b.rounds} cutting-plane rounds)")

# %%
# Q_l^- and Q_l^+ for l = 3 .. 18
# -------------------------------
# One Qhull call per grasp and ``l``; its cost grows like ``l^3``, while the bracket above
# already holds ``Q`` to 1e-6.
ls = np.arange(3, 19)
lower = np.array([[quality_lower(g, int(l)) for l in ls] for g in grasps])
outer = np.array([[quality_outer(g, int(l)) for l in ls] for g in grasps])

fig, axs = plt.subplots(1, len(grasps), figsize=(12, 3.8), sharex=True)
for ax, k, b, lo, up in zip(axs, stable, brackets, lower, outer):
    ax.plot(ls, lo, "o-", ms=3, label="Q_l^- (inscribed)")
    ax.plot(ls, up, "s-", ms=3, label="Q_l^+ (circumscribed)")
    ax.axhspan(b.lower, b.upper, color="k", alpha=0.3)
    ax.axhline(b.lower, color="k", linewidth=0.8, label="certified Q (exact_bracket)")
    ax.set_title(f"grasp {k} of D(2)")
    ax.set_xlabel("edges per cone l")
axs[0].set_ylabel("quality")
axs[0].legend(fontsize=8)
fig.tight_layout()

# %%
# The error against Lemma 3.2
# ---------------------------
# ``Q - Q_l^-`` is measured from the certified upper end (an error never understated); the bound
# ``Err(r, l)`` takes the grasp's contact radius ``r`` (``contact_radius``) and ``mu``.
fig, ax = plt.subplots(figsize=(6, 4))
for k, g, b, lo in zip(stable, grasps, brackets, lower):
    err = np.maximum(b.upper - lo, 1e-12)
    line = ax.semilogy(ls, err, "o-", ms=3, label=f"grasp {k}: Q - Q_l^-")[0]
    bound = error_bound(contact_radius(g), int(ls[0]), float(g.mu))
    bounds = [error_bound(contact_radius(g), int(l), float(g.mu)) for l in ls]
    ax.semilogy(ls, bounds, "--", color=line.get_color(), label=f"grasp {k}: Err(r, l)")
    print(
        f"grasp {k}: r = {contact_radius(g):.3f}, Err(r, 3) = {bound:.4f}, "
        f"worst ratio (Q - Q_l^-) / Err = {np.max(err / np.array(bounds)):.3f}"
    )
ax.set_xlabel("edges per cone l")
ax.set_ylabel("error")
ax.set_title("Q - Q_l^- and Lemma 3.2's bound")
ax.legend(fontsize=7, ncol=2)
fig.tight_layout()
plt.show()
