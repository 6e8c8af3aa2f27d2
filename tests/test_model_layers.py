"""Contact models and metrics through every layer (issue 14): data, every quality function, the
certificate, the pipeline, the CLI, and the relations that must hold between models.

Each test states what it checks; all draws are seeded (numpy) or Hypothesis-generated.  The
model-level inequalities (support closed form, error bound, Lipschitz constant) are in
``test_models.py``; here the same claims are checked where they end up: in ``Q``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import graspq_verify as gv
from graspq_verify import Certificate, Grasp, GraspBatch, socp
from graspq_verify.cli import main
from graspq_verify.errors import InvalidArgumentError, InvalidGraspError
from graspq_verify.pipeline import evaluate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: The models checked everywhere: (metric, torque scale, torsion per contact).
MODELS = [
    ("L1", 1.0, 0.0),
    ("L1", 0.3, 0.0),
    ("L1", 1.0, 0.4),
    ("Linf", 1.0, 0.0),
    ("Linf", 2.0, 0.3),
]


def _grasps(n: int, seed: int, torsion: float, per_contact_mu: bool = True) -> list[Grasp]:
    """``n`` grasps of D(2) (3 contacts) with friction (0.5, 1, 1.5) per contact and ``torsion``:
    the first few stable ones of a larger draw first, so that both signs are covered."""
    batch = gv.sample_grasps(40 * n, 3, 2.0, 1.0, seed=seed)
    q = gv.quality_lower(batch, 8)
    order = np.concatenate([np.flatnonzero(q > 0)[: n // 2], np.flatnonzero(q == 0)])[:n]
    mu = [0.5, 1.0, 1.5] if per_contact_mu else 1.0
    return [
        Grasp(batch.contacts[k], batch.normals[k], mu, batch.center_of_mass[k], torsion)
        for k in order
    ]


# --- data -------------------------------------------------------------------------------------


def test_per_contact_friction_and_torsion_round_trip_through_files(tmp_path) -> None:
    """``mu`` and ``torsion`` per contact survive JSON and NPZ for grasps and batches; a number
    stays a number (today's files unchanged: no ``torsion`` key when it is 0)."""
    g = Grasp(np.eye(3), -np.eye(3), [0.3, 1.0, 0.6], torsion=[0.0, 0.2, 0.1])
    assert Grasp.from_dict(json.loads(g.to_json())).to_dict() == g.to_dict()
    assert g.to_dict()["mu"] == [0.3, 1.0, 0.6] and g.to_dict()["torsion"] == [0.0, 0.2, 0.1]
    plain = Grasp(np.eye(3), -np.eye(3), 0.5)
    assert "torsion" not in plain.to_dict() and plain.to_dict()["mu"] == 0.5
    batch = GraspBatch.from_grasps([g, g])
    assert batch.mu.shape == (2, 3) and batch.torsion.shape == (2, 3)
    for name in ("b.npz", "b.json"):
        batch.save(tmp_path / name)
        back = GraspBatch.load(tmp_path / name)
        assert np.array_equal(back.contact_mu, batch.contact_mu)
        assert np.array_equal(back.contact_torsion, batch.contact_torsion)
    assert np.array_equal(batch[1].contact_mu, g.contact_mu)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"torsion": -0.1}, "torsion"),
        ({"torsion": float("nan")}, "torsion"),
        ({"torsion": [0.1, 0.2]}, "torsion"),
        ({"mu": [0.5, 0.5]}, "mu"),
        ({"mu": [0.5, -1.0, 0.5]}, "mu"),
    ],
)
def test_bad_per_contact_values_name_their_field(kwargs: dict, field: str) -> None:
    """Negative or NaN torsion, per-contact arrays of the wrong length: InvalidGraspError naming
    the field."""
    args = {"contacts": np.eye(3), "normals": -np.eye(3), "mu": 0.5, **kwargs}
    with pytest.raises(InvalidGraspError) as err:
        Grasp(**args)
    assert err.value.field == field


