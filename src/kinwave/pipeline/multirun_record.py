"""The untracked run record of a whole Hydra multirun (a sweep's wall time), beside its jobs' own.

Every job of a multirun runs under the stage wrapper and leaves its own record
(:func:`kinwave.pipeline.run_record.write_run_record`); with a parallel launcher their times
overlap, so none of them, nor their sum, is what the sweep took. This Hydra callback, configured
for every stage in conf/base/hydra.yaml, writes ``.kinwave/runs/<job name>/multirun-<key>.json``
when a multirun ends: when it started, its wall time and the command-line arguments, which ``scripts/stage_times.py`` matches to a DVC stage's command.

When a multirun starts, the same callback stops it (exit 2, one line) if a sweep of its command
line or of ``hydra.sweeper.params`` has no value (``seed=range(0)``): Hydra would launch no job
and exit 0, as if the sweep had been run.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from kinwave.io import kinwave_dir, provenance
from kinwave.pipeline.stage_config import project_root


class MultirunRecord(Callback):
    """Hydra callback: on_multirun_start notes the time, on_multirun_end writes the record."""

    def __init__(self) -> None:
        self._started: str | None = None
        self._clock = 0.0

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        empty = empty_sweeps(config)
        if empty:
            print(f"[kinwave] stage {config.hydra.job.name} failed: the multirun would launch no job: "
                  f"{', '.join(repr(e) for e in empty)} sweeps no value", file=sys.stderr, flush=True)
            raise SystemExit(2)
        self._started, self._clock = provenance.now_utc(), time.perf_counter()

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if self._started is None:
            return
        write(str(config.hydra.job.name), sys.argv[1:], started=self._started,
              wall_s=time.perf_counter() - self._clock, root=project_root())


def empty_sweeps(config: DictConfig) -> list[str]:
    """The sweeps of a multirun (``hydra.sweeper.params`` and the command line's overrides, as
    Hydra's basic sweeper reads them) that have no value: each makes the sweep launch no job."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    params = config.hydra.sweeper.get("params") or {}
    lines = [f"{k}={v}" for k, v in params.items()] + list(config.hydra.overrides.task)
    return [o.input_line for o in OverridesParser.create().parse_overrides(lines)
            if o.is_sweep_override() and o.is_discrete_sweep() and not list(o.sweep_string_iterator())]


def write(stage: str, argv: list[str], *, started: str, wall_s: float, root: Path) -> Path:
    """Write the record of one multirun of ``stage`` made with ``argv``; returns its path."""
    record = kinwave_dir.RunRecord(stage=stage, argv=argv, wall_s=wall_s, started=started,
                                   facts=provenance.run_facts(root), multirun=True)
    return kinwave_dir.write(record, root)
