"""Work on threads: ``thread_map``, for the one loop over grasps that stays in Python (one Qhull
call per grasp; scipy's Qhull releases the GIL)."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, TypeVar

from . import validate

T = TypeVar("T")


def thread_map(
    fn: Callable[[int], T],
    n: int,
    workers: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> list[T]:
    """``[fn(i) for i in range(n)]`` on a thread pool (Qhull releases the GIL).

    ``progress``, if given, is called with 1 as each item finishes (e.g. ``tqdm.update``).
    """
    workers = validate.workers(workers)
    workers = os.cpu_count() or 1 if workers is None else workers
    run = fn if progress is None else (lambda i: (fn(i), progress(1))[0])
    if workers <= 1 or n < 2:
        return [run(i) for i in range(n)]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run, range(n)))
