"""The audit: impossible claims are found, and every one is refuted by a certificate that re-checks.

Soundness (no false alarm) is checked on the project's own values (thousands of D(2) grasps and
the adversarial strategies) and on every flagged claim (its certificate verifies and contradicts
the claim by more than tol, also after a JSON round trip).  Completeness is checked against an
independent truth (the SOCP distance and the circumscribed Q_20^+), not against the audit's own
certificates, and the triaged audit against the naive one (every grasp certified).
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspq_verify as gv
from graspq_verify import Certificate, Grasp, GraspBatch, InvalidArgumentError, socp
from graspq_verify.audit import (
    CONVENTIONS,
    Convention,
    MissingExtraError,
    audit,
    audit_callable,
    read_claims,
    write_claims,
    write_report,
)
from graspq_verify.audit import strategies as adversarial
from graspq_verify.cli import main

from .strategies import examples, grasps, inward_batch

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-6


def _implementations():
    spec = importlib.util.spec_from_file_location(
        "audit_implementations", ROOT / "examples" / "audit" / "implementations.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


IMPL = _implementations()


def _values(fn, batch: GraspBatch) -> np.ndarray:
    return np.array([fn(g.contacts, g.normals, float(g.mu), g.center_of_mass) for g in batch])


def _assert_findings_hold(result) -> None:
    """Every impossible claim has a finding whose certificate re-checks, also from its JSON, and
    contradicts the claim by more than tol."""
    assert len(result.findings) == int(result.impossible.sum())
    for f in result.findings:
        assert result.kind[f.index] == "impossible"
        assert f.check() and f.contradiction() > result.tol
        cert = Certificate.from_json(f.certificate.to_json())
        assert gv.verify_certificate(Grasp.from_dict(cert.grasp), cert, tol=result.tol)
        if f.rule == "above":
            assert f.claimed - cert.Q_upper > result.tol
        elif f.rule == "force_closure":
            assert cert.q_upper < -result.tol


@pytest.fixture(scope="module")
def d2() -> GraspBatch:
    return gv.sample_grasps(2000, m=3, r=2.0, mu=1.0, seed=11)


# --- the project's own values: never impossible --------------------------------------------


def test_project_values_on_d2_are_never_impossible(d2) -> None:
    q8 = gv.evaluate(d2, 8).values  # the naive Q_8^-, by the pipeline
    plain = audit(d2, q8)
    assert plain.counts["impossible"] == 0 and plain.counts["undetermined"] == 0
    stated = audit(d2, q8, edges=8)
    assert stated.counts == {
        "impossible": 0,
        "inconsistent": 0,
        "undetermined": 0,
        "consistent": 2000,
    }
    # triage alone decided them: no grasp needed a certificate
    assert not stated.certificates and np.all(stated.stage != "certificate")
    stable = inward_batch(150, mu=1.0, seed=4)
    q = gv.quality_lower(stable, 8)
    assert np.sum(q > 0) > 60
    assert audit(stable, q, edges=8).counts["consistent"] == 150
    # Q_20^- claimed with no edges stated: at most Q, never impossible
    few = stable.subset(np.flatnonzero(q > 0)[:30])
    assert audit(few, gv.quality_lower(few, 20)).counts["impossible"] == 0
    # found by review: the project's signed Q_8^- is the smallest facet offset, not -dist(0, S):
    # under graspq (a negative value reads as "not force closure") it is never impossible; under
    # signed, which promises -dist, the audit may flag it, and every such finding re-checks
    some = d2.subset(slice(0, 200))
    signed = gv.quality_lower(some, 8, signed=True)
    assert np.sum(signed < 0) > 50
    for edges in (None, 8):
        assert audit(some, signed, edges=edges).counts["impossible"] == 0
    strict = audit(some, signed, convention="signed")
    assert all(f.check(1e-6) for f in strict.findings)


@settings(max_examples=examples(25))
@given(adversarial.any_grasp(tuple(adversarial.STRATEGIES)))
def test_project_values_on_adversarial_grasps_are_never_impossible(g) -> None:
    q8 = gv.quality_lower(g, 8)
    assert audit(g, [q8]).kind[0] != "impossible"
    assert audit(g, [q8], edges=8).kind[0] == "consistent"


@settings(max_examples=examples(30))
@given(grasps(), st.floats(-0.5, 0.5))
def test_a_claim_flagged_impossible_is_refuted_by_a_certificate(g, delta) -> None:
    """Claims around Q_8^-: at or below it never impossible; anything flagged re-checks."""
    q8 = gv.quality_lower(g, 8)
    claim = max(0.0, q8 + delta)
    result = audit(g, [claim], edges=8)
    _assert_findings_hold(result)
    if delta <= 0:
        assert result.rule[0] != "above"


# --- flawed implementations: every wrong claim is found -------------------------------------


def _independently_wrong(batch: GraspBatch, claims: np.ndarray) -> np.ndarray:
    """Claims above Q by more than 2 tol, by the SOCP distance (q < 0, so Q = 0) or the
    circumscribed Q_20^+ >= Q: a truth that is not the audit's certificates."""
    wrong = np.zeros(len(batch), dtype=bool)
    for i in np.flatnonzero(claims > 2 * TOL):
        g = batch[int(i)]
        dist = socp.distance_to_wrench_set(g).value
        if dist is not None and dist > 1e-7:
            wrong[i] = True
        elif claims[i] > gv.quality_outer(g, 20) + 2 * TOL:
            wrong[i] = True
    return wrong


