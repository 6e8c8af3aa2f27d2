"""The JSON Schema shipped with the package (``certify/certificate.schema.json``) describes what
``Certificate.to_json`` and ``MinFriction.to_json`` write and their ``from_json`` read.

Every certificate these tests produce validates (each verdict, soft fingers, Linf, a witness
certificate, robustness evidence, minimum-friction results, a certificate of before 0.2.0), a
malformed one does not, and the schema's fields, required keys and enumerations are the code's:
a new field fails here until the schema has it.  ``jsonschema`` is a test-only dependency (the
``test`` extra); the package never imports it.
"""

from __future__ import annotations

import copy
import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from graspq_verify import Grasp, robustness, sample_grasps
from graspq_verify.certify import (
    EDGES,
    LOWER_KEYS,
    VERDICTS,
    Certificate,
    certificate_schema,
    certify,
    verify_certificate,
    witness_certificate,
)
from graspq_verify.minimum_friction import STATUSES, MinFriction, min_friction
from graspq_verify.model import METRICS

jsonschema = pytest.importorskip("jsonschema")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _validator(kind: str | None = "certificate") -> Any:
    schema = certificate_schema(kind)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _errors(document: Any, kind: str | None = "certificate") -> list[str]:
    return [e.message for e in _validator(kind).iter_errors(document)]


@pytest.fixture(scope="module")
def documents() -> dict[str, dict[str, Any]]:
    """A certificate of every kind the library issues, as JSON (``to_json``), by name."""
    fast = sample_grasps(40, m=3, r=1.0, mu=1.0, seed=11)[0]  # stable, 0.15 s to certify
    unstable = Grasp.load(EXAMPLES / "unstable_top.json")
    pinch = Grasp.load(EXAMPLES / "pinch_marginal.json")
    soft = Grasp(fast.contacts, fast.normals, fast.mu, fast.center_of_mass, 0.05)
    soft_unstable = Grasp(unstable.contacts, unstable.normals, unstable.mu, torsion=0.05)
    certs: dict[str, Certificate] = {
        "stable": certify(fast),
        "unstable": certify(unstable),
        "marginal": certify(pinch),
        "undecided": certify(Grasp.load(EXAMPLES / "three_finger_stable.json"), tol=0.2729),
        "soft stable": certify(soft),
        "soft unstable": certify(soft_unstable),
        "Linf unstable": certify(unstable, metric="Linf"),
        "torque scale": certify(unstable, torque_scale=0.5),
        "robust box": robustness(fast, position=1e-3).certificate,
        "robust unstable": robustness(unstable).certificate,
    }
    witness = witness_certificate(unstable, certs["unstable"].evidence["witness"])
    assert witness is not None
    certs["witness"] = witness
    assert [certs[v].verdict for v in VERDICTS] == list(VERDICTS)
    out = {name: json.loads(c.to_json()) for name, c in certs.items()}
    # a lower bound from the inscribed pyramids (as certify states it when they do better)
    edges = copy.deepcopy(out["stable"])
    edges["evidence"].update(dict.fromkeys(LOWER_KEYS), lower_edges=8)
    out["lower edges"] = edges
    # before 0.2.0: no width, converged or model
    old = copy.deepcopy(out["unstable"])
    for key in ("width", "converged", "model"):
        del old[key]
    out["before 0.2.0"] = old
    return out


@pytest.fixture(scope="module")
def min_frictions() -> dict[str, dict[str, Any]]:
    """Minimum-friction results: bracketed (a witness and internal forces), infinite (two hard
    contacts), soft fingers."""
    fast = sample_grasps(40, m=3, r=1.0, mu=1.0, seed=11)[0]
    pinch = Grasp.load(EXAMPLES / "pinch_marginal.json")
    soft = Grasp(fast.contacts, fast.normals, fast.mu, fast.center_of_mass, 0.05)
    found = {"bracketed": min_friction(fast), "infinite": min_friction(pinch)}
    found["soft"] = min_friction(soft)
    assert found["bracketed"].status == "bracketed" and found["infinite"].status == "infinite"
    return {name: json.loads(r.to_json()) for name, r in found.items()}


