"""Run `dvc repro` and time each stage: paper_figures/stage_times.json and stage_times.md.

    .venv/bin/python scripts/stage_times.py [dvc repro arguments...]

DVC records no stage durations (dvc.lock holds hashes and sizes only), so they cannot be read back
after a `dvc repro`; this script therefore *is* the `dvc repro` of `make paper`: it runs DVC's own
command line in this process (same arguments, same behaviour, same exit code) with each stage's
``Stage.reproduce`` wrapped in a wall-clock timer. A stage that ran gets a fresh time; a stage that
DVC skipped as unchanged, or restored from its run cache (outputs of an identical run, e.g. one
made by a `dvc exp run --queue` worker), keeps the time measured when it last ran (date, commit), so
the table always holds a measured time for every stage that has ever run, and their sum is what
a `make paper` from a fresh clone costs on this machine (the figure the README states).

Times are wall-clock seconds on whatever machine ran them, loaded by whatever else ran at the same
time; the table states the core count and load average at the start.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

OUT_DIR = Path("paper_figures")
JSON_NAME = "stage_times.json"
MD_NAME = "stage_times.md"


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short=10", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _now() -> str:
    return dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat()


def timed_repro(argv: list[str]) -> tuple[int, dict[str, dict[str, Any]]]:
    """Run ``dvc repro *argv`` in this process; return its exit code and each stage's timing."""
    from dvc.cli import main as dvc_main
    from dvc.stage import Stage
    from dvc.stage.cache import StageCache

    seen: dict[str, dict[str, Any]] = {}
    restored: set[str] = set()
    original, original_restore = Stage.reproduce, StageCache.restore

    def restore(self: StageCache, stage: Stage, *args: Any, **kwargs: Any) -> Any:
        result = original_restore(self, stage, *args, **kwargs)  # raises when not in the run cache
        if not kwargs.get("dry"):
            restored.add(stage.addressing)
        return result

    def reproduce(self: Stage, *args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            result = original(self, *args, **kwargs)
        except BaseException:
            seen[self.addressing] = {"seconds": time.perf_counter() - start, "ran": False, "failed": True}
            raise
        seen[self.addressing] = {"seconds": time.perf_counter() - start, "ran": result is not None}
        if self.addressing in restored:  # outputs checked out from DVC's run cache: not a run
            seen[self.addressing].update(ran=False, restored=True)
        return result

    Stage.reproduce, StageCache.restore = reproduce, restore  # type: ignore[method-assign]
    try:
        code = dvc_main(["repro", *argv])
    finally:
        Stage.reproduce, StageCache.restore = original, original_restore  # type: ignore[method-assign]
    return int(code or 0), seen


def pipeline_stages() -> list[str]:
    """The names of every stage in the pipeline (dvc.yaml), as DVC addresses them."""
    from dvc.repo import Repo

    with Repo(".") as repo:
        return [stage.addressing for stage in repo.index.stages]


def merge(previous: dict[str, Any], seen: dict[str, dict[str, Any]], *, current: list[str],
          when: str, commit: str) -> dict[str, Any]:
    """The new record: fresh times for stages that ran, the last measured ones for the others;
    stages no longer in the pipeline (``current``) are dropped."""
    stages = {k: v for k, v in previous.get("stages", {}).items() if k in current}
    order = [k for k in previous.get("order", []) if k in current]
    for name, t in seen.items():
        if name not in order:
            order.append(name)
        if t["ran"]:
            stages[name] = {"seconds": round(t["seconds"], 2), "measured_at": when, "commit": commit}
    status = {name: _status(t) for name, t in seen.items()}
    return {"order": order, "stages": stages, "last_run": {"at": when, "commit": commit, "status": status,
                                                           **_machine()}}


def _status(t: dict[str, Any]) -> str:
    if t.get("failed"):
        return "failed"
    if t.get("restored"):
        return "restored from run cache"
    return "ran" if t["ran"] else "unchanged"


def _machine() -> dict[str, Any]:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {"cores": os.cpu_count(), "load_average_1min": None if load is None else round(load, 2)}


def markdown(record: dict[str, Any]) -> str:
    last = record["last_run"]
    lines = [
        "# Stage times",
        "",
        "Wall-clock time of each DVC stage, measured by `scripts/stage_times.py`, which runs `dvc repro`",
        "for `make paper`. A stage that DVC skipped as unchanged shows the time measured when it last ran.",
        "",
        f"Last run: {last['at']}, commit {last['commit']}, {last['cores']} cores, 1-minute load average "
        f"{last['load_average_1min']} at its start (a shared machine: other work ran at the same time).",
        "",
        "| stage | this run | wall time [s] | measured at | commit |",
        "| --- | --- | ---: | --- | --- |",
    ]
    total = 0.0
    for name in record["order"]:
        t = record["stages"].get(name)
        status = last["status"].get(name, "not in this run")
        if t is None:
            lines.append(f"| {name} | {status} | (never ran) | | |")
            continue
        total += t["seconds"]
        lines.append(f"| {name} | {status} | {t['seconds']:.1f} | {t['measured_at']} | {t['commit']} |")
    lines += ["", f"Sum over all stages, i.e. the pipeline part of a `make paper` from a fresh clone: "
                  f"{total:.1f} s = {total / 60:.1f} min.", ""]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    from kinwave.io import safe_write

    when, commit = _now(), _commit()
    code, seen = timed_repro(argv)
    path = OUT_DIR / JSON_NAME
    previous = json.loads(path.read_text()) if path.exists() else {}
    record = merge(previous, seen, current=pipeline_stages(), when=when, commit=commit)
    if seen:
        safe_write.write_json(path, record)
        safe_write.write_text(OUT_DIR / MD_NAME, markdown(record))
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