def _near_critical_batch(n: int, seed: int) -> GraspBatch:
    """Contacts on rays of a plane, normals tilted out of it by alpha: force closure iff mu >
    tan(alpha).  The rays are at multiples of pi / 4, where the paper's 8-gon has a vertex in the
    critical direction, so its polytope misses the origin by about as little as S does."""
    rng = np.random.default_rng(seed)
    rays = [[0, 3, 5], [0, 2, 5], [0, 3, 6], [1, 4, 6]]
    out_c, out_n, out_mu = [], [], []
    for k in range(n):
        phi = np.pi / 4 * np.array(rays[k % len(rays)], dtype=float)
        alpha = rng.uniform(0.2, 1.1)
        u = np.stack([np.cos(phi), np.sin(phi), np.zeros(3)], axis=-1)
        out_c.append(rng.uniform(0.3, 2.0, (3, 1)) * u + rng.uniform(-1, 1, 3))
        out_n.append(-np.cos(alpha) * u + np.sin(alpha) * np.array([0.0, 0.0, 1.0]))
        side = -1.0 if k % 2 == 0 else 1.0
        out_mu.append(np.tan(alpha) * (1 + side * 10.0 ** -rng.uniform(3, 5)))
    return GraspBatch(np.array(out_c), np.array(out_n), np.array(out_mu))


def _joined(parts: list[GraspBatch]) -> GraspBatch:
    """One batch of the grasps of ``parts`` in order (each part's friction broadcast)."""
    return GraspBatch(
        np.concatenate([p.contacts for p in parts]),
        np.concatenate([p.normals for p in parts]),
        np.concatenate([np.broadcast_to(p.mu, (len(p),)) for p in parts]),
    )


@pytest.mark.parametrize("name", sorted(IMPL.FLAWED))
def test_every_wrong_claim_of_a_flawed_function_is_found(name) -> None:
    fn = IMPL.FLAWED[name]
    parts = [gv.sample_grasps(150, seed=21), _near_critical_batch(40, seed=22)]
    if name == "joggled_qhull":  # its error is 1e-10 of the wrench scale: in other units
        parts = [gv.sample_grasps(150, seed=21, r=2e5)]
    batch = _joined(parts)
    claims = _values(fn, batch)
    result = audit(batch, claims)
    _assert_findings_hold(result)
    wrong = _independently_wrong(batch, claims)
    assert wrong.sum() > 0
    for i in np.flatnonzero(wrong):
        cert = result.certificates[int(i)]
        assert result.kind[i] == "impossible" or (
            result.kind[i] == "undetermined" and not cert.converged
        ), result.reason[i]
    # and nothing is flagged where the claim is at most Q_20^- (<= Q)
    flagged = np.flatnonzero(result.impossible)
    q20 = gv.evaluate(batch.subset(flagged), 20).values
    assert np.all(claims[flagged] > q20 + TOL)