QUALITY_FUNCTIONS = {
    "support_function": lambda g, **kw: gv.support_function(g, np.eye(6)[0], **kw),
    "quality_lower": lambda g, **kw: gv.quality_lower(g, 8, **kw),
    "quality_outer": lambda g, **kw: gv.quality_outer(g, 8, **kw),
    "reject_unstable": lambda g, **kw: gv.reject_unstable(g.as_batch(), **kw),
    "upper_bound": lambda g, **kw: gv.upper_bound(g.as_batch(), restarts=1, iters=5, **kw),
    "exact_bracket": lambda g, **kw: gv.exact_bracket(g, **kw),
    "certify": lambda g, **kw: gv.certify(g, **kw),
    "evaluate": lambda g, **kw: evaluate(g, 8, **kw),
    "socp.support_function": lambda g, **kw: socp.support_function(g, np.eye(6)[0], **kw),
    "socp.force_closure_margin": lambda g, **kw: socp.force_closure_margin(g, **kw),
}


@pytest.mark.parametrize("name", sorted(QUALITY_FUNCTIONS))
@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"metric": "L2"}, "metric"),
        ({"torque_scale": -1.0}, "torque_scale"),
        ({"torque_scale": float("nan")}, "torque_scale"),
        ({"torque_scale": 0.0}, "torque_scale"),
    ],
)
def test_every_quality_function_refuses_a_bad_model(name: str, kwargs: dict, field: str) -> None:
    """An unknown metric or a torque scale that is not a positive finite number: an
    InvalidArgumentError naming the field, from every quality function."""
    g = Grasp.load(EXAMPLES / "three_finger_stable.json")
    with pytest.raises(InvalidArgumentError) as err:
        QUALITY_FUNCTIONS[name](g, **kwargs)
    assert err.value.field == field


# --- independent agreement, for each model ---------------------------------------------------


@pytest.mark.parametrize(("metric", "scale", "torsion"), MODELS)
def test_certificates_agree_with_qhull_and_the_socp(
    metric: str, scale: float, torsion: float
) -> None:
    """For each model, on 8 grasps (4 stable under L1, 4 not): every certificate re-checks
    (also after a JSON round trip) and records the model; ``Q_l^- <= Q_upper + 1e-9`` and
    ``Q_l^+ >= Q_lower - 1e-9`` (Qhull against the certified bracket, l = 6); the bracket's sign
    agrees with the SOCP force-closure margin wherever the margin decides it
    (``stable`` iff ``positive``, ``unstable`` never with ``positive``)."""
    kw = {"metric": metric, "torque_scale": scale}
    for g in _grasps(8, seed=21, torsion=torsion):
        cert = gv.certify(g, **kw)
        assert gv.verify_certificate(g, cert), gv.check_certificate(g, cert)
        back = Certificate.from_json(cert.to_json())
        assert back.model == {"metric": metric, "torque_scale": scale}
        assert gv.verify_certificate(g, back)
        q_minus, q_plus = gv.quality_lower(g, 6, **kw), gv.quality_outer(g, 6, **kw)
        assert q_minus <= cert.Q_upper + 1e-9, (q_minus, cert.Q_upper)
        assert q_plus >= cert.Q_lower - 1e-9, (q_plus, cert.Q_lower)
        sign = socp.force_closure_margin(g, **kw).extra["sign"]
        if cert.verdict == "stable":
            assert sign == "positive"
        if cert.verdict in ("unstable", "marginal"):
            assert sign != "positive"


def test_a_certificate_does_not_verify_under_another_model() -> None:
    """A stable Linf certificate whose recorded model is changed to L1 (a forgery): its stored
    bounds are the Linf ones, which the L1 recomputation contradicts, so it is refused."""
    g = _grasps(2, seed=21, torsion=0.0)[0]
    cert = gv.certify(g, metric="Linf")
    assert cert.verdict == "stable" and gv.verify_certificate(g, cert)
    forged = Certificate.from_json(cert.to_json())
    forged.model = {"metric": "L1", "torque_scale": 1.0}
    assert not gv.verify_certificate(g, forged)
    forged.model = {"metric": "L3", "torque_scale": 1.0}
    assert not gv.verify_certificate(g, forged)


@pytest.mark.parametrize(("metric", "scale", "torsion"), MODELS)
def test_pipeline_values_equal_the_naive_path(metric: str, scale: float, torsion: float) -> None:
    """``evaluate`` (rejections, pinches, Qhull on the survivors) returns exactly the naive
    Qhull values for each model (60 grasps of D(2), per-contact friction, l = 4)."""
    batch = gv.sample_grasps(60, 3, 2.0, 1.0, seed=5)
    batch = GraspBatch(
        batch.contacts,
        batch.normals,
        np.broadcast_to([0.5, 1.0, 1.5], (60, 3)),
        batch.center_of_mass,
        torsion,
    )
    kw = {"metric": metric, "torque_scale": scale}
    fast, naive = evaluate(batch, 4, **kw), evaluate(batch, 4, method="naive", **kw)
    assert np.array_equal(fast.values, naive.values)
    assert np.any(fast.values > 0) and fast.counts.get("witness", 0) > 0