# --- the schema is valid, shipped, and the code's ----------------------------------------------


def test_schema_is_a_valid_draft_2020_12_schema() -> None:
    for kind in (None, "certificate", "min_friction"):
        _validator(kind)


def test_schema_ships_with_the_package() -> None:
    """The file is package data (pyproject) and loads through importlib.resources."""
    text = (ROOT / "pyproject.toml").read_text()  # tomllib is Python >= 3.11
    (data,) = re.findall(r"^graspq_verify = \[(.*)\]$", text, flags=re.M)
    assert '"certify/certificate.schema.json"' in data
    (test,) = re.findall(r"^test = \[(.*)\]$", text, flags=re.M)
    assert re.search(r'"jsonschema>=[0-9.]+"', test)
    assert certificate_schema()["$defs"]["certificate"]["title"] == "Certificate"


def test_the_package_never_imports_jsonschema() -> None:
    code = (
        "import sys, graspq_verify.cli;"
        "from graspq_verify.certify import certificate_schema;"
        "certificate_schema();"
        "assert 'jsonschema' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    for path in (ROOT / "graspq_verify").rglob("*.py"):
        assert "import jsonschema" not in path.read_text(), path


def test_fields_required_keys_and_enumerations_are_the_codes() -> None:
    defs = certificate_schema()["$defs"]
    cert, found = defs["certificate"], defs["min_friction"]
    assert set(cert["properties"]) == set(Certificate.__dataclass_fields__)
    optional = {"versions", "width", "converged", "model"}  # from_json: absent is allowed
    assert set(cert["required"]) == set(Certificate.__dataclass_fields__) - optional
    assert set(found["properties"]) == set(MinFriction.__dataclass_fields__)
    assert set(found["required"]) == set(MinFriction.__dataclass_fields__) - {"steps", "versions"}
    assert cert["properties"]["verdict"]["enum"] == list(VERDICTS)
    assert found["properties"]["status"]["enum"] == list(STATUSES)
    assert defs["model"]["properties"]["metric"]["enum"] == list(METRICS)
    evidence = defs["evidence"]["properties"]
    assert set(LOWER_KEYS) <= set(evidence)
    assert evidence["lower_edges"]["anyOf"][0]["enum"] == list(EDGES)
    assert set(defs["grasp"]["properties"]) == {*Grasp.__dataclass_fields__} | {"meta"} - {"m"}


# --- every certificate validates; malformed ones do not ------------------------------------------


@pytest.mark.parametrize(
    "name",
    [
        "stable",
        "unstable",
        "marginal",
        "undecided",
        "soft stable",
        "soft unstable",
        "Linf unstable",
        "torque scale",
        "robust box",
        "robust unstable",
        "witness",
        "lower edges",
        "before 0.2.0",
    ],
)
def test_every_certificate_validates(documents, name) -> None:
    """Against the certificate's definition and the schema's root (either document); and it
    is what ``from_json`` reads back (the same JSON again)."""
    doc = documents[name]
    assert _errors(doc) == []
    assert _errors(doc, None) == []
    assert _errors(doc, "min_friction") != []
    again = json.loads(Certificate.from_json(json.dumps(doc)).to_json())
    assert _errors(again) == []
    if name != "before 0.2.0":  # from_json fills in width, converged and the model
        assert again == doc


def test_robust_evidence_is_described(documents) -> None:
    robust = documents["robust box"]["evidence"]["robustness"]
    assert {"radius", "box"} <= set(robust)
    assert "witness" in documents["robust unstable"]["evidence"]["robustness"]["radius"]


def test_the_schema_describes_certificates_that_verify(documents) -> None:
    for name in ("stable", "robust box", "soft unstable"):
        cert = Certificate.from_json(json.dumps(documents[name]))
        assert verify_certificate(Grasp.from_dict(cert.grasp), cert)


@pytest.mark.parametrize("name", ["bracketed", "infinite", "soft"])
def test_every_min_friction_result_validates(min_frictions, name) -> None:
    doc = min_frictions[name]
    assert _errors(doc, "min_friction") == []
    assert _errors(doc, None) == []
    assert _errors(doc, "certificate") != []
    assert json.loads(MinFriction.from_json(json.dumps(doc)).to_json()) == doc


def _set(path: str, value: Any) -> Any:
    def change(doc: dict[str, Any]) -> None:
        *keys, last = path.split(".")
        for key in keys:
            doc = doc[key]
        if value is _DELETE:
            del doc[last]
        else:
            doc[last] = value

    return change


_DELETE = object()

#: A malformed certificate -> True when ``from_json`` refuses it too (structure it reads); the
#: others it reads and the checks then fail (evidence), or it ignores (an unknown evidence key).
MALFORMED = {
    "no verdict": (_set("verdict", _DELETE), True),
    "verdict great": (_set("verdict", "great"), True),
    "q_lower a string": (_set("q_lower", "high"), True),
    "q_upper a bool": (_set("q_upper", True), True),
    "tolerance 0": (_set("tolerance", 0.0), True),
    "converged a number": (_set("converged", 1), True),
    "an unknown key": (_set("extra", 1), True),
    "quality_lower key": (_set("quality_lower.four", 0.1), True),
    "model metric L2": (_set("model.metric", "L2"), True),
    "model without torque scale": (_set("model.torque_scale", _DELETE), True),
    "grasp centre_of_mass": (_set("grasp.centre_of_mass", [0, 0, 0]), False),
    "grasp without normals": (_set("grasp.normals", _DELETE), False),
    "grasp mu 0": (_set("grasp.mu", 0.0), False),
    "direction of 5": (_set("evidence.upper_direction", [1, 0, 0, 0, 0]), False),
    "forces of 2": (_set("evidence.internal_forces", [[1, 0], [0, 1], [1, 1]]), False),
    "negative contact": (_set("evidence.inner_contact", [-1] * 7), False),
    "lower_edges 6": (_set("evidence.lower_edges", 6), False),
    "unknown evidence": (_set("evidence.proof", "trust me"), False),
    "evidence a list": (_set("evidence", [1]), True),
    "negative radius": (_set("certified_radius", -1.0), False),
}


@pytest.mark.parametrize("name", sorted(MALFORMED))
def test_malformed_certificates_do_not_validate(documents, name) -> None:
    change, refused = MALFORMED[name]
    doc = copy.deepcopy(documents["stable"])
    change(doc)
    assert _errors(doc) != [], name
    assert _errors(doc, None) != []
    if refused:
        with pytest.raises(ValueError):
            Certificate.from_json(json.dumps(doc))


@pytest.mark.parametrize(
    ("path", "value"),
    [
        ("evidence.robustness.box.normal", 4.0),  # at least pi
        ("evidence.robustness.box.friction", 1.0),  # all friction lost
        ("evidence.robustness.box.position", -1e-3),  # shrinks the box
        ("evidence.robustness.box.holds", "yes"),
        ("evidence.robustness.radius.weights", [1.0, 0.0, 1.0]),
        ("evidence.robustness.radius.atoms.contact", [0.5]),
        ("evidence.robustness.extra", {}),
    ],
)
def test_malformed_robustness_does_not_validate(documents, path, value) -> None:
    doc = copy.deepcopy(documents["robust box"])
    _set(path, value)(doc)
    assert _errors(doc) != []


@pytest.mark.parametrize(
    ("path", "value"),
    [
        ("status", "done"),
        ("tolerance", None),
        ("weights", []),
        ("evidence.torque_scale", _DELETE),
        ("evidence.witness", {"anchor": 0}),
        ("steps", -1),
    ],
)
def test_malformed_min_friction_does_not_validate(min_frictions, path, value) -> None:
    doc = copy.deepcopy(min_frictions["bracketed"])
    _set(path, value)(doc)
    assert _errors(doc, "min_friction") != []
    assert _errors(doc, None) != []


def test_unknown_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="kind"):
        certificate_schema("grasp")
