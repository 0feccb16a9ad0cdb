"""One MD run of the tube measured as the paper measures it (Lee & Leibig 1994, text before Fig. 1:
"we divide the tube into 15 vertical regions of equal length, and measure the density and the
average velocity in each region"): the seeded uniform start at rho0, Eqs. (1a)-(1b) integrated by
kinwave.md, the frames binned into region fields by kinwave.fields.

Used by the stages that run the MD in-process (stages/wave_velocity.py with ``trajectory=null``,
stages/wave_sensitivity.py); stages/md_run.py writes the same run to an H5MD trajectory instead.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinwave import fields, md


@dataclass(frozen=True)
class Scene:
    """The MD scene and sampling of one run (CGS; see conf/md_run.yaml for each value's source)."""

    tube: md.Tube
    grains: md.Grains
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
        return cls(tube=md.Tube(**conf["tube"]), grains=md.Grains(**conf["grains"]), dt=conf["dt"],
                   duration=conf["duration"], frame_interval=conf["sample_interval"],
                   velocity_scale=conf["init"]["velocity_scale"], jitter=conf["init"]["jitter"],
                   skin=conf["engine"]["skin"], max_overlap=conf["engine"]["max_overlap"])


def region_fields(scene: Scene, rho0: float, seed: int, *, integrator: str, n_regions: int,
                  sample_interval: float) -> fields.Fields:
    """The density and mean velocity in ``n_regions`` regions every ``sample_interval`` s of one MD
    run of ``scene`` (``integrator``) from the uniform start at ``rho0`` seeded by ``seed``; the
    fields' parameters record rho0, seed, dt, integrator, the disc mass m, W and L."""
    state = md.initial_state(scene.tube, scene.grains, rho0, velocity_scale=scene.velocity_scale,
                             rng=np.random.default_rng(seed), jitter=scene.jitter)
    traj = md.run(state, scene.tube, scene.grains, dt=scene.dt, n_steps=md.steps_for(scene.duration, scene.dt),
                  integrator=integrator,
                  sample_every=md.steps_per(scene.frame_interval, scene.dt, "sample_interval"),
                  skin=scene.skin, max_overlap=scene.max_overlap)
    params = {"rho0": rho0, "seed": seed, "dt": scene.dt, "integrator": integrator, "m": scene.grains.mass,
              "W": scene.tube.width, "L": scene.tube.length}
    return fields.from_trajectory(traj.times, traj.positions, traj.velocities, length=scene.tube.length,
                                  width=scene.tube.width, n_regions=n_regions, sample_interval=sample_interval,
                                  parameters=params)
