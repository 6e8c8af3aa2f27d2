"""Tests that kill the single-line bugs of issue 26, one named test per bug class.

Each bug was planted in a copy of the code and survived the nearest tests: the audit's
impossibility threshold and Lemma 3.2's "below" rule (``audit/referee.py``), the Dex-Net
convention's normals (``audit/conventions.py``), the torsion term of the minimum friction's
separating witness (``minimum_friction.py``), the round-off allowance ``B`` of the certificates'
checks (``certify/``), a tampered ``Finding``, and the centre of mass of an open mesh
(``objects/mesh.py``); also ``certify.internal_forces_hold`` on a grasp matrix of fewer than six
columns.  Every expected value is computed by the library from its own evidence (a certificate,
``error_bounds``) or by an independent closed form; every float comparison names its tolerance.
"""

from __future__ import annotations

import importlib
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import graspq_verify as gv
from graspq_verify import Certificate, Grasp, GraspBatch, socp
from graspq_verify.audit import audit, write_claims
from graspq_verify.cli import main
from graspq_verify.minimum_friction import (
    MinFriction,
    check_min_friction,
    min_friction,
    verify_min_friction,
    with_friction,
    witness_separates,
)
from graspq_verify.model import Model, frames_of, wrench_matrix
from graspq_verify.tolerances import tol as tolerances

from .strategies import inward_batch

certify_module = importlib.import_module("graspq_verify.certify")
certificate_module = importlib.import_module("graspq_verify.certify.certificate")
evidence_module = importlib.import_module("graspq_verify.certify.evidence")

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-6
#: Claims sit this fraction of ``tol`` inside and outside the impossibility threshold.
NEAR = 1.0 / 8.0
EPS = float(np.finfo(float).eps)


@pytest.fixture(scope="module")
def robust() -> Grasp:
    """A stable grasp whose certificate closes in 0.2 s (``Q`` about 0.37)."""
    return inward_batch(300, mu=1.0, noise=0.2, seed=4)[0]


@pytest.fixture(scope="module")
def unstable() -> Grasp:
    """The unstable example (``q`` about -0.56, a bracket closed to 1e-9 whatever ``tol``)."""
    return Grasp.load(ROOT / "examples" / "unstable_top.json")


def _err(g: Grasp, edges: int = 8, model: Model | None = None) -> float:
    """Lemma 3.2's ``Err(r, l)`` of ``g`` under ``model`` (the paper's by default)."""
    return float(gv.error_bounds(g.as_batch(), model or gv.Model(), edges)[0])


def _certificate(result, i: int = 0) -> Certificate:
    assert i in result.certificates, result.reason[i]
    return result.certificates[i]


# --- audit: the impossibility threshold sits at tol, on each rule ------------------------------