# --- relations between models ----------------------------------------------------------------


def _moved(g: Grasp, s: float) -> Grasp:
    """``g`` with its contacts at ``z + s (c_i - z)``."""
    return Grasp(g.center_of_mass + s * g.offsets, g.normals, g.mu, g.center_of_mass, g.torsion)


@pytest.mark.parametrize("s", [0.25, 3.0])
def test_torque_scale_is_the_unscaled_model_on_moved_contacts(s: float) -> None:
    """Hard contacts: ``torque_scale = s`` equals the unscaled model on contacts moved to
    ``z + s (c_i - z)`` — ``Q_l^-`` to 1e-12, the certified brackets to their width plus 1e-9,
    the same verdict (Dex-Net's ``torque_scaling`` and GraspIt's division by the largest
    radius are this map)."""
    for g in _grasps(6, seed=4, torsion=0.0):
        assert gv.quality_lower(g, 8, torque_scale=s) == pytest.approx(
            gv.quality_lower(_moved(g, s), 8), abs=1e-12
        )
        a, b = gv.certify(g, torque_scale=s), gv.certify(_moved(g, s))
        assert a.verdict == b.verdict
        assert a.q_lower <= b.q_upper + 1e-9 and b.q_lower <= a.q_upper + 1e-9


def test_linf_quality_lies_between_q1_and_m_times_q1() -> None:
    """``Q_1 <= Q_inf <= m Q_1`` (docs/theory.md): on 8 grasps, the certified brackets satisfy
    ``Q_inf_upper >= Q_1_lower`` and ``Q_inf_lower <= m Q_1_upper`` (to 1e-9), the verdicts
    agree (force closure does not depend on the metric), and so do the inscribed-polytope values
    at l = 4: ``Q_1,4^- <= Q_inf,4^- <= m Q_1,4^-``."""
    for g in _grasps(8, seed=9, torsion=0.0, per_contact_mu=False):
        one, inf = gv.certify(g), gv.certify(g, metric="Linf")
        assert inf.Q_upper >= one.Q_lower - 1e-9
        assert inf.Q_lower <= g.m * one.Q_upper + 1e-9
        assert {one.verdict, inf.verdict} <= {"stable", "undecided"} or one.verdict == inf.verdict
        q1, qi = gv.quality_lower(g, 4), gv.quality_lower(g, 4, metric="Linf")
        assert q1 - 1e-12 <= qi <= g.m * q1 + 1e-12


def test_soft_fingers_only_add_quality_and_tend_to_hard_contacts() -> None:
    """``Q_soft >= Q_hard`` (each ``W_i`` grows), and as ``gamma -> 0`` the soft value tends to the
    hard one: ``|q_soft - q_hard| <= gamma lambda`` (``h_i`` moves by at most
    ``gamma lambda |<n_i, b>|``).  Checked on certified brackets (width 1e-6) at
    ``gamma = 0.3`` and ``1e-4``."""
    for g in _grasps(6, seed=13, torsion=0.0):
        hard = gv.exact_bracket(g)
        for gamma in (0.3, 1e-4):
            soft = gv.exact_bracket(Grasp(g.contacts, g.normals, g.mu, g.center_of_mass, gamma))
            assert soft.upper >= hard.lower - 1e-9
            if gamma == 1e-4 and soft.converged and hard.converged:
                assert abs(soft.lower - hard.lower) <= gamma + 2e-6


def test_two_antipodal_soft_fingers_are_force_closure() -> None:
    """The marginal pinch (two antipodal hard contacts, ``q = 0`` exactly) becomes stable with
    torsion: certified ``stable`` with internal forces and moments, and the SOCP margin is
    positive; the hard pair stays ``marginal``."""
    contacts, normals = [[1.0, 0, 0], [-1.0, 0, 0]], [[-1.0, 0, 0], [1.0, 0, 0]]
    hard, soft = Grasp(contacts, normals, 0.5), Grasp(contacts, normals, 0.5, torsion=0.2)
    assert gv.certify(hard).verdict == "marginal"
    cert = gv.certify(soft)
    assert cert.verdict == "stable" and cert.q_lower > 0.1
    assert cert.evidence["internal_moments"] is not None
    assert gv.verify_certificate(soft, cert)
    assert socp.force_closure_margin(soft).extra["sign"] == "positive"


