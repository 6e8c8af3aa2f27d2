"""Property-based audit of a quality function: Hypothesis drives it where implementations break.

``audit_callable(fn, n, seed)`` calls a third-party ``fn(contacts, normals, mu, center_of_mass)
-> Q`` (arrays ``(m, 3)``, ``(m, 3)``, a number and ``(3,)``; normals in the claimant's
``convention``) on the grasps of ``strategies.STRATEGIES`` and checks two kinds of property:

* **sound on <strategy>**: every value is a number (a call that raises, or returns NaN, infinity
  or a non-number, is a violation, never a crash of the audit) and ``audit`` does not find it
  impossible (a certificate that re-checks contradicts it by more than ``tol``);
* **invariances** every correct ``Q`` has: ``translation`` of the whole grasp, a ``rotation`` of
  it (an ``l``-edge discretisation may move by ``Err(r, l)``: with ``edges = l`` that much is
  allowed), ``relabelling`` the contacts, and ``monotone in mu`` (``Q`` cannot decrease when the
  friction grows); values may differ by ``tol`` plus round-off.

Each property runs up to ``n`` examples; its first violation is shrunk by Hypothesis to a minimal
example and reported (``Violation``) with the certificate(s) of its grasp(s).  The run is seeded
(``seed``) and keeps no example database, so the same call finds the same violations.  Shrinking
stops after ``shrink_seconds`` per property (the smallest violation found by then is reported).

Needs Hypothesis: ``pip install graspq-verify[audit]``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .. import validate
from ..bracket import TOLERANCE
from ..certify import Certificate, certify, float_bound
from ..errors import GraspqError, InvalidArgumentError, require
from ..grasp import Grasp
from ..jsonable import jsonable
from ..model import Metric, check_metric, error_bounds, model_of
from .conventions import (
    Convention,
    as_claimant,
    check_torque_source,
    claimed_values,
    convention_of,
    torque_scales,
)
from .referee import Finding, audit

#: A third-party quality function: ``fn(contacts, normals, mu, center_of_mass) -> Q``.
QualityFunction = Callable[[np.ndarray, np.ndarray, float, np.ndarray], Any]
#: The invariance properties ``audit_callable`` checks (module doc).
INVARIANCES = ("translation", "rotation", "relabelling", "monotone in mu")
#: Kinds of violation: a certified impossible value, a call that raised, a value that is not a
#: finite number (or not one the convention allows), a broken invariance.
VIOLATIONS = ("impossible", "raised", "not a number", "invalid", "invariance")
#: Round-off allowed between two honest values, in units of ``certify.float_bound`` (``B = 32 m
#: eps W``): a Qhull facet distance errs by a few hundred ulps of the wrench scale ``W``.
ROUNDOFF_UNITS = 1e4


def _hypothesis() -> Any:
    # the test extra installs it; the audit extra is for users
    return require("hypothesis", "audit")


@dataclass(frozen=True)
class Violation:
    """One property's violation, shrunk: the grasp(s) (inward normals, as this project states
    them), the value(s) ``fn`` returned, and the certificates of the grasps.

    Parameters
    ----------
    property : str
        The property violated (``"sound on <strategy>"`` or one of ``INVARIANCES``).
    kind : str
        One of ``VIOLATIONS``.
    message : str
        In words.
    grasp : Grasp
        The minimal example.
    value : float or None
        What ``fn`` returned on it.
    other : Grasp, optional
        The transformed grasp of an invariance.
    other_value : float, optional
        What ``fn`` returned on it.
    certificates : tuple of Certificate, optional
        The grasps' certificates.
    finding : Finding, optional
        The audit's finding, for an impossible value.

    Examples
    --------
    The violation ``audit_callable`` found in a function that says 1 whatever the grasp:

    >>> from graspq_verify import audit
    >>> found = audit.audit_callable(lambda c, n, mu, z: 1.0, n=5, strategies=["generic"],
    ...                              invariances=[], shrink_seconds=2)
    >>> v = found.violations[0]
    >>> v.kind, v.value, v.certificates[0].verdict in ("stable", "unstable", "marginal")
    ('impossible', 1.0, True)
    """

    property: str
    kind: str
    message: str
    grasp: Grasp
    value: float | None
    other: Grasp | None = None
    other_value: float | None = None
    certificates: tuple[Certificate, ...] = ()
    finding: Finding | None = None

    def to_dict(self) -> dict[str, Any]:
        return jsonable(
            {
                "property": self.property,
                "kind": self.kind,
                "message": self.message,
                "grasp": self.grasp.to_dict(),
                "value": self.value,
                "other": None if self.other is None else self.other.to_dict(),
                "other_value": self.other_value,
                "certificates": [
                    {"verdict": c.verdict, "Q_lower": c.Q_lower, "Q_upper": c.Q_upper}
                    for c in self.certificates
                ],
            }
        )


@dataclass(frozen=True)
class CallableAudit:
    """The violations found (at most one per property, shrunk) and, per property, how many
    times it ran (generated examples plus shrinking steps).

    Parameters
    ----------
    violations : list of Violation
        At most one per property.
    examples : dict of str to int
        Runs per property.
    seed : int
        The seed.
    seconds : float
        Wall time.
    tol : float
        The resolution.
    edges : int, optional
        The claimant's edges.
    convention : str, optional
        The claimant's convention.
    properties : list of str, optional
        Every property run.

    Examples
    --------
    An honest function (the library's own ``Q_8^-``) passes the soundness property:

    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> def q8(contacts, normals, mu, center_of_mass):
    ...     return gv.quality_lower(gv.Grasp(contacts, normals, mu, center_of_mass), 8)
    >>> result = audit.audit_callable(q8, n=5, strategies=["generic"], invariances=[])
    >>> result.passed, result.violated(), result.properties
    (True, [], ['sound on generic'])
    """

    violations: list[Violation]
    examples: dict[str, int]
    seed: int
    seconds: float
    tol: float
    edges: int | None = None
    convention: str = "graspq"
    properties: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return not self.violations

    def violated(self) -> list[str]:
        """The properties with a violation."""
        return [v.property for v in self.violations]

    def to_dict(self) -> dict[str, Any]:
        return jsonable(
            {
                "passed": self.passed,
                "seed": self.seed,
                "tol": self.tol,
                "edges": self.edges,
                "convention": self.convention,
                "seconds": self.seconds,
                "examples": self.examples,
                "violations": [v.to_dict() for v in self.violations],
            }
        )


class _Found(Exception):
    """Raised inside a property to tell Hypothesis that the example violates it."""


def _key(value: Any) -> bytes:
    """A byte key of a drawn example (grasps, arrays, numbers, lists of them)."""
    if isinstance(value, Grasp):
        parts = (value.contacts, value.normals, np.asarray(value.mu), value.center_of_mass)
        return b"G" + b"".join(np.ascontiguousarray(p).tobytes() for p in parts)
    if isinstance(value, np.ndarray):
        return b"A" + np.ascontiguousarray(value).tobytes()
    if isinstance(value, (list, tuple)):
        return b"L" + b"|".join(_key(v) for v in value)
    return repr(value).encode()


class _Judge:
    """Calls ``fn`` on a grasp and reads the value through the convention."""

    def __init__(
        self,
        fn: QualityFunction,
        conv: Convention,
        edges: int | None,
        metric: Metric,
        torque_scale: Any,
        tol: float,
    ) -> None:
        self.fn, self.conv, self.edges, self.metric = fn, conv, edges, metric
        self.torque_scale, self.tol = torque_scale, tol

    def call(self, g: Grasp) -> tuple[float | None, str | None, str]:
        """``(value as audited, problem kind, message)``; the value is None with a problem."""
        try:
            raw = self.fn(
                np.array(g.contacts),
                np.array(as_claimant(g.normals, self.conv)),
                float(np.asarray(g.mu).reshape(-1)[0]),
                np.array(g.center_of_mass),
            )
        except Exception as exc:  # noqa: BLE001 -- a crash of fn is a finding
            return None, "raised", f"raised {type(exc).__name__}: {str(exc)[:200]}"
        try:
            arr = np.asarray(raw, dtype=float)
        except (TypeError, ValueError):
            return None, "not a number", f"returned {raw!r}, not a number"
        if arr.size != 1:
            return None, "not a number", f"returned an array of shape {arr.shape}"
        value = float(arr.reshape(()))
        if not math.isfinite(value):
            return None, "not a number", f"returned {value!r}"
        try:
            read = float(claimed_values([value], 1, self.conv)[0])
        except InvalidArgumentError as exc:
            return None, "invalid", f"returned {value!r}: {exc}"
        return read, None, f"returned {value!r}"

    def scale(self, g: Grasp) -> float:
        return float(torque_scales(g.as_batch(), self.conv, self.torque_scale)[0])

    def certificate(self, g: Grasp) -> tuple[Certificate, ...]:
        try:
            return (certify(g, self.tol, metric=self.metric, torque_scale=self.scale(g)),)
        except GraspqError:  # never seen: certify always returns a certificate
            return ()

    def slack(self, *grasps: Grasp) -> float:
        """``tol`` plus the round-off two honest values of these grasps may differ by."""
        bounds = [float_bound(g, model_of(self.metric, self.scale(g))) for g in grasps]
        return self.tol + ROUNDOFF_UNITS * max(bounds)

    def error_bound(self, g: Grasp) -> float:
        if self.edges is None:
            return 0.0
        model = model_of(self.metric, self.scale(g))
        return float(error_bounds(g.as_batch(), model, self.edges)[0])


def _sound(judge: _Judge, name: str) -> Callable[[Grasp], Violation | None]:
    def check(g: Grasp) -> Violation | None:
        value, problem, message = judge.call(g)
        if problem is not None or value is None:
            return Violation(f"sound on {name}", str(problem), message, g, None)
        batch = g.as_batch()
        claimant = batch if judge.conv.normals == "inward" else _flipped(g).as_batch()
        result = audit(
            claimant,
            [value],
            edges=judge.edges,
            metric=judge.metric,
            torque_scale=judge.torque_scale,
            tol=judge.tol,
            convention=judge.conv,
            workers=1,
        )
        if result.kind[0] != "impossible":
            return None
        finding = result.findings[0]
        return Violation(
            f"sound on {name}",
            "impossible",
            f"{message}: {finding.message}",
            g,
            value,
            certificates=(finding.certificate,),
            finding=finding,
        )

    return check


def _flipped(g: Grasp) -> Grasp:
    return Grasp(g.contacts, -g.normals, g.mu, g.center_of_mass, g.torsion)


def _pair(
    judge: _Judge, name: str, g: Grasp, h: Grasp, allowed: float, monotone: bool = False
) -> Violation | None:
    """Compare ``fn`` on ``g`` and its transform ``h``."""
    a, problem, message = judge.call(g)
    if problem is not None:
        return Violation(name, problem, message, g, None)
    b, problem, message = judge.call(h)
    if problem is not None:
        return Violation(name, problem, message, h, None)
    assert a is not None and b is not None
    broken = b < a - allowed if monotone else abs(a - b) > allowed
    if not broken:
        return None
    how = "decreased" if monotone else "changed"
    return Violation(
        name,
        "invariance",
        f"{how} from {a!r} to {b!r} (by {abs(a - b):.3g}, allowed {allowed:.3g})",
        g,
        a,
        h,
        b,
    )


def _invariance(judge: _Judge, name: str) -> Callable[[Any], Violation | None]:
    from . import strategies as s

    def check(drawn: Any) -> Violation | None:
        g, param = drawn
        if name == "translation":
            h = s.translated(g, param)
            return _pair(judge, name, g, h, judge.slack(g, h))
        if name == "rotation":
            h = s.rotated(g, param)
            return _pair(judge, name, g, h, judge.slack(g, h) + judge.error_bound(g))
        if name == "relabelling":
            h = s.relabelled(g, param)
            return _pair(judge, name, g, h, judge.slack(g, h))
        h = s.with_friction(g, param)
        return _pair(judge, name, g, h, judge.slack(g, h), monotone=True)

    return check


def _run(
    hypothesis: Any,
    strategy: Any,
    check: Callable[[Any], Violation | None],
    n: int,
    seed: int,
    budget: float,
) -> tuple[Violation | None, int]:
    """Run one property under Hypothesis; the shrunk violation (or None) and the examples run."""
    state: dict[str, Any] = {"count": 0, "first": None, "last": None}
    failing: set[bytes] = set()

    def body(drawn: Any) -> None:
        state["count"] += 1
        key = _key(drawn)
        if state["first"] is not None and time.perf_counter() - state["first"] > budget:
            if key in failing:  # the shrink budget is spent: replay known failures only
                raise _Found
            return
        found = check(drawn)
        if found is not None:
            state["last"] = found
            failing.add(key)
            if state["first"] is None:
                state["first"] = time.perf_counter()
            raise _Found

    settings = hypothesis.settings(
        max_examples=n,
        database=None,
        deadline=None,
        derandomize=False,
        report_multiple_bugs=False,
        suppress_health_check=list(hypothesis.HealthCheck),
        verbosity=hypothesis.Verbosity.quiet,
        phases=[hypothesis.Phase.explicit, hypothesis.Phase.generate, hypothesis.Phase.shrink],
    )
    test = hypothesis.seed(seed)(settings(hypothesis.given(strategy)(body)))
    try:
        test()
    except _Found:
        pass
    except hypothesis.errors.Flaky:  # fn answered differently on a replay: keep the last one
        pass
    return state["last"], int(state["count"])


def audit_callable(
    fn: QualityFunction,
    n: int = 50,
    seed: int = 0,
    *,
    edges: int | None = None,
    metric: Metric | str | None = None,
    torque_scale: float | str | None = None,
    tol: float = TOLERANCE,
    convention: str | Convention = "graspq",
    strategies: tuple[str, ...] | list[str] | None = None,
    invariances: tuple[str, ...] | list[str] | None = None,
    shrink_seconds: float = 30.0,
) -> CallableAudit:
    """Drive ``fn`` with Hypothesis and report each property's shrunk violation (module doc).

    ``n`` examples per property; ``seed`` fixes every draw.  ``edges``, ``metric``,
    ``torque_scale``, ``tol`` and ``convention`` state the claimant's model as for ``audit``.
    ``strategies`` (names of ``strategies.STRATEGIES``; default all) choose the soundness
    properties and ``invariances`` (of ``INVARIANCES``; default all) the invariance ones.

    Parameters
    ----------
    fn : callable
        ``fn(contacts, normals, mu, center_of_mass) -> Q`` with ``(m, 3)``, ``(m, 3)``, a
        number and ``(3,)``.
    n : int, optional
        Examples per property, ``>= 1`` (default 50).
    seed : int, optional
        The seed ``>= 0`` (default 0).
    edges : int, optional
        Keyword only: the claimant's ``l`` (allows ``Err(r, l)`` under rotation).
    metric : {"L1", "Linf"}, optional
        Keyword only.
    torque_scale : float or str, optional
        Keyword only.
    tol : float, optional
        Keyword only: the resolution ``> 0``.
    convention : str or Convention, optional
        Keyword only: how ``fn`` states ``Q``.
    strategies : sequence of str, optional
        Keyword only: grasp strategies for the soundness properties.
    invariances : sequence of str, optional
        Keyword only: of ``INVARIANCES``.
    shrink_seconds : float, optional
        Keyword only: shrinking time per property, ``>= 0`` (default 30).

    Returns
    -------
    CallableAudit
        ``passed``, the violations and the example counts.

    Raises
    ------
    InvalidArgumentError
        ``fn`` not callable, a bad ``n``, ``seed``, ``tol``, ``shrink_seconds``, ``edges``,
        convention, metric, torque scale, or an unknown strategy or invariance.
    MissingExtraError
        Hypothesis (the ``audit`` extra) is not installed.

    Examples
    --------
    A function that says 1 whatever the grasp is refuted by a certificate:

    >>> from graspq_verify import audit
    >>> def always_one(contacts, normals, mu, center_of_mass):
    ...     return 1.0
    >>> result = audit.audit_callable(always_one, n=5, strategies=["generic"], invariances=[],
    ...                               shrink_seconds=2)
    >>> result.passed, result.violated(), result.violations[0].kind
    (False, ['sound on generic'], 'impossible')
    """
    hypothesis = _hypothesis()
    from . import strategies as s

    if not callable(fn):
        raise InvalidArgumentError("fn", f"must be callable, got {type(fn).__name__}")
    n = validate.integer("n", n)
    seed = validate.integer("seed", seed, least=0)
    tol = float(validate.number("tol", tol, positive=True))
    budget = float(validate.number("shrink_seconds", shrink_seconds, nonnegative=True))
    conv = convention_of(convention)
    check_torque_source(conv, torque_scale)  # an object's scale must be passed, not guessed
    metric_name = check_metric(conv.metric if metric is None else metric)
    if edges is not None:
        edges = validate.integer("edges", edges, least=3)
    names = list(s.STRATEGIES) if strategies is None else list(strategies)
    for name in names:
        if name not in s.STRATEGIES:
            raise InvalidArgumentError(
                "strategies", f"unknown {name!r}; choose from {', '.join(s.STRATEGIES)}"
            )
    checks = list(INVARIANCES) if invariances is None else list(invariances)
    for name in checks:
        if name not in INVARIANCES:
            raise InvalidArgumentError(
                "invariances", f"unknown {name!r}; choose from {', '.join(INVARIANCES)}"
            )
    judge = _Judge(fn, conv, edges, metric_name, torque_scale, tol)
    start = time.perf_counter()
    violations: list[Violation] = []
    examples: dict[str, int] = {}
    properties: list[tuple[str, Any, Callable[[Any], Violation | None]]] = [
        (f"sound on {name}", s.STRATEGIES[name](), _sound(judge, name)) for name in names
    ]
    drawn = {
        "translation": s.translations(),
        "rotation": s.rigid_rotations(),
        "relabelling": s.relabellings(),
        "monotone in mu": s.frictions(),
    }
    properties += [(name, drawn[name], _invariance(judge, name)) for name in checks]
    for k, (name, strategy, check) in enumerate(properties):
        found, count = _run(hypothesis, strategy, check, n, seed + k, budget)
        examples[name] = count
        if found is None:
            continue
        if not found.certificates:  # certificates of the minimal example's grasp(s)
            certs = judge.certificate(found.grasp)
            if found.other is not None:
                certs += judge.certificate(found.other)
            found = Violation(
                found.property,
                found.kind,
                found.message,
                found.grasp,
                found.value,
                found.other,
                found.other_value,
                certs,
                found.finding,
            )
        violations.append(found)
    return CallableAudit(
        violations,
        examples,
        seed,
        time.perf_counter() - start,
        tol,
        edges,
        conv.name,
        [p[0] for p in properties],
    )
