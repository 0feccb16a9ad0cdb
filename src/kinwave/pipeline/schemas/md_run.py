"""Schema of conf/md_run.yaml: one MD run of the tube (Eqs. (1a)-(1b)), CGS units. Types only:
kinwave.md.run_config.check states every range (and the whole multiples of dt) before a run starts."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import seed_range
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper


@dataclass(frozen=True)
class Tube:
    """md_run.tube: the vertical tube."""

    width: float     # W, cm
    length: float    # L, cm, periodic
    gravity: float   # g, cm s^-2, along -y


@dataclass(frozen=True)
class Grains:
    """md_run.grains: the discs and their contact law, Eqs. (1a)-(1b)."""

    radius: float    # a, cm
    mass: float      # m, g
    k_n: float       # dyn cm^-3/2
    gamma_n: float   # s^-1
    gamma_s: float   # s^-1


@dataclass(frozen=True)
class Init:
    """md_run.init: the initial state."""

    velocity_scale: float   # cm/s, std of each velocity component
    jitter: float           # fraction of a, random moves of the lattice sites


@dataclass(frozen=True)
class Engine:
    """md_run.engine: the engine, its neighbour list and blow-up guards."""

    backend: str         # kinwave | lammps (kinwave.md.backend.BACKENDS)
    mpi_ranks: int       # lammps: MPI ranks
    mpi_launcher: str    # lammps: the command starting the ranks
    skin: float          # cm, Verlet-list skin
    max_overlap: float   # fraction of a
    max_step: float      # radii per step


@dataclass(frozen=True)
class Scene:
    """conf/md_run.yaml's own keys: also the node ``md`` or ``scene`` of the stages composing it."""

    paper: Paper
    seed: int = seed_range()
    rho0: float                  # rho_o, particles per cm^2
    duration: float              # s simulated
    sample_interval: float       # s between frames
    dt: float                    # s, time step
    integrator: str              # verlet | gear5 (kinwave.md.integrators.INTEGRATORS)
    tube: Tube
    grains: Grains
    init: Init
    engine: Engine
    checkpoint_interval: float   # simulated s between checkpoints
    progress: bool               # tqdm bar
    accuracy: dict[str, Any]     # free-form notes (duration_s: the duration, for the catalogue)


@dataclass(frozen=True)
class Config(Base, Scene):
    """conf/md_run.yaml as stage md_run receives it."""
