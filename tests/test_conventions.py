"""One home for the peers' conventions (``graspq_verify.conventions``), and GraspIt!'s torque
scale as its one definition: ``1 / maxRadius``, the largest distance of a mesh *vertex* from the
centre of mass, the object's number, which the audit takes from the object and never guesses
from the contacts."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

import graspq_verify as gv
from graspq_verify import GraspBatch, InvalidArgumentError, conventions
from graspq_verify.audit import CONVENTIONS, Convention, audit, audit_callable, write_claims
from graspq_verify.cli import main

trimesh = pytest.importorskip("trimesh")

from graspq_verify.objects import load_object, sample_surface_grasps  # noqa: E402

PACKAGE = Path(__file__).resolve().parents[1] / "graspq_verify"


@pytest.fixture(scope="module")
def box():  # an off-centre box: its vertices are farther from the centre than any face point
    mesh = trimesh.creation.box(extents=[0.1, 0.06, 0.04])
    mesh.apply_translation([0.3, -0.2, 0.1])
    return load_object(mesh, mu=1.0)


@pytest.fixture(scope="module")
def grasps(box) -> GraspBatch:
    return sample_surface_grasps(box, 12, m=4, seed=3)


def test_the_object_scales_are_the_definitions(box) -> None:
    """``graspit`` is one over the largest vertex distance from the centre of mass and
    ``dexnet`` one over the median bounding-box side, both computed here from the vertices."""
    vertices = np.asarray(box.mesh.vertices, dtype=float)
    radius = float(np.max(np.linalg.norm(vertices - box.center_of_mass, axis=1)))
    assert radius == pytest.approx(np.sqrt(0.05**2 + 0.03**2 + 0.02**2), rel=1e-12)
    assert box.max_radius == radius
    assert box.torque_scale("graspit") == 1.0 / radius
    sides = vertices.max(axis=0) - vertices.min(axis=0)
    assert box.torque_scale("dexnet") == 1.0 / float(np.median(sides))
    assert box.torque_scale("unit") == 1.0
    assert box.torque_scales == conventions.torque_scales(radius, sides)
    assert list(box.torque_scales) == list(conventions.TORQUE_CONVENTIONS)


def test_the_audit_under_graspit_uses_the_objects_number(box, grasps) -> None:
    """GraspIt's honest claims (``Q_8^-`` at ``1 / maxRadius``) audited with the object's scale
    are consistent, at exactly that scale; the contact-radius rule is another, larger ``lambda``
    under which the same honest claims are not all consistent (what the old ``graspit`` preset
    reported)."""
    lam = box.torque_scale("graspit")
    vertices = np.asarray(box.mesh.vertices, dtype=float)
    assert lam == 1.0 / np.max(np.linalg.norm(vertices - box.center_of_mass, axis=1))
    claims = gv.quality_lower(grasps, 8, torque_scale=lam)
    assert np.sum(claims > 0) >= 4
    result = audit(grasps, claims, edges=8, convention="graspit", torque_scale=lam)
    assert np.all(result.torque_scale == lam)
    assert list(result.kind) == ["consistent"] * len(grasps)
    contact = 1.0 / gv.contact_radius(grasps)
    assert np.all(contact > lam)  # contacts lie inside the vertex radius
    guessed = audit(grasps, claims, edges=8, convention="graspit", torque_scale="contact_radius")
    assert np.array_equal(guessed.torque_scale, contact)
    assert any(kind != "consistent" for kind in guessed.kind)


def test_the_contact_rule_made_honest_claims_impossible() -> None:
    """What the old ``graspit`` preset (``1 / r``, ``r`` the largest contact distance) did to
    honest GraspIt! claims of ``Q_20^-``: a larger ``lambda`` gives a larger ``Q`` (the wrench
    set is stretched along the torques), and one claim falls below ``Q - Err(r, 20)``."""
    rod = load_object(trimesh.creation.box(extents=[0.3, 0.04, 0.04]), mu=1.0)
    batch = sample_surface_grasps(rod, 40, m=4, seed=1).subset(np.array([11, 0, 1, 2]))
    lam = rod.torque_scale("graspit")
    claims = gv.quality_lower(batch, 20, torque_scale=lam)
    honest = audit(batch, claims, edges=20, convention="graspit", torque_scale=lam)
    assert honest.counts["consistent"] == len(batch)
    old = audit(batch, claims, edges=20, convention="graspit", torque_scale="contact_radius")
    assert list(old.kind) == ["impossible", "consistent", "inconsistent", "inconsistent"]
    assert old.rule[0] == "below"


def test_graspit_without_a_scale_is_refused(grasps) -> None:
    claims = np.zeros(len(grasps))
    for call in (
        lambda: audit(grasps, claims, convention="graspit"),
        lambda: audit_callable(lambda c, n, mu, z: 0.0, n=1, convention="graspit"),
    ):
        with pytest.raises(InvalidArgumentError) as info:
            call()
        assert info.value.field == "torque_scale"
        assert "obj.torque_scale('graspit')" in str(info.value)
        assert "largest distance of a mesh vertex" in str(info.value)
    for name in ("graspit", "dexnet"):  # by name, the object's number is needed too
        with pytest.raises(InvalidArgumentError, match=f"obj.torque_scale\\('{name}'\\)"):
            audit(grasps, claims, torque_scale=name)
    # the former rule's name says what it was and what to write
    for make in (
        lambda: audit(grasps, claims, torque_scale="max_radius"),
        lambda: Convention("mine", torque_scale="max_radius"),
    ):
        with pytest.raises(InvalidArgumentError, match="not GraspIt!'s maxRadius") as info:
            make()
        assert info.value.field == "torque_scale" and "contact_radius" in str(info.value)
    assert Convention("mine", torque_scale="unit").torque_scale == 1.0
    assert Convention("mine", torque_scale="Contact_Radius").torque_scale == "contact_radius"


def test_the_cli_audit_needs_a_scale_for_graspit(grasps, tmp_path, capsys) -> None:
    lam = 16.0
    claims = gv.quality_lower(grasps[:3], 8, torque_scale=lam)
    path = tmp_path / "claims.npz"
    write_claims(path, grasps[:3], claims, edges=8, convention="graspit")
    out = str(tmp_path / "out")
    assert main(["audit", str(path), "--out", out]) == 2  # the file's convention is graspit
    assert "torque_scale" in capsys.readouterr().err
    assert main(["audit", str(path), "--torque-scale", str(lam), "--out", out, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["counts"]["consistent"] == 3


def test_one_definition_each() -> None:
    """The presets read the peers' normals and sentinels from ``conventions``; the names
    ``torque_scale=`` knows are its ``TORQUE_CONVENTIONS`` everywhere."""
    from graspq_verify import model, objects

    for name, peer in conventions.PEERS.items():
        preset = CONVENTIONS[name]
        assert (preset.normals, preset.negative) == (peer.normals, peer.negative)
    assert CONVENTIONS["graspit"].torque_scale == "graspit"
    assert conventions.PEERS["graspit"].not_fc == -1.0
    assert objects.TORQUE_CONVENTIONS is conventions.TORQUE_CONVENTIONS
    assert model.TORQUE_CONVENTIONS is conventions.TORQUE_CONVENTIONS
    assert set(conventions.OBJECT_CONVENTIONS) < set(conventions.TORQUE_CONVENTIONS)


def test_conventions_sits_low_in_the_layers() -> None:
    """``conventions.py`` imports the standard library and numpy only (model, objects, audit
    and the CLI import it, never the other way round)."""
    tree = ast.parse((PACKAGE / "conventions.py").read_text())
    roots = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            roots |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, "no import from the package"
            roots.add((node.module or "").split(".")[0])
    assert roots <= {"__future__", "dataclasses", "typing", "numpy"}, roots
