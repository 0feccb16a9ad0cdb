"""Schema of conf/bagnold.yaml: the Bagnold continuum of the tube (Eqs. (4a), (4b), (5)-(7)), its
calibration on the MD flux-density curve, linear stability and a finite-volume check; CGS units."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, in_range, non_empty, positive, seed_range
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper
from kinwave.pipeline.schemas.sweep import Sweep


@dataclass(frozen=True)
class Physics:
    """bagnold.physics: the paper's MD scene."""

    g: float = at_least(0)                  # cm s^-2
    W: float = positive()                   # cm, tube width
    particle_radius: float = positive()     # a, cm
    shear_layer_in_diameters: float = positive()   # D = this x 2a
    tube_length: float = positive()         # L, cm


@dataclass(frozen=True)
class Closure:
    """bagnold.closure: the Bagnold (1954) grain-inertia closure."""

    p_max: float = in_range(0, 1, lo_open=True)        # random close packing of discs
    p_max_upper: float = in_range(0, 1, lo_open=True)  # bound of the fitted p_max (hexagonal packing)
    tan_alpha: float = positive()
    a_i: float = positive()
    n_walls: int = at_least(1)
    lambda_power: float = positive()        # stress ~ lambda^n
    dim_exponent: float = positive()        # lambda = 1/((p_max/p)^e - 1)


@dataclass(frozen=True)
class Inputs:
    """bagnold.inputs: the MD results it is calibrated on."""

    flux_density: str = non_empty()         # stage flux_density's JSON
    wave_velocity: str = non_empty()        # stage wave_velocity_table's CSV
    flux_key: str = non_empty()
    parabola_key: str = non_empty()


@dataclass(frozen=True)
class Fit:
    """bagnold.fit: which flux points are fitted, and the test for freeing p_max."""

    rho_min: float = at_least(0)            # particles per cm^2
    n_min: int = at_least(1)                # samples behind a flux point
    delta_chi2: float = positive()


@dataclass(frozen=True)
class Form:
    """A variant of f_xy = A lambda^n with lambda = 1/((p_max/p)^e - 1)."""

    name: str = non_empty()
    lambda_power: float = positive()
    dim_exponent: float = positive()


@dataclass(frozen=True)
class Sensitivity:
    """bagnold.sensitivity: p_max values and closure forms."""

    p_max: list[float] = in_range(0, 1, lo_open=True)
    forms: list[Form]


@dataclass(frozen=True)
class Stability:
    """bagnold.stability: the (p0, k) diagram."""

    n_p: int = at_least(2)                  # p0 grid
    p_lo: float = in_range(0, 1, lo_open=True)
    n_k: int = at_least(2)                  # k grid
    k_dispersion_rho0: list[float] = positive()   # particles per cm^2
    shear_layer_factors: list[float] = positive()


@dataclass(frozen=True)
class Solver:
    """bagnold.solver: the finite-volume convergence study."""

    rho0: float = positive()                # particles per cm^2, base state
    amplitude: float = positive()           # perturbation of p
    cells: list[int] = at_least(1)
    t_end: float = positive()               # s
    t_fit_from: float = at_least(0)         # s
    n_out: int = at_least(2)
    cfl: float = in_range(0, 0.5, lo_open=True)   # the MUSCL + SSP-RK2 stability bound
    source_cfl: float = positive()


@dataclass(frozen=True)
class Config(Base):
    """conf/bagnold.yaml as stage bagnold receives it."""

    paper: Paper
    sweep: Sweep
    seed: int = seed_range()
    physics: Physics
    closure: Closure
    inputs: Inputs
    fit: Fit
    paper_wave_velocity: list[tuple[float, float, float]]   # the paper's (rho0, U, U_err), cm/s
    paper_U_zero_rho: float = positive()    # particles per cm^2
    md_wave_densities: list[float] = positive()
    sensitivity: Sensitivity
    stability: Stability
    solver: Solver
    accuracy: dict[str, Any]                # free-form notes