def test_the_triaged_audit_equals_the_naive_one() -> None:
    """Certifying every grasp (the naive baseline) classifies every claim the same way."""
    n = 50
    batch = gv.sample_grasps(n, seed=31)
    q8 = gv.quality_lower(batch, 8)
    signed = np.abs(gv.quality_lower(batch, 8, signed=True))
    rng = np.random.default_rng(0)
    claims = np.where(rng.random(n) < 0.5, q8, signed) + np.where(
        rng.random(n) < 0.2, rng.uniform(0, 0.05, n), 0.0
    )
    fc = rng.random(n) < 0.3
    for edges in (None, 8):
        fast = audit(batch, claims, fc, edges=edges)
        naive = audit(batch, claims, fc, edges=edges, certify_all=True)
        assert list(fast.kind) == list(naive.kind)
        assert len(naive.certificates) == n and len(fast.certificates) < n
        _assert_findings_hold(fast)


def test_the_audits_certificates_are_those_of_certify_without_classical_values() -> None:
    """Each certificate the audit issues (``certify_all``: none from a witness alone) has the
    bracket (to the last bit), verdict and evidence of ``certify(g)``, and states no ``Q_l^-``
    where its bracket closed and no witness proves them 0 (the Qhull calls saved)."""
    parts = [gv.sample_grasps(20, seed=32), inward_batch(10, mu=1.0, noise=0.2, seed=33)]
    batch = _joined(parts)
    q8 = gv.quality_lower(batch, 8)
    result = audit(batch, q8 + 0.01, certify_all=True)
    assert len(result.certificates) == len(batch)
    assert {"stable", "unstable"} <= {c.verdict for c in result.certificates.values()}
    closed = [i for i, c in result.certificates.items() if c.converged and c.verdict == "stable"]
    assert closed  # the Qhull calls are saved on these: not a vacuous check below
    for i, cert in result.certificates.items():
        full = gv.certify(batch[i], TOL)
        assert (cert.q_lower, cert.q_upper, cert.verdict) == (
            full.q_lower,
            full.q_upper,
            full.verdict,
        )
        assert cert.evidence == full.evidence
        assert gv.verify_certificate(batch[i], cert, tol=TOL)
        if cert.converged and cert.verdict == "stable":
            assert all(np.isnan(v) for v in cert.quality_lower.values())
            assert all(v >= 0 for v in full.quality_lower.values())


# --- the rules ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def examples_grasps() -> dict[str, Grasp]:
    """The marginal and unstable examples, and a robust grasp that certifies in 0.1 s
    (``Q_8^- = 0.34``; the three-finger example takes 2 s)."""
    names = ("pinch_marginal", "unstable_top")
    found = {name: Grasp.load(ROOT / "examples" / f"{name}.json") for name in names}
    found["robust"] = inward_batch(300, mu=1.0, noise=0.2, seed=4)[0]
    return found


def test_force_closure_claims(examples_grasps) -> None:
    g = examples_grasps
    batch = GraspBatch.from_grasps([g["robust"], g["unstable_top"]])
    result = audit(batch, None, [True, True])
    assert list(result.kind) == ["consistent", "impossible"]
    assert result.findings[0].rule == "force_closure" and result.findings[0].check()
    # a pinch: |q| <= tol cannot refute 0 < q <= tol
    pinch = audit(g["pinch_marginal"], None, [True])
    assert pinch.kind[0] == "undetermined" and pinch.rule[0] == "force_closure"
    assert audit(g["pinch_marginal"], [5e-6]).kind[0] == "impossible"
    assert audit(g["pinch_marginal"], [5e-7]).kind[0] == "consistent"
    # not force closure: conservative without edges, impossible with them on a robust grasp
    assert audit(g["robust"], None, [False]).kind[0] == "consistent"
    strict = audit(g["robust"], None, [False], edges=8)
    assert strict.kind[0] == "impossible" and strict.rule[0] == "not_force_closure"


