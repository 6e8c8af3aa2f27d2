"""Certificates for one grasp: the sign of ``q`` with evidence that re-checks without a solver.

``certify(g)`` brackets ``q`` (``exact_bracket``), gathers the evidence, recomputes every number
it will state from that evidence with the functions ``check_certificate`` uses — closed forms
and Qhull only — and issues the verdict the bracket proves, whatever its width:

* ``stable``: ``q >= q_lower > tol`` (inner points on the friction circles, or the inscribed
  ``l``-edge pyramids, whose hull holds ``B(0, q_lower)``; internal forces strictly inside the
  cones with ``G F = 0``);
* ``unstable``: ``q <= q_upper < -tol`` (a witness ``u`` with ``h_S(u) < 0``, Lemma 3.7);
* ``marginal``: ``-tol <= q_lower <= q_upper <= tol`` (``Q`` is 0 to within ``tol``);
* ``undecided``: a solver failed, the bracket straddles ``tol`` or ``-tol``, or a check did not
  pass (``reason`` says which).

``width`` and ``converged`` say whether the bracket reached ``tol``.  A claim whose evidence
does not re-check is dropped before the certificate is returned, so ``certify`` never returns
a certificate that ``verify_certificate`` rejects.

The certified radius is ``|q|`` bound over the Lipschitz constant (Theorem 3.6): every grasp
``g'`` with ``d(g, g') < radius`` keeps the sign of ``q(g)``.

Every contact model is certified the same way (``graspq_verify.model``): the certificate records the
``metric`` and ``torque_scale`` (``Certificate.model``; the grasp records ``mu`` per contact and
``torsion``), and the checks recompute everything under them.

The package's modules: ``certificate`` (the type, its verdicts and JSON), ``evidence`` (the
bounds each kind of evidence proves), ``checks`` (``check_certificate``, ``verify_certificate``),
``issue`` (``certify``, ``witness_certificate``) and ``schema`` (``certificate_schema``: the
JSON Schema shipped as ``certificate.schema.json``).
"""

from __future__ import annotations

from .certificate import (
    CHECK_ATOL,
    CLASSICAL_POINTS,
    EDGES,
    HULL_ATOL,
    VERDICTS,
    Certificate,
    Verdict,
    json_number,
    package_versions,
    verdict_counts,
    verdict_for,
)
from .checks import (
    check_certificate,
    internal_forces_hold,
    same_grasp,
    verify_certificate,
)
from .evidence import (
    classical_edges,
    classical_points,
    float_bound,
    inner_points,
    lower_from_forces,
    lower_from_points,
    unit_direction,
    upper_from_direction,
)
from .issue import (
    LOWER_KEYS,
    certify,
    witness_certificate,
)
from .schema import certificate_schema

__all__ = [
    "package_versions",
    "Certificate",
    "certificate_schema",
    "certify",
    "CHECK_ATOL",
    "check_certificate",
    "classical_edges",
    "CLASSICAL_POINTS",
    "classical_points",
    "EDGES",
    "float_bound",
    "HULL_ATOL",
    "inner_points",
    "internal_forces_hold",
    "json_number",
    "lower_from_forces",
    "lower_from_points",
    "LOWER_KEYS",
    "same_grasp",
    "unit_direction",
    "upper_from_direction",
    "Verdict",
    "verdict_counts",
    "verdict_for",
    "VERDICTS",
    "verify_certificate",
    "witness_certificate",
]
