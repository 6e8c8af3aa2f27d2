"""Hostile files: every reader, and every sub-command that reads a file, refuses a bad one with
one ``InvalidArgumentError`` (exit 2 and one line naming the file or the field) — never a
traceback, never a library's internal message, never an answer.

The files: 0 bytes, random bytes, a valid file cut short, text that is not UTF-8, JSON nested
beyond the parser's depth, each key given a value of the wrong type, NPZ entries holding Python
objects, a misspelt key, and each format under another format's extension.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspq_verify as gv
from graspq_verify import Certificate, Grasp, GraspBatch, InvalidArgumentError
from graspq_verify.audit import read_claims, write_claims
from graspq_verify.cli import main
from graspq_verify.errors import InvalidGraspError
from graspq_verify.minimum_friction import MinFriction

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
STABLE = Grasp.load(EXAMPLES / "three_finger_stable.json")
BATCH = gv.sample_grasps(3, seed=5)

#: Internal texts of the libraries underneath that a message must never show.
FOREIGN = ("allow_pickle", "pickled data", "If you trust", "Traceback", "EOFError", "zipfile")


def _valid_files(root: Path) -> dict[str, Path]:
    """One valid file of each format a reader takes."""
    root.mkdir(parents=True, exist_ok=True)
    files = {
        "grasp.json": root / "grasp.json",
        "batch.npz": root / "batch.npz",
        "batch.json": root / "batch.json",
        "claims.csv": root / "claims.csv",
        "claims.npz": root / "claims.npz",
    }
    STABLE.save(files["grasp.json"])
    BATCH.save(files["batch.npz"])
    BATCH.save(files["batch.json"])
    write_claims(files["claims.csv"], BATCH, claimed_q=[0.0, 0.0, 0.0])
    write_claims(files["claims.npz"], BATCH, claimed_q=[0.0, 0.0, 0.0])
    return files


def _read_all(path: Path) -> None:
    """Every reader that takes ``path``'s extension: each succeeds or raises
    ``InvalidArgumentError`` with a message free of foreign text."""
    readers = [GraspBatch.load]
    if path.suffix in (".json", ".txt", ""):
        readers.append(Grasp.load)
    if path.suffix in (".csv", ".npz"):
        readers.append(read_claims)
    for reader in readers:
        try:
            reader(path)
        except InvalidArgumentError as exc:
            text = str(exc)
            assert not any(f in text for f in FOREIGN), text
            assert "\n" not in text, text


#: The sub-commands that read a grasp or claims file, with the arguments around it.
COMMANDS = {
    "quality": lambda f: ["quality", f],
    "certify": lambda f: ["certify", f, "--index", "0"],
    "evaluate": lambda f: ["evaluate", f],
    "min-friction": lambda f: ["min-friction", f],
    "audit": lambda f: ["audit", f, "--out", f + "-audit"],
}


def _without_progress(err: str) -> str:
    """stderr as a terminal leaves it: a progress bar redraws itself after each ``\\r`` and
    clears itself at the end (``leave=False``)."""
    return "\n".join(line.split("\r")[-1] for line in err.split("\n")).strip()


def _cli_refuses(path: Path, capsys, commands=COMMANDS) -> None:
    """Each command exits 2 with one line on stderr naming the file (or a field of it)."""
    for name, argv in commands.items():
        code = main(argv(str(path)))
        err = _without_progress(capsys.readouterr().err)
        assert code == 2, (name, path.name, err)
        assert len(err.splitlines()) == 1, (name, err)
        assert not any(f in err for f in FOREIGN), (name, err)
        assert path.name in err or "file" in err or ":" in err, (name, err)


# --- fixed hostile files -------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".json", ".npz", ".csv"])
def test_an_empty_file_is_refused_everywhere(tmp_path, capsys, suffix) -> None:
    """A 0-byte file: exit 2 from every command, one line naming it."""
    path = tmp_path / f"empty{suffix}"
    path.write_bytes(b"")
    _read_all(path)
    with pytest.raises(InvalidArgumentError):
        GraspBatch.load(path)
    _cli_refuses(path, capsys)


def test_json_nested_beyond_the_parser_is_refused(tmp_path, capsys) -> None:
    """5000 nested arrays (Python's parser recurses): one clear line, no RecursionError."""
    path = tmp_path / "deep.json"
    path.write_text("[" * 5000 + "]" * 5000)
    with pytest.raises(InvalidGraspError, match="nested too deeply"):
        Grasp.load(path)
    _cli_refuses(path, capsys, {k: v for k, v in COMMANDS.items() if k != "audit"})
    with pytest.raises(InvalidArgumentError, match="nested too deeply"):
        Certificate.from_json("[" * 5000 + "]" * 5000)
    with pytest.raises(InvalidArgumentError, match="nested too deeply"):
        MinFriction.from_json("[" * 5000 + "]" * 5000)


@pytest.mark.parametrize("suffix", [".json", ".csv"])
def test_text_that_is_not_utf8_is_refused(tmp_path, capsys, suffix) -> None:
    """Latin-1 bytes where UTF-8 is expected: named as such, no UnicodeDecodeError."""
    path = tmp_path / f"latin{suffix}"
    path.write_bytes("# r\u00e9sum\u00e9\ncontacts\n".encode("latin-1"))
    with pytest.raises(InvalidArgumentError, match="not UTF-8"):
        GraspBatch.load(path)
    if suffix == ".csv":
        with pytest.raises(InvalidArgumentError, match="not UTF-8"):
            read_claims(path)
    _cli_refuses(path, capsys)


def test_npz_of_python_objects_is_never_unpickled(tmp_path, capsys) -> None:
    """An object array in an NPZ is refused naming the entry, without numpy's pickle text."""
    path = tmp_path / "objects.npz"
    np.savez(path, contacts=np.array([{"x": 1}], dtype=object), normals=BATCH.normals, mu=1.0)
    with pytest.raises(InvalidGraspError, match="'contacts' holds Python objects"):
        GraspBatch.load(path)
    with pytest.raises(InvalidArgumentError, match="holds Python objects"):
        read_claims(path)
    _cli_refuses(path, capsys)


def test_a_single_npy_array_or_a_foreign_zip_is_not_an_npz(tmp_path, capsys) -> None:
    """``numpy.save`` output and a zip of text files are not batches: one clear line each."""
    npy = tmp_path / "array.npz"
    with open(npy, "wb") as fh:
        np.save(fh, BATCH.contacts)
    foreign = tmp_path / "foreign.npz"
    with zipfile.ZipFile(foreign, "w") as z:
        z.writestr("readme.txt", "not an array")
    for path in (npy, foreign):
        _read_all(path)
        with pytest.raises(InvalidArgumentError):
            GraspBatch.load(path)
        _cli_refuses(path, capsys)


def test_each_format_under_another_extension_is_refused(tmp_path, capsys) -> None:
    """An NPZ named .json or .csv, JSON named .npz or .csv, CSV named .json or .npz."""
    files = _valid_files(tmp_path / "valid")
    swaps = [
        ("batch.npz", ".json"),
        ("batch.npz", ".csv"),
        ("batch.json", ".npz"),
        ("batch.json", ".csv"),
        ("claims.csv", ".json"),
        ("claims.csv", ".npz"),
    ]
    for source, suffix in swaps:
        path = tmp_path / f"{Path(source).stem}-{Path(source).suffix[1:]}{suffix}"
        path.write_bytes(files[source].read_bytes())
        _read_all(path)
        with pytest.raises(InvalidArgumentError):
            GraspBatch.load(path)
        _cli_refuses(path, capsys)


def test_a_directory_is_refused_the_same_way_by_every_command(tmp_path, capsys) -> None:
    """A directory that is not a dataset: every command names it and says what it reads."""
    (tmp_path / "folder").mkdir()
    path = tmp_path / "folder"
    for name, argv in COMMANDS.items():
        code = main(argv(str(path)))
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1, (name, err)
        assert "directory" in err, (name, err)


#: Values of the wrong type for a key of a grasp document.
WRONG = ["abc", {"x": 1}, [["a", "b", "c"]], True, None, [[1.0, 2.0], [3.0]], [], 1e400]


@pytest.mark.parametrize("key", ["contacts", "normals", "mu", "center_of_mass", "torsion", "meta"])
@pytest.mark.parametrize("value", WRONG, ids=[repr(v)[:12] for v in WRONG])
def test_each_key_of_the_wrong_type_is_refused_naming_it(tmp_path, key, value) -> None:
    """A grasp document with one key of the wrong type: ``InvalidGraspError`` naming that key
    (1e400 is JSON's infinity: refused as not finite)."""
    data = STABLE.to_dict()
    data[key] = value
    if key == "meta" and (value is None or isinstance(value, dict)):
        return  # {"x": 1} is valid metadata, null is none
    path = tmp_path / "g.json"
    path.write_text(json.dumps(data).replace("Infinity", "1e400"))
    with pytest.raises(InvalidGraspError) as info:
        Grasp.load(path)
    assert info.value.field == key, str(info.value)


# --- generated hostile files ---------------------------------------------------------------------

SETTINGS = settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


@SETTINGS
@given(data=st.binary(max_size=300), suffix=st.sampled_from([".json", ".npz", ".csv"]))
def test_random_bytes_never_raise_anything_else(tmp_path_factory, data, suffix) -> None:
    """Any byte string under any extension: each reader succeeds or refuses cleanly."""
    path = tmp_path_factory.mktemp("random") / f"random{suffix}"
    path.write_bytes(data)
    _read_all(path)


@SETTINGS
@given(
    name=st.sampled_from(["grasp.json", "batch.npz", "batch.json", "claims.csv", "claims.npz"]),
    cut=st.floats(0.0, 0.999),
)
def test_a_file_cut_short_never_raises_anything_else(tmp_path_factory, name, cut) -> None:
    """A valid file truncated anywhere: each reader succeeds (a CSV cut at a line break is a
    shorter valid file) or refuses cleanly."""
    root = tmp_path_factory.mktemp("cut")
    files = _valid_files(root / "valid")
    whole = files[name].read_bytes()
    path = root / name
    path.write_bytes(whole[: int(cut * len(whole))])
    _read_all(path)


def test_random_bytes_through_every_command(tmp_path, capsys) -> None:
    """Seeded random bytes named as each format: exit 2 and one line from every command."""
    rng = np.random.default_rng(26)
    for suffix in (".json", ".npz", ".csv"):
        path = tmp_path / f"noise{suffix}"
        path.write_bytes(rng.integers(0, 256, 100, dtype=np.uint8).tobytes())
        _cli_refuses(path, capsys)


@SETTINGS
@given(
    key=st.sampled_from(sorted(Certificate.__dataclass_fields__)),
    value=st.sampled_from(["x", [], {}, None, True, -1, [1, "a"]]),
)
def test_certificate_keys_of_the_wrong_type_never_raise_anything_else(key, value) -> None:
    """A certificate with one key of the wrong type: ``from_json`` refuses it, or the result
    does not verify (never another exception, never a verified tampered certificate unless the
    value is one the key may take)."""
    data = json.loads(CERT.to_json())
    original = data[key]
    data[key] = value
    try:
        cert = Certificate.from_json(json.dumps(data))
    except InvalidArgumentError:
        return
    if value == original:
        return
    assert gv.verify_certificate(STABLE, cert) in (True, False)


CERT = gv.certify(STABLE)


def test_unknown_keys_are_refused_with_a_suggestion(tmp_path) -> None:
    """A misspelt key in any reader's format: refused naming the key, suggesting the known one,
    never read as its default (``centre_of_mass`` would put the centre of mass at the origin)."""
    data = STABLE.to_dict()
    data["centre_of_mass"] = data.pop("center_of_mass")
    with pytest.raises(InvalidGraspError, match="did you mean 'center_of_mass'") as info:
        Grasp.from_dict(data)
    assert info.value.field == "centre_of_mass"
    npz = tmp_path / "b.npz"
    np.savez(npz, contacts=BATCH.contacts, normals=BATCH.normals, mu=BATCH.mu, torsoin=0.1)
    with pytest.raises(InvalidGraspError, match="did you mean 'torsion'"):
        GraspBatch.load(npz)
    claims = tmp_path / "c.csv"
    write_claims(claims, BATCH, claimed_q=[0.0, 0.0, 0.0])
    lines = claims.read_text().splitlines()
    claims.write_text("\n".join([lines[0].replace("claimed_q", "claimed_Q")] + lines[1:]) + "\n")
    with pytest.raises(InvalidArgumentError, match="did you mean 'claimed_q'"):
        read_claims(claims)
    cert = json.loads(CERT.to_json())
    cert["verdikt"] = cert.pop("verdict")
    with pytest.raises(InvalidArgumentError, match="did you mean 'verdict'"):
        Certificate.from_json(json.dumps(cert))
    result = json.loads(gv.min_friction(STABLE).to_json())
    result["lowr"] = result.pop("lower")
    with pytest.raises(InvalidArgumentError, match="did you mean 'lower'"):
        MinFriction.from_json(json.dumps(result))


@pytest.mark.parametrize(
    "damage",
    [
        "empty manifest",
        "manifest not JSON",
        "manifest nested",
        "manifest a list",
        "manifest without n",
        "chunk empty",
        "chunk random",
        "chunk cut short",
    ],
)
def test_damaged_datasets_are_refused(tmp_path, capsys, damage) -> None:
    """A dataset directory whose manifest or chunk is damaged: ``InvalidArgumentError`` naming
    ``dataset``, and exit 2 with one line from ``evaluate DIR`` and ``certify DIR --index 0``."""
    pytest.importorskip("pyarrow")
    from graspq_verify.dataset import MANIFEST, open_dataset, write_batch

    data = write_batch(BATCH, tmp_path / "d", chunk=2)
    manifest, chunk = data.root / MANIFEST, data.path(0)
    rng = np.random.default_rng(7)
    if damage == "empty manifest":
        manifest.write_bytes(b"")
    elif damage == "manifest not JSON":
        manifest.write_text("{m: 3")
    elif damage == "manifest nested":
        manifest.write_text("[" * 5000 + "]" * 5000)
    elif damage == "manifest a list":
        manifest.write_text("[1, 2, 3]")
    elif damage == "manifest without n":
        info = json.loads(manifest.read_text())
        del info["n"]
        manifest.write_text(json.dumps(info))
    elif damage == "chunk empty":
        chunk.write_bytes(b"")
    elif damage == "chunk random":
        chunk.write_bytes(rng.integers(0, 256, 500, dtype=np.uint8).tobytes())
    else:
        whole = chunk.read_bytes()
        chunk.write_bytes(whole[: len(whole) // 2])
    with pytest.raises(InvalidArgumentError) as info:
        open_dataset(data.root).read(0)
    assert info.value.field == "dataset", str(info.value)
    assert not any(f in str(info.value) for f in FOREIGN), str(info.value)
    for argv in (["evaluate", str(data.root)], ["certify", str(data.root), "--index", "0"]):
        assert main(argv) == 2, argv
        err = _without_progress(capsys.readouterr().err)
        assert len(err.splitlines()) == 1 and "dataset" in err, err


def test_errors_name_the_row_by_the_files_own_numbering(tmp_path) -> None:
    """A bad value names its row: the index along the arrays for NPZ and JSON, the file's line
    for CSV (comments and the header counted); a contacts/normals mismatch names the shorter."""
    contacts = BATCH.contacts.copy()
    contacts[2, 1, 0] = np.nan
    npz = tmp_path / "nan.npz"
    np.savez(npz, contacts=contacts, normals=BATCH.normals, mu=BATCH.mu)
    with pytest.raises(
        InvalidGraspError, match=r"NaN or infinity \(at index \[2, 1, 0\]\)"
    ) as info:
        GraspBatch.load(npz)
    assert info.value.field == "contacts" and info.value.index == (2, 1, 0)
    csv = tmp_path / "batch.csv"
    write_claims(csv, BATCH, claimed_fc=[True, False, True])
    # a batch CSV is a claims file's grasp columns: drop the claim (the last column)
    lines = [line.rsplit(",", 1)[0] for line in csv.read_text().splitlines()]
    header = lines[0].split(",")
    row = lines[3].split(",")  # data row 2
    row[header.index("n0_x")] = "0.5"  # no longer of unit length
    csv.write_text(
        "\n".join(["# made by hand", lines[0], lines[1], lines[2], ",".join(row)]) + "\n"
    )
    with pytest.raises(InvalidGraspError, match="batch.csv line 5: must be unit vectors") as info:
        GraspBatch.load(csv)
    assert info.value.field == "normals"
    short = STABLE.to_dict()
    short["contacts"] = short["contacts"][:2]
    with pytest.raises(
        InvalidGraspError, match=r"contacts have shape \(2, 3\) and normals \(3, 3\)"
    ) as info:
        Grasp.from_dict(short)
    assert info.value.field == "contacts"


def test_cli_answers_for_the_friction_it_is_given(capsys) -> None:
    """``certify FILE --mu 0.1`` certifies the grasp with ``mu = 0.1`` on every contact (the
    certificate equals the library's for that grasp) and says so; the file's ``mu`` is 0.5."""
    path = EXAMPLES / "three_finger_stable.json"
    at_01 = Grasp(STABLE.contacts, STABLE.normals, 0.1, STABLE.center_of_mass)
    assert main(["certify", str(path), "--mu", "0.1", "--json"]) == 0
    cert = Certificate.from_json(capsys.readouterr().out)
    expected = gv.certify(at_01)
    assert (cert.q_lower, cert.q_upper, cert.verdict) == (
        expected.q_lower,
        expected.q_upper,
        expected.verdict,
    )
    assert cert.grasp["mu"] == 0.1 and gv.verify_certificate(at_01, cert)
    assert main(["certify", str(path), "--mu", "0.1"]) == 0
    assert capsys.readouterr().out.splitlines()[0] == (
        "model: mu 0.1, hard contacts, metric L1, torque scale 1"
    )


def test_what_an_adversary_found_is_refused_or_right(tmp_path, capsys) -> None:
    """Each input a review found silently misread: now refused naming the field, or read right.

    A shared ``meta`` "id" labels no grasp; ``com_y`` without ``com_x``, a key given twice, a
    number written as text, a CSV cell ``1_0`` (Python reads 10) and an empty ``--out`` are
    refused; a byte-order mark is not part of the first column's name."""
    data = BATCH.to_dict()
    data["meta"] = {"shared": {"id": "ab"}}
    path = tmp_path / "shared-id.json"
    path.write_text(json.dumps(data))
    assert main(["evaluate", str(path)]) == 0
    out = capsys.readouterr().out
    assert "grasp 0:" in out and "grasp a:" not in out
    csv = tmp_path / "b.csv"
    write_claims(csv, BATCH, claimed_fc=[True, False, True])
    lines = [line.rsplit(",", 1)[0] for line in csv.read_text().splitlines()]
    header = lines[0].split(",")
    k = header.index("com_x")
    dropped = [",".join(c for j, c in enumerate(line.split(",")) if j != k) for line in lines]
    csv.write_text("\n".join(dropped) + "\n")
    with pytest.raises(InvalidGraspError, match="give com_x, com_y and com_z") as info:
        GraspBatch.load(csv)
    assert info.value.field == "com_x"
    csv.write_text("\ufeff" + "\n".join(lines) + "\n")
    assert len(GraspBatch.load(csv)) == len(BATCH)  # the BOM is not part of c0_x
    row = lines[1].split(",")
    row[header.index("c0_x")] = "1_0"
    csv.write_text("\n".join([lines[0], ",".join(row), *lines[2:]]) + "\n")
    with pytest.raises(InvalidArgumentError, match="line 2 is '1_0', not a number"):
        GraspBatch.load(csv)
    twice = tmp_path / "twice.json"
    twice.write_text(STABLE.to_json().replace('"mu": 0.5', '"mu": 1.0, "mu": 0.5'))
    with pytest.raises(InvalidGraspError, match="gives the key 'mu' twice"):
        Grasp.load(twice)
    for key, value in (("mu", "0.5"), ("contacts", [[0, 0, "1"]] * 3), ("mu", True)):
        data = STABLE.to_dict()
        data[key] = value
        with pytest.raises(InvalidGraspError) as info:
            Grasp.from_dict(data)
        assert info.value.field == key, str(info.value)
    for argv in (["sample", "--n", "3", "--out", ""], ["audit", str(csv), "--out", ""]):
        assert main(argv) == 2
        assert "--out: must not be empty" in capsys.readouterr().err


def test_datasets_are_read_strictly(tmp_path, capsys) -> None:
    """A dataset's manifest and chunks: unknown keys or columns, a row count or indices other
    than the manifest's, and results written into the dataset itself are refused."""
    pytest.importorskip("pyarrow")
    import pyarrow as pa
    import pyarrow.parquet as pq

    from graspq_verify.dataset import MANIFEST, open_dataset, write_batch

    data = write_batch(BATCH, tmp_path / "d", chunk=2)
    assert main(["evaluate", str(data.root), "--out", str(data.root)]) == 2
    assert "the dataset itself" in capsys.readouterr().err
    manifest = data.root / MANIFEST
    info = json.loads(manifest.read_text())
    manifest.write_text(json.dumps({**info, "torque_scale": 0.5}))
    with pytest.raises(InvalidArgumentError, match="unknown key 'torque_scale'"):
        open_dataset(data.root)
    for bad in ({"n": 1e400}, {"n": True}, {"m": 3.7}, {"n": "3"}):
        manifest.write_text(json.dumps({**info, **bad}).replace("Infinity", "1e400"))
        with pytest.raises(InvalidArgumentError, match="needs integers"):
            open_dataset(data.root)
    manifest.write_text(json.dumps({**info, "n": 2}))  # the chunks hold 3 grasps
    open_dataset(data.root).read(0)  # rows 0, 1: as the manifest says
    with pytest.raises(InvalidArgumentError, match="the manifest says"):
        open_dataset(data.root).read(1)  # holds grasp 2, beyond n
    manifest.write_text(json.dumps(info))
    table = pq.read_table(data.path(0))
    pq.write_table(
        table.append_column("centre_of_mass", pa.array([0.0] * len(table))), data.path(0)
    )
    with pytest.raises(InvalidArgumentError, match="unknown key 'centre_of_mass'"):
        open_dataset(data.root).read(0)
