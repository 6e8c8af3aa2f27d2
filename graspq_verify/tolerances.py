"""Every numerical tolerance of the library in one frozen object, ``tol``.

Each field says what it decides and why it has its value; the modules read ``tol.<name>``
(the old module constants, e.g. ``hull.ROUNDOFF``, remain as aliases of these values).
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
    #: value, so calling it ``Q = 0`` errs by no more (hull).
    rank: float = 1e-9
    #: Facet distances within this fraction of the largest wrench norm (as Qhull sees it) are
    #: Qhull round-off (a pinch with ``q = 0`` otherwise comes out as ``+-1e-16``) (hull).
    roundoff: float = 1e-12
    #: A rejection witness must satisfy ``h_S(u) < -reject_margin * |u| * L``, ``L`` the model's
    #: wrench scale: far above the closed form's round-off (~1e-15 of it) (subgradient).
    reject_margin: float = 1e-10
    #: The min-norm search stops, undecided, at a point of ``S`` shorter than this fraction of
    #: the wrench scale: then ``q >= -|x|`` (subgradient).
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
    #: Default width of the certified bracket on ``q`` (bracket, certify).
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


#: The tolerances every module uses.
tol = Tolerances()
