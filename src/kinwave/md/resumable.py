"""A long MD run that a kill, a full disk or a second run cannot cost more than one checkpoint.

The run's frames are cut at its checkpoints into segments, ``segment-00000.npz``,
``segment-00001.npz``, ...: each holds the frames taken since the previous checkpoint and the full
state at its end (integrator history included, :mod:`kinwave.md.checkpoint`), written to a
temporary file and renamed, so a segment is there whole or not at all. They live in a folder of
their own (:func:`work_dir`, outside any output folder that DVC deletes before it reruns a stage).
A run started again with the same config continues from the end of the last segment that reads
back whole (dropping any later or damaged one) and ends bit for bit where an uninterrupted run
ends; the trajectory file is written from the segments only when the run has finished
(:func:`write_trajectory`).
"""

from __future__ import annotations

import errno
import hashlib
import json
import logging
import os
import shutil
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from kinwave.io import kinwave_dir
from kinwave.md import checkpoint, h5md
from kinwave.md.engine import run as run_engine
from kinwave.md.engine import steps_for, steps_per
from kinwave.md.init import initial_state
from kinwave.md.scene import Scene
from kinwave.md.state import State

log = logging.getLogger(__name__)

_SEGMENT = "segment-{:05d}.npz"
# Config keys that do not change the numbers a run produces.
NOT_PHYSICS = ("out_dir", "figures_dir", "timings_file", "progress", "checkpoint_interval", "accuracy", "paper", "author")


def fingerprint(conf: Mapping[str, Any]) -> str:
    """A hash of everything in an md_run config that changes the trajectory."""
    phys = {k: v for k, v in conf.items() if k not in NOT_PHYSICS}
    return hashlib.sha256(json.dumps(phys, sort_keys=True).encode()).hexdigest()[:16]


def work_dir(root: str | os.PathLike[str], out_dir: str | os.PathLike[str], fp: str) -> Path:
    """The folder of the checkpoints of the run of config fingerprint ``fp`` into ``out_dir``:
    ``<root>/.kinwave/checkpoints/<hash of out_dir's absolute path>/<fp>``."""
    return kinwave_dir.checkpoints_dir(root, out_dir) / fp


