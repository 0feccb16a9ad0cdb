"""kinwave.workers.map_in_order: the same results, in task order, on one process or several."""

from __future__ import annotations

import os

import pytest

from kinwave.workers import map_in_order


def _square_and_pid(x: int) -> tuple[int, int]:
    return x * x, os.getpid()


def _fails_on_three(x: int) -> int:
    if x == 3:
        raise ValueError("task 3 failed")
    return x


def test_results_come_back_in_task_order_from_other_processes() -> None:
    out = map_in_order(_square_and_pid, range(8), workers=2)
    assert [v for v, _ in out] == [x * x for x in range(8)]
    assert {pid for _, pid in out} - {os.getpid()}, "the tasks ran in child processes"
    assert [v for v, _ in map_in_order(_square_and_pid, range(8), workers=1)] == [v for v, _ in out]


def test_a_failing_task_raises_here() -> None:
    with pytest.raises(ValueError, match="task 3 failed"):
        map_in_order(_fails_on_three, range(5), workers=2)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_bad_worker_counts_are_refused_by_name(workers) -> None:
    with pytest.raises(ValueError, match="workers must be a whole number >= 1"):
        map_in_order(_square_and_pid, [1, 2], workers=workers)
