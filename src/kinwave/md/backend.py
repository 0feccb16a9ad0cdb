"""The engine of an md_run config (``engine.backend``): kinwave's own (one process) or LAMMPS over
MPI ranks (one tube on many cores or nodes, :mod:`kinwave.md.lammps_run`). Both write the same
resumable segments, hence the same trajectory layout, final state and catalogue entries.

:func:`check` refuses, before anything runs, what the chosen engine cannot do: an unknown backend,
fewer than one rank, LAMMPS or the MPI launcher not found, an integrator LAMMPS does not have.
"""

from __future__ import annotations

import shlex
import shutil
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kinwave.io import config_check as cc
from kinwave.md import lammps, lammps_run, resumable
from kinwave.md.scene import Scene
from kinwave.md.state import State

BACKENDS = ("kinwave", "lammps")
# LAMMPS's fix nve is velocity Verlet (its damping force at the half-kicked velocity, docs/lammps.md)
LAMMPS_INTEGRATOR = "verlet"


@dataclass(frozen=True)
class Backend:
    """A checked engine choice: its name, and for LAMMPS its MPI ranks and launcher command."""

    name: str
    mpi_ranks: int = 1
    mpi_launcher: str = "mpirun"

    def parameters(self) -> dict[str, Any]:
        """What a trajectory records of the engine beyond the scene (nothing for kinwave's own)."""
        return {} if self.name == "kinwave" else {"backend": self.name, "mpi_ranks": self.mpi_ranks}

    def run(self, scene: Scene, rho0: float, seed: int, *, integrator: str, folder: Path, fp: str,
            checkpoint_every: int, max_step: float, progress: bool = False) -> State:
        """The run of ``scene`` into the segments of ``folder`` (resumed from the last good one); its end state."""
        if self.name == "lammps":
            return lammps_run.run(scene, rho0, seed, folder=folder, fp=fp, checkpoint_every=checkpoint_every,
                                  ranks=self.mpi_ranks, launcher=self.mpi_launcher, progress=progress)
        return resumable.run(scene, rho0, seed, integrator=integrator, folder=folder, fp=fp,
                             checkpoint_every=checkpoint_every, max_step=max_step, progress=progress)


def check(conf: Mapping[str, Any]) -> Backend:
    """The engine an md_run config asks for; ConfigError naming the key, value and allowed values."""
    name = cc.choice(conf, "engine.backend", BACKENDS)
    ranks = cc.integer(conf, "engine.mpi_ranks", lo=1)
    launcher = cc.text(conf, "engine.mpi_launcher")
    if name == "kinwave":
        return Backend(name)
    if lammps.find_lammps() is None:
        raise cc.ConfigError(f"config key 'engine.backend' = 'lammps': {lammps.INSTALL_HINT}")
    integrator = cc.lookup(conf, "integrator")
    if integrator != LAMMPS_INTEGRATOR:
        raise cc.ConfigError(f"config key 'integrator' = {integrator!r}: the lammps backend integrates with "
                             f"velocity Verlet (fix nve), must be {LAMMPS_INTEGRATOR}")
    if ranks > 1:
        words = shlex.split(launcher)
        if not words or shutil.which(words[0]) is None:
            raise cc.ConfigError(f"config key 'engine.mpi_launcher' = {launcher!r}: {words[0] if words else launcher!r} "
                                 f"not found on PATH, needed for engine.mpi_ranks = {ranks} (install Open MPI, "
                                 f"`apt-get install openmpi-bin`, or name the launcher, e.g. srun)")
    return Backend(name, ranks, launcher)
