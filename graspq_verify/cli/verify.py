"""``graspq-verify verify``: re-check a certificate someone sent, without trusting the sender.

It reads what ``certify --json`` writes (and the audit's ``certificates/grasp-*.json``, which
are the same documents), the certificate inside a ``robust --json`` record, and a
``min-friction --json`` result, and recomputes every claim from the evidence with closed forms
and Qhull only (``check_certificate``, ``check_min_friction``): no solver is trusted.

What is checked against what:

* without ``GRASP``, the claims are re-checked on the grasp the certificate states (its
  ``grasp`` field): the answer is whether the certificate is true *of the grasp it names*;
* with ``GRASP``, the certificate must be about that grasp: the same contacts, normals (to
  ``tol.normal_match``, as ``same_grasp``), ``mu`` and torsion per contact and centre of mass.  A
  difference fails the check ``grasp is GRASP's`` naming the first field that differs, and no
  other claim is checked against a grasp it is not about;
* ``--metric`` and ``--torque-scale`` state the model the user needs: a certificate of another
  model fails naming ``metric`` or ``torque_scale`` (equality, no tolerance); without them the
  certificate's own model is checked and printed.

``--tol T`` only ever adds a check: the certificate's ``tolerance`` must be at most ``T``
(``verify_certificate(g, cert, tol=T)``), since a ``marginal`` verdict says no more than
``|q| <= tolerance``.  It never widens the checks' round-off slack (``tol.check``,
``tol.hull_check``, ``float_bound``), which is fixed by the library.

Exit 0 when every check passes, 1 when one fails (each is named in the output), 2 when a file
cannot be read as one of the documents above (a ``GraspqError`` naming the field).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..certify import LOWER_KEYS, Certificate, check_certificate
from ..errors import InvalidArgumentError
from ..files import parse_json, read_text
from ..grasp import Grasp
from ..minimum_friction import MinFriction, check_min_friction
from ..model import METRICS, Model
from ..tolerances import tol
from .common import EXIT_NOT_STABLE, EXIT_OK, _metric_value, _Parser, model_line
from .inputs import _read_batch

#: The fields of a certificate that no check reads: the sender's words and environment.
UNCHECKED = {
    "reason": "the sender's sentence",
    "method": "how the sender computed the bracket",
    "versions": "the sender's package versions",
}

#: The evidence keys some check reads (``check_certificate``); any other is listed as not checked.
EVIDENCE_KEYS = {
    *LOWER_KEYS,
    "upper_direction",
    "witness",
    "internal_forces",
    "internal_moments",
    "robustness",
}

#: The robustness claims ``check_robustness`` reads.
ROBUSTNESS_KEYS = {"radius", "box"}

#: The fields of a ``robust --json`` record that the certificate inside it does not prove.
ROBUST_UNCHECKED = {
    "record.upper": "attained by a counterexample grasp: re-certify 'counterexample' with certify",
    "record.ratio": "upper / lower",
    "record.counterexample": "a grasp; certify it to re-check its verdict",
    "record.counterexample_verdict": "the counterexample's certificate is not in the record",
    "record.q_worst_upper": "attained by a grasp in the box: not a claim of the certificate",
    "record.box_counterexample": "a grasp; certify it to re-check it",
    "record.holds": "false only: found by box_counterexample (true is the certificate's claim)",
    "record.expected": "a Monte-Carlo estimate (seeded), not a proof",
    "record.reason": "the sender's sentence",
    "record.seed": "the attack's seed",
}

#: The robust record's fields that repeat the certificate's (they must be equal).
ROBUST_KEYS = {
    "model",
    "verdict",
    "lower",
    "upper",
    "ratio",
    "global_radius",
    "reason",
    "seed",
    "counterexample",
    "counterexample_verdict",
    "box",
    "holds",
    "q_worst_lower",
    "q_worst_upper",
    "scale",
    "box_counterexample",
    "expected",
    "certificate",
}


@dataclass
class Check:
    """One named check and its result; ``detail`` says what was compared."""

    name: str
    passed: bool
    detail: str = ""


@dataclass
class Result:
    """What ``verify`` found: the document, every check, what no check reads."""

    kind: str  # "certificate" or "min_friction"
    source: str  # what the file was: "certificate", "robust record", "min-friction result"
    verdict: str  # the certificate's verdict, or the minimum friction's status
    claims: str
    grasp: Grasp
    grasp_source: str
    model: dict[str, Any] | None
    model_line: str
    tolerance: float
    checks: list[Check] = field(default_factory=list)
    not_checked: dict[str, str] = field(default_factory=dict)

    @property
    def verified(self) -> bool:
        return bool(self.checks) and all(c.passed for c in self.checks)

    def to_dict(self, args: argparse.Namespace) -> dict[str, Any]:
        return {
            "verified": self.verified,
            "kind": self.kind,
            "source": self.source,
            "verdict": self.verdict,
            "file": args.certificate,
            "grasp_file": args.grasp,
            "claims": self.claims,
            "model": self.model,
            "tolerance": self.tolerance,
            "tol": args.tol,
            "checks": [
                {"name": c.name, "passed": c.passed, "detail": c.detail} for c in self.checks
            ],
            "failed": [c.name for c in self.checks if not c.passed],
            "not_checked": self.not_checked,
        }


def add_parser(subparsers: argparse._SubParsersAction[_Parser]) -> None:
    parser = subparsers.add_parser(
        "verify",
        help="re-check a certificate without a solver (certify --json, robust --json, an "
        "audit's certificates, min-friction --json)",
        description="Re-check every claim of a certificate from its evidence with closed forms "
        "and Qhull only, on the grasp it states or, with GRASP, on that grasp (the certificate "
        "must be about it: contacts, normals, mu, torsion, centre of mass). Exit 0 when every "
        "check passes, 1 when one fails (named in the output), 2 bad input.",
    )
    parser.add_argument(
        "certificate",
        metavar="CERT",
        help="certificate JSON (certify --json, an audit's certificates/grasp-*.json), a "
        "robust --json record or a min-friction --json result; - reads standard input",
    )
    parser.add_argument(
        "grasp",
        nargs="?",
        default=None,
        metavar="GRASP",
        help="the grasp the certificate must be about (grasp JSON, or a batch of one grasp); "
        "default: the grasp the certificate states",
    )
    parser.add_argument(
        "--tol",
        type=float,
        default=None,
        metavar="T",
        help="also require the certificate's tolerance to be at most T (a marginal verdict says "
        "only |q| <= its tolerance); never widens the round-off slack of the checks (default: "
        "the certificate's own tolerance, printed)",
    )
    parser.add_argument(
        "--metric",
        type=_metric_value,
        default=None,
        metavar="{" + ",".join(METRICS) + "}",
        help="the metric the certificate must be of (default: the one it states, printed)",
    )
    parser.add_argument(
        "--torque-scale",
        type=float,
        default=None,
        metavar="LAMBDA",
        help="the torque scale the certificate must be of, compared exactly (default: the one "
        "it states, printed)",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.tol is not None and not (np.isfinite(args.tol) and args.tol > 0):
        raise InvalidArgumentError("tol", f"must be a positive finite number, got {args.tol!r}")
    if args.torque_scale is not None and not (
        np.isfinite(args.torque_scale) and args.torque_scale > 0
    ):
        raise InvalidArgumentError(
            "torque_scale", f"must be a positive finite number, got {args.torque_scale!r}"
        )
    data, text = _read_document(args.certificate)
    given = None if args.grasp is None else _given_grasp(args.grasp)
    if isinstance(data, dict) and "status" in data and "weights" in data:
        result = _verify_min_friction(text, given, args)
    else:
        result = _verify_certificate(data, text, given, args)
    if args.json:
        print(json.dumps(result.to_dict(args), indent=2))
    else:
        _print(result, args)
    return EXIT_OK if result.verified else EXIT_NOT_STABLE


# --- reading -----------------------------------------------------------------------------------


def _read_document(path: str) -> tuple[Any, str]:
    """The JSON document of ``path`` (``-``: standard input) and its text; an audit summary or
    a list of results is refused with what to give instead."""
    if path == "-":
        text, where = sys.stdin.read(), "standard input"
    else:
        text, where = read_text(path, "certificate"), path
    data = parse_json(text, "certificate", where)
    if isinstance(data, list):
        raise InvalidArgumentError(
            "certificate",
            f"{where} is a list of {len(data)} results (min-friction --json on a batch): verify "
            "reads one certificate",
        )
    if isinstance(data, dict) and {"contacts", "normals"} <= set(data):
        raise InvalidArgumentError(
            "certificate",
            f"{where} is a grasp file, not a certificate: give the certificate first "
            "(graspq-verify verify CERT.json GRASP.json)",
        )
    if isinstance(data, dict) and "findings" in data and "grasps" in data:
        raise InvalidArgumentError(
            "certificate",
            f"{where} is an audit's summary (audit.json): verify the certificate files it names "
            "(certificates/grasp-<index>.json)",
        )
    if not isinstance(data, dict):
        raise InvalidArgumentError("certificate", f"{where} must hold a JSON object")
    return data, text


def _given_grasp(path: str) -> Grasp:
    """The grasp of ``GRASP``: a grasp file, or a batch file of exactly one grasp."""
    batch = _read_batch(path, "verify")
    if len(batch) != 1:
        raise InvalidArgumentError(
            "grasp", f"{path} is a batch of {len(batch)} grasps: give the one grasp certified"
        )
    return batch[0]


def _stated_grasp(stored: Any) -> Grasp:
    """The grasp a certificate states (``Grasp.from_dict``), refused naming ``grasp``."""
    if not isinstance(stored, dict):
        raise InvalidArgumentError("grasp", "the certificate's grasp must be a JSON object")
    try:
        return Grasp.from_dict(stored)
    except InvalidArgumentError as exc:
        raise InvalidArgumentError("grasp", f"the certificate's grasp: {exc}") from None


def grasp_difference(stated: Grasp, given: Grasp) -> tuple[str, str] | None:
    """The first field in which ``given`` is not the grasp ``stated`` (``same_grasp``'s
    comparison, field by field), with the largest difference; None when it is the same grasp."""
    if stated.m != given.m:
        return "contacts", f"contacts: {given.m} given, the certificate's grasp has {stated.m}"
    for name, a, b, atol in (
        ("contacts", stated.contacts, given.contacts, 0.0),
        ("normals", stated.normals, given.normals, tol.normal_match),
        ("mu", stated.contact_mu, given.contact_mu, 0.0),
        ("torsion", stated.contact_torsion, given.contact_torsion, 0.0),
        ("center_of_mass", stated.center_of_mass, given.center_of_mass, 0.0),
    ):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        same = np.array_equal(a, b) if atol == 0.0 else np.allclose(a, b, rtol=0.0, atol=atol)
        if not same:
            gap = float(np.max(np.abs(a - b)))
            return name, f"{name}: differs from the certificate's by up to {gap:.6g}"
    return None


# --- checking ----------------------------------------------------------------------------------


def _grasp_checks(
    stated: Grasp, given: Grasp | None, path: str | None
) -> tuple[Grasp, list[Check]]:
    """The grasp the claims are checked on, and the check that it is GRASP's."""
    if given is None:
        return stated, []
    differs = grasp_difference(stated, given)
    name = f"grasp is {path}'s"
    if differs is None:
        return given, [Check(name, True, "contacts, normals, mu, torsion, centre of mass equal")]
    return given, [Check(name, False, differs[1])]