def test_audit_threshold_sits_at_tol_on_each_rule(robust, unstable) -> None:
    """A claim is impossible iff its certified contradiction exceeds ``tol``: for each rule a
    claim ``tol / 8`` inside the threshold is not flagged (consistent where the certificate's
    bracket closed) and one ``tol / 8`` outside is flagged by that rule.

    above: ``y - Q_upper > tol`` (and ``y - q_upper`` signed); below (signed, ``l = 8``):
    ``q_lower - Err - y > tol``; force_closure: ``-q_upper > tol``; not_force_closure:
    ``Q_lower - Err > tol``.  A true claim is consistent at any ``tol``: force closure where the
    bracket proves ``q > 0``, not force closure where ``Q = 0``, even when the contradiction
    (``-q_upper`` resp. ``-Err``) lies within ``tol`` of zero.
    """
    inside, outside = 1.0 - NEAR, 1.0 + NEAR
    # above, Q: the audit's certificate is certify(g, tol, classical=False) (deterministic)
    cert = gv.certify(robust, TOL, classical=False)
    assert cert.verdict == "stable" and cert.converged
    for factor, kind in ((inside, "consistent"), (outside, "impossible")):
        result = audit(robust, [cert.Q_upper + factor * TOL], tol=TOL)
        assert _certificate(result).Q_upper == cert.Q_upper
        assert result.kind[0] == kind, result.reason[0]
        assert result.rule[0] == ("above" if kind == "impossible" else "")
    # above and below, signed q on the unstable grasp (Q_l^- = 0 = max(0, y): no discretisation
    # inconsistency can hide the classification)
    bad = gv.certify(unstable, TOL, classical=False)
    err = _err(unstable)
    assert bad.verdict == "unstable" and bad.converged
    for factor, kind in ((inside, "consistent"), (outside, "impossible")):
        above = audit(unstable, [bad.q_upper + factor * TOL], tol=TOL, convention="signed")
        below = audit(
            unstable, [bad.q_lower - err - factor * TOL], tol=TOL, convention="signed", edges=8
        )
        for result, rule in ((above, "above"), (below, "below")):
            assert _certificate(result).q_lower == bad.q_lower
            assert _certificate(result).q_upper == bad.q_upper
            assert result.kind[0] == kind, (rule, result.reason[0])
            assert result.rule[0] == (rule if kind == "impossible" else "")
    # force closure claimed on the unstable grasp, the resolution tol moved around -q_upper
    # (its bracket does not depend on tol: certify_all certifies it with the full bracket)
    contradiction = -bad.q_upper
    for factor, kind in ((inside, "undetermined"), (outside, "impossible")):
        level = contradiction / factor  # contradiction = factor tol
        result = audit(unstable, None, [True], tol=level, certify_all=True)
        assert -_certificate(result).q_upper == contradiction
        assert result.kind[0] == kind, result.reason[0]
        assert result.rule[0] == "force_closure"
    # force closure claimed where the bracket proves 0 < q_lower <= q_upper < tol: true, and
    # the contradiction -q_upper lies in (-tol, 0)
    level = 2.0 * cert.Q_upper
    result = audit(robust, None, [True], tol=level, certify_all=True)
    loose = _certificate(result)
    assert 0.0 < loose.q_lower <= loose.q_upper < level
    assert result.kind[0] == "consistent", result.reason[0]
    # not force closure claimed on the robust grasp: Q_lower - Err against tol, where the
    # certificate at that tol gives Q_lower (it depends on tol: checked, not assumed)
    err_robust = _err(robust)
    # a starting resolution of 0.1, where the bracket is loose enough for Q_lower - Err ~ tol
    start = gv.certify(robust, 0.1, classical=False).Q_lower - err_robust
    seen = set()
    for factor in (inside, outside):
        level = start / factor
        result = audit(robust, None, [False], edges=8, tol=level, certify_all=True)
        excess = _certificate(result).Q_lower - err_robust
        assert abs(excess / level - factor) <= NEAR  # within tol / 8 of the threshold
        flagged = excess > level
        seen.add(flagged)
        assert (result.kind[0] == "impossible") == flagged, result.reason[0]
        if flagged:
            assert result.rule[0] == "not_force_closure"
    assert seen == {True, False}
    # not force closure claimed on the unstable grasp (true): the contradiction is -Err, and
    # at tol = Err / (1 - 1/8) it is within tol of zero
    level = err / inside
    result = audit(unstable, None, [False], edges=8, tol=level, certify_all=True)
    assert _certificate(result).Q_upper == 0.0
    assert result.kind[0] == "consistent", result.reason[0]


# --- audit: Lemma 3.2's "below" rule reads the bracket's lower end -----------------------------


