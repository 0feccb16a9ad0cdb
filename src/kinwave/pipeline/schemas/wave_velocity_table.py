"""Schema of conf/wave_velocity_table.yaml: the pooled wave velocities against the kinetic-wave
prediction U = dj/drho (Eq. (3)) and the paper's values."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, non_empty, positive
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper
from kinwave.pipeline.schemas.verdict import Verdict


@dataclass(frozen=True)
class LocalSlope:
    """The slope dj/drho at rho0 from a local quadratic of j(rho) (kinwave.analysis.flux)."""

    half_width: float = positive()    # cm^-2, points within rho0 +- half_width
    min_samples: int = at_least(1)    # (region, time) samples behind a used point


@dataclass(frozen=True)
class Config(Base):
    """conf/wave_velocity_table.yaml as stage wave_velocity_table receives it."""

    paper: Paper
    seed: int = at_least(0)
    runs_glob: str = non_empty()      # wave.json files of stage wave_velocity
    flux_density: str = non_empty()   # the paper scene's j(rho) (stage flux_density)
    paper_wave_velocity: list[tuple[float, float, float]]   # the paper's (rho0, U, U_err), cm/s
    slope: LocalSlope
    verdict: Verdict                  # the one verdict rule (conf/verdict.yaml)
    accuracy: dict[str, Any]          # free-form notes
