"""Schema of conf/eq3_across_runs.yaml: Eq. (3) across runs, U(rho0) against dJ/drho0 of the flux of
homogeneous states on a fine rho0 grid, and the transition (docs/kinetic_limit.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, non_empty, positive
from kinwave.pipeline.schemas.analysis.steady import Steady
from kinwave.pipeline.schemas.analysis.waves import Waves
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.md_run import Scene
from kinwave.pipeline.schemas.verdict import Verdict


@dataclass(frozen=True)
class Start:
    """eq3_across_runs.starts.<name>: the init keys of conf/md_run.yaml a start sets."""

    jitter: float = positive()            # fraction of a
    velocity_scale: float = positive()    # cm/s


@dataclass(frozen=True)
class RunSet:
    """eq3_across_runs.run_sets.<name>: the runs of one part of the study."""

    lengths: list[float] = positive()     # L, cm
    rho0s: list[float] = positive()       # rho_o, cm^-2
    seeds: Any                            # a count, or {L: count}
    starts: list[str] = non_empty()       # keys of starts
    duration: float = positive()          # s per run


@dataclass(frozen=True)
class Measure:
    """eq3_across_runs.measure: what each run is measured on."""

    region_size: float = positive()       # cm
    sample_interval: float = positive()   # s between field samples
    max_lag_check: list[float] = positive()   # s, track lengths of U's systematic
    flux_n_blocks: int = at_least(2)
    series_interval: float = positive()   # s, windows of the mean-velocity record


@dataclass(frozen=True)
class Fit:
    """eq3_across_runs.fit: the piecewise polynomial of J(rho0) (kinwave.analysis.homogeneous_flux)."""

    degree: int = at_least(1)
    max_breaks: int = at_least(0)
    min_points: int = at_least(3)


@dataclass(frozen=True)
class Config(Base):
    """conf/eq3_across_runs.yaml as stage eq3_across_runs receives it."""

    md: Scene
    steady: Steady
    waves: Waves
    verdict: Verdict
    workers: int = at_least(1)
    runs_file: str | None                 # null: run the MD; a path: the runs.json of an earlier run
    starts: dict[str, Start]
    run_sets: dict[str, RunSet]
    grid_length: float = positive()       # cm: the L of the constitutive test
    measure: Measure
    fit: Fit
    paper_U_zero: float = positive()      # rho0 where the paper's U changes sign (conf/paper.yaml)
    accuracy: dict[str, Any]