def test_below_rule_uses_the_brackets_lower_end(robust, unstable) -> None:
    """Lemma 3.2 (``Q - Q_l^- <= Err``) refutes a claim ``y`` only when ``q_lower - Err - y >
    tol``: the proven lower end, not ``q_upper``.  A claim ``y = (q_lower + q_upper) / 2 - Err
    - tol`` lies between the two: ``q_lower - Err - y = tol - w / 2 <= tol`` but ``q_upper - Err
    - y = tol + w / 2 > tol`` (``w`` the width).  The audit leaves it consistent (its bracket
    closed, and under ``signed`` ``Q_8^- = 0 = max(0, y)``), and a finding moved there does not
    re-check (``Finding.contradiction`` reads ``q_lower`` too)."""
    bad = gv.certify(unstable, TOL, classical=False)
    err = _err(unstable)
    width = bad.q_upper - bad.q_lower
    assert bad.converged and width > 0.0
    between = 0.5 * (bad.q_lower + bad.q_upper) - err - TOL
    # the claim sits where the two ends disagree, by more than the claim's own round-off
    resolution = 8.0 * EPS * max(1.0, abs(between))
    assert bad.q_lower - err - between < TOL - 0.25 * width + resolution
    assert bad.q_upper - err - between > TOL + 0.25 * width - resolution
    assert 0.25 * width > resolution
    result = audit(unstable, [between], tol=TOL, convention="signed", edges=8)
    assert result.kind[0] == "consistent", result.reason[0]
    # a finding of the rule, honest, and the same finding moved between the two ends
    cert = gv.certify(robust, TOL, classical=False)
    err_robust = _err(robust)
    low = audit(robust, [0.5 * (cert.Q_lower - err_robust)], tol=TOL, edges=8)
    (finding,) = low.findings
    assert finding.rule == "below" and finding.check()
    w = finding.certificate.Q_upper - finding.certificate.Q_lower
    assert w > 0.0
    mid = 0.5 * (finding.certificate.Q_lower + finding.certificate.Q_upper) - err_robust - TOL
    moved = replace(finding, claimed=mid)
    assert moved.contradiction() == pytest.approx(TOL - 0.5 * w, abs=1e-15)
    assert not moved.check()


# --- audit: the Dex-Net convention flips its outward normals -----------------------------------


def test_dexnet_outward_claims_audit_as_graspq_inward(robust, unstable) -> None:
    """Dex-Net states outward normals: ``audit(outward, y, convention="dexnet")`` must be
    ``audit(inward, y, convention="graspq")`` claim by claim (kinds, rules, brackets, excess,
    the batch as audited), here with a centre of mass off the origin and per-contact friction.

    The comparison is not vacuous: ``Q`` itself is the same for ``-n`` (the wrench set is
    ``-S``), but the stated 8-edge discretisation is not, so the same outward normals read as
    inward change the classification."""
    stable = inward_batch(20, mu=1.0, noise=0.2, seed=4)
    grasps = [robust, stable[1], stable[2], unstable, robust]
    n = len(grasps)
    shift = np.array([0.4, -0.3, 0.7])
    com = shift + np.array([0.05, 0.02, -0.04])
    inward = GraspBatch(
        np.stack([g.contacts for g in grasps]) + shift,
        np.stack([g.normals for g in grasps]),
        np.array([[0.8, 1.0, 1.2]] * n),
        np.broadcast_to(com, (n, 3)),
    )
    q8 = gv.quality_lower(inward, 8)
    between, low = gv.certify(inward[1], TOL), gv.certify(inward[4], TOL)
    err = _err(inward[4])
    assert between.Q_lower - q8[1] > 4.0 * TOL and low.Q_lower - err > 4.0 * TOL
    claims = np.array(
        [
            q8[0],  # the stated discretisation's value: consistent
            q8[1] + 0.5 * (between.Q_lower - q8[1]),  # below Q, not Q_8^-: inconsistent
            q8[2] + 0.5,  # above Q_upper: impossible
            0.0,  # Q = 0 on the unstable grasp: consistent
            0.5 * (low.Q_lower - err),  # below Q - Err: impossible (Lemma 3.2)
        ]
    )
    outward = GraspBatch(inward.contacts, -inward.normals, inward.mu, inward.center_of_mass)
    reference = audit(inward, claims, edges=8, convention="graspq")
    dexnet = audit(outward, claims, edges=8, convention="dexnet")
    assert list(reference.kind) == [
        "consistent",
        "inconsistent",
        "impossible",
        "consistent",
        "impossible",
    ]
    assert list(reference.rule) == ["", "discretisation", "above", "", "below"]
    assert list(dexnet.kind) == list(reference.kind)
    assert list(dexnet.rule) == list(reference.rule)
    for name in ("q_lower", "q_upper", "quality_lower", "error_bound", "excess"):
        np.testing.assert_array_equal(getattr(dexnet, name), getattr(reference, name))
    np.testing.assert_array_equal(dexnet.grasps.normals, inward.normals)
    np.testing.assert_array_equal(dexnet.grasps.center_of_mass, inward.center_of_mass)
    assert [f.index for f in dexnet.findings] == [f.index for f in reference.findings]
    assert all(f.check() for f in dexnet.findings)
    misread = audit(outward, claims, edges=8, convention="graspq")
    assert list(misread.kind) != list(reference.kind)


