"""Stage md_run: one MD run of the tube, written as an H5MD trajectory, resumable.

Writes ``${out_dir}/trajectory.h5`` (frames every ``sample_interval``; marked complete at the end)
and ``${out_dir}/final_state.npz`` (the double-precision end state), both catalogued. While it
runs, ``${out_dir}/checkpoint.npz`` is rewritten every ``checkpoint_interval``; started again with
the same config after a kill, the stage resumes from it and ends bit for bit where an uninterrupted
run ends.
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

import hydra
import numpy as np
from omegaconf import DictConfig

from kinwave.md import checkpoint, engine, h5md
from kinwave.md.init import initial_state
from kinwave.md.params import Grains, Tube, validate, validate_dt
from kinwave.md.state import State
from kinwave.pipeline import stage_wrapper

log = logging.getLogger("md_run")

# Config keys that do not change the numbers a run produces.
_NOT_PHYSICS = ("out_dir", "figures_dir", "progress", "checkpoint_interval", "accuracy")


def fingerprint(conf: dict) -> str:
    """A hash of everything in the config that changes the trajectory."""
    phys = {k: v for k, v in conf.items() if k not in _NOT_PHYSICS}
    return hashlib.sha256(json.dumps(phys, sort_keys=True).encode()).hexdigest()[:16]


@hydra.main(config_path="../conf", config_name="md_run", version_base="1.3")
def main(cfg: DictConfig) -> None:
    conf = stage_wrapper.config_dict(cfg)
    tube, grains = Tube(**conf["tube"]), Grains(**conf["grains"])
    validate(tube, grains)
    validate_dt(cfg.dt)
    n_total = engine.steps_for(cfg.duration, cfg.dt)
    sample_every = engine.steps_per(cfg.sample_interval, cfg.dt, "sample_interval")
    ckpt_every = sample_every * max(1, int(round(cfg.checkpoint_interval / cfg.sample_interval)))
    out = Path(cfg.out_dir)
    traj_path, ckpt_path, final_path = out / "trajectory.h5", out / "checkpoint.npz", out / "final_state.npz"
    fp = fingerprint(conf)
    state, writer = _resume(traj_path, ckpt_path, fp)
    if state is None:
        state = initial_state(tube, grains, cfg.rho0, velocity_scale=cfg.init.velocity_scale,
                              rng=np.random.default_rng(cfg.seed), jitter=cfg.init.jitter)
        params = {"rho0": cfg.rho0, "dt": cfg.dt, "integrator": cfg.integrator, "W": tube.width,
                  "L": tube.length, "a": grains.radius, "m": grains.mass, "k_n": grains.k_n,
                  "gamma_n": grains.gamma_n, "gamma_s": grains.gamma_s, "g": tube.gravity,
                  "seed": cfg.seed, "sample_interval": cfg.sample_interval,
                  "velocity_scale": cfg.init.velocity_scale, "n_particles": state.n_particles,
                  "config_fingerprint": fp}
        writer = h5md.Writer.create(traj_path, n_particles=state.n_particles,
                                    box=(tube.width, tube.length), parameters=params,
                                    provenance=stage_wrapper.provenance_record(cfg, stage="md_run", seed=cfg.seed))
        start_sample = True
    else:
        log.info("resuming from %s at step %d (t = %.4f s)", ckpt_path, state.step, state.time)
        start_sample = False

    def on_checkpoint(full: State) -> None:  # after the frame of the same step is appended
        writer.flush()
        checkpoint.save(ckpt_path, full, {"n_frames": writer.n_frames, "fingerprint": fp})

    complete = False
    try:
        traj = engine.run(state, tube, grains, dt=cfg.dt, n_steps=n_total - state.step,
                          integrator=cfg.integrator, sample_every=sample_every,
                          progress=bool(cfg.progress), skin=cfg.engine.skin,
                          max_overlap=cfg.engine.max_overlap, on_sample=writer.append, keep=False,
                          include_start=start_sample, on_checkpoint=on_checkpoint,
                          checkpoint_every=ckpt_every)
        checkpoint.save(final_path, traj.final, {"fingerprint": fp})
        complete = True
    finally:
        writer.close(complete=complete)
    ckpt_path.unlink(missing_ok=True)
    stage_wrapper.register_all([traj_path, final_path], stage="md_run", cfg=cfg, seed=cfg.seed)


def _resume(traj_path: Path, ckpt_path: Path, fp: str) -> tuple[State | None, h5md.Writer | None]:
    """The checkpointed state and the reopened trajectory, if both belong to this config."""
    if not (ckpt_path.is_file() and traj_path.is_file()):
        return None, None
    state, meta = checkpoint.load(ckpt_path)
    try:
        if meta.get("fingerprint") != fp or h5md.is_complete(traj_path):
            log.warning("ignoring %s: it belongs to another config or a finished run", ckpt_path)
            return None, None
        return state, h5md.Writer.resume(traj_path, int(meta["n_frames"]))
    except OSError as exc:  # killed while writing frames: the file cannot be reopened
        log.warning("cannot resume %s (%s); starting again", traj_path, exc)
        return None, None


if __name__ == "__main__":
    main()
