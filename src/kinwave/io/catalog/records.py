"""Reading the stage wrapper's untracked run records (``.kinwave/runs/``): the time, host, commit,
wall time and measured values of a run, which the catalogue joins to the entries it made by each
output's path and SHA-256. The only module of the catalogue that knows the record format."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

from kinwave.io.catalog.errors import CatalogWarning
from kinwave.io.catalog.index import relative
from kinwave.io.catalog.terms import flatten

RUN_RECORDS = Path(".kinwave") / "runs"


def run_records(root: Path) -> dict[tuple[str, str], dict[str, Any]]:
    """``(path, sha256) -> run record`` from the untracked records of the stage wrapper. A record
    that cannot be read (e.g. one of an older format) is skipped with a warning: it only ever adds
    the time, host and commit of a run, so it never makes an entry damaged."""
    found: dict[tuple[str, str], dict[str, Any]] = {}
    base = root / RUN_RECORDS
    if not base.is_dir():
        return found
    for path in sorted(base.rglob("*.json")):
        try:
            rec = json.loads(path.read_text())
            if isinstance(rec, dict) and rec.get("multirun"):
                continue  # a whole sweep's wall time (kinwave.pipeline.multirun_record): its jobs have their own
            outputs = rec["outputs"]
            pairs = [(str(o["path"]), str(o["sha256"])) for o in outputs]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            warnings.warn(f"skipped run record {relative(path, root)}: not readable ({type(exc).__name__}: {exc})",
                          CatalogWarning, stacklevel=3)
            continue
        facts = {k: v for k, v in rec.items() if k != "outputs"}
        for pair in pairs:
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
