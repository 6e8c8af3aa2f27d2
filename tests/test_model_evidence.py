"""Soft-finger evidence checks that the rest of the suite does not pin down (found by mutation).

``certify.lower_from_forces`` and ``certify._check_internal_forces`` each have a soft-finger branch
(the cone ``|F_t|^2 / mu^2 + tau^2 / gamma^2 <= f_n^2``) that the suite only ever exercises with
certificates ``certify`` itself issued, whose moments are inside the cones.  The tests here feed
them forces and moments inside and outside the soft cones and check the inequalities the two
functions' docstrings state.  Everything is seeded or deterministic; the wrenches are built from
the definition ``(F_i, lam (r_i x F_i + tau_i n_i))``, not from the package's grasp matrix.
"""

from __future__ import annotations

import importlib
import json

import numpy as np

from graspq_verify import Certificate, Grasp, certify, check_certificate, verify_certificate
from graspq_verify.jsonable import jsonable
from graspq_verify.model import Model

certify_module = importlib.import_module("graspq_verify.certify")

#: The antipodal soft pair of ``test_model_layers``.
PAIR_CONTACTS = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
PAIR_NORMALS = [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]


def _wrench(g: Grasp, lam: float, F: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``sum_i (F_i, lam (r_i x F_i + tau_i n_i))``, from the definition."""
    torque = np.cross(g.offsets, F) + tau[:, None] * g.normals
    return np.concatenate([F.sum(axis=0), lam * torque.sum(axis=0)])


def _tangents(normals: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A random unit tangent per normal."""
    t = np.cross(normals, rng.standard_normal(normals.shape))
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def _draw(
    rng: np.random.Generator, ratio: tuple[float, float]
) -> tuple[Grasp, float, np.ndarray, np.ndarray, np.ndarray]:
    """A soft grasp (contact 0 hard half the time), ``lam`` and forces ``(F, tau)`` with
    ``E_i / f_i = |(|F_t,i| / mu_i, tau_i / gamma_i)| / f_i`` drawn in ``ratio`` (``tau_i = 0`` at a
    hard contact, whose ratio is then ``|F_t,i| / (mu_i f_i)``)."""
    m = 3
    contacts = rng.uniform(-2.0, 2.0, (m, 3))
    normals = rng.standard_normal((m, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    mu = rng.uniform(0.2, 1.5, m)
    gamma = rng.uniform(0.05, 0.5, m)
    if rng.random() < 0.5:
        gamma[0] = 0.0
    z = rng.uniform(-0.3, 0.3, 3)
    g = Grasp(contacts, normals, mu, z, gamma)
    lam = float(10.0 ** rng.uniform(-0.5, 0.5))
    f = rng.uniform(0.1, 1.0, m)
    rho = rng.uniform(*ratio, m)
    phi = rng.uniform(0.0, 2.0 * np.pi, m)
    phi[gamma == 0] = 0.0  # a hard contact: all of the ratio is tangential
    ft = f * mu * rho * np.abs(np.cos(phi))
    tau = f * gamma * rho * np.sin(phi)
    F = f[:, None] * g.normals + ft[:, None] * _tangents(g.normals, rng)
    return g, lam, F, tau, f


def test_soft_forces_inside_their_cones_are_charged_only_round_off() -> None:
    """For ``(F_i, tau_i)`` strictly inside the soft cones (``E_i <= 0.9 f_i``) nothing needs to
    move: ``-(|G x| + 4 B |x|) / s <= lower_from_forces <= -(|G x| - 4 B |x|) / s``, ``s =
    sum_i f_i``, ``|x| = sum_i |(F_i, tau_i)|``, ``B = float_bound`` (the stated charge is
    ``2 B |x|``).  A moment within ``gamma_i f_i`` is not excess: 40 seeded grasps, ``lam`` in
    [0.3, 3], a hard contact in about half of them."""
    rng = np.random.default_rng(2024)
    for _ in range(40):
        g, lam, F, tau, f = _draw(rng, (0.0, 0.9))
        model = Model("L1", lam)
        s = float(np.sum(f))
        size = float(np.sum(np.linalg.norm(F, axis=1)) + np.sum(np.abs(tau)))
        slack = 4.0 * certify_module.float_bound(g, model) * size / s
        gx = float(np.linalg.norm(_wrench(g, lam, F, tau))) / s
        bound = certify_module.lower_from_forces(g, F, model, tau)
        assert -gx - slack <= bound <= -gx + slack, (bound, -gx, slack)


def test_soft_forces_outside_their_cones_bound_only_the_point_they_move_to() -> None:
    """``lower_from_forces(F, tau) <= -|G x'| / s + 4 B |x| / s``, ``x'`` the forces moved into the
    cones (soft: ``(F_t,i, tau_i)`` scaled by ``f_i / E_i`` where ``E_i > f_i``; hard: ``F_t,i``
    scaled to ``mu_i f_i``): ``G x' / s`` is the point of ``S`` whose norm the bound claims to
    cover (``q >= -|G x'| / s``).  Two seeded families:

    * 40 grasps of three contacts with ``E_i / f_i`` in [1.2, 3] (soundness in general);
    * 20 antipodal soft pairs on a random axis ``a`` (``n_1 = -a``, ``n_2 = a``, contacts on the
      line through ``z + p``), squeezed with ``F_i = f n_i`` and equal moments ``t > gamma_i f``
      at different ``gamma_1 < gamma_2``: ``G x = 0`` to round-off (forces and moments cancel) but
      ``G x' = (0, lam f (gamma_2 - gamma_1) a)``, so the bound must be at most
      ``-lam (gamma_2 - gamma_1) / 2``.  (Charging a soft contact like a hard one, its moment
      ignored, would claim ``-2 B |x| / s ~ 0`` there; the first family alone does not notice.)
    """
    rng = np.random.default_rng(2025)
    for _ in range(40):
        g, lam, F, tau, f = _draw(rng, (1.2, 3.0))
        model = Model("L1", lam)
        gamma, mu = g.contact_torsion, g.contact_mu
        fn = np.sum(F * g.normals, axis=1)
        Ft = F - fn[:, None] * g.normals
        ratio = np.where(gamma > 0, tau / np.where(gamma > 0, gamma, 1.0), 0.0)
        E = np.hypot(np.linalg.norm(Ft, axis=1) / mu, ratio)
        shrink = np.where(E > fn, fn / E, 1.0)
        moved = fn[:, None] * g.normals + shrink[:, None] * Ft
        s = float(np.sum(f))
        size = float(np.sum(np.linalg.norm(F, axis=1)) + np.sum(np.abs(tau)))
        slack = 4.0 * certify_module.float_bound(g, model) * size / s
        point = float(np.linalg.norm(_wrench(g, lam, moved, shrink * tau))) / s
        bound = certify_module.lower_from_forces(g, F, model, tau)
        assert bound <= -point + slack, (bound, -point)
    rng = np.random.default_rng(2026)
    for k in range(20):
        a = rng.standard_normal(3)
        a /= np.linalg.norm(a)
        z = rng.uniform(-0.5, 0.5, 3)
        p = z + np.cross(a, rng.uniform(-0.5, 0.5, 3))  # the line through p along a
        d1, d2 = rng.uniform(0.3, 2.0, 2)
        gamma = np.sort(rng.uniform(0.05, 0.5, 2))
        lam = float(10.0 ** rng.uniform(-0.5, 0.5))
        squeeze = float(rng.uniform(0.2, 1.0))
        t = float(rng.uniform(1.2, 3.0)) * gamma[1] * squeeze * (1.0 if k % 2 else -1.0)
        g = Grasp([p + d1 * a, p - d2 * a], [-a, a], rng.uniform(0.2, 1.5, 2), z, gamma)
        F = squeeze * g.normals
        tau = np.array([t, t])
        assert np.linalg.norm(_wrench(g, lam, F, tau)) <= 1e-14
        bound = certify_module.lower_from_forces(g, F, Model("L1", lam), tau)
        assert bound <= -lam * (gamma[1] - gamma[0]) / 2.0 + 1e-12, (bound, k)


def test_internal_moments_outside_the_soft_cones_prove_no_force_closure() -> None:
    """The antipodal soft pair (``mu = 0.5``, ``gamma = 0.2``), certified ``stable``: its internal
    forces ``0.5 n_i`` with moments ``tau = (t, t)`` balance exactly for every ``t`` (the moments
    ``t n_1 + t n_2`` cancel), but lie in the cones only for ``|t| < gamma f_n = 0.1``.  The force
    closure check accepts ``t = 0.05`` and refuses ``t = 0.3`` and ``t = -0.15`` (the hard
    contact's margin ``(mu f_n - |F_t|) / sqrt(1 + mu^2) > 0`` ignores the moment)."""
    g = Grasp(PAIR_CONTACTS, PAIR_NORMALS, 0.5, torsion=0.2)
    cert = certify(g)
    assert cert.verdict == "stable" and verify_certificate(g, cert)
    name = "force closure: internal forces inside the cones"
    forces = (0.5 * np.asarray(PAIR_NORMALS)).tolist()
    for t, inside in ((0.05, True), (0.3, False), (-0.15, False)):
        data = json.loads(cert.to_json())
        data["evidence"].update(internal_forces=forces, internal_moments=[t, t])
        forged = Certificate.from_json(json.dumps(jsonable(data)))
        checks = check_certificate(g, forged)
        assert checks[name] is inside, (t, checks)
        assert verify_certificate(g, forged) is inside


def test_linf_brackets_of_hard_grasps_close_to_the_tolerance() -> None:
    """For the stable examples with hard contacts, ``exact_bracket(metric="Linf")`` closes,
    ``upper - lower <= 1e-6`` with ``lower > 0``, which needs the inner points to be Linf sums of
    one support atom per contact (single atoms span only the L1 set, up to ``m`` times smaller:
    with each atom its own point the bracket of ``three_finger_stable`` stalls at a gap of 0.16)."""
    from pathlib import Path

    from graspq_verify import exact_bracket

    examples = Path(__file__).resolve().parents[1] / "examples"
    for name in ("three_finger_stable", "fig3_sphere"):
        g = Grasp.load(examples / f"{name}.json")
        b = exact_bracket(g, metric="Linf")
        assert b.converged and b.upper - b.lower <= 1e-6 and b.lower > 0, (name, b.reason)


def test_a_linf_point_summing_two_atoms_of_one_contact_is_refused() -> None:
    """A Linf evidence point is a sum of atoms of distinct contacts (then it lies in
    ``S_inf = ⊕ conv({0} ∪ W_i)``); a forged one adding a second atom of the same contact (a point
    of ``2 W_i``, not of ``conv({0} ∪ W_i)``) makes the certificate fail its checks."""
    from pathlib import Path

    g = Grasp.load(Path(__file__).resolve().parents[1] / "examples" / "three_finger_stable.json")
    cert = certify(g, metric="Linf")
    assert cert.verdict == "stable" and cert.evidence.get("inner_group") is not None
    ev = cert.evidence
    data = json.loads(cert.to_json())
    data["evidence"].update(
        inner_contact=[*ev["inner_contact"], ev["inner_contact"][0]],
        inner_angle=[*ev["inner_angle"], ev["inner_angle"][0] + 0.1],
        inner_group=[*ev["inner_group"], ev["inner_group"][0]],
    )
    forged = Certificate.from_json(json.dumps(jsonable(data)))
    assert not verify_certificate(g, forged)
    assert not all(check_certificate(g, forged).values())