def test_the_discretisation_rules(examples_grasps) -> None:
    g = examples_grasps["robust"]
    cert = gv.certify(g)
    q8, err = gv.quality_lower(g, 8), float(gv.error_bounds(g.as_batch(), gv.Model(), 8)[0])
    assert cert.Q_lower - err > 0.05
    low = 0.5 * (cert.Q_lower - err)  # below what any inscribed 8-edge discretisation gives
    other = q8 + 0.5 * (cert.Q_lower - q8)  # allowed to another rotation, not the paper's
    claims = [low, other, q8, cert.Q_upper + 1e-3]
    four = GraspBatch.from_grasps([g] * 4)
    result = audit(four, claims, edges=8)
    assert list(result.kind) == ["impossible", "inconsistent", "consistent", "impossible"]
    assert list(result.rule) == ["below", "discretisation", "", "above"]
    _assert_findings_hold(result)
    assert list(audit(four, claims).kind) == ["consistent"] * 3 + ["impossible"]
    # an explicit edge array: the paper's edges give the paper's value
    forces = gv.friction_edges(g.normals[None], np.array([g.mu]), 8)[0]
    explicit = audit(four[:2], [q8, q8 + 1e-3], edges=forces)
    assert list(explicit.kind) == ["consistent", "inconsistent"]
    assert explicit.edges == "explicit"


def test_sentinels_and_conventions(examples_grasps) -> None:
    stable, bad = examples_grasps["robust"], examples_grasps["unstable_top"]
    batch = GraspBatch.from_grasps([stable, bad])
    q8 = gv.quality_lower(stable, 8)
    graspit = audit(batch, [q8, -1.0], convention=Convention("g", negative="not_fc"))
    assert list(graspit.kind) == ["consistent", "consistent"]
    # Dex-Net: outward normals (flipped here) and 0 for not force closure, never negative
    outward = GraspBatch(batch.contacts, -batch.normals, batch.mu)
    dexnet = audit(outward, [q8, 0.0], convention="dexnet")
    assert list(dexnet.kind) == ["consistent", "consistent"]
    assert audit(outward, [q8, 0.0], convention="graspq", edges=8).kind[0] in (
        "inconsistent",
        "impossible",
    )
    with pytest.raises(InvalidArgumentError, match="claimed_q: row 1 .*never returns a negative"):
        audit(outward, [q8, -1.0], convention="dexnet")
    # signed: the certified q is consistent; -1 is below q - Err(8) for an unstable grasp
    cert = gv.certify(bad)
    q = 0.5 * (cert.q_lower + cert.q_upper)
    assert audit(bad, [q], convention="signed").kind[0] == "consistent"
    assert audit(bad, [q + 1e-3], convention="signed").kind[0] == "impossible"
    assert audit(bad, [q - 0.5], convention="signed").kind[0] == "consistent"
    low = audit(bad, [q - 0.5], convention="signed", edges=8)
    assert low.kind[0] == "impossible" and low.rule[0] == "below"
    _assert_findings_hold(low)
    assert set(CONVENTIONS) == {"graspq", "signed", "dexnet", "graspit"}


def test_torque_scales_per_grasp_and_by_rule(examples_grasps) -> None:
    g = examples_grasps["robust"]
    stable = Grasp(2.0 * g.contacts, g.normals, g.mu)  # r_max = 2
    batch = GraspBatch.from_grasps([stable, examples_grasps["unstable_top"], stable])
    r = gv.contact_radius(batch)
    scales = 1.0 / r
    values = np.array(
        [gv.quality_lower(batch[i], 8, torque_scale=float(scales[i])) for i in range(3)]
    )
    result = audit(batch, values, edges=8, torque_scale="contact_radius")
    assert list(result.kind) == ["consistent"] * 3
    assert np.allclose(result.torque_scale, scales)
    # graspit reads the scale it is given (GraspIt's is the object's: tests/test_conventions.py)
    graspit = audit(batch, values, edges=8, convention="graspit", torque_scale=scales)
    assert list(graspit.kind) == ["consistent"] * 3
    with pytest.raises(InvalidArgumentError, match="torque_scale: convention 'graspit' needs"):
        audit(batch, values, edges=8, convention="graspit")
    with pytest.raises(InvalidArgumentError, match="write 'contact_radius'"):
        audit(batch, values, edges=8, torque_scale="max_radius")
    # read unscaled, the scaled value is another grasp's
    assert audit(batch, values, edges=8).kind[0] in ("inconsistent", "impossible")
    per_grasp = audit(batch, values + [0, 0.5, 0], torque_scale=scales)
    assert list(per_grasp.kind) == ["consistent", "impossible", "consistent"]
    _assert_findings_hold(per_grasp)
    assert per_grasp.findings[0].certificate.model["torque_scale"] == pytest.approx(scales[1])


