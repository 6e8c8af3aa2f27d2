"""Grasp datasets stored in chunks: a directory of Parquet files, one chunk per file.

Parquet is what the ecosystem reads: pyarrow, pandas, Dask and Spark open the directory as one
table with a schema, column by column and compressed, and a chunk is the unit of work, of
resumption and of memory (a directory of NPZ files would be readable by numpy alone).  A chunk
``part-00012.parquet`` holds grasps ``12 K .. 13 K - 1`` of a dataset of chunk size ``K``, one row
per grasp: ``index`` (the grasp's global index), ``contacts`` and ``normals`` (``3 m`` floats
each, contact by contact), ``mu`` and ``torsion`` (``m`` floats: per contact), ``center_of_mass``
(3 floats).  ``_dataset.json`` beside the chunks records ``m``, the chunk size, the number of
grasps and how the dataset was made (Parquet readers skip names that start with ``_`` or
``.``, so ``pyarrow.parquet.read_table(root)`` reads the directory as one table).

``sample_dataset`` writes the paper's ``D(r)`` chunk by chunk: chunk ``c`` is drawn from the seed
sequence ``(seed, c)``, so every chunk is reproducible on its own (whatever ``n`` and whichever
process draws it).  ``write_batch`` stores any ``GraspBatch``.  Needs the ``distributed`` extra
(pyarrow); without it these functions raise ``MissingExtraError`` naming it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from . import errors, files, validate
from .atomic import write_replacing
from .errors import InvalidArgumentError
from .grasp import GraspBatch
from .sampling import points_in_ball, unit_vectors

#: The extra that installs pyarrow and Dask.
EXTRA = "distributed"
#: The file beside the chunks that describes the dataset.
MANIFEST = "_dataset.json"
#: Grasps per chunk by default: about 10 MB of grasps in memory, a few seconds of work.
CHUNK = 20_000


def require(module: str) -> ModuleType:
    """``import module``, or ``MissingExtraError`` naming the ``distributed`` extra.

    Parameters
    ----------
    module : str
        The module (``"pyarrow"``, ``"distributed"``).

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    MissingExtraError
        It is not installed.
    """
    return errors.require(module, EXTRA)


def chunk_name(index: int) -> str:
    """The file of chunk ``index``: ``part-00012.parquet``.

    Parameters
    ----------
    index : int
        The chunk's number.

    Returns
    -------
    str
        Its file name.

    Examples
    --------
    >>> from graspq_verify.dataset import chunk_name
    >>> chunk_name(12)
    'part-00012.parquet'
    """
    return f"part-{index:05d}.parquet"


@dataclass(frozen=True)
class Dataset:
    """A chunked grasp dataset on disk: ``root`` and its manifest's fields.

    Made by ``open_dataset``, ``write_batch`` and ``sample_dataset``; ``read(c)`` reads chunk
    ``c``.

    Parameters
    ----------
    root : pathlib.Path
        The directory.
    m : int
        Contacts per grasp.
    chunk : int
        Grasps per chunk.
    n : int
        Grasps in all.
    chunks : int
        The number of chunk files, ``ceil(n / chunk)``.
    info : dict
        The manifest.

    Examples
    --------
    >>> import tempfile
    >>> from graspq_verify import dataset
    >>> data = dataset.sample_dataset(tempfile.mkdtemp(), 250, chunk=100, seed=1)
    >>> data.n, data.chunks, data.info["distribution"]
    (250, 3, 'D(2)')
    >>> indices, batch = data.read(2)
    >>> int(indices[0]), len(batch)
    (200, 50)
    """

    root: Path
    m: int
    chunk: int
    n: int
    chunks: int
    info: dict[str, Any]

    def path(self, index: int) -> Path:
        return self.root / chunk_name(index)

    def read(self, index: int) -> tuple[np.ndarray, GraspBatch]:
        """Chunk ``index``: the grasps' global indices and the grasps (validated): exactly the
        indices ``index * chunk ..`` the manifest says, each once."""
        indices, batch = read_chunk(self.path(index), self.m)
        start = index * self.chunk
        expected = np.arange(start, min(start + self.chunk, self.n), dtype=np.int64)
        if not np.array_equal(indices, expected):
            raise InvalidArgumentError(
                "dataset",
                f"{self.path(index)} holds grasps {_span(indices)}, the manifest says "
                f"{_span(expected)} (n = {self.n}, chunk = {self.chunk})",
            )
        return indices, batch


#: The keys a manifest may hold: the layout, and what made it (``write_batch``, or
#: ``sample_dataset`` with its distribution and seed).
MANIFEST_KEYS = ("m", "chunk", "n", "made_by", "distribution", "r", "mu", "seed")
#: The columns of a chunk file.
CHUNK_COLUMNS = ("index", "contacts", "normals", "mu", "torsion", "center_of_mass")


def _span(indices: np.ndarray) -> str:
    if indices.size == 0:
        return "none"
    unique = np.unique(indices).size == indices.size
    return f"{indices.size} rows, {indices.min()}..{indices.max()}" + (
        "" if unique else ", repeated"
    )


def open_dataset(root: str | os.PathLike[str]) -> Dataset:
    """The dataset in directory ``root`` (``InvalidArgumentError`` naming ``dataset`` if it is
    not one: no manifest, a bad manifest or a missing chunk).

    Parameters
    ----------
    root : str or path
        The directory.

    Returns
    -------
    Dataset
        Its layout (the chunks are read on demand).

    Raises
    ------
    InvalidArgumentError
        As above (field ``dataset``).

    Examples
    --------
    >>> import tempfile
    >>> import graspq_verify as gv
    >>> from graspq_verify import dataset
    >>> root = tempfile.mkdtemp()
    >>> _ = dataset.write_batch(gv.sample_grasps(10, seed=0), root, chunk=4)
    >>> data = dataset.open_dataset(root)
    >>> data.m, data.n, data.chunks, dataset.chunk_name(2)
    (3, 10, 3, 'part-00002.parquet')
    """
    path = Path(root)
    manifest = path / MANIFEST
    if not path.is_dir():
        raise InvalidArgumentError("dataset", f"{path} is not a directory")
    if not manifest.is_file():
        raise InvalidArgumentError(
            "dataset",
            f"{path} is a directory without {MANIFEST}: not a dataset (graspq-verify sample "
            "writes one); a grasp file is read by name",
        )
    info = files.read_json(manifest, "dataset")
    if not isinstance(info, dict):
        raise InvalidArgumentError("dataset", f"{manifest} must be a JSON object")
    files.check_keys(info, MANIFEST_KEYS, str(manifest), field="dataset")
    values = [info.get(k) for k in ("m", "chunk", "n")]
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        raise InvalidArgumentError("dataset", f"{manifest} needs integers m, chunk and n")
    m, chunk, n = (int(v) for v in values)  # type: ignore[arg-type]
    if m < 1 or chunk < 1 or n < 1:
        raise InvalidArgumentError("dataset", f"{manifest}: m, chunk and n must be positive")
    chunks = -(-n // chunk)
    missing = [chunk_name(c) for c in range(chunks) if not (path / chunk_name(c)).is_file()]
    if missing:
        raise InvalidArgumentError(
            "dataset", f"{path} lacks {len(missing)} chunk file(s), first {missing[0]}"
        )
    return Dataset(path, m, chunk, n, chunks, info)


def _columns(batch: GraspBatch, start: int) -> dict[str, Any]:
    pa = require("pyarrow")
    n, m = len(batch), batch.m

    def fixed(values: np.ndarray, width: int) -> Any:
        flat = pa.array(np.ascontiguousarray(values, dtype=float).reshape(-1))
        return pa.FixedSizeListArray.from_arrays(flat, width)

    return {
        "index": pa.array(np.arange(start, start + n, dtype=np.int64)),
        "contacts": fixed(batch.contacts.reshape(n, 3 * m), 3 * m),
        "normals": fixed(batch.normals.reshape(n, 3 * m), 3 * m),
        "mu": fixed(np.broadcast_to(batch.contact_mu, (n, m)), m),
        "torsion": fixed(np.broadcast_to(batch.contact_torsion, (n, m)), m),
        "center_of_mass": fixed(batch.center_of_mass, 3),
    }


def write_parquet(path: Path, columns: dict[str, Any]) -> None:
    """Write a table atomically (``atomic.write_replacing``): a file that exists is complete.

    Parameters
    ----------
    path : pathlib.Path
        The Parquet file (replaced if it exists).
    columns : dict
        Column name -> values (anything ``pyarrow.table`` takes).

    Raises
    ------
    MissingExtraError
        pyarrow is not installed.
    """
    pa = require("pyarrow")
    pq = require("pyarrow.parquet")
    table = pa.table(columns)
    write_replacing(path, lambda tmp: pq.write_table(table, tmp))


def read_chunk(path: Path, m: int) -> tuple[np.ndarray, GraspBatch]:
    """A chunk file's global indices and grasps.

    Parameters
    ----------
    path : pathlib.Path
        The Parquet file.
    m : int
        Contacts per grasp (the manifest's).

    Returns
    -------
    index : numpy.ndarray of int, shape (k,)
        The grasps' global indices.
    batch : GraspBatch
        The grasps, validated.

    Raises
    ------
    InvalidArgumentError
        An unreadable file, a missing, unknown or malformed column (field ``dataset``).
    """
    pq = require("pyarrow.parquet")
    try:
        table = pq.read_table(path)
    except (OSError, ValueError) as exc:  # pyarrow's errors derive from these
        raise InvalidArgumentError(
            "dataset", f"cannot read {path} as Parquet ({type(exc).__name__})"
        ) from None

    def column(name: str, width: int) -> np.ndarray:
        if name not in table.column_names:
            raise InvalidArgumentError("dataset", f"{path} has no column {name!r}")
        values = table.column(name).combine_chunks()
        try:
            flat = np.asarray(values.flatten() if width else values, dtype=float)
            return flat.reshape(len(table), width) if width else flat
        except (TypeError, ValueError, AttributeError):
            raise InvalidArgumentError(
                "dataset", f"{path}: column {name!r} is not {width or 1} numbers per grasp"
            ) from None

    files.check_keys(table.column_names, CHUNK_COLUMNS, str(path), field="dataset")
    if "index" not in table.column_names:
        raise InvalidArgumentError("dataset", f"{path} has no column 'index'")
    try:
        index = np.asarray(table.column("index"), dtype=np.int64)
    except (TypeError, ValueError):
        raise InvalidArgumentError("dataset", f"{path}: column 'index' is not integers") from None
    n = len(table)
    contacts = column("contacts", 3 * m).reshape(n, m, 3)
    normals = column("normals", 3 * m).reshape(n, m, 3)
    mu, torsion = column("mu", m), column("torsion", m)
    # a number per grasp when every contact has the same (the files of sample_dataset)
    mu_value: np.ndarray = mu[:, 0] if np.all(mu == mu[:, :1]) else mu
    torsion_value: np.ndarray = torsion[:, 0] if np.all(torsion == torsion[:, :1]) else torsion
    batch = GraspBatch(contacts, normals, mu_value, column("center_of_mass", 3), torsion_value)
    return index, batch


def load_dataset(root: str | os.PathLike[str] | Dataset) -> GraspBatch:
    """The whole dataset as one ``GraspBatch``, the chunks' arrays exactly as ``read`` gives
    them (the single-process path the chunked one is compared with, bitwise).

    Parameters
    ----------
    root : str, path or Dataset
        The dataset.

    Returns
    -------
    GraspBatch
        Every grasp, in index order.

    Raises
    ------
    InvalidArgumentError
        Not a dataset, or a damaged chunk (field ``dataset``).
    MissingExtraError
        pyarrow (the ``distributed`` extra) is not installed.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> from graspq_verify import dataset
    >>> batch = gv.sample_grasps(10, seed=0)
    >>> root = tempfile.mkdtemp()
    >>> _ = dataset.write_batch(batch, root, chunk=4)
    >>> bool(np.array_equal(dataset.load_dataset(root).contacts, batch.contacts))
    True
    """
    data = root if isinstance(root, Dataset) else open_dataset(root)
    parts = [data.read(c)[1] for c in range(data.chunks)]

    def stacked(name: str) -> np.ndarray:
        arrays = [np.asarray(getattr(p, name)) for p in parts]
        if name in ("mu", "torsion") and len({a.ndim for a in arrays}) > 1:
            key = "contact_" + name
            arrays = [np.asarray(getattr(p, key)) for p in parts]
        return np.concatenate(arrays)

    return GraspBatch._trusted(
        stacked("contacts"),
        stacked("normals"),
        stacked("mu"),
        stacked("center_of_mass"),
        stacked("torsion"),
    )


def write_batch(batch: GraspBatch, root: str | os.PathLike[str], chunk: int = CHUNK) -> Dataset:
    """Store ``batch`` as a chunked dataset in ``root`` (created; existing chunks replaced).

    Parameters
    ----------
    batch : GraspBatch
        The grasps.
    root : str or path
        The directory.
    chunk : int, optional
        Grasps per chunk, ``>= 1`` (default ``CHUNK``, 20000).

    Returns
    -------
    Dataset
        The dataset written.

    Raises
    ------
    InvalidArgumentError
        ``chunk`` not an integer ``>= 1``.
    MissingExtraError
        pyarrow (the ``distributed`` extra) is not installed.

    Examples
    --------
    >>> import tempfile
    >>> import graspq_verify as gv
    >>> from graspq_verify import dataset
    >>> data = dataset.write_batch(gv.sample_grasps(10, seed=0), tempfile.mkdtemp(), chunk=4)
    >>> data.chunks, data.info["made_by"]
    (3, 'write_batch')
    """
    chunk = validate.integer("chunk", chunk)
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    n = len(batch)
    for c, start in enumerate(range(0, n, chunk)):
        part = batch.subset(slice(start, min(start + chunk, n)))
        write_parquet(path / chunk_name(c), _columns(part, start))
    info = {"m": batch.m, "chunk": chunk, "n": n, "made_by": "write_batch"}
    (path / MANIFEST).write_text(json.dumps(info, indent=2) + "\n")
    return open_dataset(path)


def sample_chunk(c: int, size: int, m: int, r: float, mu: float, seed: int) -> GraspBatch:
    """Chunk ``c`` of ``sample_dataset``: ``size`` grasps of ``D(r)`` from the seed sequence
    ``(seed, c)``.

    Parameters
    ----------
    c : int
        The chunk's number.
    size : int
        Its grasps.
    m : int
        Contacts per grasp.
    r : float
        The ball's radius.
    mu : float
        The friction.
    seed : int
        The dataset's seed.

    Returns
    -------
    GraspBatch
        The chunk's grasps (needs no extra).

    Examples
    --------
    >>> import numpy as np
    >>> from graspq_verify.dataset import sample_chunk
    >>> a, b = sample_chunk(1, 5, 3, 2.0, 1.0, 0), sample_chunk(1, 5, 3, 2.0, 1.0, 0)
    >>> len(a), bool(np.array_equal(a.contacts, b.contacts))
    (5, True)
    """
    rng = np.random.default_rng([seed, c])
    return GraspBatch(points_in_ball(rng, (size, m), r), unit_vectors(rng, (size, m)), mu)


def sample_dataset(
    root: str | os.PathLike[str],
    n: int,
    m: int = 3,
    r: float = 2.0,
    mu: float = 1.0,
    seed: int = 0,
    chunk: int = CHUNK,
    progress: Any = None,
) -> Dataset:
    """Write ``n`` grasps of the paper's ``D(r)`` to ``root`` in chunks of ``chunk`` (module
    doc); a chunk file that exists already is kept (an interrupted run resumes).  ``progress``,
    if given, is called with the grasps of each chunk written.

    Parameters
    ----------
    root : str or path
        The directory (created; if it holds a manifest, it must be this dataset's).
    n : int
        Grasps, ``>= 1``.
    m : int, optional
        Contacts per grasp (default 3).
    r : float, optional
        The ball's radius ``> 0`` (default 2).
    mu : float, optional
        The friction ``> 0`` (default 1).
    seed : int, optional
        The seed ``>= 0`` (default 0).
    chunk : int, optional
        Grasps per chunk (default 20000).
    progress : callable, optional
        Called with each chunk's number of grasps.

    Returns
    -------
    Dataset
        The dataset.

    Raises
    ------
    InvalidArgumentError
        A bad number, or a directory that holds another dataset (field ``out``).
    MissingExtraError
        pyarrow (the ``distributed`` extra) is not installed.

    See Also
    --------
    graspq_verify.sample_grasps : ``D(r)`` in memory (other draws: one seed, not per chunk).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from graspq_verify import dataset
    >>> a = dataset.sample_dataset(tempfile.mkdtemp(), 300, chunk=100, seed=3)
    >>> b = dataset.sample_dataset(tempfile.mkdtemp(), 150, chunk=100, seed=3)
    >>> bool(np.array_equal(a.read(0)[1].contacts, b.read(0)[1].contacts))  # chunk by chunk
    True
    """
    n, m = validate.integer("n", n), validate.integer("m", m)
    chunk = validate.integer("chunk", chunk)
    seed = validate.integer("seed", seed, least=0)
    r = float(validate.number("r", r, positive=True))
    mu = float(validate.number("mu", mu, positive=True))
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    info = {"m": m, "chunk": chunk, "n": n, "made_by": "sample_dataset"}
    info.update(distribution=f"D({r:g})", r=r, mu=mu, seed=seed)
    manifest = path / MANIFEST
    if manifest.is_file():
        old = files.read_json(manifest, "out")
        if not isinstance(old, dict) or {k: old.get(k) for k in info} != info:
            raise InvalidArgumentError(
                "out", f"{path} holds another dataset ({old}); choose an empty directory"
            )
    manifest.write_text(json.dumps(info, indent=2) + "\n")
    for c, start in enumerate(range(0, n, chunk)):
        size = min(chunk, n - start)
        target = path / chunk_name(c)
        if not target.is_file():
            write_parquet(target, _columns(sample_chunk(c, size, m, r, mu, seed), start))
        if progress is not None:
            progress(size)
    return open_dataset(path)
