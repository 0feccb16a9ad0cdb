"""Schema of conf/wave_sensitivity.yaml: U(rho0) at the paper's four densities against the disc
mass, readings of the stated model, the integrator, the measurement window and the method
(docs/wave_sensitivity.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, in_range, non_empty, positive, seed_range
from kinwave.pipeline.schemas.analysis.fields import Fields
from kinwave.pipeline.schemas.analysis.steady import Steady
from kinwave.pipeline.schemas.analysis.waves import Waves
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.md_run import Scene
from kinwave.pipeline.schemas.paper import Paper
from kinwave.pipeline.schemas.verdict import Verdict
from kinwave.pipeline.schemas.wave_velocity_table import LocalSlope


@dataclass(frozen=True)
class Variant:
    """One change from the baseline scene; a key left out keeps the baseline's value."""

    mass_factor: float = positive()    # x grains.mass
    integrator: str = non_empty()      # verlet | gear5 (kinwave.md.integrators.INTEGRATORS)
    gamma_factor: float = positive(omittable=True)   # x grains.gamma_n and grains.gamma_s
    pair_mass: float = positive(omittable=True)      # m_e / m of the disc-disc damping (paper: 1/2)
    wall_mass: float = positive(omittable=True)      # m_e / m of the disc-wall damping (paper: 1)
    gear_c0: float = in_range(0, 1, lo_open=True, hi_open=True, omittable=True)   # Gear-5's c_0
    dt: float = positive(omittable=True)             # s, the time step


@dataclass(frozen=True)
class Scale:
    """wave_sensitivity.scale: the factor the paper's U is tested against (U_paper = factor x U)."""

    factor: float = positive()


@dataclass(frozen=True)
class Densest:
    """wave_sensitivity.densest: the track of the densest region (kinwave.studies.wave_sensitivity)."""

    smooth: int = at_least(1)          # regions in the periodic running mean
    max_step: float = positive()       # regions per sample
    min_duration: float = positive()   # s


@dataclass(frozen=True)
class Config(Base):
    """conf/wave_sensitivity.yaml as stage wave_sensitivity receives it."""

    paper: Paper
    verdict: Verdict
    md: Scene                          # conf/md_sweep.yaml with this stage's duration
    fields: Fields
    steady: Steady
    waves: Waves
    seed: int = seed_range()
    seeds: list[int] = at_least(0)     # independent runs per (variant, rho0)
    workers: int = at_least(1)         # processes
    rho0s: list[float] = positive()    # rho_o, particles per cm^2
    variants: dict[str, Variant]
    contact_speeds: list[float] = positive()   # cm/s, impact speeds of the contact table
    transient_windows: list[tuple[float, float]] = at_least(0)   # s, (start, end) from the uniform start
    transient_max_lag: float = positive()      # s
    densest: Densest
    flux_n_blocks: int = at_least(2)
    slope: LocalSlope
    scale: Scale
    accuracy: dict[str, Any]           # free-form notes
