"""
Friction cones and a projection of the wrench set
=================================================

A grasp is a set of contacts ``c_i`` with inward unit normals ``n_i`` and a friction coefficient
``mu``. Each contact can push with any force inside its friction cone; the wrench set ``S`` of the
L1 model is the convex hull of the contact wrenches ``(f, (c_i - z) x f)`` of unit normal force.
The Ferrari-Canny quality ``Q`` is the radius of the largest ball about the origin inside ``S``.

This example draws a three-finger grasp on the unit sphere with its friction cones and the
``l``-edge pyramids that the classical measure ``Q_l^-`` uses in place of the cones
(``friction_edges``), then projects the six-dimensional ``S`` onto two planes: the exact
projection from the closed-form support function (``support_function``, Lemma 3.5 of Pokorny &
Kragic 2013), the projections of the inscribed 4- and 8-edge polytopes (``polytope_wrenches``),
and the disc of radius ``Q`` that every projection of ``S`` contains.
"""

# %%
# The grasp
# ---------
# Three contacts on the unit sphere, normals pointing to its centre (the centre of mass).
import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial import ConvexHull

from graspq_verify import Grasp, certify, friction_edges, rotation_to_normal, support_function
from graspq_verify.classical import polytope_wrenches

azimuth = np.radians([0.0, 125.0, 240.0])
height = np.array([0.1, -0.15, 0.05])
ring = np.sqrt(1.0 - height**2)
contacts = np.column_stack([ring * np.cos(azimuth), ring * np.sin(azimuth), height])
grasp = Grasp(contacts, -contacts, mu=0.5)
cert = certify(grasp)
print(f"verdict: {cert.verdict}, {cert.Q_lower:.6f} <= Q <= {cert.Q_upper:.6f}")

# %%
# Friction cones and their pyramids
# ---------------------------------
# ``friction_edges`` returns the edges ``R(n_i) (mu cos a_j, mu sin a_j, 1)`` of the inscribed
# ``l``-gon pyramids, shape ``(n, m, l, 3)`` for a batch of ``n`` grasps.
edges = friction_edges(grasp.normals[None], np.array([grasp.mu]), 8)[0]  # (m, l, 3)
print("edges per contact:", edges.shape[1], "| |edge| =", np.linalg.norm(edges[0, 0]).round(6))

fig = plt.figure(figsize=(6, 6))
ax = fig.add_subplot(projection="3d")
u, v = np.mgrid[0 : 2 * np.pi : 30j, 0 : np.pi : 15j]
ax.plot_wireframe(
    np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v), color="0.8", linewidth=0.4
)
length = 0.45  # drawn length of the cones along the normal
for c, n, e in zip(grasp.contacts, grasp.normals, edges):
    # the circular cone, drawn as a surface from its apex at the contact
    t1, t2 = rotation_to_normal(n)[:, :2].T  # the tangents of the paper's frame R(n)
    a = np.linspace(0, 2 * np.pi, 40)
    rim = c + length * (n + grasp.mu * (np.outer(np.cos(a), t1) + np.outer(np.sin(a), t2)))
    for k in range(len(a) - 1):
        ax.plot(*np.column_stack([c, rim[k]]), color="tab:blue", alpha=0.15)
    ax.plot(*rim.T, color="tab:blue")
    # the 8 pyramid edges
    for f in e:
        ax.plot(*np.column_stack([c, c + length * f]), color="tab:red", linewidth=1.2)
    ax.scatter(*c, color="k", s=30)
ax.set_box_aspect((1, 1, 1), zoom=1.4)
ax.set_title("friction cones (blue) and their 8-edge pyramids (red)")
ax.set_axis_off()

# %%
# Projections of the wrench set
# -----------------------------
# The projection of ``S`` onto a plane spanned by two unit vectors ``d1, d2`` of wrench space has
# the support function ``h_S`` restricted to that plane, so its boundary is the envelope of the
# lines ``<x, d> = h_S(d)``. Adjacent lines meet at points of the boundary.


def exact_projection(g, d1, d2, k=720):
    """Boundary points of the projection of S onto span(d1, d2), in plane coordinates."""
    angle = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    dirs = np.outer(np.cos(angle), d1) + np.outer(np.sin(angle), d2)  # (k, 6), unit
    h = support_function(g, dirs)
    planar = np.column_stack([np.cos(angle), np.sin(angle)])
    nxt = np.roll(np.arange(k), -1)
    points = [
        np.linalg.solve(np.stack([planar[i], planar[j]]), [h[i], h[j]])
        for i, j in zip(range(k), nxt)
    ]
    return np.array(points)


def polytope_projection(g, d1, d2, l):
    """The hull of the inscribed l-edge polytope's vertices projected onto span(d1, d2)."""
    w = polytope_wrenches(g, l)[0]
    p = np.column_stack([w @ d1, w @ d2])
    return p[ConvexHull(p).vertices]


axes6 = np.eye(6)
planes = {
    "forces (f_x, f_y)": (axes6[0], axes6[1]),
    "torques (tau_x, tau_z)": (axes6[3], axes6[5]),
}
fig, axs = plt.subplots(1, 2, figsize=(10, 4.8))
for ax, (label, (d1, d2)) in zip(axs, planes.items()):
    exact = exact_projection(grasp, d1, d2)
    ax.fill(*exact.T, color="tab:blue", alpha=0.15, label="S (exact, support function)")
    ax.plot(*np.vstack([exact, exact[:1]]).T, color="tab:blue", linewidth=1)
    for l, style in ((8, "-"), (4, "--")):
        poly = polytope_projection(grasp, d1, d2, l)
        ax.fill(*np.vstack([poly, poly[:1]]).T, fill=False, linestyle=style, label=f"S_{l}^-")
    disc = np.linspace(0, 2 * np.pi, 200)
    ax.plot(cert.Q_lower * np.cos(disc), cert.Q_lower * np.sin(disc), "k", label="disc of radius Q")
    ax.plot(0, 0, "k+")
    ax.set_aspect("equal")
    ax.set_title(f"projection onto {label}")
    area = 0.5 * abs(
        np.sum(exact[:, 0] * np.roll(exact[:, 1], -1) - np.roll(exact[:, 0], -1) * exact[:, 1])
    )
    print(f"{label}: area of the projection of S = {area:.4f}")
axs[0].legend(loc="lower left", fontsize=8)
fig.tight_layout()
plt.show()
