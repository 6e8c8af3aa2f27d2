"""
The certified bracket closing, round by round
=============================================

``exact_bracket`` brackets the signed quality ``lower <= q <= upper`` without discretising the
friction cones. The lower end is the inscribed radius of an inner polytope whose vertices lie
exactly in the wrench set ``S``; the upper end is the support function ``h_S(v)`` at the normal
``v`` of that polytope's facet nearest the origin. Each cutting-plane round adds the support point
of ``S`` in direction ``v``, which cuts that facet away, and both ends move.

A bracket stopped after ``k`` rounds (``max_rounds=k``) is the same computation cut short, so
calling it for ``k = 1, 2, ...`` replays the rounds. On grasps of the paper's ``D(2)`` the gap
shrinks about 4x per round and reaches the default 1e-6 in about ten rounds. An exactly
symmetric three-finger grasp is the hard case: its nearest facets come in symmetric families, the
gap shrinks slowly, and the bracket stops early, saying why (its bounds are still proven).
"""

# %%
# Grasps of D(2)
# --------------
import matplotlib.pyplot as plt
import numpy as np

from graspq_verify import Grasp, evaluate, exact_bracket, sample_grasps

batch = sample_grasps(40, m=3, r=2.0, mu=1.0, seed=3)
stable = np.flatnonzero(evaluate(batch, edges=8).values > 0)[:3]
history = {}
for k in stable:
    g = batch[int(k)]
    final = exact_bracket(g)  # the full run, to tol = 1e-6
    rounds = [exact_bracket(g, max_rounds=r) for r in range(1, final.rounds + 1)]
    history[f"D(2) grasp {k}"] = rounds
    gaps = np.array([b.width for b in rounds])
    shrink = (gaps[0] / gaps[-1]) ** (1.0 / (len(gaps) - 1))  # geometric mean per round
    print(
        f"grasp {k}: {final.lower:.8f} <= q <= {final.upper:.8f} after {final.rounds} rounds "
        f"(converged: {final.converged}); the gap shrank {shrink:.2f}x a round"
    )

# %%
# The symmetric grasp
# -------------------
# Three fingers 120 degrees apart on the equator of the unit sphere, ``mu = 0.5``.
angle = np.radians([0.0, 120.0, 240.0])
ring = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(3)])
symmetric = Grasp(ring, -ring, mu=0.5)
final = exact_bracket(symmetric)
print(f"symmetric: {final.lower:.6f} <= q <= {final.upper:.6f} after {final.rounds} rounds")
print(f"  converged: {final.converged}; reason: {final.reason}")
steps = list(range(1, final.rounds, 3)) + [final.rounds]
history["symmetric"] = [exact_bracket(symmetric, max_rounds=r) for r in steps]

# %%
# Both ends of one bracket, and every gap
# ---------------------------------------
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
first = next(iter(history))
r = np.arange(1, len(history[first]) + 1)
ax1.plot(r, [b.upper for b in history[first]], "v-", label="upper: h_S(v) at the nearest facet")
ax1.plot(r, [b.lower for b in history[first]], "^-", label="lower: inradius of the inner polytope")
ax1.set_xlabel("cutting-plane round")
ax1.set_ylabel("q")
ax1.set_title(first)
ax1.legend(fontsize=8)

for label, rounds in history.items():
    x = steps if label == "symmetric" else range(1, len(rounds) + 1)
    style = "k.--" if label == "symmetric" else ".-"
    ax2.semilogy(list(x), [b.width for b in rounds], style, label=label)
ax2.axhline(1e-6, color="0.5", linewidth=0.8)
ax2.text(1, 1.3e-6, "tol = 1e-6", fontsize=8, color="0.4")
ax2.set_xlabel("cutting-plane round")
ax2.set_ylabel("gap upper - lower")
ax2.set_title("the gap per round")
ax2.legend(fontsize=8)
fig.tight_layout()
plt.show()
