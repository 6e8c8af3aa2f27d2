"""Files written whole and once (``atomic.py``): what the report's pieces, the chunked results
and the datasets rely on to resume and to survive retried tasks."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

from graspq_verify.atomic import write_once, write_replacing


def _leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


def test_write_once_keeps_the_first(tmp_path) -> None:
    path = tmp_path / "piece.json"
    assert write_once(path, lambda tmp: tmp.write_text("first"))
    assert not write_once(path, lambda tmp: tmp.write_text("second"))
    assert path.read_text() == "first" and _leftovers(tmp_path) == []


def test_racing_writers_commit_exactly_one(tmp_path) -> None:
    """Eight threads write the same file at once: one call returns True, and the file holds
    that writer's whole content."""
    path = tmp_path / "part-00000.parquet"
    barrier = threading.Barrier(8)
    won: dict[int, bool] = {}

    def attempt(k: int) -> None:
        def write(tmp: Path) -> None:
            tmp.write_text(str(k) * 10000)
            barrier.wait()  # every writer has its file before any links

        won[k] = write_once(path, write)

    threads = [threading.Thread(target=attempt, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    winners = [k for k, ok in won.items() if ok]
    assert len(winners) == 1 and path.read_text() == str(winners[0]) * 10000
    assert _leftovers(tmp_path) == []


def test_a_failed_writer_leaves_nothing(tmp_path) -> None:
    path = tmp_path / "piece.json"

    def broken(tmp: Path) -> None:
        tmp.write_text('{"half": ')
        raise RuntimeError("killed")

    with pytest.raises(RuntimeError):
        write_once(path, broken)
    with pytest.raises(RuntimeError):
        write_replacing(path, broken)
    assert list(tmp_path.iterdir()) == []


def test_without_hard_links_a_rename(tmp_path, monkeypatch) -> None:
    """A file system that refuses hard links (``EPERM``) still gets a complete file."""

    def refuse(src: object, dst: object) -> None:
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "link", refuse)
    path = tmp_path / "piece.json"
    assert write_once(path, lambda tmp: tmp.write_text("whole"))
    assert path.read_text() == "whole" and _leftovers(tmp_path) == []


def test_write_replacing_replaces(tmp_path) -> None:
    path = tmp_path / "part-00001.parquet"
    write_replacing(path, lambda tmp: tmp.write_text("old"))
    write_replacing(path, lambda tmp: tmp.write_text("new"))
    assert path.read_text() == "new" and _leftovers(tmp_path) == []
