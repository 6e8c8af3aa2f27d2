"""The contact model and the metric: the one package that knows how a contact turns into wrenches.

A grasp's physics (``mu_i``, the torsion ``gamma_i``; ``grasp.py``) and the measuring choices
(``metric``, ``torque_scale``; the ``Model`` here) give, for each contact ``i``, a convex set
``W_i`` of wrenches of unit normal force.  With ``r_i = c_i - z``, ``lambda`` the torque scale
and the contact frame ``(n_i, t1_i, t2_i) = R(n_i)(e3, e1, e2)`` (the paper's assignment):

    W_i = { e_i + mu_i (s_1 T1_i + s_2 T2_i) + gamma_i s_3 T3_i : |s| <= 1 },

    e_i = (n_i, lambda r_i x n_i),  Tk_i = (tk_i, lambda r_i x tk_i),  T3_i = (0, lambda n_i).

``s_3`` is the soft finger's moment (``tau = gamma_i s_3``), so ``W_i`` is the image of the unit
ball: a disc for a hard contact (``gamma_i = 0``: the paper's ``w_i(D(n_i))``), a solid ellipsoid
for a soft finger.  Its support function is (``y = Z_i u`` the frame coordinates of ``u``)

    h_i(u) = y_0 + |(mu_i y_1, mu_i y_2, gamma_i y_3)|
           = <n_i, v> + sqrt(mu_i^2 |n_i x v|^2 + gamma_i^2 lambda^2 <n_i, b>^2),

``v = a + lambda b x r_i`` (Lemma 3.5 for ``gamma = 0``), attained at the support point
``e_i + M_i s*``, ``s* = (mu y_1, mu y_2, gamma y_3) / |.|``.  The metric aggregates them:

- ``"L1"``: ``S = conv(W_1 ∪ .. ∪ W_m)``, ``h_S = max_i h_i`` (the paper's ``S(g)``);
- ``"Linf"``: ``S_inf = conv({0} ∪ W_1) ⊕ .. ⊕ conv({0} ∪ W_m)``,
  ``h_inf = sum_i max(0, h_i)``.  ``0 ∈ S_inf`` always, so ``min h_inf >= 0``; the signed value
  used here (``signed_support``) is ``max_i h_i`` where every ``h_i < 0`` and ``h_inf``
  elsewhere, whose minimum over the sphere is ``q_1`` when ``q_1 <= 0`` and ``Q_inf`` otherwise
  (``docs/theory.md``, "Contact models").

The package's modules, one concept each (every other layer imports from ``graspq_verify.model``):

- ``spec``: ``Model`` (the metric and the torque scale), checked once at the API boundary;
- ``metrics``: each metric's operations (``MetricRule``: aggregation, support points, Qhull
  input, error total); no other layer compares a metric's name;
- ``scale``: moment arms under the torque scale, the wrench scale and its overflow check;
- ``frames``: ``Frames``, the batch as the model sees it (support values and points);
- ``support``: the public ``support_function`` and the paper's fast-path predicate ``is_paper``;
- ``discretise``: the point sets Qhull gets (``l``-gons, soft fingers' rings);
- ``bounds``: Lemma 3.2's error bound and Theorem 3.6's Lipschitz constant per model;
- ``matrix``: the grasp matrix with the soft fingers' moment columns (the SOCP's data);
- ``evidence``: exact points of the set named by contact and angles (brackets, certificates);
- ``forces``: contact forces and moments moved into the cones, and their wrench.
"""

from __future__ import annotations

from ..wrench import frame_rows, grasp_matrix_of
from .bounds import error_bounds, lipschitz_constants
from .discretise import (
    contact_maps,
    contact_points,
    kind_parts,
    latitude_rings,
    pair_maps,
    soft_pairs,
    split_by_kind,
    stated_edges,
    unit_inradius,
    unit_points,
)
from .evidence import (
    Atoms,
    atom_points,
    evidence_matches,
    evidence_points,
    first_atoms,
    support_atoms,
    support_cuts,
    unit_of,
    wide_faces,
)
from .forces import (
    cone_excess,
    cone_margins,
    flat_by_count,
    force_vector,
    force_wrench,
    into_cone_set,
    into_cones,
    moment_vector,
    soft_moments,
    store_moments,
)
from .frames import Frames, frames_of
from .matrix import grasp_wrench_matrix, wrench_matrix
from .metrics import (
    METRICS,
    RULES,
    Metric,
    MetricRule,
    NormalForces,
    PointOf,
    minkowski_points,
    polytope_size,
    register,
)
from .scale import (
    arms,
    check_scale,
    contact_radii,
    wrench_scale,
)
from .spec import (
    DEFAULT,
    TORQUE_CONVENTIONS,
    Model,
    check_metric,
    check_torque_scale,
    model_from,
    model_from_keywords,
    model_of,
)
from .support import is_paper, support_function

__all__ = [
    "model_from",
    "PointOf",
    "register",
    "NormalForces",
    "model_from_keywords",
    "grasp_wrench_matrix",
    "soft_moments",
    "evidence_matches",
    "stated_edges",
    "store_moments",
    "moment_vector",
    "force_vector",
    "flat_by_count",
    "cone_margins",
    "cone_excess",
    "into_cones",
    "into_cone_set",
    "force_wrench",
    "wide_faces",
    "support_cuts",
    "first_atoms",
    "Atoms",
    "DEFAULT",
    "Frames",
    "METRICS",
    "Metric",
    "MetricRule",
    "Model",
    "RULES",
    "TORQUE_CONVENTIONS",
    "arms",
    "atom_points",
    "check_metric",
    "check_scale",
    "check_torque_scale",
    "contact_maps",
    "contact_points",
    "contact_radii",
    "error_bounds",
    "evidence_points",
    "frame_rows",
    "frames_of",
    "grasp_matrix_of",
    "kind_parts",
    "is_paper",
    "latitude_rings",
    "lipschitz_constants",
    "minkowski_points",
    "model_of",
    "polytope_size",
    "pair_maps",
    "soft_pairs",
    "split_by_kind",
    "support_atoms",
    "support_function",
    "unit_inradius",
    "unit_of",
    "unit_points",
    "wrench_matrix",
    "wrench_scale",
]
