"""Schema of conf/md_speed_vs_error.yaml: speed against error of the MD integrators on the paper's
scene, error measured three ways (trajectory, energy balance, observables); times in s."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, in_range, non_empty, positive, seed_range
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.md_run import Scene
from kinwave.pipeline.schemas.paper import Paper
from kinwave.pipeline.schemas.sweep import Sweep


@dataclass(frozen=True)
class Duration:
    """A stretch of simulated time."""

    duration: float = positive()          # s


@dataclass(frozen=True)
class Trajectory:
    """md_speed_vs_error.trajectory: (a) deviations from a reference run."""

    reference_integrator: str = non_empty()
    reference_dt: float = positive()
    divergence_dt: float = positive()
    divergence_duration: float = positive()
    perturbation: float = positive()      # cm, kick of disc 0
    ceiling: float = positive()           # cm
    amplification: float = in_range(1, float("inf"), lo_open=True)   # horizon = ln(this) / rate


@dataclass(frozen=True)
class Observables:
    """md_speed_vs_error.observables: (c) the mean velocity and j(rho) against dt."""

    duration: float = positive()
    replica_dt: float = positive()
    reference_runs: int = at_least(1)
    settle: float = at_least(0)
    workers: int = at_least(1)            # processes
    n_regions: int = at_least(1)
    sample_interval: float = positive()
    n_blocks: int = at_least(2)           # batch means
    min_samples: int = at_least(1)
    reference_integrator: str = non_empty()
    reference_dt: float = positive()
    bias_order: float = positive()        # p of the fit O_0 + C dt^p
    asymptotic_energy_error: float = positive()   # of the dissipated energy


@dataclass(frozen=True)
class Cost:
    """md_speed_vs_error.cost: the timed runs."""

    duration: float = positive()
    repeats: int = at_least(1)
    step_cost: dict[str, float] = positive()   # CPU time of one step per integrator, in Verlet steps


@dataclass(frozen=True)
class Recommendation:
    """md_speed_vs_error.recommendation: which setting each scene should use."""

    fraction: float = positive()          # of the statistical error
    stability_margin: float = at_least(1)
    sweep_rho0: list[float] = positive()  # rho_o of the other scenes, particles per cm^2


@dataclass(frozen=True)
class Config(Base):
    """conf/md_speed_vs_error.yaml as stage md_speed_vs_error receives it."""

    scene: Scene                          # conf/md_run.yaml itself
    paper: Paper
    sweep: Sweep
    seed: int = seed_range()
    integrators: list[str] = non_empty()
    dts: dict[str, list[float]] = positive()   # s, the time steps tried per integrator
    warmup: Duration
    stability: Duration
    trajectory: Trajectory
    energy: Duration
    observables: Observables
    cost: Cost
    recommendation: Recommendation
    accuracy: dict[str, Any]              # free-form notes