# --- min_friction: the torsion term of the separating witness ----------------------------------


def _axis_grasp(torsion: float) -> tuple[Grasp, dict[str, int], float, float]:
    """Two hard contacts on the x axis and a third, soft (``gamma = torsion``), off it; the
    witness is the torque about the axis, oriented to separate.  With ``v`` the third contact's
    ``lambda b x (c_3 - c_j)`` (``lambda = 1``) and ``n`` its unit normal, the witness separates
    at friction ``s`` iff ``<v, n> <= 0`` and ``<v, n>^2 >= s^2 |v_t|^2 + gamma^2 <b, n>^2``:
    up to ``sqrt(<v, n>^2 - gamma^2 <b, n>^2) / |v_t|`` (returned with the torsion-free
    ``|<v, n>| / |v_t|``)."""
    n3 = np.array([0.3, -1.0, 0.2]) / np.linalg.norm([0.3, -1.0, 0.2])
    contacts = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.3]])
    normals = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], n3])
    g = Grasp(contacts, normals, 1.0, torsion=[0.0, 0.0, torsion])
    for anchor, through in ((0, 1), (1, 0)):
        b = contacts[through] - contacts[anchor]
        v = np.cross(b, contacts[2] - contacts[anchor])
        vn = float(v @ n3)
        if vn < 0:
            break
    vt = float(np.linalg.norm(v - vn * n3))
    bn = float(b @ n3)
    soft = math.sqrt(vn * vn - (torsion * bn) ** 2) / vt
    return g, {"anchor": anchor, "through": through}, soft, abs(vn) / vt