def _model_checks(model: dict[str, Any], args: argparse.Namespace) -> list[Check]:
    checks = []
    if args.metric is not None:
        ok = model["metric"] == args.metric
        checks.append(
            Check(
                "metric is --metric's",
                ok,
                f"metric: the certificate's {model['metric']}, --metric {args.metric}",
            )
        )
    if args.torque_scale is not None:
        ok = float(model["torque_scale"]) == float(args.torque_scale)
        checks.append(
            Check(
                "torque scale is --torque-scale's",
                ok,
                f"torque_scale: the certificate's {model['torque_scale']!r}, --torque-scale "
                f"{args.torque_scale!r}",
            )
        )
    return checks


def _tolerance_check(tolerance: float, args: argparse.Namespace) -> list[Check]:
    if args.tol is None:
        return []
    return [
        Check(
            "tolerance at most --tol",
            bool(tolerance <= args.tol),
            f"tolerance: the certificate's {tolerance:g}, --tol {args.tol:g}",
        )
    ]


def _verify_certificate(
    data: dict[str, Any], text: str, given: Grasp | None, args: argparse.Namespace
) -> Result:
    record = None
    source = "certificate"
    if "certificate" in data:
        record, source = data, "robust record"
        unknown = sorted(set(data) - ROBUST_KEYS)
        if unknown:
            raise InvalidArgumentError(
                unknown[0], f"unknown key in the robust record {args.certificate}"
            )
        if not isinstance(data["certificate"], dict):
            raise InvalidArgumentError("certificate", "the record's certificate must be an object")
        text = json.dumps(data["certificate"])
    cert = Certificate.from_json(text)
    stated = _stated_grasp(cert.grasp)
    g, checks = _grasp_checks(stated, given, args.grasp)
    result = Result(
        kind="certificate",
        source=source,
        verdict=cert.verdict,
        claims=_claims(cert),
        grasp=g,
        grasp_source="the certificate's own" if given is None else str(args.grasp),
        model=dict(cert.model),
        model_line=model_line(g, cert.contact_model),
        tolerance=cert.tolerance,
        checks=checks,
        not_checked=dict(UNCHECKED),
    )
    result.not_checked.update(_unread(cert))
    if checks and not checks[0].passed:  # about another grasp: nothing else is checked on it
        result.not_checked["every other claim"] = "the certificate is about another grasp"
        return result
    result.checks += _model_checks(cert.model, args)
    result.checks += _tolerance_check(cert.tolerance, args)
    result.checks += [Check(name, ok) for name, ok in check_certificate(g, cert).items()]
    if record is not None:
        result.checks += _record_checks(record, cert)
        result.not_checked.update(ROBUST_UNCHECKED)
    return result