class DiskFullError(OSError):
    """No space was left to write a checkpoint or the trajectory; what was saved before is kept."""


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a run: the message says where, and which checkpoint is kept; a rerun of the
    same command resumes from it (``resumable``, which the stage wrapper reads to say so)."""

    resumable = True


class _Frames:
    """The frames taken since the last checkpoint, held as the trajectory stores them (float32)."""

    def __init__(self, n_particles: int, capacity: int) -> None:
        self.steps = np.empty(capacity, dtype=np.int64)
        self.times = np.empty(capacity)
        self.positions = np.empty((capacity, n_particles, 2), dtype=np.float32)
        self.velocities = np.empty((capacity, n_particles, 2), dtype=np.float32)
        self.held = 0

    def append(self, s: State) -> None:
        i = self.held
        self.steps[i], self.times[i] = s.step, s.time
        self.positions[i], self.velocities[i] = s.positions, s.velocities
        self.held += 1

    def arrays(self) -> dict[str, np.ndarray]:
        k = self.held
        return {"frame_steps": self.steps[:k], "frame_times": self.times[:k],
                "frame_positions": self.positions[:k], "frame_velocities": self.velocities[:k]}


def _save(path: Path, state: State, meta: dict[str, Any], frames: dict[str, np.ndarray]) -> None:
    try:
        checkpoint.save(path, state, meta, frames)
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT):
            raise DiskFullError(exc.errno, f"No space left on device writing the checkpoint {path} at "
                                           f"t = {state.time:.6g} s; the checkpoints before it are kept: "
                                           f"free some space and rerun to resume") from None
        raise


def save_segment(folder: Path, index: int, state: State, fp: str, frames: dict[str, np.ndarray]) -> None:
    """Write segment ``index`` of the run of fingerprint ``fp``: its ``frames`` (keys
    kinwave.md.checkpoint.FRAME_KEYS, as the trajectory stores them) and ``state`` at its end."""
    _save(folder / _SEGMENT.format(index), state, {"fingerprint": fp, "index": index}, frames)


def segments(folder: Path) -> list[Path]:
    """The segment files of a run, in order."""
    return sorted(folder.glob("segment-*.npz"))


def resume_point(folder: Path, fp: str) -> tuple[State | None, int]:
    """The state at the end of the last segment that reads back whole, and how many segments
    there are up to it; every later, damaged or half-written file is removed (logged)."""
    for stale in folder.glob(".segment-*.tmp-*"):
        stale.unlink()
    state, good = None, 0
    files = segments(folder)
    for k, path in enumerate(files):
        try:
            if path.name != _SEGMENT.format(k):
                raise ValueError(f"expected {_SEGMENT.format(k)}")
            s, meta = checkpoint.load(path)
            if meta.get("fingerprint") != fp or meta.get("index") != k:
                raise ValueError("it belongs to another run")
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            log.warning("checkpoint %s cannot be used (%s): resuming from the one before it", path, exc)
            break
        state, good = s, k + 1
    for path in files[good:]:
        path.unlink()
    return state, good


def run(scene: Scene, rho0: float, seed: int, *, integrator: str, folder: Path, fp: str,
        checkpoint_every: int, max_step: float, progress: bool = False) -> State:
    """Run ``scene`` from the uniform start at ``rho0`` seeded by ``seed`` (or from the last good
    checkpoint in ``folder``) to its end, a segment every ``checkpoint_every`` steps; the end state.
    """
    folder.mkdir(parents=True, exist_ok=True)
    n_total = steps_for(scene.duration, scene.dt)
    sample_every = steps_per(scene.frame_interval, scene.dt, "sample_interval")
    state, count = resume_point(folder, fp)
    fresh = state is None
    if fresh:
        state = initial_state(scene.tube, scene.grains, rho0, velocity_scale=scene.velocity_scale,
                              rng=np.random.default_rng(seed), jitter=scene.jitter)
    else:
        log.info("resuming from %s at step %d (t = %.4f s)", folder / _SEGMENT.format(count - 1),
                 state.step, state.time)
    if state.step >= n_total:
        return state
    frames = _Frames(state.n_particles, checkpoint_every // sample_every + 1)
    saved = state.time if not fresh else None   # the time of the last checkpoint kept

    def on_checkpoint(full: State) -> None:  # after the frame of the same step is taken
        nonlocal count, saved
        save_segment(folder, count, full, fp, frames.arrays())
        count += 1
        frames.held = 0
        saved = full.time

    try:
        traj = run_engine(state, scene.tube, scene.grains, dt=scene.dt, n_steps=n_total - state.step,
                          integrator=integrator, sample_every=sample_every, progress=progress,
                          skin=scene.skin, max_overlap=scene.max_overlap, max_step=max_step,
                          on_sample=frames.append, keep=False, include_start=fresh,
                          on_checkpoint=on_checkpoint, checkpoint_every=checkpoint_every)
    except KeyboardInterrupt:
        reached = frames.times[frames.held - 1] if frames.held else (saved or 0.0)
        kept = (f"the checkpoint at t = {saved:.6g} s is kept in {folder}" if saved is not None
                else "no checkpoint was written yet, the rerun starts from the beginning")
        raise RunInterrupted(f"at t = {reached:.6g} s of {scene.duration:g} s simulated; {kept}") from None
    on_checkpoint(traj.final)
    return traj.final


def write_trajectory(path: Path, folder: Path, *, box: tuple[float, float], parameters: dict[str, Any],
                     provenance: dict[str, Any]) -> Path:
    """The H5MD trajectory of the finished run whose segments are in ``folder``, marked complete
    (one segment in memory at a time, written a chunk of frames at a time)."""
    files = segments(folder)
    first = checkpoint.load_frames(files[0])
    try:
        writer = h5md.Writer.create(path, n_particles=first["frame_positions"].shape[1], box=box,
                                    parameters=parameters, provenance=provenance, buffer_frames=h5md.CHUNK_FRAMES)
    except OSError as exc:
        path.unlink(missing_ok=True)
        _raise_if_disk_full(exc, path, folder)
        raise
    try:
        for k, seg in enumerate(files):
            block = first if k == 0 else checkpoint.load_frames(seg)
            writer.extend(*(block[key] for key in checkpoint.FRAME_KEYS))
        writer.close(complete=True)
    except BaseException as exc:
        writer.abandon()
        path.unlink(missing_ok=True)
        if isinstance(exc, KeyboardInterrupt):
            raise RunInterrupted(f"while writing the trajectory {path} of the finished run; its checkpoints "
                                 f"in {folder} are kept") from None
        if isinstance(exc, OSError):
            _raise_if_disk_full(exc, path, folder)
        raise
    return path


def _raise_if_disk_full(exc: OSError, path: Path, folder: Path) -> None:
    """DiskFullError, one line, if ``exc`` is a full disk (or quota) met writing the trajectory."""
    if exc.errno in (errno.ENOSPC, errno.EDQUOT) or "errno = 28" in str(exc):
        raise DiskFullError(errno.ENOSPC, f"No space left on device writing the trajectory {path}; "
                                          f"the run's checkpoints in {folder} are kept: free some "
                                          f"space and rerun to write it") from None


def clear(folder: Path) -> None:
    """Remove a finished run's checkpoints (and the folder of its output folder, once empty)."""
    shutil.rmtree(folder, ignore_errors=True)
    try:
        folder.parent.rmdir()
    except OSError:
        pass
