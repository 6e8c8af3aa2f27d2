"""Near-degenerate grasps: the methods never contradict each other beyond their proven bounds.

Nearly tangent normals, collinear and coplanar contacts, friction from 1e-3 to 10 and up to 20
contacts.  For each grasp: a rejection (witness ``h_S(u) < 0``) forces ``Q_l^- = 0`` and a
force-closure sign that is not positive; ``Q_l^- > 1e-6`` forces a positive sign and no
rejection; a certificate's verdict agrees with both and re-checks.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspq_verify import Grasp, certify, quality_lower, reject_unstable, socp, verify_certificate

from .strategies import examples, points_in_ball, unit_vectors

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@st.composite
def awkward_grasps(draw, least: int = 2, most: int = 20) -> Grasp:
    m = draw(st.integers(least, most))
    kind = draw(st.sampled_from(["tangent", "collinear", "coplanar", "random"]))
    mu = draw(st.sampled_from([1e-3, 0.05, 0.3, 1.0, 3.0, 10.0]))
    contacts = np.array([draw(points_in_ball(2.0)) for _ in range(m)])
    if kind == "collinear":
        axis = draw(unit_vectors())
        contacts = np.outer(np.linspace(-1.5, 1.5, m), axis)
    elif kind == "coplanar":
        contacts[:, 2] = 0.0
    normals = np.array([draw(unit_vectors()) for _ in range(m)])
    if kind == "tangent":  # normals nearly tangent to the sphere through the contact
        radial = contacts / np.maximum(np.linalg.norm(contacts, axis=1, keepdims=True), 1e-9)
        normals = normals - np.sum(normals * radial, axis=1, keepdims=True) * radial + 1e-4 * radial
        bad = np.linalg.norm(normals, axis=1) < 1e-6
        normals[bad] = np.array([0.0, 0.0, 1.0])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return Grasp(contacts, normals, mu)


@settings(max_examples=examples(40))
@given(awkward_grasps())
def test_methods_agree_on_awkward_grasps(g: Grasp) -> None:
    q8 = quality_lower(g, 8)
    rejection = reject_unstable(g)
    sign = socp.force_closure_margin(g).extra["sign"]
    if rejection.unstable[0]:
        assert q8 == 0.0 and sign in ("negative", "undecided")
    if q8 > 1e-6:
        assert not rejection.unstable[0] and sign in ("positive", "undecided")


@settings(max_examples=examples(15))
@given(awkward_grasps(most=4))
def test_certificates_on_awkward_grasps(g: Grasp) -> None:
    _certificate_agrees(g)


@settings(max_examples=examples(4), deadline=None)
@given(awkward_grasps(least=5, most=20))
def test_certificates_with_many_contacts(g: Grasp) -> None:
    """Up to 20 contacts: the certificate re-checks and agrees with Qhull and the rejection."""
    _certificate_agrees(g)


def _certificate_agrees(g: Grasp) -> None:
    cert = certify(g)
    assert verify_certificate(g, cert)
    q8 = quality_lower(g, 8)
    if cert.verdict == "unstable":
        assert q8 == 0.0 and not reject_unstable(g).q_lower[0] >= 0
    if cert.verdict == "stable":
        assert q8 <= cert.Q_upper + 1e-9 and not reject_unstable(g).unstable[0]
    if q8 > cert.tolerance:
        assert cert.verdict in ("stable", "undecided")


@pytest.mark.parametrize("scale", [1e-9, 1e-6, 1e6, 1e9])
def test_extreme_coordinate_scales(scale: float) -> None:
    """Scaling the contacts (z = 0) is a linear map of the torque coordinates: it keeps the origin
    inside ``S_l^-`` and ``S``, so ``Q_8^- > 0`` and force closure survive at 1e-9 and 1e9, and a
    certificate never contradicts them (``Q_8^- <= Q_upper``) and re-checks."""
    g0 = Grasp.load(EXAMPLES / "three_finger_stable.json")
    g = Grasp(g0.contacts * scale, g0.normals, g0.mu)
    q8 = quality_lower(g, 8)
    assert q8 > 0 and quality_lower(g, 8, signed=True) == q8
    assert socp.force_closure_margin(g).extra["sign"] == "positive"
    cert = certify(g)
    assert cert.verdict in ("stable", "marginal") and verify_certificate(g, cert)
    assert q8 <= cert.Q_upper + 1e-9 and cert.q_lower > 0
    unstable = Grasp.load(EXAMPLES / "unstable_top.json")
    h = Grasp(unstable.contacts * scale, unstable.normals, unstable.mu)
    assert reject_unstable(h).unstable[0] and quality_lower(h, 8) == 0.0
    assert certify(h).verdict == "unstable"


def test_round_off_rule_keeps_real_margins_at_huge_reach() -> None:
    """Contacts at 1e12..1e20: torques dwarf forces, the origin stays inside ``S_8^-`` and the
    margin is limited by the forces, so ``Q_8^-`` settles to one positive value (the round-off rule,
    measured on the scaled wrenches, must not erase it); ``certify`` never calls such a grasp
    unstable."""
    g0 = Grasp.load(EXAMPLES / "three_finger_stable.json")
    values = [
        quality_lower(Grasp(g0.contacts * s, g0.normals, g0.mu), 8) for s in (1e12, 1e15, 1e20)
    ]
    assert values[0] > 0.1 and max(values) - min(values) <= 1e-9
    cert = certify(Grasp(g0.contacts * 1e12, g0.normals, g0.mu))
    assert cert.verdict in ("stable", "undecided") and cert.q_lower > 0
