"""Chunked datasets and the pipeline on Dask (``dataset.py``, ``distributed.py``): values bitwise
equal to the single-process path, results written once per chunk, resumption, a worker killed
in the middle of a run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from graspq_verify import Certificate, evaluate, evaluate_dataset
from graspq_verify.cli import main
from graspq_verify.dataset import (
    chunk_name,
    load_dataset,
    open_dataset,
    sample_chunk,
    sample_dataset,
    write_batch,
)
from graspq_verify.distributed import COMMITS, ChunkSummary
from graspq_verify.errors import InvalidArgumentError
from graspq_verify.sampling import sample_grasps

distributed = pytest.importorskip("distributed")  # the README's test command installs it
pq = pytest.importorskip("pyarrow.parquet")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("d2")
    sample_dataset(root, 9000, chunk=1000, seed=7)
    return root


def test_chunks_are_reproducible_on_their_own(tmp_path) -> None:
    """Chunk ``c`` depends on ``(seed, c)`` and its size only: two datasets of different ``n``
    share their first chunks bitwise, and a chunk drawn alone equals its file."""
    a = sample_dataset(tmp_path / "a", 2500, chunk=1000, seed=3)
    b = sample_dataset(tmp_path / "b", 4000, chunk=1000, seed=3)
    for c in (0, 1):
        _, ga = a.read(c)
        _, gb = b.read(c)
        assert np.array_equal(ga.contacts, gb.contacts) and np.array_equal(ga.normals, gb.normals)
    index, last = a.read(2)
    assert len(last) == 500 and index[0] == 2000 and index[-1] == 2499
    alone = sample_chunk(1, 1000, 3, 2.0, 1.0, 3)
    assert np.array_equal(alone.contacts, a.read(1)[1].contacts)


def test_values_are_bitwise_the_single_process_ones(data, client) -> None:
    """``evaluate_dataset(dataset, client=...)`` returns the ``Evaluation`` of the whole
    dataset, equal bit for bit to ``evaluate(load_dataset(...))`` in this process, stage by
    stage."""
    chunked = evaluate_dataset(data, 8, client=client)
    single = evaluate(load_dataset(data), 8)
    assert np.array_equal(chunked.values, single.values)
    assert np.array_equal(chunked.decided_by, single.decided_by)
    assert chunked.counts == single.counts


def test_results_per_chunk_and_resumption(data, client, tmp_path) -> None:
    """With ``out`` every chunk is a Parquet file of its grasps' results; a run that stopped
    part-way (two chunks missing, a temporary file left behind) resumes to the same files."""
    out = tmp_path / "r"
    first = evaluate_dataset(data, 8, client=client, out=out)
    assert isinstance(first, ChunkSummary) and first.computed == 9 and first.grasps == 9000
    single = evaluate(load_dataset(data), 8)
    table = pq.read_table(out)  # the directory reads as one table
    order = np.argsort(np.asarray(table.column("index")))
    assert np.array_equal(np.asarray(table.column("Q_lower"))[order], single.values)
    reference = {c: pq.read_table(out / chunk_name(c)) for c in range(9)}
    (out / chunk_name(3)).unlink()
    (out / chunk_name(7)).unlink()
    (out / ".part-00003.parquet.1.2.tmp").write_bytes(b"half a file")
    again = evaluate_dataset(data, 8, client=client, out=out)
    assert (again.computed, again.skipped) == (2, 7)
    assert again.stable == first.stable and again.counts == first.counts
    for c in range(9):
        assert pq.read_table(out / chunk_name(c)).equals(reference[c])
    with pytest.raises(InvalidArgumentError, match="out"):
        evaluate_dataset(data, 20, client=client, out=out)  # other settings: refused, not mixed


@pytest.mark.slow  # ~35 s: a worker process is killed and the chunk recomputed
def test_a_killed_worker_loses_no_chunk(client, tmp_path) -> None:
    """One of two workers is killed while chunks run: its task is rescheduled, and every chunk
    is committed exactly once (``_commits.log``), with the values of a clean run."""
    root = tmp_path / "d"
    sample_dataset(root, 16000, chunk=1000, seed=11)
    out = tmp_path / "r"
    result: dict[str, object] = {}

    def run() -> None:
        result["summary"] = evaluate_dataset(root, 8, client=client, out=out)

    worker = threading.Thread(target=run)
    worker.start()
    deadline = time.monotonic() + 60
    while not (out / COMMITS).is_file() and time.monotonic() < deadline:
        time.sleep(0.05)
    pids = client.run(os.getpid)  # {worker address: pid}
    os.kill(pids[sorted(pids)[0]], signal.SIGKILL)  # its nanny starts a new one
    # the kill came in the middle of the run: it had not finished, not every chunk was done
    assert worker.is_alive()
    assert len((out / COMMITS).read_text().split()) < 16
    worker.join(timeout=180)
    summary = result["summary"]
    assert isinstance(summary, ChunkSummary) and summary.grasps == 16000
    commits = (out / COMMITS).read_text().split()
    assert sorted(commits, key=int) == [str(c) for c in range(16)]
    single = evaluate(load_dataset(root), 8)
    table = pq.read_table(out)
    order = np.argsort(np.asarray(table.column("index")))
    assert np.array_equal(np.asarray(table.column("Q_lower"))[order], single.values)


def test_certified_results_carry_the_verdicts(client, tmp_path, capsys) -> None:
    """With ``certified`` every chunk's Parquet file holds each grasp's certificate (bracket and
    verdict) as the single process computes it; the summary counts the verdicts, also when the
    chunks are found done and counted from their files."""
    root, out = tmp_path / "d", tmp_path / "r"
    sample_dataset(root, 90, chunk=30, seed=13)
    summary = evaluate_dataset(root, 8, client=client, out=out, certified=True)
    single = evaluate(load_dataset(root), 8, certified=True)
    assert single.verdict is not None and {"stable", "unstable"} <= set(single.verdict)
    table = pq.read_table(out)
    order = np.argsort(np.asarray(table.column("index")))
    for column, expected in (
        ("q_lower", single.lower),
        ("q_upper", single.upper),
        ("converged", single.converged),
    ):
        assert np.array_equal(np.asarray(table.column(column))[order], expected), column
    verdict = np.asarray(table.column("verdict").to_pylist(), dtype=object)[order]
    assert np.array_equal(verdict, single.verdict)
    counts = {k: int(np.sum(single.verdict == k)) for k in set(single.verdict)}
    assert isinstance(summary, ChunkSummary) and summary.verdicts == counts
    again = evaluate_dataset(root, 8, client=client, out=out, certified=True)
    assert again.skipped == 3 and again.verdicts == counts
    # the certificate behind a row: ``certify DIR --index K`` gives its bracket and verdict
    index = np.asarray(table.column("index"))
    for k in (0, 44, 89):
        row = int(np.flatnonzero(index == k)[0])
        assert main(["certify", str(root), "--index", str(k), "--json"]) in (0, 1)
        cert = Certificate.from_json(capsys.readouterr().out)
        assert (cert.q_lower, cert.q_upper, cert.verdict) == (
            table.column("q_lower")[row].as_py(),
            table.column("q_upper")[row].as_py(),
            table.column("verdict")[row].as_py(),
        )
    for args, message in (([], "give --index K"), (["--index", "90"], "below 90")):
        assert main(["certify", str(root), *args]) == 2
        assert message in capsys.readouterr().err


def test_a_batch_in_memory_runs_in_chunks(client, tmp_path) -> None:
    """Values equal to the plain run; with ``out``, a resumed run must bring the same grasps
    cut the same way: another batch of the same size, or another chunk size, is refused."""
    batch = sample_grasps(2500, seed=4)
    chunked = evaluate_dataset(batch, 8, client=client, chunk=600)
    assert np.array_equal(chunked.values, evaluate(batch, 8).values)
    out = tmp_path / "r"
    first = evaluate_dataset(batch, 8, client=client, chunk=600, out=out)
    assert first.computed == 5
    assert evaluate_dataset(batch, 8, client=client, chunk=600, out=out).skipped == 5
    for other, size in ((sample_grasps(2500, seed=5), 600), (batch, 500)):
        with pytest.raises(InvalidArgumentError, match="^out"):
            evaluate_dataset(other, 8, client=client, chunk=size, out=out)


def test_write_batch_round_trips_every_field(tmp_path) -> None:
    """Per-contact friction, torsion and a centre of mass survive the Parquet files."""
    b = sample_grasps(30, seed=2)
    soft = type(b)(
        b.contacts,
        b.normals,
        np.linspace(0.2, 1.0, 90).reshape(30, 3),
        np.ones((30, 3)) * [0.1, 0.2, 0.3],
        np.full((30, 3), 0.01),
    )
    ds = write_batch(soft, tmp_path / "s", chunk=7)
    back = load_dataset(ds)
    assert ds.chunks == 5
    for name in ("contacts", "contact_mu", "center_of_mass", "contact_torsion"):
        assert np.array_equal(getattr(back, name), getattr(soft, name)), name
    assert np.allclose(back.normals, soft.normals, rtol=0, atol=1e-15)


def test_bad_datasets(tmp_path) -> None:
    with pytest.raises(InvalidArgumentError, match="dataset"):
        open_dataset(tmp_path / "none")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InvalidArgumentError, match="dataset"):
        open_dataset(tmp_path / "empty")
    ds = sample_dataset(tmp_path / "d", 300, chunk=100, seed=1)
    (ds.root / chunk_name(1)).unlink()
    with pytest.raises(InvalidArgumentError, match="lacks 1 chunk"):
        open_dataset(ds.root)
    with pytest.raises(InvalidArgumentError, match="out"):
        sample_dataset(tmp_path / "d", 300, chunk=100, seed=2)  # another dataset is there


def test_the_core_works_without_the_extra() -> None:
    """Without dask and pyarrow the package imports and evaluates; a chunked call names the
    extra that is missing."""
    code = (
        "import sys; sys.modules['pyarrow'] = None; sys.modules['distributed'] = None\n"
        "import graspq_verify as gq\n"
        "from graspq_verify.errors import MissingExtraError\n"
        "gq.evaluate(gq.sample_grasps(5), 8)\n"
        "try:\n"
        "    gq.evaluate_dataset(gq.sample_grasps(5), 8, jobs=1)\n"
        "except MissingExtraError as e:\n"
        "    print('dataset extra', e.extra)\n"
        "from graspq_verify.dataset import sample_dataset\n"
        "try:\n"
        "    sample_dataset('/nonexistent-dir-for-test', 10)\n"
        "except MissingExtraError as e:\n"
        "    print('extra', e.extra)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "extra distributed" in out.stdout and "dataset extra distributed" in out.stdout


def test_evaluate_in_memory_refuses_the_distributed_layers_work(tmp_path) -> None:
    """``evaluate`` works on grasps in memory: a dataset directory or a cluster keyword is
    refused naming it and pointing to ``evaluate_dataset`` (never silently run or dropped)."""
    batch = sample_grasps(4, seed=1)
    for keyword in ("client", "scheduler", "jobs", "chunk", "out"):
        with pytest.raises(InvalidArgumentError, match="evaluate_dataset") as info:
            evaluate(batch, 8, **{keyword: 1})
        assert info.value.field == keyword
    with pytest.raises(InvalidArgumentError, match="evaluate_dataset"):
        evaluate(str(tmp_path), 8)
    with pytest.raises(TypeError, match="clients"):
        evaluate(batch, 8, clients=1)
    with pytest.warns(DeprecationWarning, match="evaluate_dataset"):
        from graspq_verify.distributed import evaluate_chunks

        with pytest.raises(InvalidArgumentError):
            evaluate_chunks(str(tmp_path / "none"), 8)


def test_the_command_line(tmp_path, capsys, monkeypatch) -> None:
    """``sample --n N --out DIR`` then ``evaluate DIR --jobs 2 --out R``: the counts of the
    library's run; a re-run skips every chunk; bad directories, a scheduler nobody answers at
    exit 2 with one line."""
    from graspq_verify import distributed as dist
    from graspq_verify.cli import main

    monkeypatch.setattr(dist, "CONNECT_TIMEOUT", 1.0)
    data, out = tmp_path / "d", tmp_path / "r"
    assert main(["-q", "sample", "--n", "900", "--out", str(data), "--chunk", "300"]) == 0
    assert "900 grasps of D(2) in 3 chunks" in capsys.readouterr().out
    assert main(["-q", "evaluate", str(data), "--jobs", "2", "--out", str(out), "--json"]) == 0
    summary = __import__("json").loads(capsys.readouterr().out)
    reference = evaluate(load_dataset(data), 8)
    assert summary["decided_by"] == reference.counts and summary["chunks"]["computed"] == 3
    assert main(["-q", "evaluate", str(data), "--jobs", "2", "--out", str(out)]) == 0
    assert "0 computed, 3 done before" in capsys.readouterr().out
    batch_file, plain, tasks = tmp_path / "b.npz", tmp_path / "p.csv", tmp_path / "t.csv"
    sample_grasps(800, seed=5).save(batch_file)
    assert main(["-q", "evaluate", str(batch_file), "--out", str(plain)]) == 0
    argv = ["-q", "evaluate", str(batch_file), "--jobs", "2", "--chunk", "300", "--out", str(tasks)]
    assert main(argv) == 0
    assert plain.read_text() == tasks.read_text()  # a batch file in Dask tasks: the same values
    capsys.readouterr()
    for argv in (
        ["evaluate", str(batch_file), "--chunk", "400"],
        ["evaluate", str(data), "--jobs", "2", "--chunk", "400"],
        ["evaluate", str(tmp_path), "--jobs", "2"],
        ["evaluate", str(data), "--jobs", "2", "--out", str(tmp_path / "r.csv")],
        ["evaluate", str(data), "--jobs", "2", "--scheduler", "tcp://127.0.0.1:1"],
        ["evaluate", str(data), "--scheduler", "tcp://127.0.0.1:1"],
        ["sample", "--n", "0", "--out", str(tmp_path / "e")],
    ):
        assert main(["-q", *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("graspq-verify: invalid input:") and len(err.splitlines()) == 1