def test_soft_finger_witnesses_pay_for_torsion() -> None:
    """The separating-witness test keeps a soft finger's torsion term ``gamma^2 lambda^2 <b,
    n>^2``: the axis witness separates a hair below the torsion-aware limit, and not midway to
    the torsion-free one, which it does reach on the same grasp with a hard third contact.

    A forged ``MinFriction`` of two soft fingers, built from the honest one, claims ``mu* >=
    2 upper`` with the pinch axis as its witness: the axis exerts no torque at either contact,
    so only the torsion term ``gamma lambda |<b, n_i>| > 0`` refuses it; the claim is false (the
    force-closure SOCP is positive at ``2 upper``)."""
    g, witness, soft, hard = _axis_grasp(torsion=1.0)
    assert soft < (1.0 - 1e-3) * hard  # the torsion term decides between them
    midway = 0.5 * (soft + hard)
    assert witness_separates(g, witness, (1.0 - 1e-9) * soft, 1.0)
    assert not witness_separates(g, witness, midway, 1.0)
    rigid, _, soft0, hard0 = _axis_grasp(torsion=0.0)
    assert soft0 == hard0
    assert witness_separates(rigid, witness, midway, 1.0)
    # the forgery: two soft fingers not coplanar with their line (torsion lowers mu*)
    n1 = np.array([math.cos(0.6), math.sin(0.6), 0.0])
    n2 = np.array([-math.cos(0.5), 0.0, math.sin(0.5)])
    pair = Grasp([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [n1, n2], mu=0.5, torsion=0.5)
    honest = min_friction(pair, TOL)
    assert honest.status == "bracketed" and verify_min_friction(pair, honest)
    lam = honest.evidence["torque_scale"]
    high = 2.0 * honest.upper
    evidence = {**honest.evidence, "witness": {"anchor": 0, "through": 1}}
    evidence.update(forces=None, moments=None)
    forged = replace(
        honest,
        lower=high,
        upper=math.inf,
        width=math.inf,
        converged=False,
        status="undecided",
        evidence=evidence,
    )
    checks = check_min_friction(pair, forged)
    assert checks["lower end: a witness separates the origin (exact)"] is False
    assert all(ok for name, ok in checks.items() if not name.startswith("lower end"))
    assert not verify_min_friction(pair, forged)
    assert not verify_min_friction(pair, MinFriction.from_json(forged.to_json()))
    margin = socp.force_closure_margin(with_friction(pair, high), torque_scale=lam)
    assert margin.extra["sign"] == "positive"  # force closure at 2 upper: the forgery lies


# --- certify: the round-off allowance B = float_units m eps W ----------------------------------


def _restated(g: Grasp, cert: Certificate, q_lower: float, q_upper: float) -> Certificate:
    """``cert`` with other stated bounds and every number that follows from them recomputed."""
    width = q_upper - q_lower
    L = float(gv.lipschitz_constants(g.as_batch(), cert.contact_model)[0])
    return replace(
        cert,
        q_lower=q_lower,
        q_upper=q_upper,
        Q_lower=max(0.0, q_lower),
        Q_upper=max(0.0, q_upper),
        width=width,
        converged=bool(width <= cert.tolerance),
        certified_radius=certificate_module._radius(cert.verdict, q_lower, q_upper, L),
        evidence=dict(cert.evidence),
    )


def test_round_off_allowance_is_m_eps_w_at_scale() -> None:
    """``B = float_units m eps W`` with ``W = max_i (1 + mu_i)(1 + |c_i - z|)`` (closed form,
    computed here from the contacts): at 24 contacts and reach 1e5, ``B`` is 6% of ``tol``.  A
    stated bound may be tighter than its recomputation by less than ``B``: ``q_upper`` at ``h +
    2 B - B / 2`` and ``q_lower`` at ``lower + B / 2`` are accepted, ``q_upper`` at ``h`` and
    ``q_lower`` at ``lower + 2 B`` (between ``B`` and ``3 B`` too tight) are refused, and an
    issued upper bound carries exactly ``2 B`` over ``h_S(u)``."""
    rng = np.random.default_rng(0)
    m, reach = 24, 1e5
    contacts = reach * rng.normal(size=(m, 3))
    normals = np.array([0.0, 0.0, 1.0]) + 0.3 * rng.normal(size=(m, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    g = Grasp(contacts, normals, 0.4)  # every normal near +z: unstable, certified in 0.2 s
    W = float(np.max((1.0 + g.contact_mu) * (1.0 + np.linalg.norm(g.offsets, axis=1))))
    B = tolerances.float_units * m * EPS * W
    assert certify_module.float_bound(g) == pytest.approx(B, rel=1e-12)
    assert B > 0.05 * TOL
    cert = gv.certify(g, TOL)
    assert cert.verdict == "unstable" and gv.verify_certificate(g, cert)
    u = np.asarray(cert.evidence["upper_direction"])
    v = certify_module.unit_direction(u)
    h = float(frames_of(g.as_batch(), Model()).support(v[None])[0][0])  # h_S(u / |u|)
    upper = certify_module.upper_from_direction(g, u)
    assert abs((upper - h) - 2.0 * B) <= 4.0 * EPS * max(1.0, abs(h))  # one rounding of h + 2B
    found = evidence_module._lower_evidence(g, cert.evidence)
    assert found is not None and np.isfinite(found[1])
    lower = found[1]
    assert cert.q_upper == upper and cert.q_lower == lower
    # round-off of the restated numbers themselves is an ulp of |q|, far below B / 2
    assert 8.0 * EPS * max(1.0, abs(lower), abs(upper)) < 0.01 * B
    for q_lower, q_upper, accepted in (
        (lower, upper - 0.5 * B, True),
        (lower, upper - 2.0 * B, False),
        (lower + 0.5 * B, upper, True),
        (lower + 2.0 * B, upper, False),
    ):
        restated = _restated(g, cert, q_lower, q_upper)
        assert gv.verify_certificate(g, restated) is accepted, (q_lower - lower, q_upper - upper)
        assert gv.verify_certificate(g, Certificate.from_json(restated.to_json())) is accepted


# --- audit: a tampered finding, and the audit command --------------------------------------


def test_a_finding_moved_inside_its_tolerance_is_refused(robust, unstable) -> None:
    """``Finding.check`` recomputes the contradiction from the certificate: ``claimed - Q_upper``
    (above), ``Q_lower - Err - claimed`` (below), ``-q_upper`` (force closure), ``Q_lower -
    Err`` (not force closure), and accepts only ``> tol``.  Each honest finding is moved to
    ``tol / 8`` inside (refused) and ``tol / 8`` outside (accepted), and to the other side of the
    bound (refused); a claim checked at a larger ``tol`` than the contradiction is refused."""
    cert = gv.certify(robust, TOL, classical=False)
    err = _err(robust)
    above = audit(robust, [cert.Q_upper + 1e-3], tol=TOL).findings[0]
    below = audit(robust, [0.5 * (cert.Q_lower - err)], tol=TOL, edges=8).findings[0]
    assert (above.rule, below.rule) == ("above", "below")
    inside, outside = 1.0 - NEAR, 1.0 + NEAR
    bound_above = above.certificate.Q_upper
    bound_below = below.certificate.Q_lower - err
    for finding, at in (
        (above, lambda f: bound_above + f * TOL),
        (below, lambda f: bound_below - f * TOL),
    ):
        assert finding.check()
        assert replace(finding, claimed=at(outside)).check()
        assert not replace(finding, claimed=at(inside)).check()
        assert not replace(finding, claimed=at(-1.0)).check()  # the bound's other side
        assert not replace(finding, claimed=at(-1e3)).check()
    # the two rules without a claimed number: moved by the resolution they are checked at
    fc = audit(unstable, None, [True], tol=TOL).findings[0]
    nfc = audit(robust, None, [False], tol=TOL, edges=8).findings[0]
    assert (fc.rule, nfc.rule) == ("force_closure", "not_force_closure")
    for finding in (fc, nfc):
        contradiction = finding.contradiction()
        assert contradiction > TOL and finding.check()
        assert finding.check(contradiction / outside)
        assert not finding.check(contradiction / inside)
    # a finding relabelled to a rule its certificate does not support
    assert not replace(above, rule="below").check()  # no edges: no Lemma 3.2
    tampered = replace(
        above.certificate, Q_upper=above.certificate.Q_upper + 1e-3, q_upper=cert.q_upper + 1e-3
    )
    assert not replace(above, certificate=tampered).check()


def test_the_audit_command_exit_codes_and_counts(tmp_path, capsys, robust, unstable) -> None:
    """``graspq-verify audit`` exits 0 when no claim is impossible and 1 otherwise, and prints
    the library's counts: honest claims (``Q_8^-``) are all consistent; a claim ``Q_upper +
    1e-3`` (``> tol`` above the certified bound) is impossible, with one certificate written."""
    batch = GraspBatch.from_grasps([robust, unstable, robust])
    q8 = gv.quality_lower(batch, 8)
    honest = tmp_path / "honest.npz"
    write_claims(honest, batch, q8, edges=8)
    out = tmp_path / "honest-out"
    assert main(["audit", str(honest), "--out", str(out), "--json", "--workers", "1"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["counts"] == {
        "impossible": 0,
        "inconsistent": 0,
        "undetermined": 0,
        "consistent": 3,
    }
    assert not list((out / "certificates").glob("*.json"))
    cert = gv.certify(robust, TOL, classical=False)
    claims = q8.copy()
    claims[2] = cert.Q_upper + 1e-3
    flawed = tmp_path / "flawed.csv"
    write_claims(flawed, batch, claims)
    out = tmp_path / "flawed-out"
    assert main(["audit", str(flawed), "--out", str(out), "--json", "--workers", "1"]) == 1
    summary = json.loads(capsys.readouterr().out)
    expected = audit(batch, claims)
    assert summary["counts"] == expected.counts
    kinds = {"impossible": 1, "inconsistent": 0, "undetermined": 0, "consistent": 2}
    assert expected.counts == kinds
    assert summary["rules"]["above"] == 1 and summary["claims"] == 3
    (written,) = sorted((out / "certificates").glob("*.json"))
    stored = Certificate.from_json(written.read_text())
    assert gv.verify_certificate(robust, stored, tol=TOL)
    assert claims[2] - stored.Q_upper > TOL


# --- objects: the centre of mass of a mesh that is not watertight ------------------------------


def test_open_mesh_centre_of_mass_is_its_hulls_volume_centroid() -> None:
    """A mesh that is not watertight takes the volume centroid of its convex hull.  A square
    pyramid (base ``[-a, a]^2``, apex at height ``h``) without its base: the solid's centroid
    is at ``h / 4`` above the base (closed form), its vertices' mean at ``h / 5``.  A seeded
    random hull with one face removed: trimesh's ``convex_hull.center_mass``.  Both to 1e-12 of
    the object's size."""
    trimesh = pytest.importorskip("trimesh")
    from graspq_verify.objects import ObjectWarning, load_object

    a, h = 1.0, 3.0
    shift = np.array([0.5, -1.0, 2.0])
    vertices = np.array([[-a, -a, 0], [a, -a, 0], [a, a, 0], [-a, a, 0], [0, 0, h]]) + shift
    sides = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    pyramid = trimesh.Trimesh(vertices, sides, process=False)
    assert not pyramid.is_watertight
    with pytest.warns(ObjectWarning, match="not watertight"):
        obj = load_object(pyramid)
    assert obj.center_of_mass_from == "convex hull"
    size = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    expected = shift + np.array([0.0, 0.0, h / 4.0])
    np.testing.assert_allclose(obj.center_of_mass, expected, rtol=0, atol=1e-12 * size)
    assert np.linalg.norm(vertices.mean(axis=0) - expected) >= h / 20.0 - 1e-12 * size
    rng = np.random.default_rng(26)
    points = rng.normal(size=(40, 3)) * [1.0, 2.0, 0.5] + [3.0, 0.0, -1.0]
    hull = trimesh.convex.convex_hull(points)
    hull.update_faces(np.arange(1, len(hull.faces)))  # one face removed: open
    assert not hull.is_watertight
    with pytest.warns(ObjectWarning, match="not watertight"):
        cloud = load_object(hull)
    reference = np.asarray(hull.convex_hull.center_mass, dtype=float)
    scale = float(np.linalg.norm(np.ptp(points, axis=0)))
    np.testing.assert_allclose(cloud.center_of_mass, reference, rtol=0, atol=1e-12 * scale)
    mean = np.asarray(hull.convex_hull.vertices, dtype=float).mean(axis=0)
    assert np.linalg.norm(mean - reference) > 1e-3 * scale  # the vertices' mean is not it


# --- certify.internal_forces_hold: fewer than six columns -------------------------------------


def test_internal_forces_on_one_contact_are_refused_without_index_error() -> None:
    """One contact has a grasp matrix of 3 (hard) or 4 (soft) columns: ``rank G <= 4 < 6``, so
    no internal forces prove force closure; ``internal_forces_hold`` says False (before the fix
    it read the sixth singular value first and raised ``IndexError``), and a forged bracketed
    ``MinFriction`` of a soft finger fails its upper-end check by name, not as unreadable."""
    normal = np.array([-1.0, 0.0, 0.0])
    for torsion, columns in ((0.1, 4), (0.0, 3)):
        g = Grasp([[1.0, 0.0, 0.0]], [normal], 0.5, torsion=torsion)
        G, _ = wrench_matrix(g.as_batch(), Model())
        assert G.shape == (1, 6, columns)
        F = normal[None, :]  # the normal force: strictly inside its cone
        tau = np.zeros(1) if torsion > 0 else None
        assert certify_module.internal_forces_hold(g, F, tau, Model()) is False
    soft = Grasp([[1.0, 0.0, 0.0]], [normal], 0.5, torsion=0.1)
    honest = min_friction(soft)
    assert honest.status == "infinite" and verify_min_friction(soft, honest)
    evidence = {**honest.evidence, "forces": [normal.tolist()], "moments": [0.0]}
    forged = replace(
        honest,
        lower=0.0,
        upper=1.0,
        width=1.0,
        tolerance=1.0,
        converged=True,
        status="bracketed",
        evidence=evidence,
    )
    checks = check_min_friction(soft, forged)
    assert checks["upper end: internal forces strictly inside the cones"] is False
    assert not any(name.startswith("evidence readable") for name in checks)
    assert not verify_min_friction(soft, forged)
