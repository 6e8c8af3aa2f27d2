"""The batch pipeline on Dask: one task per chunk, from a laptop's cores to a cluster.

``evaluate_dataset(dataset, ...)`` runs ``pipeline.evaluate`` on every chunk of a chunked dataset
(``dataset.py``) as one Dask task, with one thread per task (``workers=1``: the library's own
thread pool does not oversubscribe the cores Dask already uses).  The values are the ones the
single-process pipeline gives (every stage decides each grasp on its own; Qhull sees the same
points), so they are bitwise equal whatever the chunking.

* Without ``out`` the values come back: an ``Evaluation`` of the whole dataset, in index order.
* With ``out`` each chunk's results go to ``out/part-XXXXX.parquet`` (``index``, ``Q_lower``,
  ``decided_by``, and with ``certified`` ``q_lower``, ``q_upper``, ``converged``, ``verdict``: each
  grasp's certified bracket and verdict, ``pipeline.evaluate``), and the call
  returns a ``ChunkSummary``.  Memory is bounded by the chunk size, not the dataset: a task
  holds one chunk, the client only counts.  A chunk is committed by an exclusive hard link of
  a complete temporary file (``os.link`` fails if the name exists), so it is written once even
  when a task is retried after its worker died; a re-run skips the chunks already there.

The cluster: ``client=`` any ``distributed.Client``; ``scheduler=`` an address
(``tcp://host:8786``) to connect to; otherwise a ``LocalCluster`` of ``jobs`` processes (default:
one per core), one thread each, closed at the end.  ``make_client(jobs, scheduler)`` makes the
same client for other work (the report's chunks, the soak's) and says what to close.  Needs the
``distributed`` extra.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union, overload

import numpy as np

from . import validate
from .atomic import write_once
from .certify import VERDICTS, verdict_counts
from .cones import check_edges
from .dataset import Dataset, chunk_name, open_dataset, require
from .errors import GraspqError, InvalidArgumentError
from .grasp import GraspBatch
from .model import Model, model_from
from .pipeline import DECIDED_BY, Evaluation, evaluate

log = logging.getLogger(__name__)

#: Beside the results: the settings they were computed with (a re-run must match them).
RESULTS = "_results.json"
#: Seconds to wait for a scheduler given by its address.
CONNECT_TIMEOUT = 20.0
#: One line per chunk committed, in commit order (what a test counts to see none twice).
COMMITS = "_commits.log"


@dataclass(frozen=True)
class ChunkSummary:
    """What ``evaluate_dataset(out=...)`` did: per-stage counts, the stable grasps, the chunks
    computed now and those found done, the seconds (wall time and summed task time), and with
    ``certified`` the grasps per certificate verdict.

    Parameters
    ----------
    out : pathlib.Path
        The results directory.
    grasps : int
        Grasps evaluated (now or before).
    chunks : int
        Chunks in all.
    computed : int
        Chunks computed by this call.
    skipped : int
        Chunks found already written.
    stable : int
        Grasps with ``Q_l^- > 0``.
    counts : dict of str to int
        Grasps per deciding stage (``Evaluation.decided_by``).
    seconds : float
        Wall time.
    task_seconds : float
        Summed task time.
    timings : dict of str to float, optional
        Seconds per stage, summed over the tasks.
    verdicts : dict of str to int, optional
        Grasps per verdict (``certified`` only).

    Examples
    --------
    ``evaluate_dataset(..., out=DIR)`` returns one (its example runs a cluster); the fields
    read as their names say:

    >>> from pathlib import Path
    >>> from graspq_verify.distributed import ChunkSummary
    >>> s = ChunkSummary(Path("results"), 100, 3, 2, 1, 12, {"witness": 80, "qhull": 20},
    ...                  1.5, 2.5)
    >>> s.grasps, s.chunks, s.computed + s.skipped, sum(s.counts.values())
    (100, 3, 3, 100)
    """

    out: Path
    grasps: int
    chunks: int
    computed: int
    skipped: int
    stable: int
    counts: dict[str, int]
    seconds: float
    task_seconds: float
    timings: dict[str, float] = field(default_factory=dict)
    verdicts: dict[str, int] = field(default_factory=dict)


def _settings(edges: int, certified: bool, metric: str, torque_scale: float) -> dict[str, Any]:
    """What the results were computed with, and their columns (a resumed run must match)."""
    columns = ["index", "Q_lower", "decided_by"]
    if certified:
        columns += ["q_lower", "q_upper", "converged", "verdict"]
    return {
        "edges": edges,
        "certified": certified,
        "metric": metric,
        "torque_scale": torque_scale,
        "columns": columns,
    }


def _commit(out: Path, index: int, columns: dict[str, Any]) -> bool:
    """Write chunk ``index``'s results once: a complete temporary file, then an exclusive
    hard link to its name.  False if another attempt committed it first."""
    pa = require("pyarrow")
    pq = require("pyarrow.parquet")
    table = pa.table(columns)
    if not write_once(out / chunk_name(index), lambda tmp: pq.write_table(table, tmp)):
        return False
    with open(out / COMMITS, "a") as fh:  # one short append: atomic on POSIX
        fh.write(f"{index}\n")
    return True


def run_chunk(
    root: str | GraspBatch,
    index: int,
    edges: int,
    certified: bool,
    metric: str,
    torque_scale: float,
    max_iter: int,
    out: str | None,
    first: int = 0,
) -> dict[str, Any]:
    """One task: evaluate chunk ``index`` of the dataset at ``root`` (or ``root`` itself, a
    batch whose first grasp has the global index ``first``) with one
    thread, commit its results when ``out`` is given; returns the counts (and the values when
    ``out`` is None).  Bad input (a ``GraspqError``: a damaged chunk, a bad value) comes back as
    ``{"error": err}`` for the client to raise: a worker would otherwise log it with its
    traceback before the client reports it on one line.

    Parameters
    ----------
    root : str or GraspBatch
        The dataset's directory, or the chunk's grasps themselves.
    index : int
        The chunk's number.
    edges : int
        The ``l`` of ``Q_l^-``.
    certified : bool
        Whether to certify each grasp too.
    metric : str
        The metric.
    torque_scale : float
        The torque scale.
    max_iter : int
        Passed to ``evaluate``.
    out : str or None
        The results directory (None: return the values).
    first : int, optional
        The global index of ``root``'s first grasp, for a batch.

    Returns
    -------
    dict
        ``index``, ``n``, ``stable``, the per-stage ``counts``, ``timings``, ``skipped``,
        ``seconds``, with ``certified`` ``verdicts``; without ``out`` also ``grasp_index``,
        ``values`` and ``decided_by`` (and the certified arrays), with ``out`` ``committed``;
        or ``{"index", "error"}`` for bad input.
    """
    try:
        return _run_chunk(root, index, edges, certified, metric, torque_scale, max_iter, out, first)
    except GraspqError as exc:
        return {"index": index, "error": exc}


def _run_chunk(
    root: str | GraspBatch,
    index: int,
    edges: int,
    certified: bool,
    metric: str,
    torque_scale: float,
    max_iter: int,
    out: str | None,
    first: int,
) -> dict[str, Any]:
    start = time.perf_counter()
    if out is not None and (Path(out) / chunk_name(index)).is_file():
        found = _counted(Path(out) / chunk_name(index))
        return {"index": index, **found, "skipped": True, "seconds": time.perf_counter() - start}
    if isinstance(root, GraspBatch):
        batch = root
        grasp_index = first + np.arange(len(batch), dtype=np.int64)
    else:
        grasp_index, batch = open_dataset(root).read(index)  # the rows the manifest says
    result = evaluate(
        batch,
        edges,
        certified=certified,
        max_iter=max_iter,
        workers=1,
        metric=metric,
        torque_scale=torque_scale,
    )
    decided = result.decided_by.astype(str)
    summary: dict[str, Any] = {
        "index": index,
        "n": len(batch),
        "stable": int(np.sum(result.values > 0)),
        "counts": {k: int(np.sum(decided == k)) for k in DECIDED_BY},
        "timings": result.timings,
        "skipped": False,
    }
    if certified:
        assert result.verdict is not None  # evaluate(certified=True) fills it
        summary["verdicts"] = verdict_counts(result.verdict)
    if out is None:
        summary.update(grasp_index=grasp_index, values=result.values, decided_by=decided)
        if certified:
            summary.update(
                lower=result.lower,
                upper=result.upper,
                converged=result.converged,
                verdict=result.verdict,
            )
    else:
        pa = require("pyarrow")
        columns: dict[str, Any] = {
            "index": pa.array(grasp_index),
            "Q_lower": pa.array(result.values),
            "decided_by": pa.array(decided),
        }
        if certified:
            columns.update(
                q_lower=pa.array(result.lower),
                q_upper=pa.array(result.upper),
                converged=pa.array(result.converged),
                verdict=pa.array(result.verdict.astype(str)),  # type: ignore[union-attr]
            )
        summary["committed"] = _commit(Path(out), index, columns)
    summary["seconds"] = time.perf_counter() - start
    return summary


def _digest(batch: GraspBatch) -> str:
    """A short SHA-256 of every field of ``batch`` that a value depends on."""
    h = hashlib.sha256()
    for part in (
        batch.contacts,
        batch.normals,
        batch.contact_mu,
        batch.contact_torsion,
        batch.center_of_mass,
    ):
        arr = np.ascontiguousarray(part, dtype=float)
        h.update(str(arr.shape).encode())
        h.update(arr.tobytes())
    return h.hexdigest()[:16]


def _counted(path: Path) -> dict[str, Any]:
    """The counts of a committed chunk, read back from its file."""
    pq = require("pyarrow.parquet")
    table = pq.read_table(path)
    decided = np.asarray(table.column("decided_by").to_pylist(), dtype=object)
    values = np.asarray(table.column("Q_lower"), dtype=float)
    found: dict[str, Any] = {
        "n": len(values),
        "stable": int(np.sum(values > 0)),
        "counts": {k: int(np.sum(decided == k)) for k in DECIDED_BY},
        "timings": {},
    }
    if "verdict" in table.column_names:
        found["verdicts"] = verdict_counts(table.column("verdict").to_pylist())
    return found


def _client(client: Any, scheduler: str | None, jobs: int | None) -> tuple[Any, list[Any]]:
    """The client to use and what to close afterwards (a cluster made here)."""
    if client is not None:
        return client, []
    distributed = require("distributed")
    if scheduler is not None:
        try:
            made = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise InvalidArgumentError(
                "scheduler", f"cannot connect to {scheduler!r} ({type(exc).__name__}: {exc})"
            ) from None
        return made, [made]
    jobs = os.cpu_count() or 1 if jobs is None else validate.integer("jobs", jobs)
    # the dashboard on a free port: two clusters on one machine never collide on 8787
    cluster = distributed.LocalCluster(
        n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    made = distributed.Client(cluster)
    return made, [made, cluster]


def make_client(jobs: int | None = None, scheduler: str | None = None) -> tuple[Any, list[Any]]:
    """A Dask client for work of one's own (the report, the soak), and what to close when done.

    ``scheduler``: connect to that address (``InvalidArgumentError`` naming ``scheduler`` if it
    cannot be reached); otherwise a ``LocalCluster`` of ``jobs`` processes (default one per
    core), one thread each.  Returns ``(client, closers)``: call ``close()`` on each of
    ``closers`` in order at the end (the client, then a cluster made here).  Giving both is an
    ``InvalidArgumentError`` naming ``jobs``.  Needs the ``distributed`` extra.

    Parameters
    ----------
    jobs : int, optional
        Worker processes of the local cluster, ``>= 1``.
    scheduler : str, optional
        A scheduler's address, ``tcp://host:8786``.

    Returns
    -------
    client : distributed.Client
        The client.
    closers : list
        What to close, in order.

    Raises
    ------
    InvalidArgumentError
        Both given, a bad ``jobs``, or a scheduler that cannot be reached.
    MissingExtraError
        Dask (the ``distributed`` extra) is not installed.

    Examples
    --------
    >>> from graspq_verify.distributed import make_client
    >>> client, closers = make_client(jobs=2)  # doctest: +SKIP
    >>> for thing in closers:  # doctest: +SKIP
    ...     thing.close()
    """
    if jobs is not None and scheduler is not None:
        raise InvalidArgumentError("jobs", "give jobs or scheduler, not both")
    return _client(None, scheduler, jobs)


DatasetSource = Union[str, "os.PathLike[str]", Dataset, GraspBatch]


@overload
def evaluate_dataset(
    dataset: DatasetSource,
    edges: int = 8,
    *,
    certified: bool = False,
    metric: str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
    max_iter: int = 400,
    client: Any = None,
    scheduler: str | None = None,
    jobs: int | None = None,
    out: None = None,
    progress: Callable[[int], object] | None = None,
    retries: int = 2,
    chunk: int | None = None,
) -> Evaluation: ...


@overload
def evaluate_dataset(
    dataset: DatasetSource,
    edges: int = 8,
    *,
    certified: bool = False,
    metric: str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
    max_iter: int = 400,
    client: Any = None,
    scheduler: str | None = None,
    jobs: int | None = None,
    out: str | os.PathLike[str],
    progress: Callable[[int], object] | None = None,
    retries: int = 2,
    chunk: int | None = None,
) -> ChunkSummary: ...


def evaluate_dataset(
    dataset: DatasetSource,
    edges: int = 8,
    *,
    certified: bool = False,
    metric: str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
    max_iter: int = 400,
    client: Any = None,
    scheduler: str | None = None,
    jobs: int | None = None,
    out: str | os.PathLike[str] | None = None,
    progress: Callable[[int], object] | None = None,
    retries: int = 2,
    chunk: int | None = None,
) -> Evaluation | ChunkSummary:
    """``pipeline.evaluate`` on every chunk of ``dataset`` as Dask tasks (module doc): an
    ``Evaluation`` of the whole dataset, or with ``out`` a ``ChunkSummary`` of the chunks
    written there.

    ``dataset`` is a chunked dataset (a directory or a ``Dataset``) or a ``GraspBatch`` in
    memory, cut into tasks of ``chunk`` grasps (default ``dataset.CHUNK``; its results keep the
    batch's order).  ``progress``, if given, is called with each finished chunk's number of
    grasps.  ``retries``: how often a task that raised is tried again (a task whose worker died
    is rescheduled by Dask itself).

    Parameters
    ----------
    dataset : str, path, Dataset or GraspBatch
        The grasps.
    edges : int, optional
        The ``l`` of ``Q_l^-`` (default 8).
    certified : bool, optional
        Keyword only: also bracket and certify each grasp (``evaluate(certified=True)``).
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric.
    torque_scale : float, optional
        Keyword only: ``lambda > 0``.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.
    max_iter : int, optional
        Keyword only: passed to ``evaluate``.
    client : distributed.Client, optional
        Keyword only: the client to submit to (not closed here).
    scheduler : str, optional
        Keyword only: a scheduler's address to connect to.
    jobs : int, optional
        Keyword only: processes of the ``LocalCluster`` made otherwise (default one per core).
    out : str or path, optional
        Keyword only: write each chunk's results there as Parquet (resumable).
    progress : callable, optional
        Keyword only: called with each finished chunk's number of grasps.
    retries : int, optional
        Keyword only: retries of a task that raised (default 2).
    chunk : int, optional
        Keyword only: grasps per task for a ``GraspBatch`` (default 20000).

    Returns
    -------
    Evaluation or ChunkSummary
        Without ``out`` the values of every grasp in index order; with ``out`` a summary.

    Raises
    ------
    InvalidArgumentError
        A bad argument (before any task runs), ``out`` holding other results or being the
        dataset itself, a scheduler that cannot be reached, a damaged chunk.
    MissingExtraError
        Dask or pyarrow (the ``distributed`` extra) is not installed.

    Notes
    -----
    Every stage of ``evaluate`` decides each grasp on its own, so the values are bitwise those
    of one ``evaluate`` call on the whole batch, whatever the chunking.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from distributed import Client
    >>> client = Client(processes=False, n_workers=1, threads_per_worker=1,
    ...                 dashboard_address=":0")
    >>> batch = gv.sample_grasps(100, seed=0)
    >>> result = gv.evaluate_dataset(batch, 8, client=client, chunk=40)
    >>> bool(np.array_equal(result.values, gv.evaluate(batch, 8, workers=1).values))
    True

    With ``out`` the results go to Parquet files, and a second run resumes (computes nothing):

    >>> import tempfile
    >>> out = tempfile.mkdtemp()
    >>> summary = gv.evaluate_dataset(batch, 8, client=client, chunk=40, out=out)
    >>> summary.grasps, summary.chunks, summary.computed
    (100, 3, 3)
    >>> gv.evaluate_dataset(batch, 8, client=client, chunk=40, out=out).skipped
    3
    >>> client.close()
    """
    from .dataset import CHUNK

    batch: GraspBatch | None = dataset if isinstance(dataset, GraspBatch) else None
    size = CHUNK if chunk is None else validate.integer("chunk", chunk)
    if batch is not None:
        starts = list(range(0, len(batch), size))
        data = None
        # a batch in memory is known by its content and its cut: a resumed run must match both
        root_name = f"batch of {len(batch)} grasps, sha256 {_digest(batch)}, chunks of {size}"
        chunks = len(starts)
    else:
        assert not isinstance(dataset, GraspBatch)
        data = dataset if isinstance(dataset, Dataset) else open_dataset(dataset)
        root_name = str(data.root.resolve())
        chunks = data.chunks
    model = model_from(model, metric, torque_scale)
    edges = check_edges(edges)  # before any task: a bad argument is the caller's, not a chunk's
    certified = validate.flag("certified", certified)
    settings = _settings(int(edges), certified, model.metric, model.torque_scale)
    out_path = None if out is None else Path(out)
    if out_path is not None and data is not None and out_path.resolve() == data.root.resolve():
        raise InvalidArgumentError("out", f"{out_path} is the dataset itself: choose another one")
    todo = list(range(chunks))
    results: list[dict[str, Any]] = []
    if out_path is not None:
        out_path.mkdir(parents=True, exist_ok=True)
        stored = out_path / RESULTS
        if stored.is_file():
            old = json.loads(stored.read_text())
            if old.get("settings") != settings or old.get("dataset") != root_name:
                raise InvalidArgumentError(
                    "out",
                    f"{out_path} holds results of other grasps or settings, or of an older "
                    f"version ({old.get('dataset')}: {old.get('settings')}); choose another "
                    "directory",
                )
        stored.write_text(json.dumps({"settings": settings, "dataset": root_name}, indent=2) + "\n")
        # chunks committed by an earlier run are counted here, not sent to a worker
        for c in [c for c in todo if (out_path / chunk_name(c)).is_file()]:
            found = _counted(out_path / chunk_name(c))
            results.append({"index": c, **found, "skipped": True, "seconds": 0.0})
            todo.remove(c)
            if progress is not None:
                progress(int(found["n"]))
    wall = time.perf_counter()
    active, closing = _client(client, scheduler, jobs)
    log.info(
        "%d chunks of %s on %d workers%s",
        chunks,
        root_name,
        len(active.scheduler_info().get("workers", {})),
        "" if out_path is None else f", results in {out_path}",
    )
    distributed = require("distributed")
    try:
        futures = [
            active.submit(
                run_chunk,
                str(data.root)
                if data is not None
                else batch.subset(slice(starts[c], starts[c] + size)),  # type: ignore[union-attr]
                c,
                int(edges),
                certified,
                model.metric,
                model.torque_scale,
                int(max_iter),
                None if out_path is None else str(out_path),
                0 if data is not None else starts[c],
                key=f"graspq-chunk-{c}-{time.monotonic_ns()}",
                retries=retries,
                pure=False,
            )
            for c in todo
        ]
        for future in distributed.as_completed(futures):
            part = future.result()
            if "error" in part:
                raise part["error"]
            results.append(part)
            log.debug(
                "chunk %d: %d grasps%s",
                part["index"],
                part["n"],
                " (done before)" if part["skipped"] else "",
            )
            if progress is not None:
                progress(int(part["n"]))
    finally:
        for thing in closing:
            thing.close()
    results.sort(key=lambda p: int(p["index"]))
    # a chunk written before a stage existed has no count for it
    counts = {k: sum(int(p["counts"].get(k, 0)) for p in results) for k in DECIDED_BY}
    verdicts = (
        {k: sum(int(p["verdicts"][k]) for p in results) for k in VERDICTS} if certified else {}
    )
    timings: dict[str, float] = {}
    for p in results:
        for k, v in p["timings"].items():
            timings[k] = timings.get(k, 0.0) + float(v)
    if out_path is not None:
        return ChunkSummary(
            out=out_path,
            grasps=sum(int(p["n"]) for p in results),
            chunks=len(results),
            computed=sum(not p["skipped"] for p in results),
            skipped=sum(bool(p["skipped"]) for p in results),
            stable=sum(int(p["stable"]) for p in results),
            counts={k: v for k, v in counts.items() if v},
            seconds=time.perf_counter() - wall,
            task_seconds=sum(float(p["seconds"]) for p in results),
            timings=timings,
            verdicts={k: v for k, v in verdicts.items() if v},
        )
    values = np.concatenate([p["values"] for p in results])
    decided = np.concatenate([np.asarray(p["decided_by"], dtype=object) for p in results])
    extra: dict[str, Any] = {}
    if certified:
        extra = {
            k: np.concatenate([p[k] for p in results])
            for k in ("lower", "upper", "converged", "verdict")
        }
    timings["total"] = time.perf_counter() - wall
    return Evaluation(
        values,
        decided,
        timings,
        int(edges),
        extra.get("lower"),
        extra.get("upper"),
        extra.get("converged"),
        {k: v for k, v in counts.items() if v},
        extra.get("verdict"),
    )


def evaluate_chunks(*args: Any, **kwargs: Any) -> Evaluation | ChunkSummary:
    """The name of ``evaluate_dataset`` in 0.2.0 (deprecated; removed in the next release)."""
    import warnings

    warnings.warn(
        "distributed.evaluate_chunks is now graspq_verify.evaluate_dataset",
        DeprecationWarning,
        stacklevel=2,
    )
    return evaluate_dataset(*args, **kwargs)