def _unread(cert: Certificate) -> dict[str, str]:
    """What the certificate carries that no check reads: the grasp's ``meta`` and evidence keys
    (or robustness claims) unknown to this version."""
    out = {}
    if cert.grasp.get("meta"):
        out["grasp.meta"] = "the grasp's provenance"
    for key in sorted(set(cert.evidence) - EVIDENCE_KEYS):
        out[f"evidence.{key}"] = "unknown evidence: no check reads it"
    robust = cert.evidence.get("robustness")
    if isinstance(robust, dict):
        for key in sorted(set(robust) - ROBUSTNESS_KEYS):
            out[f"evidence.robustness.{key}"] = "unknown claim: no check reads it"
    return out


def _record_checks(record: dict[str, Any], cert: Certificate) -> list[Check]:
    """The robust record's numbers are the ones its certificate proves (what it adds beyond
    them is listed as not checked)."""
    robust = cert.evidence.get("robustness")
    if not isinstance(robust, dict):
        return [Check("robust record: its certificate carries robustness evidence", False)]
    radius = robust.get("radius") if isinstance(robust.get("radius"), dict) else None
    box = robust.get("box") if isinstance(robust.get("box"), dict) else None
    expected: dict[str, Any] = {
        "verdict": cert.verdict,
        "model": cert.model,
        "global_radius": cert.certified_radius,
        # no radius claimed: the record's lower end is 0 (rho* >= 0 needs no evidence)
        "lower": 0.0 if radius is None else radius.get("lower"),
    }
    for key in ("holds", "q_worst_lower", "scale"):
        expected[key] = None if box is None else box.get(key)
    stated = {key: record.get(key) for key in expected}
    record_box = record.get("box")
    for key in ("position", "normal", "friction", "com"):
        expected[f"box {key}"] = None if box is None else box.get(key)
        stated[f"box {key}"] = record_box.get(key) if isinstance(record_box, dict) else None
    checks = []
    for key, value in expected.items():
        ok = _equal(stated[key], value)
        if key == "holds" and value is None and box is not None:
            # a box the attack broke: the record says false, the certificate claims nothing (the
            # counterexample's certificate is not in the record)
            ok = stated[key] in (False, None)
        checks.append(
            Check(
                f"robust record: {key} is its certificate's",
                ok,
                "" if ok else f"{key}: the record's {stated[key]!r}, the certificate's {value!r}",
            )
        )
    return checks


