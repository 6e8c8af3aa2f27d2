"""Saved parts of a report run, so that a long run can resume (one JSON file per finished chunk).

A run directory holds ``parts/meta.json`` (profile, seed, package version) and one file per
finished piece of work.  A second run with the same meta reuses the finished pieces; a run with
different meta refuses to mix them (``fresh=True`` starts over).
"""

from __future__ import annotations

import json
import shutil
from functools import partial
from pathlib import Path
from typing import Any, Callable

from ..errors import InvalidArgumentError
from ..jsonable import jsonable


class Store:
    """Finished pieces of a run under ``root/parts`` (nothing is saved when ``root`` is None)."""

    def __init__(self, root: Path | None, meta: dict[str, Any], fresh: bool = False) -> None:
        self.meta = jsonable(meta)
        self.reused = 0
        self.dir = None if root is None else Path(root) / "parts"
        if self.dir is None:
            return
        if fresh and self.dir.exists():
            shutil.rmtree(self.dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        meta_file = self.dir / "meta.json"
        if meta_file.exists():
            old = json.loads(meta_file.read_text())
            if old != self.meta:
                raise InvalidArgumentError(
                    "out",
                    f"{self.dir} holds parts of another run ({old}); "
                    "use --fresh to start over or choose another --out",
                )
        else:
            meta_file.write_text(json.dumps(self.meta, indent=1))

    def piece(self, key: str, compute: Callable[[], dict[str, Any]]) -> dict[str, Any]:
        """The saved result ``key`` if this run has it, else ``compute()`` (saved first)."""
        path = None if self.dir is None else self.dir / f"{key}.json"
        if path is not None and path.exists():
            self.reused += 1
            saved: dict[str, Any] = json.loads(path.read_text())
            return saved
        result = jsonable(compute())
        if path is not None:
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(result))
            tmp.replace(path)
        return result

    def chunks(
        self, key: str, n: int, size: int, compute: Callable[[int, int], dict[str, Any]]
    ) -> dict[str, Any]:
        """``compute(start, stop)`` over ``[0, n)`` in chunks of ``size``, joined (``join``)."""
        parts = [
            self.piece(f"{key}-{start:07d}", partial(compute, start, min(start + size, n)))
            for start in range(0, n, max(1, size))
        ]
        return join(parts)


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
