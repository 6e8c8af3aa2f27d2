"""Saved pieces of a report run, so that a long run can resume (one JSON file per finished chunk).

A store is a directory of its own, not the report's output directory (``default_store``: in the
user's cache, ``$XDG_CACHE_HOME/graspq-verify/reports/PROFILE-SEED``; ``--store`` chooses
another).  It holds ``meta.json`` (profile, seed, package version) and one file per finished
piece of work.  A second run with the same meta reuses the finished pieces, and a run that finds
every piece saved computes nothing: it re-renders the report from the store.  A run with
different meta refuses to mix them (``fresh=True`` starts over: it removes the store's own files,
``meta.json``, the pieces and their steps, and nothing else), and a directory that holds files
but no ``meta.json`` is not a store: it is refused, never emptied.

A piece of work is a ``Job``: a key (its file's name) and a module-level function called as
``fn(*args, workers=..., tick=...)``.  ``Store.run`` computes the jobs whose pieces are not saved:
in this process, one after the other (``workers=None``: the library's thread pools use every
core; ``tick`` the progress callback), or, with a Dask ``client``, each as a task (``workers=1``:
one thread per task; the progress is ticked as the tasks finish).  Either way the values are the
same: a job depends on its arguments only (it draws its grasps from the run's seed and starts
from fresh persistent SOCP solvers, ``_compute``).

A long piece may keep steps of its own (``checkpoint``): each step is saved as it finishes under
``STORE/partial/KEY/``, a piece cut off mid-run (a stopped run, a lost worker) resumes after its
last finished step, and the steps are removed once the piece is saved.  A step is a measurement
complete in itself (the timing chunks' naive and pipeline ``Q_l^-`` of one ``l``), so a piece
made of steps from two runs holds the same kind of numbers as one from a single run.

A piece is saved atomically (``save``): written to a temporary file of a name of its own, then
hard-linked to its name, which fails if the name exists, so a piece file is always complete (a
killed writer leaves only a ``.*.tmp`` file, which nothing reads) and written once even when Dask
runs a task twice (after its worker was lost).  A task writes its piece where it runs, so
``--store`` is best on a path the workers share; where they do not see it, the client saves what
the task returned.  A piece or ``meta.json`` that does not read back as JSON (damaged by hand or
by a full disk) is refused, naming the file, rather than recomputed or read half.
"""

from __future__ import annotations

import heapq
import itertools
import json
import logging
import math
import os
import shutil
import threading
import time
import uuid
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any, Callable, Optional

from ..atomic import write_once
from ..dataset import require
from ..errors import InvalidArgumentError
from ..jsonable import jsonable

log = logging.getLogger(__name__)

#: A progress callback, called with a number of grasps (or units of work) done.
Tick = Optional[Callable[[int], object]]


@dataclass(frozen=True)
class Job:
    """One piece of work: ``fn(*args, workers=, tick=)`` saved as ``key``; ``weight`` is what it
    adds to its progress bar (ticked at once when it runs as a task)."""

    key: str
    fn: Callable[..., dict[str, Any]]
    args: tuple[Any, ...] = ()
    weight: int = 0


def spans(n: int, size: int) -> list[tuple[int, int]]:
    """``[0, n)`` in chunks of ``size``: the ``(start, stop)`` of each."""
    return [(start, min(start + size, n)) for start in range(0, n, max(1, size))]


def chunk_jobs(
    key: str, n: int, size: int, fn: Callable[..., dict[str, Any]], *args: Any, per_grasp: int = 1
) -> list[Job]:
    """The jobs of ``fn(*args, start, stop)`` over ``[0, n)`` in chunks of ``size``, saved as
    ``key-START`` (``START`` seven digits)."""
    return [
        Job(f"{key}-{start:07d}", fn, (*args, start, stop), per_grasp * (stop - start))
        for start, stop in spans(n, size)
    ]


def default_store(profile: str, seed: int) -> Path:
    """Where a report run of ``profile`` and ``seed`` keeps its pieces unless told otherwise:
    ``$XDG_CACHE_HOME/graspq-verify/reports/PROFILE-SEED``, or under ``~/.cache`` when
    ``XDG_CACHE_HOME`` is unset, empty or relative (the XDG Base Directory specification ignores
    a relative one).  Nothing is created here."""
    base = os.environ.get("XDG_CACHE_HOME", "")
    if base and Path(base).is_absolute():
        cache = Path(base)
    else:
        try:
            cache = Path.home() / ".cache"
        except RuntimeError:  # no HOME and no password entry
            raise InvalidArgumentError(
                "store", "no default: set XDG_CACHE_HOME or HOME, or give --store"
            ) from None
    return cache / "graspq-verify" / "reports" / f"{profile}-{seed}"