def _equal(a: Any, b: Any) -> bool:
    """JSON values equal (floats exactly: both went through the same ``json.dumps``)."""
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return bool(a == b)


def _verify_min_friction(text: str, given: Grasp | None, args: argparse.Namespace) -> Result:
    if args.metric is not None or args.torque_scale is not None:
        option = "metric" if args.metric is not None else "torque_scale"
        raise InvalidArgumentError(
            option, "a minimum friction does not depend on the metric or the torque scale"
        )
    found = MinFriction.from_json(text)
    stated = _stated_grasp(found.grasp)
    g, checks = _grasp_checks(stated, given, args.grasp)
    upper = "inf" if not np.isfinite(found.upper) else f"{found.upper:.9g}"
    result = Result(
        kind="min_friction",
        source="min-friction result",
        verdict=found.status,
        claims=f"{found.status}: {found.lower:.9g} <= mu* < {upper} (mu_i = s w_i)",
        grasp=g,
        grasp_source="the result's own" if given is None else str(args.grasp),
        model=None,
        model_line=model_line(g, Model("L1", 1.0)).split(", metric")[0]
        + " (the friction is found)",
        tolerance=found.tolerance,
        checks=checks,
        not_checked={"reason": "the sender's sentence", "versions": "the sender's versions"},
    )
    if checks and not checks[0].passed:
        result.not_checked["every other claim"] = "the result is about another grasp"
        return result
    result.checks += _tolerance_check(found.tolerance, args)
    result.checks += [Check(name, ok) for name, ok in check_min_friction(g, found).items()]
    return result


