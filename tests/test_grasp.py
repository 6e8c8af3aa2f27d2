"""Grasp and GraspBatch: validation naming the field, normalisation, JSON / NPZ round trips."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspq_verify import Grasp, GraspBatch, InvalidGraspError, sample_grasps

C = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
N = [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]


def test_normals_within_tolerance_are_normalised() -> None:
    g = Grasp(C, np.array(N) * (1 + 5e-7), 0.5)
    np.testing.assert_allclose(np.linalg.norm(g.normals, axis=1), 1.0, atol=1e-15)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(contacts=C, normals=np.array(N) * 1.001, mu=0.5), "normals"),
        (dict(contacts=C, normals=[[0, 0, 0]] * 3, mu=0.5), "normals"),
        (dict(contacts=C, normals=N, mu=0.0), "mu"),
        (dict(contacts=C, normals=N, mu=-1.0), "mu"),
        (dict(contacts=C, normals=N, mu=float("nan")), "mu"),
        (dict(contacts=[[np.nan, 0, 0]] + C[1:], normals=N, mu=0.5), "contacts"),
        (dict(contacts=C, normals=[[np.inf, 0, 0]] + N[1:], mu=0.5), "normals"),
        (dict(contacts=C, normals=N[:2], mu=0.5), "normals"),
        (dict(contacts=[[1.0, 2.0]], normals=[[1.0, 0.0]], mu=0.5), "contacts"),
        (dict(contacts=np.zeros((0, 3)), normals=np.zeros((0, 3)), mu=0.5), "contacts"),
        (dict(contacts=C, normals=N, mu=0.5, center_of_mass=[0, 0]), "center_of_mass"),
        (dict(contacts=C, normals=N, mu="abc"), "mu"),
    ],
)
def test_bad_input_names_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(InvalidGraspError) as info:
        Grasp(**kwargs)
    assert info.value.field == field
    assert str(info.value).startswith(field)
    assert isinstance(info.value, ValueError)


def test_one_contact_is_valid() -> None:
    assert Grasp([[0, 0, 1]], [[0, 0, -1]], 1.0).m == 1


def test_batch_validation() -> None:
    with pytest.raises(InvalidGraspError, match="empty"):
        GraspBatch(np.zeros((0, 3, 3)), np.zeros((0, 3, 3)), 1.0)
    with pytest.raises(InvalidGraspError) as info:
        GraspBatch(np.zeros((2, 3, 3)), np.tile(np.array(N), (2, 1, 1)), [1.0, 2.0, 3.0])
    assert info.value.field == "mu"


def test_json_round_trip(tmp_path) -> None:
    g = Grasp(C, N, 0.7, [0.1, 0.2, 0.3])
    path = tmp_path / "g.json"
    g.save(path)
    back = Grasp.load(path)
    np.testing.assert_array_equal(back.contacts, g.contacts)
    np.testing.assert_array_equal(back.normals, g.normals)
    np.testing.assert_array_equal(back.center_of_mass, g.center_of_mass)
    assert back.mu == g.mu
    assert set(json.loads(path.read_text())) == {"contacts", "normals", "mu", "center_of_mass"}


@pytest.mark.parametrize("suffix", [".npz", ".json"])
def test_batch_round_trip(tmp_path, suffix: str) -> None:
    batch = sample_grasps(5, m=4, seed=3)
    path = tmp_path / f"b{suffix}"
    batch.save(path)
    back = GraspBatch.load(path)
    for key in ("contacts", "normals", "mu", "center_of_mass"):
        np.testing.assert_array_equal(getattr(back, key), getattr(batch, key))


def test_single_grasp_file_loads_as_batch_of_one(tmp_path) -> None:
    path = tmp_path / "g.json"
    Grasp(C, N, 0.7).save(path)
    assert len(GraspBatch.load(path)) == 1


def test_missing_key_and_malformed_json(tmp_path) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"contacts": C, "mu": 1.0}))
    with pytest.raises(InvalidGraspError, match="^normals: missing key"):
        Grasp.load(path)
    path.write_text("{not json")
    with pytest.raises(InvalidGraspError, match="^file:"):
        Grasp.load(path)
    with pytest.raises(InvalidGraspError, match="^file:"):
        Grasp.load(tmp_path / "absent.json")


def test_batch_indexing_and_subset() -> None:
    batch = sample_grasps(6, seed=1, mu=0.5)
    g = batch[2]
    np.testing.assert_array_equal(g.contacts, batch.contacts[2])
    assert g.mu == 0.5
    sub = batch.subset(np.array([True, False, True, False, False, True]))
    assert len(sub) == 3
    assert len(GraspBatch.from_grasps(list(batch))) == 6


def test_grasp_meta_is_plain_json_and_round_trips(tmp_path) -> None:
    g = Grasp(
        C, N, 0.7, meta={"object": "box", "center": np.array([0.5, 0.0, 1.0]), "k": np.int64(3)}
    )
    assert g.meta == {"object": "box", "center": [0.5, 0.0, 1.0], "k": 3}
    assert type(g.meta["k"]) is int
    path = tmp_path / "g.json"
    g.save(path)
    assert json.loads(path.read_text())["meta"] == g.meta
    assert Grasp.load(path).meta == g.meta
    assert Grasp(C, N, 0.7).meta == {}
    assert "meta" not in Grasp(C, N, 0.7).to_dict()
    assert g.as_batch().meta == {}  # internal constructors drop it


@pytest.mark.parametrize("meta", ["object", {"a": {1, 2}}, {"a": object()}, {1: "x"}])
def test_bad_meta_names_the_field(meta) -> None:
    with pytest.raises(InvalidGraspError) as info:
        Grasp(C, N, 0.7, meta=meta)
    assert info.value.field == "meta"
    with pytest.raises(InvalidGraspError) as info:
        GraspBatch(np.array([C] * 2), np.array([N] * 2), 0.7, meta=meta)
    assert info.value.field == "meta"


def test_batch_meta_per_grasp_and_shared(tmp_path) -> None:
    batch = sample_grasps(5, m=3, seed=2)
    meta = {
        "index": np.arange(5) * 10,
        "pose": np.arange(15.0).reshape(5, 3),
        "label": np.array(list("abcde")),
        "object": "box",
        "invalid": [{"index": 7, "reason": "misses"}],
        "triple": np.array([1.0, 2.0, 3.0]),  # not 5 rows: shared, as a list
    }
    b = GraspBatch(batch.contacts, batch.normals, batch.mu, meta=meta)
    assert b.meta["triple"] == [1.0, 2.0, 3.0] and b.meta["object"] == "box"
    assert not b.meta["index"].flags.writeable
    sub = b.subset(np.array([False, True, False, True, False]))
    np.testing.assert_array_equal(sub.meta["index"], [10, 30])
    np.testing.assert_array_equal(sub.meta["pose"], meta["pose"][[1, 3]])
    assert sub.meta["object"] == "box" and sub.meta["invalid"] == meta["invalid"]
    np.testing.assert_array_equal(b[1:3].meta["label"], ["b", "c"])
    g = b[4]
    assert g.meta["index"] == 40 and type(g.meta["index"]) is int
    assert g.meta["pose"] == [12.0, 13.0, 14.0] and g.meta["label"] == "e"
    assert g.meta["object"] == "box"
    for suffix in (".npz", ".json"):
        path = tmp_path / f"b{suffix}"
        b.save(path)
        back = GraspBatch.load(path)
        assert set(back.meta) == set(b.meta)
        for key in ("index", "pose", "label"):
            np.testing.assert_array_equal(back.meta[key], b.meta[key])
            assert back.meta[key].dtype.kind == b.meta[key].dtype.kind
        for key in ("object", "invalid", "triple"):
            assert back.meta[key] == b.meta[key]
    with np.load(tmp_path / "b.npz") as npz:
        assert {"meta.index", "meta.pose", "meta.label", "meta.json"} <= set(npz.files)
        assert json.loads(str(npz["meta.json"]))["object"] == "box"
    # a batch without meta writes exactly the keys it always did
    batch.save(tmp_path / "plain.npz")
    with np.load(tmp_path / "plain.npz") as npz:
        assert set(npz.files) == {"contacts", "normals", "mu", "center_of_mass"}
    assert "meta" not in batch.to_dict() and GraspBatch.load(tmp_path / "plain.npz").meta == {}


def test_bad_batch_meta() -> None:
    batch = sample_grasps(3, seed=0)
    for meta in ({"x": np.array([object()] * 3)}, {"json": np.zeros(3)}):
        with pytest.raises(InvalidGraspError) as info:
            GraspBatch(batch.contacts, batch.normals, batch.mu, meta=meta)
        assert info.value.field == "meta"
    data = batch.to_dict()
    data["meta"] = {"per_grasp": {"x": [1, 2]}}
    with pytest.raises(InvalidGraspError, match="3 rows") as info:
        GraspBatch.from_dict(data)
    assert info.value.field == "meta"
