"""One md_run of the tube on LAMMPS over MPI ranks, cut at the checkpoints into resumable segments.

The run is the same seeded start as kinwave's (:meth:`kinwave.md.scene.Scene.initial_state`), then
one LAMMPS process group (:func:`kinwave.md.lammps.execute`) per stretch between two checkpoints:
each starts from the double-precision end state of the one before, dumps its frames every
``sample_interval`` and its end state in LAMMPS's binary format (doubles), and becomes one segment
of :mod:`kinwave.md.resumable` (frames in single precision as the trajectory stores them, the end
state as it is), so that the trajectory, the final state and their resumption after a kill are
those of kinwave's own runs. A resumed run repeats the cuts of an uninterrupted one, hence ends on
the same bits (for the same number of ranks: the ranks' force sums run in another order).

Each cut costs LAMMPS's start-up (about 0.1-0.5 s) and re-evaluates the damping forces at the
full-step velocity v(t) where the uninterrupted LAMMPS run uses its half-kicked one (docs/lammps.md):
a change of O(dt gamma_n) in one step's damping force every ``checkpoint_interval``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from kinwave.md import lammps, resumable
from kinwave.md.engine import steps_for, steps_per
from kinwave.md.scene import Scene
from kinwave.md.state import State

WORK = "lammps"  # the folder, inside the run's checkpoint folder, of the stretch LAMMPS is running


def run(scene: Scene, rho0: float, seed: int, *, folder: Path, fp: str, checkpoint_every: int, ranks: int,
        launcher: str, progress: bool = False) -> State:
    """Run ``scene`` from the uniform start at ``rho0`` seeded by ``seed`` (or from the last good
    segment in ``folder``) to its end on LAMMPS with ``ranks`` MPI ranks started by ``launcher``,
    a segment every ``checkpoint_every`` steps; the end state (without integrator history)."""
    folder.mkdir(parents=True, exist_ok=True)
    n_total = steps_for(scene.duration, scene.dt)
    sample_every = steps_per(scene.frame_interval, scene.dt, "sample_interval")
    state, count = resumable.resume_point(folder, fp)
    fresh = state is None
    if state is None:
        state = scene.initial_state(rho0, seed)
    bar = None
    if progress and state.step < n_total:
        from kinwave.io.progress import Progress

        bar = Progress(n_total - state.step, label=f"MD lammps x{ranks}", unit="step")
    try:
        while state.step < n_total:
            begin, stop = state.step, min(n_total, (state.step // checkpoint_every + 1) * checkpoint_every)
            frames, state = _stretch(scene, state, stop, sample_every, folder / WORK, ranks=ranks,
                                     launcher=launcher, include_start=fresh)
            resumable.save_segment(folder, count, state, fp, frames)
            count, fresh = count + 1, False
            if bar is not None:
                bar.update(stop - begin, note=f"t = {state.time:.3f} s")
    finally:
        if bar is not None:
            bar.close()
        shutil.rmtree(folder / WORK, ignore_errors=True)
    return state


def _stretch(scene: Scene, state: State, stop: int, sample_every: int, work: Path, *, ranks: int,
             launcher: str, include_start: bool) -> tuple[dict[str, np.ndarray], State]:
    """Run LAMMPS from ``state`` to step ``stop``: the frames after the start (and at it, if
    ``include_start``) as the trajectory stores them, and the end state."""
    work = work.resolve()  # LAMMPS runs inside it: every path it is given must be absolute
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    tube, dt = scene.tube, scene.dt
    lammps.write_data_file(work / "start.data", state.positions, state.velocities, tube, scene.grains)
    variables = lammps.deck_variables(
        tube, scene.grains, dt=dt, n_steps=stop - state.step, data_file=work / "start.data",
        skin=lammps.DEFAULT_SKIN, start_step=state.step, frames_every=sample_every,
        frames_file=work / "frames.bin", end_file=work / "end.bin")
    lammps.execute(variables, work, ranks=ranks, launcher=launcher)
    n = state.n_particles
    first = state.step if include_start and state.step % sample_every == 0 else (state.step // sample_every + 1) * sample_every
    steps = np.arange(first, stop + 1, sample_every, dtype=np.int64)
    frames = {"frame_steps": steps, "frame_times": steps * dt,
              "frame_positions": np.empty((len(steps), n, 2), dtype=np.float32),
              "frame_velocities": np.empty((len(steps), n, 2), dtype=np.float32)}
    k = 0
    for step, data in lammps.read_binary_dump(work / "frames.bin"):  # one frame in memory at a time
        if step < first:
            continue
        if k == len(steps) or step != steps[k] or len(data) != n:
            raise lammps.LammpsError(f"LAMMPS dumped step {step} with {len(data)} discs, expected step "
                                     f"{steps[k] if k < len(steps) else None} with {n}")
        frames["frame_positions"][k] = lammps.wrapped(data[:, 1:3], tube.length)
        frames["frame_velocities"][k] = data[:, 3:5]
        k += 1
    if k != len(steps):
        raise lammps.LammpsError(f"LAMMPS dumped {k} of the {len(steps)} frames from step {first} to {stop}")
    (end_step, end), = lammps.read_binary_dump(work / "end.bin")
    if end_step != stop or len(end) != n:
        raise lammps.LammpsError(f"LAMMPS ended at step {end_step} with {len(end)} discs, expected step {stop} "
                                 f"with {n}")
    final = State(lammps.wrapped(end[:, 1:3], tube.length), np.ascontiguousarray(end[:, 3:5]), stop * dt, stop)
    if not (np.isfinite(final.positions).all() and np.isfinite(final.velocities).all()):
        raise lammps.LammpsError(f"LAMMPS's state at step {stop} is not finite: the run blew up (dt = {dt:g} s "
                                 f"too large for the contact stiffness?)")
    return frames, final