def read_piece(path: Path) -> dict[str, Any]:
    """A saved piece (or ``meta.json``, or a step) as written by ``save``; a file that does not
    read back as a JSON object is refused, naming it."""
    try:
        found = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidArgumentError(
            "store", f"{path} is damaged ({exc}); delete it to compute it again"
        ) from None
    if not isinstance(found, dict):
        raise InvalidArgumentError(
            "store", f"{path} is damaged (not a JSON object); delete it to compute it again"
        )
    return found


def save(path: Path, result: dict[str, Any]) -> dict[str, Any]:
    """Save ``result`` (JSON-ready) as ``path`` atomically and once (module doc); returns what
    ``path`` holds (``result``, or what another attempt saved first)."""
    text = json.dumps(result)
    if not write_once(path, lambda tmp: tmp.write_text(text)):
        return read_piece(path)
    return result


#: Where this thread's piece keeps its steps (``checkpoint``): set while a piece is computed.
_steps = threading.local()
#: The directory of a store that holds the pieces' steps.
PARTIAL = "partial"


def checkpoint(name: str, compute: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """Step ``name`` of the piece being computed on this thread: read back if an earlier run of
    the piece finished it, else ``compute()`` (JSON-ready) and saved (module doc).  Outside a
    saved piece (no ``--out``, or a worker that does not see the run's directory) it is just
    ``compute()``."""
    where: Path | None = getattr(_steps, "dir", None)
    if where is None:
        return jsonable(compute())
    path = where / f"{name}.json"
    if path.is_file():
        found = read_piece(path)
        log.debug("step %s of %s: reused", name, where.name)
        return found
    result = jsonable(compute())
    where.mkdir(parents=True, exist_ok=True)
    return save(path, result)


def _in_steps(parts: Path | None, key: str, fn: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """``_compute(fn)`` with the steps of piece ``key`` kept under ``parts/partial/key`` (``parts``:
    the store's directory)."""
    outer = getattr(_steps, "dir", None)
    _steps.dir = None if parts is None or not parts.is_dir() else parts / PARTIAL / key
    try:
        return _compute(fn)
    finally:
        _steps.dir = outer


def _drop_steps(parts: Path | None, key: str) -> None:
    """Remove the steps of piece ``key`` (it is saved whole)."""
    if parts is not None:
        shutil.rmtree(parts / PARTIAL / key, ignore_errors=True)


def _compute(fn: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """``fn()`` as JSON-ready data, from fresh persistent solvers (``socp.reset_solvers``): a
    piece's values then depend on the piece alone, not on what its process solved before (a
    persistent Clarabel solver given new data ends a few 1e-9 away from a new one), so a resumed
    run and a task on any worker give the values of an uninterrupted run in one process."""
    from ..socp import reset_solvers

    reset_solvers()
    return jsonable(fn())


def run_job(directory: str | None, job: Job) -> tuple[dict[str, Any], float]:
    """One task: the piece ``job.key`` (saved already by an earlier attempt, or computed with one
    thread and saved) and the seconds it took."""
    start = time.perf_counter()
    path = None if directory is None else Path(directory) / f"{job.key}.json"
    if path is not None and path.is_file():
        return read_piece(path), time.perf_counter() - start
    parts = None if path is None else path.parent
    result = _in_steps(parts, job.key, partial(job.fn, *job.args, workers=1, tick=None))
    if path is not None and path.parent.is_dir():
        result = save(path, result)
        _drop_steps(parts, job.key)
    return result, time.perf_counter() - start


class Store:
    """Finished pieces of a run in the directory ``root`` (nothing is saved when it is None).

    ``client``: a ``distributed.Client`` on which ``run`` computes the pieces (module doc);
    ``on_task(n)``, if given, is called with ``n`` tasks submitted (``n > 0``) or ``-1`` each
    time one finishes.
    """

    def __init__(
        self,
        root: str | Path | None,
        meta: dict[str, Any],
        fresh: bool = False,
        client: Any = None,
        on_task: Callable[[int], object] | None = None,
    ) -> None:
        self.meta = jsonable(meta)
        self.reused = 0
        self.client = client
        self.on_task = on_task
        #: Pieces computed as tasks in this run, and their summed seconds.
        self.tasks = 0
        self.task_seconds = 0.0
        self._lock = threading.Lock()
        self._local = threading.local()
        self._pending: set[Any] = set()
        # the dispatch (``_submit``): tickets ``(-priority, order)`` of jobs not yet submitted,
        # the tasks submitted and not finished, and the cluster's threads (looked up now and then)
        self._turn = threading.Condition()
        self._waiting: list[tuple[float, int]] = []
        self._order = itertools.count()
        self._running = 0
        self._threads = (0, -math.inf)  # (threads, when looked up)
        self._cancelled = False
        self.dir = None if root is None else Path(root)
        if self.dir is not None:
            self._open(self.dir, fresh)

    def _open(self, where: Path, fresh: bool) -> None:
        """Make or check the store ``where`` (module doc): its meta must be this run's."""
        meta_file = where / "meta.json"
        if where.exists() and not where.is_dir():
            raise InvalidArgumentError("store", f"{where} is a file, not a directory")
        try:
            if where.is_dir() and not meta_file.exists() and any(where.iterdir()):
                raise InvalidArgumentError(
                    "store",
                    f"{where} holds files but no meta.json: it is not a report store "
                    "(give a new or empty directory)",
                )
            if fresh and where.is_dir():
                _clear(where)
            where.mkdir(parents=True, exist_ok=True)
            old = read_piece(meta_file) if meta_file.exists() else save(meta_file, self.meta)
        except OSError as exc:
            raise InvalidArgumentError(
                "store", f"cannot use {where}: {exc.strerror or exc}"
            ) from None
        if old != self.meta:
            raise InvalidArgumentError(
                "store",
                f"{where} holds pieces of another run ({_differences(old, self.meta)}); use "
                "--fresh to start over or choose another --store",
            )

    @property
    def priority(self) -> float:
        """The Dask priority of the tasks this thread submits (higher runs first)."""
        return float(getattr(self._local, "priority", 0.0))

    @priority.setter
    def priority(self, value: float) -> None:
        self._local.priority = value

    @property
    def placed(self) -> threading.Event | None:
        """Set by ``run`` once this thread's jobs are queued for the dispatch (or found saved)."""
        return getattr(self._local, "placed", None)

    @placed.setter
    def placed(self, event: threading.Event | None) -> None:
        self._local.placed = event

    def _path(self, key: str) -> Path | None:
        return None if self.dir is None else self.dir / f"{key}.json"

    def piece(self, key: str, compute: Callable[[], dict[str, Any]]) -> dict[str, Any]:
        """The saved result ``key`` if this run has it, else ``compute()`` (saved first), here."""
        path = self._path(key)
        if path is not None and path.exists():
            saved = read_piece(path)
            with self._lock:
                self.reused += 1
            return saved
        result = _in_steps(self.dir, key, compute)
        if path is not None:
            result = save(path, result)
            _drop_steps(self.dir, key)
        return result

    def run(self, jobs: list[Job], tick: Tick = None) -> list[dict[str, Any]]:
        """The pieces of ``jobs``, in their order: saved ones read, the others computed (module
        doc) and saved."""
        if self.client is None:
            return [
                self.piece(job.key, partial(job.fn, *job.args, workers=None, tick=tick))
                for job in jobs
            ]
        as_completed = require("distributed").as_completed
        results: dict[str, dict[str, Any]] = {}
        futures = {}
        todo: list[Job] = []
        for job in jobs:
            path = self._path(job.key)
            if path is not None and path.exists():
                results[job.key] = read_piece(path)
                with self._lock:
                    self.reused += 1
                continue
            todo.append(job)
        tickets = self._queue(len(todo))
        if self.placed is not None:
            self.placed.set()
        try:
            for job, ticket in zip(todo, tickets):
                future = self._submit(job, ticket)
                futures[future] = job
                with self._lock:
                    self._pending.add(future)
        except BaseException:  # the tickets not submitted must not block the other stages
            self._drop(tickets[len(futures) :])
            raise
        if futures and self.on_task is not None:
            self.on_task(len(futures))
        for future in as_completed(list(futures)):
            job = futures[future]
            with self._lock:
                self._pending.discard(future)
            result, seconds = future.result()
            path = self._path(job.key)
            if path is not None and not path.exists():  # the workers do not see this directory
                result = save(path, result)
            results[job.key] = result
            with self._lock:
                self.tasks += 1
                self.task_seconds += seconds
            log.debug("piece %s: %.1f s in a task", job.key, seconds)
            if tick is not None and job.weight:
                tick(job.weight)
            if self.on_task is not None:
                self.on_task(-1)
        return [results[job.key] for job in jobs]

    # --- the dispatch: every thread's jobs in one priority order, one task per cluster thread ---
    #
    # Dask orders by priority only the tasks a worker holds, and a worker runs the first task it
    # gets while idle: tasks submitted all at once by stages side by side start in the order the
    # threads happened to submit, and the scheduler may hand most of them to one worker.  So the
    # store keeps its jobs and submits the highest-priority one whenever a cluster thread is free:
    # at most as many tasks run as the cluster has threads, each on a worker that is free.

    def _queue(self, n: int) -> list[tuple[float, int]]:
        """Tickets for ``n`` jobs of this thread at its priority, in the order given."""
        with self._turn:
            tickets = [(-self.priority, next(self._order)) for _ in range(n)]
            for ticket in tickets:
                heapq.heappush(self._waiting, ticket)
            self._turn.notify_all()
        return tickets

    def _capacity(self) -> int:
        """The cluster's threads (workers may come and go: looked up every few seconds)."""
        threads, when = self._threads
        if time.monotonic() - when > 5.0:
            threads = max(1, sum(self.client.nthreads().values()))
            self._threads = (threads, time.monotonic())
        return threads

    def _submit(self, job: Job, ticket: tuple[float, int]) -> Any:
        """Submit ``job`` once its ticket is the first and a cluster thread is free."""
        while True:
            capacity = self._capacity()
            with self._turn:
                if self._cancelled:
                    raise RuntimeError("the report's tasks were cancelled")
                if self._waiting[0] == ticket and self._running < capacity:
                    heapq.heappop(self._waiting)
                    self._running += 1
                    break
                self._turn.wait(timeout=1.0)
        try:
            future = self.client.submit(
                run_job,
                None if self.dir is None else str(self.dir),
                job,
                key=f"graspq-report-{job.key}-{uuid.uuid4().hex[:8]}",
                pure=False,
                priority=self.priority,
            )
        except BaseException:
            self._release()
            raise
        future.add_done_callback(lambda _: self._release())
        return future

    def _drop(self, tickets: list[tuple[float, int]]) -> None:
        with self._turn:
            gone = set(tickets)
            self._waiting = [t for t in self._waiting if t not in gone]
            heapq.heapify(self._waiting)
            self._turn.notify_all()

    def _release(self) -> None:
        with self._turn:
            self._running -= 1
            self._turn.notify_all()

    def cancel(self) -> None:
        """Cancel the tasks not finished yet (a stage failed or the run was stopped)."""
        with self._turn:
            self._cancelled = True
            self._turn.notify_all()
        with self._lock:
            pending, self._pending = list(self._pending), set()
        if pending and self.client is not None:
            self.client.cancel(pending)

    def chunks(
        self,
        key: str,
        n: int,
        size: int,
        fn: Callable[..., dict[str, Any]],
        *args: Any,
        tick: Tick = None,
        per_grasp: int = 1,
    ) -> dict[str, Any]:
        """``fn(*args, start, stop, workers=, tick=)`` over ``[0, n)`` in chunks of ``size``,
        joined (``join``)."""
        return join(self.run(chunk_jobs(key, n, size, fn, *args, per_grasp=per_grasp), tick))


def _clear(where: Path) -> None:
    """Remove a store's own files from ``where``: ``meta.json``, the pieces, their steps and the
    temporary files of killed writers; anything else stays."""
    for entry in where.iterdir():
        if entry.name == PARTIAL and entry.is_dir():
            shutil.rmtree(entry)
        elif entry.is_file() and (
            entry.suffix == ".json" or (entry.name.startswith(".") and entry.suffix == ".tmp")
        ):
            entry.unlink()


def _differences(old: dict[str, Any], new: dict[str, Any]) -> str:
    """What differs between a store's meta and this run's, in words (one line)."""
    said = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if a == b:
            continue
        if isinstance(a, dict) and isinstance(b, dict) and a.get("name") != b.get("name"):
            said.append(f"{key} {a.get('name')!r}, not {b.get('name')!r}")
        elif isinstance(a, dict) and isinstance(b, dict):
            keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            said.append(f"{key} differs in {', '.join(keys)}")
        else:
            said.append(f"{key} {a!r}, not {b!r}")
    return "; ".join(said)


def join(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """Concatenate per-chunk dicts: lists end to end, numbers added, nested dicts joined alike."""
    out: dict[str, Any] = {}
    for key in parts[0]:
        values = [p[key] for p in parts]
        first = values[0]
        if isinstance(first, dict):
            out[key] = join(values)
        elif isinstance(first, list):
            out[key] = [x for v in values for x in v]
        elif isinstance(first, (int, float)) and not isinstance(first, bool):
            out[key] = sum(values)
        else:
            out[key] = first
    return out
