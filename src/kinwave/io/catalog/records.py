"""Reading the stage wrapper's untracked run records (``.kinwave/runs/``): the time, host, commit,
wall time and measured values of a run, which the catalogue joins to the entries it made by each
output's path and SHA-256, through the record format's owner, kinwave.io.kinwave_dir."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from kinwave.io import kinwave_dir
from kinwave.io.catalog.errors import CatalogWarning
from kinwave.io.catalog.index import relative
from kinwave.io.catalog.terms import flatten

def run_records(root: Path) -> dict[tuple[str, str], dict[str, Any]]:
    """``(path, sha256) -> run record`` from the untracked records of the stage wrapper. A record
    that cannot be read (e.g. one of an older format) is skipped with a warning: it only ever adds
    the time, host and commit of a run, so it never makes an entry damaged."""

    def skipped(path: Path, exc: kinwave_dir.RunRecordError) -> None:
        warnings.warn(f"skipped run record {relative(path, root)}: not readable ({exc})",
                      CatalogWarning, stacklevel=5)

    found: dict[tuple[str, str], dict[str, Any]] = {}
    for _, rec in kinwave_dir.read_all(root / kinwave_dir.RUNS, skipped):
        if rec.multirun:
            continue  # a whole sweep's wall time (kinwave.pipeline.multirun_record): its jobs have their own
        facts = rec.shown()
        for o in rec.outputs:
            pair = (o["path"], o["sha256"])
            if pair not in found or facts.get("finished", "") >= found[pair].get("finished", ""):
                found[pair] = facts
    return found


def record_columns(facts: dict[str, Any] | None) -> dict[str, Any]:
    """A run record as search columns: ``run.finished``, ``run.wall_s``, ``run.host``,
    ``run.commit`` and the stage's run-dependent values ``run.<key>`` (e.g. timings)."""
    if not facts:
        return {}
    columns = {"run.finished": facts.get("finished"), "run.wall_s": facts.get("wall_s"),
               "run.host": facts.get("host"), "run.commit": (facts.get("git") or {}).get("commit")}
    columns.update({f"run.{k}": v for k, v in flatten(facts.get("measured") or {}).items()})
    return columns
