"""One MD scene of the tube (Lee & Leibig 1994, text after Eqs. (1a)-(1b)): the tube, the grains, dt,
the duration and sampling of a run, the initial jitter and the engine settings, built from one
md_run-shaped config, and one seeded run of it from the uniform start at rho0.

The one way a stage builds the MD scene (:meth:`Scene.from_config`) and the one set of parameters
a run records (:meth:`Scene.parameters`): stages/md_run.py writes the run to an H5MD trajectory, the
in-process stages bin it at once (kinwave.analysis.fields.from_md_run), the speed-against-error
study starts its measurements from :meth:`Scene.warmed`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinwave.md.engine import run, steps_for, steps_per
from kinwave.md.init import initial_state, n_particles
from kinwave.md.integrators import GEAR5_C0
from kinwave.md.params import Grains, Tube
from kinwave.md.state import State, Trajectory


@dataclass(frozen=True)
class Scene:
    """The MD scene and sampling of one run (CGS; see conf/md_run.yaml for each value's source)."""

    tube: Tube
    grains: Grains
    dt: float
    duration: float
    frame_interval: float        # s between MD frames (md_run.yaml sample_interval)
    velocity_scale: float
    jitter: float
    skin: float
    max_overlap: float
    gear_c0: float = GEAR5_C0    # Gear-5's corrector coefficient of the position (kinwave.md.integrators)

    @classmethod
    def from_config(cls, conf: Mapping[str, Any]) -> Scene:
        """The scene of an md_run-shaped config (conf/md_run.yaml, conf/md_sweep.yaml)."""
        return cls(tube=Tube(**conf["tube"]), grains=Grains(**conf["grains"]), dt=conf["dt"],
                   duration=conf["duration"], frame_interval=conf["sample_interval"],
                   velocity_scale=conf["init"]["velocity_scale"], jitter=conf["init"]["jitter"],
                   skin=conf["engine"]["skin"], max_overlap=conf["engine"]["max_overlap"])

    def parameters(self, rho0: float, seed: int, integrator: str) -> dict[str, Any]:
        """The parameters a run of this scene records (the H5MD trajectory's ``parameters``): the
        paper's symbols (W, L, a, m, k_n, gamma_n, gamma_s, g; CGS), dt, the sampling and the start."""
        return {"rho0": rho0, "dt": self.dt, "integrator": integrator, "W": self.tube.width,
                "L": self.tube.length, "a": self.grains.radius, "m": self.grains.mass, "k_n": self.grains.k_n,
                "gamma_n": self.grains.gamma_n, "gamma_s": self.grains.gamma_s, "g": self.tube.gravity,
                "seed": seed, "sample_interval": self.frame_interval, "velocity_scale": self.velocity_scale,
                "n_particles": n_particles(self.tube, rho0)}

    def initial_state(self, rho0: float, seed: int) -> State:
        """The uniform start at ``rho0`` (cm^-2) of this scene, seeded by ``seed``."""
        return initial_state(self.tube, self.grains, rho0, velocity_scale=self.velocity_scale,
                             rng=np.random.default_rng(seed), jitter=self.jitter)

    def warmed(self, rho0: float, seed: int, *, integrator: str, duration: float) -> State:
        """The start of ``seed`` flowed for ``duration`` s at this scene's dt with ``integrator``, as
        a fresh state (time 0, no integrator history), so that runs started from it start alike."""
        n = steps_for(duration, self.dt)
        end = run(self.initial_state(rho0, seed), self.tube, self.grains, dt=self.dt, n_steps=n,
                  integrator=integrator, sample_every=n, keep=False, skin=self.skin,
                  max_overlap=self.max_overlap).final
        return State(end.positions.copy(), end.velocities.copy())

    def run(self, rho0: float, seed: int, *, integrator: str, progress: bool = False) -> Trajectory:
        """One run of this scene from the uniform start at ``rho0`` seeded by ``seed``, a frame every
        ``frame_interval`` s for ``duration`` s."""
        state = self.initial_state(rho0, seed)
        return run(state, self.tube, self.grains, dt=self.dt, n_steps=steps_for(self.duration, self.dt),
                   integrator=integrator, sample_every=steps_per(self.frame_interval, self.dt, "sample_interval"),
                   skin=self.skin, max_overlap=self.max_overlap, progress=progress, gear_c0=self.gear_c0)
