"""Independent tasks on several processes (the machine's cores), results in task order.

Used by the studies whose runs are independent (each a pure function of its seeded start), so a
study gives the same numbers on one process or several, only sooner. Processes are forked: the
children inherit the parent's loaded numba kernels instead of compiling them again.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from typing import Any, TypeVar

T = TypeVar("T")


def check_workers(workers: Any, name: str = "workers") -> int:
    """``workers`` as a count of processes >= 1, or a ValueError naming ``name``."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"{name} must be a whole number >= 1 (processes), got {workers!r}")
    return workers


def map_in_order(fn: Callable[..., T], tasks: Iterable[Any], *, workers: int,
                 on_result: Callable[[int, T], None] | None = None) -> list[T]:
    """``[fn(task) for task in tasks]`` on ``workers`` processes (``workers = 1``: in this process).
    ``fn`` must be a module-level function; an exception raised by a task is raised here.
    ``on_result(i, result)``, if given, is called in this process as each result arrives, in task
    order (a progress line per task)."""
    tasks = list(tasks)
    report = on_result or (lambda i, r: None)
    out: list[T] = []
    if check_workers(workers) == 1 or len(tasks) <= 1:
        for i, t in enumerate(tasks):
            out.append(fn(t))
            report(i, out[-1])
        return out
    with ProcessPoolExecutor(max_workers=min(workers, len(tasks)),
                             mp_context=multiprocessing.get_context("fork")) as pool:
        for i, r in enumerate(pool.map(fn, tasks)):
            out.append(r)
            report(i, r)
    return out
