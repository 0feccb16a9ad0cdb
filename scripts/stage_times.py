"""The wall time of each DVC stage's last run: .kinwave/stage_times.json and stage_times.md.

    .venv/bin/python scripts/stage_times.py        # after `dvc repro` (`make paper` runs both)

The stage wrapper (kinwave.pipeline.stage_wrapper) records every run it makes in the untracked
``.kinwave/runs/``: the stage, when it started, its wall time and its command-line arguments; a
Hydra multirun (the sweep stages) leaves one more for the whole sweep
(kinwave.pipeline.multirun_record). This script matches each stage of dvc.lock (the commands of
the last `dvc repro`) to the record whose arguments are that command's, and writes

- ``.kinwave/stage_times.json``: ``{stage: seconds, ..., "total_s": sum}``, flat numbers
  (``dvc metrics show .kinwave/stage_times.json`` shows them; dvc.yaml does not declare them a
  metric: a clone has no such file before its first run, and provenance that varies is no result);
- ``.kinwave/stage_times.md``: the same as a table, with when each time was measured.

Neither git nor DVC tracks them: times differ from run to run and machine to machine. A stage DVC
skipped as unchanged keeps the time of its last run. A stage with no record is listed as such: it
has not run on this machine, or its script does not run under the stage wrapper yet. Times are
wall-clock seconds on whatever machine ran them, loaded by whatever else ran at the same time.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path
from typing import Any

import yaml

from kinwave.io import kinwave_dir


def stage_commands(lock_text: str) -> dict[str, list[str]]:
    """Each stage of a dvc.lock -> the arguments its command passes to the stage script (what the
    script sees as ``sys.argv[1:]``: the shell's words after ``python <script>``)."""
    stages = (yaml.safe_load(lock_text) or {}).get("stages", {})
    out = {}
    for name, entry in stages.items():
        cmd = entry.get("cmd", "")
        words = shlex.split(" ".join(cmd) if isinstance(cmd, list) else cmd)
        skip = 3 if len(words) > 1 and words[1] == "-m" else 2  # python -m module | python script.py
        out[name] = words[skip:]
    return out


def load_records(folder: Path) -> list[dict[str, Any]]:
    """Every run record under ``folder`` (kinwave.io.kinwave_dir.RunRecord, as JSON); an
    unreadable one is skipped with a warning naming it."""

    def skipped(path: Path, exc: kinwave_dir.RunRecordError) -> None:
        print(f"stage_times: skipping {path}: {exc}", file=sys.stderr)

    return [{**record.to_json(), "record": str(path)} for path, record in kinwave_dir.read_all(folder, skipped)]


def match(commands: dict[str, list[str]], records: list[dict[str, Any]]) -> dict[str, dict[str, Any] | None]:
    """Each stage -> the latest record made with exactly its arguments, or None. A multirun's own
    record comes before its jobs' (a parallel launcher's jobs may carry the parent's arguments)."""
    latest: dict[tuple[str, ...], dict[str, Any]] = {}

    def rank(record: dict[str, Any]) -> tuple[bool, str]:
        return bool(record.get("multirun")), str(record.get("started", ""))

    for record in records:
        key = tuple(record["argv"])
        if key not in latest or rank(record) > rank(latest[key]):
            latest[key] = record
    return {stage: latest.get(tuple(argv)) for stage, argv in commands.items()}


def ordered(stages: list[str], pipeline: list[str]) -> list[str]:
    """Stages in the order of dvc.yaml (``pipeline``, the names without matrix items), then by name."""
    rank = {name: i for i, name in enumerate(pipeline)}
    return sorted(stages, key=lambda s: (rank.get(s.split("@")[0], len(rank)), s))


def summary(matched: dict[str, dict[str, Any] | None]) -> dict[str, float]:
    """The flat metrics: seconds per stage that has a record, and their sum."""
    times = {stage: round(float(r["wall_s"]), 2) for stage, r in matched.items() if r is not None}
    return {**times, "total_s": round(sum(times.values()), 2)}


def markdown(matched: dict[str, dict[str, Any] | None], order: list[str]) -> str:
    times = summary(matched)
    missing = [s for s in order if matched[s] is None]
    lines = ["# Stage times", "",
             "Wall-clock time of each DVC stage's last run, from the stage wrapper's run records "
             "(`.kinwave/runs/`); written by `scripts/stage_times.py`. Measured on a shared machine: other "
             "work may have run at the same time.", "",
             "| stage | wall time [s] | started | host |", "| --- | ---: | --- | --- |"]
    for stage in order:
        r = matched[stage]
        lines.append(f"| {stage} | (no record) | | |" if r is None else
                     f"| {stage} | {float(r['wall_s']):.1f} | {r.get('started', '')} | {r.get('host', '')} |")
    lines += ["", f"Sum over the {len(order) - len(missing)} stages with a record: {times['total_s']:.1f} s "
                  f"= {times['total_s'] / 60:.1f} min."]
    if missing:
        lines += ["", f"{len(missing)} stages have no record: not run on this machine, or their script "
                      "does not run under the stage wrapper yet."]
    return "\n".join(lines) + "\n"


def _write(path: Path, text: str) -> None:
    """Write through a temporary file beside ``path``, renamed onto it when complete."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=Path("."), help="the repository (default: here)")
    root = parser.parse_args(argv).root
    lock = root / "dvc.lock"
    if not lock.is_file():
        print(f"stage_times: no {lock}: run `dvc repro` first", file=sys.stderr)
        return 1
    matched = match(stage_commands(lock.read_text()), load_records(root / kinwave_dir.RUNS))
    pipeline = list((yaml.safe_load((root / "dvc.yaml").read_text()) or {}).get("stages", {}))
    order = ordered(list(matched), pipeline)
    _write(root / kinwave_dir.STAGE_TIMES_JSON, json.dumps(summary(matched), indent=2) + "\n")
    _write(root / kinwave_dir.STAGE_TIMES_MD, markdown(matched, order))
    print(f"stage_times: {root / kinwave_dir.STAGE_TIMES_MD}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
