"""The keys conf/base/hydra.yaml adds to every stage config (the ``hydra`` node itself is not passed on)."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import non_empty


@dataclass(frozen=True)
class Base:
    """Where a stage writes (conf/base/hydra.yaml): paths relative to the repository root."""

    out_dir: str = non_empty()        # the stage's data outputs
    figures_dir: str = non_empty()    # its figures and tables (dvc.yaml: paper_figures)
    timings_file: str = non_empty()   # untracked run-dependent measurements (wall times)