def test_linf_claims(examples_grasps) -> None:
    g = examples_grasps["robust"]
    q = gv.quality_lower(g, 8, metric="Linf")
    assert q > gv.quality_lower(g, 8)
    assert audit(g, [q], metric="Linf", edges=8).kind[0] == "consistent"
    assert audit(g, [q], edges=8).kind[0] in (
        "inconsistent",
        "impossible",
    )  # an Linf value read as L1


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"claimed_q": [0.1, np.nan, 0.2]}, "claimed_q"),
        ({"claimed_q": [0.1, 0.2]}, "claimed_q"),
        ({"claimed_q": [0.1, np.inf, 0.0]}, "claimed_q"),
        ({"claimed_q": None, "claimed_fc": [1, 2, 0]}, "claimed_fc"),
        ({"claimed_q": None}, "claimed_q"),
        ({"claimed_q": [0, 0, 0], "torque_scale": [1.0, -1.0, 1.0]}, "torque_scale"),
        ({"claimed_q": [0, 0, 0], "torque_scale": "nonsense"}, "torque_scale"),
        ({"claimed_q": [0, 0, 0], "edges": 2}, "edges"),
        ({"claimed_q": [0, 0, 0], "edges": np.zeros((4, 5, 3))}, "edges"),
        ({"claimed_q": [0, 0, 0], "convention": "klampt"}, "convention"),
        ({"claimed_q": [0, 0, 0], "metric": "L2"}, "metric"),
        ({"claimed_q": [0, 0, 0], "tol": 0.0}, "tol"),
    ],
)
def test_bad_arguments_name_their_field(kwargs, field) -> None:
    batch = gv.sample_grasps(3, seed=1)
    with pytest.raises(InvalidArgumentError) as info:
        audit(batch, **kwargs)
    assert info.value.field == field
    if "row" in str(info.value):
        assert str(info.value).startswith(f"{field}: row 1 ")


# --- claims files and the command line ------------------------------------------------------


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_claims_files_round_trip(tmp_path, suffix) -> None:
    batch = GraspBatch(
        gv.sample_grasps(5, seed=2).contacts,
        gv.sample_grasps(5, seed=2).normals,
        np.linspace(0.5, 1.0, 5),
        np.ones((5, 3)),
    )
    path = tmp_path / f"claims{suffix}"
    ids = [f"grasp-{i}" for i in range(5)]
    write_claims(
        path, batch, [0.0, 0.1, -1.0, 0.2, 0.0], [True, False, False, True, False], ids=ids
    )
    claims = read_claims(path)
    assert np.array_equal(claims.batch.contacts, batch.contacts)
    assert np.allclose(claims.batch.normals, batch.normals, atol=1e-15)
    assert np.array_equal(claims.batch.mu, batch.mu)
    assert np.array_equal(claims.batch.center_of_mass, batch.center_of_mass)
    assert list(claims.claimed_q) == [0.0, 0.1, -1.0, 0.2, 0.0]
    assert list(claims.claimed_fc) == [True, False, False, True, False]
    assert claims.ids == ids


def _csv(tmp_path, drop: str | None = None, cell: tuple[str, int, str] | None = None) -> Path:
    path = tmp_path / "c.csv"
    write_claims(path, gv.sample_grasps(4, seed=3), [0.0, 0.0, 0.0, 0.0])
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    if cell is not None:
        name, row, text = cell
        rows[row][header.index(name)] = text
    if drop is not None:
        k = header.index(drop)
        header.pop(k)
        for row in rows:
            row.pop(k)
    path.write_text("\n".join([",".join(header)] + [",".join(r) for r in rows]) + "\n")
    return path


