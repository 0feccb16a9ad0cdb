"""The untracked record of one stage run, beside the outputs it made (kinwave.io.kinwave_dir)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from kinwave.io import kinwave_dir, provenance


def write_run_record(stage: str, root: Path, entries: list[dict[str, Any]], *, started: str | None = None,
                     wall_s: float | None = None, measured: dict[str, Any] | None = None) -> Path:
    """Write what varies from run to run (time, host, commit, wall time, command line) beside the
    outputs it made, never into them: ``.kinwave/runs/<stage>.json`` holds the stage's last run and
    ``.kinwave/runs/<stage>/<hash of its output paths>.json`` the last run of each output set (one
    per job of a sweep), which the catalogue joins to its entries by path and SHA-256. ``entries``
    are the outputs' catalogue entries; ``measured`` holds the stage's own run-dependent values
    (timings, :meth:`kinwave.pipeline.outputs.Outputs.measured`). Returns the first of the two paths."""
    outputs = [{"path": e["path"], "sha256": e["sha256"], "id": e["id"]} for e in entries]
    record = kinwave_dir.RunRecord(stage=stage, argv=sys.argv[1:], wall_s=wall_s, started=started,
                                   facts=provenance.run_facts(root), measured=measured or {}, outputs=outputs)
    return kinwave_dir.write(record, root)
