"""Schema of conf/md_sweep_grid.yaml: a job of the sweep's Hydra multirun (stage md_sweep), i.e.
conf/md_sweep.yaml's keys and the grid it sweeps over (``sweep``, conf/sweep.yaml)."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.pipeline.schemas import md_run
from kinwave.pipeline.schemas.sweep import Sweep


@dataclass(frozen=True)
class Config(md_run.Config):
    """conf/md_sweep_grid.yaml as each md_run job of the multirun receives it."""

    sweep: Sweep