# --- printing ----------------------------------------------------------------------------------


def _claims(cert: Certificate) -> str:
    """What the certificate claims, in words (printed as claimed; the checks say whether)."""
    t = f"{cert.tolerance:g}"
    bracket = f"q in [{cert.q_lower:.9g}, {cert.q_upper:.9g}]"
    words = {
        "stable": f"stable: q >= {cert.q_lower:.9g} > {t}, force closure",
        "unstable": f"unstable: q <= {cert.q_upper:.9g} < -{t}, not force closure (Q = 0)",
        "marginal": f"marginal: |q| <= {t} (Q is 0 to within {t})",
        "undecided": "undecided: no verdict, only the bracket",
    }[cert.verdict]
    out = f"{words}; {bracket}, tolerance {t}"
    if cert.certified_radius > 0:
        out += f"; certified radius {cert.certified_radius:.6g} (Theorem 3.6)"
    return out


def _print(result: Result, args: argparse.Namespace) -> None:
    print(f"{result.source}: {args.certificate}")
    print(f"grasp: {result.grasp_source} ({result.grasp.m} contacts)")
    print(result.model_line)
    noun = "certificate" if result.kind == "certificate" else "result"
    tolerance = f"the {noun}'s {result.tolerance:g}"
    if args.tol is not None:
        tolerance += f", required at most --tol {args.tol:g} (given)"
    print(f"tolerance: {tolerance}; round-off slack of the checks: the library's (tol.check)")
    print(f"claims: {result.claims}")
    passed = sum(c.passed for c in result.checks)
    print(f"checks without a solver: {passed}/{len(result.checks)} passed")
    for c in result.checks:
        detail = f": {c.detail}" if c.detail and not c.passed else ""
        print(f"  [{'ok' if c.passed else 'FAILED'}] {c.name}{detail}")
    print("not checked (no check reads them):")
    for key, why in result.not_checked.items():
        print(f"  {key}: {why}")
    if result.verified:
        print("verified: every claim re-checks")
    else:
        failed = [c.name for c in result.checks if not c.passed]
        print("NOT verified: failed " + "; ".join(failed))
