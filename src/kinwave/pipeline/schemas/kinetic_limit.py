"""Schema of conf/kinetic_limit.yaml: does Eq. (3), U(rho_o) = dj/drho, hold in the MD, and at what
scale? The matrix L x Delta x rho0 and the shape-against-scale comparison (docs/kinetic_limit.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, in_range, non_empty, positive, seed_range
from kinwave.pipeline.schemas.analysis.steady import Steady
from kinwave.pipeline.schemas.analysis.waves import Waves
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.md_run import Scene
from kinwave.pipeline.schemas.verdict import Verdict


@dataclass(frozen=True)
class Measure:
    """kinetic_limit.measure: the fields and moments of each run."""

    sample_interval: float = positive()   # s between field samples
    n_blocks: int = at_least(2)           # (seed, block) units per run
    flux_n_blocks: int = at_least(2)      # batch means of each run's j(rho)
    iv_crossings: float = positive()      # instrument lag in region crossings of the mean flow
    iv_scan_lags: list[int] = at_least(1)   # samples, the instrument's lag scan


@dataclass(frozen=True)
class Slope:
    """kinetic_limit.slope: the conditional dj/drho at rho0 (kinwave.analysis.flux.local_slope)."""

    half_width: float = positive()        # cm^-2
    half_width_steps: float = positive()  # density steps 1/(Delta W)
    min_samples: int = at_least(1)
    min_reliability: float = in_range(0, 1)
    min_instrument: float = in_range(0, 1)


@dataclass(frozen=True)
class Collapse:
    """kinetic_limit.collapse: one cubic j(rho) through every rho0's points."""

    half_width: float = positive()        # cm^-2
    degree: int = at_least(1)


@dataclass(frozen=True)
class Shape:
    """kinetic_limit.shape: our U(rho0) against the paper's (existing stage outputs)."""

    sweep_table: str = non_empty()        # stage wave_velocity_table's CSV
    sensitivity: str = non_empty()        # stage wave_sensitivity's JSON
    paper_U: list[tuple[float, float, float]]   # the paper's (rho0, U, U_err), cm/s


@dataclass(frozen=True)
class Config(Base):
    """conf/kinetic_limit.yaml as stage kinetic_limit receives it."""

    md: Scene                             # conf/md_sweep.yaml with this stage's duration
    steady: Steady
    waves: Waves
    seed: int = seed_range()               # base seed
    lengths: list[float] = positive()     # L, cm
    region_sizes: list[float] = positive()   # Delta, cm
    rho0s: list[float] = positive()       # rho_o, particles per cm^2
    seeds_per_length: dict[float, int] = at_least(1)   # runs at each L
    workers: int = at_least(1)            # processes
    measure: Measure
    slope: Slope
    collapse: Collapse
    verdict: Verdict                      # conf/verdict.yaml: the one agreement threshold
    shape: Shape
    accuracy: dict[str, Any]              # free-form notes
