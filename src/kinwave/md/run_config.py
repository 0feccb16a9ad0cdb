"""The checks of an md_run-shaped config (conf/md_run.yaml, conf/md_sweep.yaml), made before a run
touches any file: every value's type and range, the intervals as whole multiples of dt, and the
memory and disk the run will need against what the machine has.

:func:`check` raises :class:`kinwave.io.config_check.ConfigError` naming the key, its value and
the allowed range, or :class:`kinwave.io.config_check.ResourceError` saying how much memory or
disk is needed and how much there is; a ``dt`` that resolves a contact in too few steps is a
:class:`kinwave.md.step_limits.ResolutionWarning`, not an error: the run is valid, only coarse (the
stage md_speed_vs_error runs such steps on purpose, to measure what they cost in accuracy).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kinwave.io import config_check as cc
from kinwave.md.h5md import CHUNK_FRAMES
from kinwave.md.integrators import INTEGRATORS
from kinwave.md.neighbours import capacity
from kinwave.md.params import Grains, Tube, max_density, validate
from kinwave.md.step_limits import ResolutionWarning, resolution_warning

# Bytes a disc costs in the engine outside the neighbour list: positions, velocities, up to four
# history arrays, the predictor and acceleration arrays, the list's reference positions and
# guard arrays, the state copies handed to checkpoints (kinwave.md.engine._workspace, run).
_STATE_BYTES_PER_DISC = 3 * 8 * 2 * 8 + 8 * 8
# Bytes per disc and list slot: the list (int64), the kernel's owner and touch arrays (3 int64)
# and its pair forces (3 float64) (kinwave.md.forces.half_work_arrays).
_LIST_BYTES_PER_SLOT = 4 * 8 + 3 * 8
# Bytes per disc and frame: positions and velocities in single precision.
FRAME_BYTES_PER_DISC = 2 * 2 * 4
# The interpreter with numpy, numba, h5py and the compiled kernels loaded (measured RSS ~0.25 GB).
BASE_BYTES = 300e6


@dataclass(frozen=True)
class RunPlan:
    """What a checked md_run config asks for, in steps and frames."""

    n_particles: int
    n_steps: int
    sample_every: int       # steps between frames
    checkpoint_every: int   # steps between checkpoints (a whole number of frames)
    n_frames: int           # frames the trajectory will hold, the start included

    @property
    def frames_per_checkpoint(self) -> int:
        return self.checkpoint_every // self.sample_every


def check(conf: Mapping[str, Any], *, out_dir: str | Path | None = None,
          work_dir: str | Path | None = None) -> RunPlan:
    """Check every value of an md_run config; the plan of the run it describes.

    Memory: the engine's arrays and the frames held between two checkpoints (while it runs), one
    such segment and the trajectory writer's chunk of frames (when it writes the trajectory,
    kinwave.md.resumable), counted together. Disk (when ``out_dir``/``work_dir`` are given):
    the frames kept at each checkpoint in ``work_dir`` and the finished trajectory in ``out_dir``,
    both counted at the uncompressed 16 bytes a disc and frame (the file's compression is not
    counted on: it depends on the data).
    """
    cc.integer(conf, "seed", lo=0, hi=cc.SEED_MAX)
    cc.choice(conf, "integrator", INTEGRATORS)
    dt = cc.number(conf, "dt", lo=0.0, lo_open=True)
    tube = Tube(width=cc.number(conf, "tube.width", lo=0.0, lo_open=True),
                length=cc.number(conf, "tube.length", lo=0.0, lo_open=True),
                gravity=cc.number(conf, "tube.gravity", lo=0.0))
    grains = Grains(radius=cc.number(conf, "grains.radius", lo=0.0, lo_open=True),
                    mass=cc.number(conf, "grains.mass", lo=0.0, lo_open=True),
                    k_n=cc.number(conf, "grains.k_n", lo=0.0, lo_open=True),
                    gamma_n=cc.number(conf, "grains.gamma_n", lo=0.0),
                    gamma_s=cc.number(conf, "grains.gamma_s", lo=0.0))
    try:
        validate(tube, grains)
    except ValueError as exc:
        raise cc.ConfigError(f"config: {exc}") from None
    a = grains.radius
    rho_max = max_density(tube, grains)
    rho0 = cc.number(conf, "rho0", lo=0.0, hi=rho_max * (1 + 1e-12), lo_open=True)
    n = int(round(rho0 * tube.width * tube.length))
    if n < 1:
        raise cc.ConfigError(f"config key 'rho0' = {rho0!r}: gives no disc in the tube's "
                             f"{tube.width * tube.length:g} cm^2; must be >= {0.5 / (tube.width * tube.length):g}")
    velocity_scale = cc.number(conf, "init.velocity_scale", lo=0.0)
    cc.number(conf, "init.jitter", lo=0.0, hi=1.0)
    skin = cc.number(conf, "engine.skin", lo=0.0, hi=2.0 * a, lo_open=True)
    max_overlap = cc.number(conf, "engine.max_overlap", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    cc.number(conf, "engine.max_step", lo=0.0, hi=2.0, lo_open=True)
    sample_every = cc.whole_multiple(conf, "sample_interval", dt, "dt")
    n_steps = cc.whole_multiple(conf, "duration", dt, "dt", at_least=sample_every)
    ckpt_frames = cc.whole_multiple(conf, "checkpoint_interval", sample_every * dt, "sample_interval")
    cc.boolean(conf, "progress")
    cc.text(conf, "out_dir")
    coarse = resolution_warning(tube, grains, dt, velocity_scale)
    if coarse is not None:
        warnings.warn(coarse, ResolutionWarning, stacklevel=2)

    plan = RunPlan(n_particles=n, n_steps=n_steps, sample_every=sample_every,
                   checkpoint_every=ckpt_frames * sample_every, n_frames=n_steps // sample_every + 1)
    held = 2 * min(plan.frames_per_checkpoint + 1, plan.n_frames) + CHUNK_FRAMES
    cap = capacity(a, skin, max_overlap * a) + 1
    need = BASE_BYTES + n * (_STATE_BYTES_PER_DISC + cap * _LIST_BYTES_PER_SLOT + held * FRAME_BYTES_PER_DISC)
    cc.fits_in_memory(f"an MD run of {n} discs holding {held} frames", need)
    frames_bytes = float(plan.n_frames) * n * FRAME_BYTES_PER_DISC
    if work_dir is not None and out_dir is not None and _same_device(work_dir, out_dir):
        cc.fits_on_disk(f"the checkpointed frames and the trajectory of {plan.n_frames} frames x {n} discs",
                        2 * frames_bytes, out_dir)
    else:
        for where, what in ((work_dir, "checkpointed frames"), (out_dir, "trajectory")):
            if where is not None:
                cc.fits_on_disk(f"the {what} of {plan.n_frames} frames x {n} discs", frames_bytes, where)
    return plan


def _same_device(a: str | Path, b: str | Path) -> bool:
    def dev(p: Path) -> int:
        p = p.resolve()
        while not p.exists():
            p = p.parent
        return p.stat().st_dev

    return dev(Path(a)) == dev(Path(b))
