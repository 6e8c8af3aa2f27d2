"""Files that exist only complete: written under a temporary name beside them, then linked or
renamed to their own.

* ``write_once(path, write)``: ``write(tmp)`` fills a temporary file in ``path``'s directory,
  which is then hard-linked to ``path``.  The link fails if ``path`` exists, so the file is
  written once even when two attempts race (a Dask task retried after its worker died, two
  report processes on one directory); the later attempt gets False and its file is dropped.
  On a file system without hard links the temporary file is renamed instead: still complete,
  but the last attempt wins.
* ``write_replacing(path, write)``: the same with a rename (the last writer wins), for files
  that are meant to be rewritten (a dataset's chunks when ``sample`` runs again).

A writer killed half-way leaves only a ``.NAME.*.tmp`` file, which no reader looks at.  The
report's pieces (``report/store.py``), the chunked results (``distributed.py``) and the chunked
datasets (``dataset.py``) are written this way.
"""

from __future__ import annotations

import os
import threading
import uuid
from collections.abc import Callable
from pathlib import Path


def temporary(path: Path) -> Path:
    """A name beside ``path`` that no other process or thread uses, hidden from readers."""
    unique = f"{os.getpid()}.{threading.get_ident()}.{uuid.uuid4().hex}"
    return path.with_name(f".{path.name}.{unique}.tmp")


def write_once(path: Path, write: Callable[[Path], object]) -> bool:
    """Create ``path`` complete with ``write(tmp)`` unless it exists (module doc).  True if this
    call created it, False if another attempt had (``path`` is then left as it was)."""
    tmp = temporary(path)
    try:
        write(tmp)
        try:
            os.link(tmp, path)
        except FileExistsError:
            return False
        except OSError:  # no hard links on this file system: an atomic rename
            os.replace(tmp, path)
        return True
    finally:
        tmp.unlink(missing_ok=True)


def write_replacing(path: Path, write: Callable[[Path], object]) -> None:
    """Write ``path`` complete with ``write(tmp)``, replacing what was there (module doc)."""
    tmp = temporary(path)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
