"""One MD scene of the tube (Lee & Leibig 1994, text after Eqs. (1a)-(1b)): the tube, the grains, dt,
the duration and sampling of a run, the initial jitter and the engine settings, built from one
md_run-shaped config, and one seeded run of it from the uniform start at rho0.

Used by every stage that runs the MD: stages/md_run.py writes the run to an H5MD trajectory, the
in-process stages bin it at once (kinwave.analysis.fields.from_md_run).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinwave.md.engine import run, steps_for, steps_per
from kinwave.md.init import initial_state
from kinwave.md.params import Grains, Tube
from kinwave.md.state import Trajectory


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

    @classmethod
    def from_config(cls, conf: Mapping[str, Any]) -> Scene:
        """The scene of an md_run-shaped config (conf/md_run.yaml, conf/md_sweep.yaml)."""
        return cls(tube=Tube(**conf["tube"]), grains=Grains(**conf["grains"]), dt=conf["dt"],
                   duration=conf["duration"], frame_interval=conf["sample_interval"],
                   velocity_scale=conf["init"]["velocity_scale"], jitter=conf["init"]["jitter"],
                   skin=conf["engine"]["skin"], max_overlap=conf["engine"]["max_overlap"])

    def run(self, rho0: float, seed: int, *, integrator: str, progress: bool = False) -> Trajectory:
        """One run of this scene from the uniform start at ``rho0`` seeded by ``seed``, a frame every
        ``frame_interval`` s for ``duration`` s."""
        state = initial_state(self.tube, self.grains, rho0, velocity_scale=self.velocity_scale,
                              rng=np.random.default_rng(seed), jitter=self.jitter)
        return run(state, self.tube, self.grains, dt=self.dt, n_steps=steps_for(self.duration, self.dt),
                   integrator=integrator, sample_every=steps_per(self.frame_interval, self.dt, "sample_interval"),
                   skin=self.skin, max_overlap=self.max_overlap, progress=progress)
