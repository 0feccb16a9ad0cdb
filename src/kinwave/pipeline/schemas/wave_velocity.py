"""Schema of conf/wave_velocity.yaml: the wave velocity U of density fluctuations in one MD run
(rho0, seed) (paper, paragraph after Eq. (3))."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, non_empty, positive
from kinwave.pipeline.schemas.analysis.fields import Fields
from kinwave.pipeline.schemas.analysis.steady import Steady
from kinwave.pipeline.schemas.analysis.waves import Waves
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.md_run import Scene
from kinwave.pipeline.schemas.paper import Paper
from kinwave.pipeline.schemas.sweep import Sweep


@dataclass(frozen=True)
class Config(Base):
    """conf/wave_velocity.yaml as stage wave_velocity receives it."""

    paper: Paper
    sweep: Sweep
    md: Scene                        # conf/md_sweep.yaml: the MD scene, run in-process without a trajectory
    fields: Fields
    steady: Steady
    waves: Waves
    rho0: float = positive()         # rho_o, particles per cm^2
    seed: int = at_least(0)
    trajectory: str | None = non_empty()   # an md_run trajectory of (rho0, seed); null: run the MD
    max_lag_check: list[float] = positive()   # s, track lengths of the method check
    flux_n_blocks: int = at_least(2)  # batch means of the run's own j(rho)
    accuracy: dict[str, Any]         # free-form notes