# --- the CLI ---------------------------------------------------------------------------------


def test_cli_flags_carry_the_model(tmp_path, capsys) -> None:
    """``--metric`` and ``--torque-scale`` on quality, certify and evaluate: the numbers are the
    library's under that model; bad values exit 2 naming the field."""
    path = tmp_path / "soft.json"
    soft = Grasp([[1.0, 0, 0], [-1.0, 0, 0]], [[-1.0, 0, 0], [1.0, 0, 0]], [0.5, 0.5], torsion=0.2)
    soft.save(path)
    assert main(["quality", str(path), "--json", "--metric", "Linf", "--torque-scale", "2"]) == 0
    row = json.loads(capsys.readouterr().out)
    expected = gv.quality_lower(soft, 8, metric="Linf", torque_scale=2.0)
    assert row["Q_lower"] == expected and row["metric"] == "Linf" and row["torsion"] == 0.2
    assert main(["certify", str(path), "--json", "--metric", "Linf"]) == 0
    cert = Certificate.from_json(capsys.readouterr().out)
    assert cert.model["metric"] == "Linf" and gv.verify_certificate(soft, cert)
    assert main(["evaluate", str(path), "--json", "--torque-scale", "0.5"]) == 0
    assert json.loads(capsys.readouterr().out)["stable"] == 1
    for flags, field in (
        (["--metric", "L2"], "metric"),
        (["--torque-scale", "-1"], "torque_scale"),
    ):
        for command in ("quality", "certify", "evaluate"):
            assert main([command, str(path), *flags]) == 2
            assert field in capsys.readouterr().err


# --- peers' conventions (docs/guide/conventions.md) ---------------------------------------------


def test_peer_conventions_map_onto_the_api() -> None:
    """The conventions table of ``docs/guide/conventions.md``, each row shown on a grasp:

    * outward normals (Dex-Net): taken as given they describe another grasp (pulling, not pushing:
      a different value for the stable example); passing ``-n`` gives this project's value;
    * a torque scaling ``s`` (Dex-Net's ``torque_scaling``) equals contacts scaled by ``s``
      about ``z``, and torques divided by a radius ``r`` (GraspIt!'s ``maxRadius``, the largest
      vertex distance of the object, is such a number) are ``torque_scale = 1 / r``; here ``r``
      is the largest contact distance, the example having no mesh;
    * GraspIt's ``-1`` for a grasp that is not force closure: here ``Q = 0`` with the signed
      ``q < 0`` available (``signed=True``), and the certificate says ``unstable``;
    * a soft finger (GraspIt's friction ellipsoid, Dex-Net's torsion) is ``torsion > 0``.
    """
    g = Grasp.load(EXAMPLES / "three_finger_stable.json")
    outward = Grasp(g.contacts, -g.normals, g.mu, g.center_of_mass)  # a peer's normals, as given
    misread = gv.quality_lower(outward, 8)  # outward normals read as inward: another grasp
    assert abs(misread - gv.quality_lower(g, 8)) > 1e-3
    inward = Grasp(outward.contacts, -outward.normals, g.mu, g.center_of_mass)  # the mapping
    assert gv.quality_lower(inward, 8) == gv.quality_lower(g, 8)
    r_max = float(np.max(np.linalg.norm(g.offsets, axis=1)))
    assert gv.quality_lower(g, 8, torque_scale=1 / r_max) == pytest.approx(
        gv.quality_lower(_moved(g, 1 / r_max), 8), abs=1e-12
    )
    bad = Grasp.load(EXAMPLES / "unstable_top.json")
    assert gv.quality_lower(bad, 8) == 0.0 and gv.quality_lower(bad, 8, signed=True) < 0
    assert gv.certify(bad).verdict == "unstable"
    soft = Grasp(g.contacts, g.normals, g.mu, g.center_of_mass, torsion=0.01)
    assert gv.quality_lower(soft, 8) >= gv.quality_lower(g, 8) - 1e-12
    assert gv.certify(soft).model == {"metric": "L1", "torque_scale": 1.0}
