"""Every numerical tolerance of the library in one frozen object, ``tol``.

Each field says what it decides and why it has its value; the modules read ``tol.<name>``
(the old module constants, e.g. ``classical.ROUNDOFF``, remain as aliases of these values).
A tolerance is a claim about round-off or about a solver's accuracy, so changing one changes
what certificates and verdicts mean: ``docs/theory.md`` and the tests refer to these names.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    """The library's tolerances (module of use in brackets)."""

    #: Normals whose length is within this of 1 are normalised; others are rejected (grasp).
    unit: float = 1e-6
    #: Affine rank of a wrench point set: singular values below this fraction of the largest
    #: count as zero.  A set that flat has an inscribed radius of at most its smallest singular
    #: value, so calling it ``Q = 0`` errs by no more (classical).
    rank: float = 1e-9
    #: Facet distances within this fraction of the largest wrench norm (as Qhull sees it) are
    #: Qhull round-off (a pinch with ``q = 0`` otherwise comes out as ``+-1e-16``) (classical).
    roundoff: float = 1e-12
    #: A rejection witness must satisfy ``h_S(u) < -reject_margin * |u| * L``, ``L`` the model's
    #: wrench scale: far above the closed form's round-off (~1e-15 of it) (rejection).
    reject_margin: float = 1e-10
    #: The min-norm search stops, undecided, at a point of ``S`` shorter than this fraction of
    #: the wrench scale: then ``q >= -|x|`` (rejection).
    inside: float = 1e-9
    #: Relative ridge added to ``J`` before its Cholesky factor (collinear contacts) (whitening).
    ridge: float = 1e-9
    #: A wrench is taken to lie in the set when its SOCP distance is at most this; Clarabel at
    #: 1e-9 tolerances returns up to ~1e-8 at the apex of the distance cone (socp).
    membership: float = 1e-7
    #: SOCP force-closure margins within this of zero do not decide the sign of ``q`` (socp).
    margin: float = 1e-8
    #: ``rank G`` counts singular values above this fraction of the largest (socp).
    grasp_rank: float = 1e-10
    #: Default width of the certified bracket on ``q`` (bracket, certify); the report's brackets
    #: are closed to it, so it is also the report's resolution: certified ``q > bracket`` is
    #: stable, ``|q| <= bracket`` marginal (report.claims, report.compare, report.experiments).
    bracket: float = 1e-6
    #: Slack when a check re-evaluates a stored number, relative to its size and never below
    #: this: round-off of the closed forms (certify).
    check: float = 1e-12
    #: Stored ``Q_l^-`` values must match Qhull's recomputation to this (certify).
    hull_check: float = 1e-9
    #: Round-off of the closed forms, in units of ``m eps W`` (``m`` contacts, ``eps`` the machine
    #: epsilon, ``W`` the wrench scale, which bounds every wrench and ``|h(u)|`` for unit ``u``):
    #: a bound on the floating-point error of a support value, an evidence point or ``|G F| /
    #: sum |F_i|``.  Each takes well under 20 such units (a 6-term dot product of entries up to
    #: ``W``, a square root, the rotation's few ulps); certificates keep twice this margin and
    #: checks allow once (certify).
    float_units: float = 32.0

    # --- Qhull, cones, whitening -------------------------------------------------------------
    #: A facet of ``supporting`` may miss a point by at most this fraction of ``1 + max |p|``,
    #: else the hull is refused (``HullError``): exact option sets leave facets within Qhull's
    #: round-off (~1e-15 of the scale), so a larger miss is a broken hull, not noise (qhull).
    support_slack: float = 1e-9
    #: Torques are rescaled to the forces' scale for Qhull only when the ratio of their largest
    #: norms is below this ...: within ``[1e-3, 1e3]`` Qhull keeps both, and ordinary input goes
    #: to Qhull unchanged (qhull).
    torque_ratio_min: float = 1e-3
    #: ... or above this (qhull).
    torque_ratio_max: float = 1e3
    #: ``R(n)`` of a normal with ``n_z < 0`` and ``n_x^2 + n_y^2`` below this (within ~1e-75 of
    #: ``-e3``) is computed from the unit direction of ``(n_x, n_y)``: there the square loses
    #: precision, underflows or makes ``(1 - c) / s2`` overflow; both forms are equal in exact
    #: arithmetic, so this decides only which rounding is used (cones).
    pole: float = 1e-150
    #: Whitening is skipped when the contacts' centroid is farther than this many times their
    #: spread from the centre of mass: torques about the centroid would cancel to round-off
    #: (whitening).
    whiten_far: float = 1e6
    #: Whitening is skipped when the contacts' RMS distance from their centroid is below this
    #: ...: ``B`` would stretch some directions by more than 1e4, and the witnesses of the
    #: whitened search would have margins too small, in the original units, for
    #: ``reject_margin`` (whitening).
    whiten_spread_min: float = 1e-4
    #: ... or above this (whitening).
    whiten_spread_max: float = 1e4
    #: A positive floor far below every magnitude the library meets, added where a scale of
    #: all-zero data must stay positive (a zero-size grid pad): it decides only the all-zero
    #: case, as ``x + tiny == x`` for every ``|x| >= 1e-283`` (objects.raycast).
    tiny: float = 1e-300

    # --- Objects: meshes and ray casting -------------------------------------------------------
    #: A mesh whose area is at most this times its bounding-box diagonal squared, or whose
    #: convex hull's volume is at most this times the diagonal cubed, is degenerate; a
    #: watertight mesh whose volume is at most this times its hull's has no volume: far below
    #: any real object's ratio (>= ~1e-3), far above the round-off of the sums (objects.mesh).
    degenerate: float = 1e-12
    #: Hits of one line closer than this times the object's size are one surface crossing (the
    #: faces of an edge), and a contact within it of a jaw touches it: ray-triangle distances
    #: carry round-off ~1e-16 of the size, and no real surface has two walls that close
    #: (objects.contacts, objects.samplers).
    surface: float = 1e-9
    #: A ray cast from a surface point ignores hits closer than this times the object's size
    #: (its own face): above the ``surface`` merge distance, below any real wall thickness
    #: (objects.samplers).
    self_hit: float = 1e-7
    #: A hit this far (in barycentric units) outside a triangle still counts, so that a ray
    #: through a shared edge or vertex hits both triangles instead of slipping between them
    #: (barycentric round-off is ~1e-16) (objects.raycast).
    barycentric: float = 1e-9
    #: A ray whose direction makes ``|cos| <= parallel`` with a triangle's plane (relative to
    #: the triangle's size) misses it: it grazes the plane, and the neighbouring triangles
    #: catch a ray along a crease (objects.raycast).
    parallel: float = 1e-12
    #: The ray-casting grid's box is the mesh's bounding box padded by this fraction of its
    #: diagonal, so that no vertex lies on the grid's outer boundary (objects.raycast).
    grid_pad: float = 1e-6
    #: A triangle is binned by its bounding box widened by this fraction of the mesh's
    #: diagonal, so that one lying on a cell boundary is in both cells (objects.raycast).
    grid_slack: float = 1e-9
    #: A gripper pose is rigid when its rotation block ``R`` has ``max |R^T R - I|`` and its last
    #: row ``max |(r_30, r_31, r_32, r_33) - (0, 0, 0, 1)|`` at most this and ``det R > 0``:
    #: poses stored in float32 (Contact-GraspNet's) are orthonormal to ~1e-7, a scaled or sheared
    #: matrix is off by far more; also how far a gripper's axes may be from unit and
    #: perpendicular (objects.gripper).
    rigid: float = 1e-6
    #: An opening width up to the gripper's maximum times ``1 + opening`` is accepted: a width
    #: clipped to the maximum and stored in float32 (GraspNet-1Billion's, clipped to 0.1) rounds
    #: up by up to 6e-8 of it (objects.gripper).
    opening: float = 1e-6

    # --- The report's checks (report.claims, report.experiments) --------------------------------
    #: The spread of Fig. 3's limits is floored at this (``max - min + report_spread``): on the
    #: exact-pinch limits the spread is 0 and the checks compare against 100x it; 1e-12 is
    #: above the round-off of ``Q_3`` values of order 1 (~1e-16) (report.claims).
    report_spread: float = 1e-12
    #: Theorem 3.3: along one approach to ``-e3`` the first cone edge settles, ``|f(eps) -
    #: f(eps/10)| <=`` this at the smallest ``eps`` (1e-8): the edge moves by ``O(eps)`` there,
    #: the jump between approaches is of order 1 (report.claims).
    report_settle: float = 1e-6
    #: Lemma 3.4: the difference quotients of ``R(n)`` at two step sizes agree to this relative
    #: difference away from the pole: their truncation error is ``O(step)`` (1e-5) and their
    #: round-off ~1e-9, so a larger difference is a discontinuity (report.claims).
    report_quotient: float = 1e-3
    #: ... relative to the quotient or to this, whichever is larger (a quotient near 0 is
    #: compared absolutely; away from the pole they are of order 1) (report.experiments).
    report_quotient_floor: float = 1e-3
    #: Closed-form and Qhull values of D(2) grasps (of order 1) that are equal in exact
    #: arithmetic agree to this: Lemma 3.5's closed form against sampled circle points, the
    #: torque-scale identity (signed ``Q_l^-`` scaled against moved contacts); round-off is
    #: ~1e-15 (report.claims).
    report_roundoff: float = 1e-12
    #: Clarabel's values (support function, distance to the wrench set) agree with the closed
    #: forms and the certified brackets to this: at its 1e-9 tolerances it returns up to ~1e-8
    #: off (as ``membership``) (report.claims).
    report_socp: float = 1e-7
    #: Translation invariance: ``Q_8^-`` and ``h_S`` of a grasp and of its translate (by up to
    #: 3 per coordinate) agree to this, the round-off of Qhull and of the closed form on
    #: coordinates of a few units (~1e-14) (report.claims).
    report_translation: float = 1e-9
    #: Clarabel's gap and feasibility tolerances (``tol_gap_abs``, ``tol_gap_rel``,
    #: ``tol_feas``): ten times tighter than its default, so that distances and margins are
    #: accurate well below the 1e-6 of a certificate; at 1e-10 about 2% of the distance programs
    #: on D(2) end "AlmostSolved" (socp).
    solver: float = 1e-9
    #: A contact's tangential part ``|(y_1, y_2)|`` (with the moment, for a soft finger) at most
    #: this fraction of ``|y_0| + |.|`` is round-off: the support point is then the disc's centre
    #: (or the circle point ``n + mu t1``), a subgradient either way, so the choice moves no
    #: value (wrench, model.frames).
    smooth: float = 1e-13
    #: The ridge, relative to the trace of the corral's Gram matrix, added before solving for
    #: its affine minimiser (Wolfe's method): keeps the solve defined for affinely dependent
    #: atoms; the weights are renormalised, and every witness is re-checked (rejection).
    corral_ridge: float = 1e-13
    #: A corral weight at most this is zero (Wolfe's minor cycles drop the atom); the iterate is
    #: a convex combination of support points whatever is dropped (rejection).
    corral_weight: float = 1e-14
    #: Added to each cone's cosine in the antipodal-pinch test: two contacts count as a pinch
    #: only when the line through them is inside both cones by more than round-off; a pinch
    #: found is then checked in closed form (rejection).
    pinch_cone: float = 1e-12
    #: A cutting-plane point within this of a point of the inner polytope, or of an earlier new
    #: one, is not new: adding it would not cut and only slows Qhull (bracket).
    duplicate_point: float = 1e-12
    #: A support point cuts a facet of the inner polytope only when it lies beyond it by more
    #: than this (model.evidence): the bracket's bounds come from the facets and the support
    #: values, never from this choice.
    cut_margin: float = 1e-12
    #: Internal forces prove force closure only when the model's grasp matrix has its sixth
    #: singular value above this fraction of the largest (rank 6 with room for round-off), on
    #: top of the margin test (certify).
    force_rank: float = 1e-12
    #: Stored normals equal a grasp's to this (they are normalised again on loading, which may
    #: move them by an ulp) (certify).
    normal_match: float = 1e-14
    #: A point given by its atoms must equal the atoms' exact point to this fraction of
    #: ``1 + |point|`` to count as a member of the set without a membership SOCP (socp).
    atom_match: float = 1e-12
    #: A separation margin ``t`` at most this (relative to the wrench scale) is no separation
    #: (the minimum friction's strict-separation SOCP).
    separation: float = 1e-11
    #: The robustness attack pushes every ``h_i(u)`` at its witness ``u`` below ``-`` this times
    #: the grasp's wrench scale, so that the counterexample's own certificate proves ``q < 0``
    #: beyond the bracket's width instead of calling it marginal (robustness.attack).  It only
    #: lengthens the attack's moves (its upper bound) by about this much.
    counterexample_margin: float = 1e-5
    #: A root of an attack move is lengthened by this fraction (and by ``tiny``) so that
    #: round-off cannot leave the moved ``h_i(u)`` a hair above its target; each move is then
    #: re-evaluated, and the counterexample re-certified (model.perturbation).
    move_overshoot: float = 1e-12
    #: The attack's polish minimises ``sum_i sqrt(|dr_i|^2 + s^2) + sqrt(|dn_i|^2 + s^2)`` with
    #: this ``s`` (the distance is not differentiable at a contact that does not move); it
    #: decides nothing: the polished grasp is re-evaluated and certified (robustness.attack).
    polish_smoothing: float = 1e-9
    #: The cutting-plane search for ``Q_l^-`` stops when the support function at the inner
    #: polytope's nearest facet normal exceeds that facet's distance by at most this fraction of
    #: the points' scale: the facet is then one of the discretised set's (facet_search).  Far
    #: below ``roundoff``, so the value is the full hull's to Qhull's own round-off.
    facet_gap: float = 1e-14
    #: A point within this fraction of the points' scale of a hyperplane lies on it: the soft
    #: finger's samples on a facet of their hull, and the points a candidate facet touches when
    #: it is refitted (pair_facets).  The samples are exact to ~1e-16; a facet's next point is
    #: at least 0.011 away for every edge count the closed form takes (3-16).
    facet_touch: float = 1e-9


#: The tolerances every module uses.
tol = Tolerances()