@pytest.mark.parametrize(
    ("drop", "cell", "field", "words"),
    [
        ("claimed_q", None, "claimed_q", "missing"),
        ("c1_y", None, "c1_y", "missing"),
        ("mu", None, "mu", "missing"),
        # a row is named by its line in the file (the header is line 1): data row 2 is line 4
        (None, ("claimed_q", 2, "nan"), "claimed_q", "line 4 is nan"),
        (None, ("claimed_q", 1, ""), "claimed_q", "line 3 is empty"),
        (None, ("n0_x", 3, "abc"), "n0_x", "line 5 is 'abc'"),
    ],
)
def test_bad_claims_files_name_the_column(tmp_path, capsys, drop, cell, field, words) -> None:
    path = _csv(tmp_path, drop, cell)
    with pytest.raises(InvalidArgumentError) as info:
        read_claims(path)
    assert info.value.field == field and words in str(info.value)
    assert main(["audit", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err and "Traceback" not in err


def test_bad_npz_claims_name_the_key(tmp_path) -> None:
    batch = gv.sample_grasps(4, seed=3)
    path = tmp_path / "c.npz"
    np.savez(path, contacts=batch.contacts, normals=batch.normals, mu=1.0, claimed_q=np.zeros(3))
    with pytest.raises(InvalidArgumentError, match="claimed_q: has 3 values for 4 grasps"):
        read_claims(path)
    np.savez(path, contacts=batch.contacts, mu=1.0, claimed_q=np.zeros(4))
    with pytest.raises(InvalidArgumentError, match="^normals: missing"):
        read_claims(path)
    with pytest.raises(InvalidArgumentError, match="^file:"):
        read_claims(tmp_path / "c.txt")


def test_cli_writes_the_report_and_one_certificate_per_impossible_claim(tmp_path, capsys) -> None:
    batch = gv.sample_grasps(40, seed=41)
    claims = np.abs(gv.quality_lower(batch, 8, signed=True))
    path = tmp_path / "flawed.npz"
    write_claims(path, batch, claims, edges=8)
    out = tmp_path / "report"
    assert main(["audit", str(path), "--out", str(out), "--json", "--workers", "1"]) == 1
    summary = json.loads(capsys.readouterr().out)
    result = audit(batch, claims, edges=8)
    assert summary["counts"] == result.counts and summary["edges"] == 8
    files = sorted((out / "certificates").glob("*.json"))
    assert len(files) == result.counts["impossible"] > 0
    data = json.loads((out / "audit.json").read_text())
    assert len(data["grasps"]) == 40 and len(data["findings"]) == len(files)
    for record in data["findings"]:
        cert = Certificate.from_json((out / record["certificate"]).read_text())
        g = Grasp.from_dict(cert.grasp)
        assert np.array_equal(g.contacts, batch[record["index"]].contacts)
        assert gv.verify_certificate(g, cert, tol=TOL)
        assert record["claimed"] - cert.Q_upper > TOL
    for name in ("index.html", "report.md", "claimed_vs_certified.png"):
        assert (out / name).stat().st_size > 0
    assert "impossible" in (out / "report.md").read_text()
    honest = tmp_path / "honest.csv"
    write_claims(honest, batch, gv.quality_lower(batch, 8))
    assert main(["audit", str(honest), "--edges", "8"]) == 0
    assert "consistent 40" in capsys.readouterr().out
    assert (tmp_path / "honest-audit" / "index.html").exists()
    outward = tmp_path / "dexnet.csv"
    flipped = GraspBatch(batch.contacts, -batch.normals, batch.mu)
    write_claims(outward, flipped, gv.quality_lower(batch, 8))
    assert main(["audit", str(outward), "--convention", "dexnet", "--edges", "8"]) == 0
    capsys.readouterr()
    code = main(["audit", str(outward), "--normals", "inward", "--edges", "8", "--json"])
    misread = json.loads(capsys.readouterr().out)["counts"]  # outward normals read as inward
    assert misread["inconsistent"] + misread["impossible"] > 0
    assert code == (1 if misread["impossible"] else 0)


def test_write_report_without_findings(tmp_path) -> None:
    batch = gv.sample_grasps(10, seed=5)
    paths = write_report(audit(batch, np.zeros(10)), tmp_path)
    assert paths["html"].read_text().startswith("<!DOCTYPE html>")
    assert not list((tmp_path / "certificates").iterdir())


# --- audit_callable ---------------------------------------------------------------------------


def _assert_violations_hold(report) -> None:
    for v in report.violations:
        assert v.certificates, v.property
        if v.kind == "impossible":
            assert v.finding is not None and v.finding.check()


@pytest.mark.parametrize(
    ("name", "strategy"),
    [
        ("signed_magnitude", "generic"),
        ("minnorm_inside", "near_critical"),
        ("joggled_qhull", "units"),
    ],
)
def test_audit_callable_finds_each_flaw(name, strategy) -> None:
    report = audit_callable(
        IMPL.FLAWED[name],
        n=examples(40),
        seed=0,
        edges=8,
        strategies=[strategy],
        invariances=[],
        shrink_seconds=5.0,
    )
    assert not report.passed and report.violated() == [f"sound on {strategy}"]
    (v,) = report.violations
    assert v.kind == "impossible"
    _assert_violations_hold(report)


def test_audit_callable_passes_the_clean_function() -> None:
    report = audit_callable(IMPL.project_quality, n=examples(5), seed=1, edges=8)
    assert report.passed, [v.message for v in report.violations]
    assert set(report.examples) == set(report.properties) and len(report.properties) == 13


def test_audit_callable_reports_crashes_nans_and_broken_invariances() -> None:
    def crashes(contacts, normals, mu, center_of_mass):
        if contacts.shape[0] > 3:
            raise ZeroDivisionError("four fingers")
        return 0.0

    def nan(contacts, normals, mu, center_of_mass):
        return float("nan")

    def ignores_com(contacts, normals, mu, center_of_mass):  # torques about the origin
        return gv.quality_lower(Grasp(contacts, normals, mu), 8)

    quick = {"shrink_seconds": 3.0}
    report = audit_callable(crashes, n=20, strategies=["generic"], invariances=[], **quick)
    (v,) = report.violations
    assert v.kind == "raised" and "ZeroDivisionError: four fingers" in v.message
    assert v.grasp.m == 4 and v.certificates
    report = audit_callable(nan, n=5, strategies=["pinch"], invariances=["translation"], **quick)
    assert [v.kind for v in report.violations] == ["not a number", "not a number"]
    report = audit_callable(ignores_com, n=20, strategies=[], invariances=["translation"], **quick)
    (v,) = report.violations
    assert v.kind == "invariance" and v.other is not None and len(v.certificates) == 2
    assert abs(v.value - v.other_value) > TOL


def test_audit_callable_is_seeded() -> None:
    runs = [
        audit_callable(
            IMPL.signed_magnitude, n=8, seed=7, strategies=["inward"], invariances=[]
        ).violations[0]
        for _ in range(2)
    ]
    assert np.array_equal(runs[0].grasp.contacts, runs[1].grasp.contacts)
    assert runs[0].value == runs[1].value


def test_audit_callable_needs_hypothesis_only_when_called(monkeypatch) -> None:
    code = (
        "import sys; sys.modules['hypothesis'] = None\n"
        "import graspq_verify.audit as a\n"
        "try:\n    a.audit_callable(lambda *x: 0.0)\n"
        "except a.MissingExtraError as e:\n    print('extra:', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert 'pip install "graspq-verify[audit]"' in out.stdout
    assert issubclass(MissingExtraError, ImportError)


def test_bounds_say_where_they_come_from(d2) -> None:
    """Found by review: triage estimates were labelled as proven.  ``bounds_from`` is
    ``certificate`` exactly where a certificate was issued, and every finding has one."""
    some = d2.subset(slice(0, 60))
    q8 = gv.quality_lower(some, 8)
    result = audit(some, np.abs(q8) + 0.3)  # 0.3 above every Q_8^-: many impossible claims
    source = result.bounds_from
    assert set(np.flatnonzero(source == "certificate")) == set(result.certificates)
    assert all(source[f.index] == "certificate" for f in result.findings)
    assert {r["bounds_from"] for r in result.rows()} <= {"certificate", "triage", "none"}
