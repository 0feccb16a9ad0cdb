"""Running the MD tube: chunks of compiled steps between samples, the blow-up guard, progress.

:func:`run` advances a :class:`State` by ``n_steps`` steps of ``dt``; the steps between two samples
run inside one compiled loop (:mod:`kinwave.md.integrators`). Samples are taken at the steps that
are multiples of ``sample_every`` (so a resumed run samples the same steps as one never stopped).
A sample holds time, step, positions and velocities; only a checkpoint (``on_checkpoint``) gets the
integrator history, which a resumed run needs to continue bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.io.config_check import fits_in_memory
from kinwave.md import integrators as _int
from kinwave.md import step_limits
from kinwave.md.forces import P_A, accelerations_half_csr, force_params, half_work_arrays
from kinwave.md.neighbours import build_csr, capacity, owners
from kinwave.md.params import Grains, Tube, validate, validate_dt
from kinwave.md.state import State, Trajectory

SKIN_RADII = 0.8  # neighbour-list skin in radii (docs/md.md: 0.5-1.2 a all within the noise)
# Default limit, in radii, of how far two discs may close in during one step (the diagonal of the
# box of the step's moves, kinwave.md.integrators): 2a, beyond which a pair can pass through each
# other between two steps unseen. At the paper's dt = 5e-5 s it is a spread of 4000 cm/s between
# velocities, far above the speeds of its flow.
MAX_STEP_RADII = 2.0


class BlowUpError(RuntimeError):
    """The run produced a non-finite value or an overlap beyond the configured limit."""


@dataclass
class _Workspace:
    """Arrays the compiled loops reuse from chunk to chunk (the step loop allocates nothing but
    the cell arrays of a neighbour-list rebuild, every ~40 steps)."""

    p: np.ndarray
    cutoff: float
    half_skin: float
    max_overlap: float
    max_step: float
    threaded: bool  # kinwave.md.parallel's loops (their kernel cuts the list in chunks)
    cap: int        # most neighbours a disc may have (kinwave.md.neighbours.capacity)
    off: np.ndarray  # compressed neighbour list: disc i's neighbours are idx[off[i]:off[i + 1]]
    idx: np.ndarray
    work_i: tuple  # the force kernel's (owner, touch_i, touch_j, chunk_end), kinwave.md.forces
    work_f: tuple  # and its (sums, pair_force): half_work_arrays
    xref: np.ndarray
    worst: np.ndarray
    partner: np.ndarray
    vpred: np.ndarray
    acc: np.ndarray
    err: np.ndarray
    errval: np.ndarray


def _workspace(state: State, tube: Tube, grains: Grains, skin: float, max_overlap: float,
               threads: int = 1, max_step: float = MAX_STEP_RADII) -> _Workspace:
    n = state.n_particles
    a = grains.radius
    cap = capacity(a, skin, max_overlap * a) + 1
    off = np.zeros(n + 1, dtype=np.int64)
    work_i, work_f = half_work_arrays(off, n, threads, n * cap)
    ws = _Workspace(
        p=force_params(tube.width, tube.length, tube.gravity, a, grains.mass,
                       grains.k_n, grains.gamma_n, grains.gamma_s, grains.pair_mass, grains.wall_mass),
        cutoff=2.0 * a + skin, half_skin=0.5 * skin, max_overlap=max_overlap * a, max_step=max_step * a,
        threaded=threads > 1, cap=cap, off=off,
        idx=np.empty(n * cap, dtype=np.int64),  # untouched pages of np.empty cost no memory
        work_i=work_i, work_f=work_f,
        xref=np.zeros((n, 2)),
        worst=np.zeros(n), partner=np.zeros(n, dtype=np.int64),
        vpred=np.zeros((n, 2)), acc=np.zeros((n, 2)),
        err=np.zeros(4, dtype=np.int64), errval=np.zeros(1),
    )
    most = build_csr(state.positions, tube.width, tube.length, ws.cutoff, cap, ws.off, ws.idx,
                     ws.xref, True)
    if most >= cap:
        raise BlowUpError(f"a disc has {most} neighbours within {ws.cutoff:g} cm, more than "
                          f"non-overlapping discs allow ({cap}): the state is overlapped")
    owners(ws.off, ws.work_i[0])
    return ws


def _start_history(state: State, integrator: str, dt: float, ws: _Workspace) -> np.ndarray:
    """The integrator history at the start of a run.

    Verlet: a(x, v). Gear: the scaled derivatives r_2..r_5 of the trajectory through the state,
    from the accelerations at t = -2dt..2dt along it (RK4 steps of dt) by central differences, with
    errors O(dt^4), O(dt^4), O(dt^2) in da/dt, d2a/dt2, d3a/dt3, below the method's own. Starting
    Gear with r_3 = r_4 = r_5 = 0 instead cuts its global order to 2 whenever d3x/dt3 != 0 there.
    """
    def acc(x: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = np.zeros_like(x)
        accelerations_half_csr(x, v, ws.off, ws.idx, ws.work_i, ws.work_f, ws.p, out)
        return out

    x0, v0 = state.positions, state.velocities
    a0 = acc(x0, v0)
    if integrator == "verlet":
        return a0[None].copy()
    along = {0: a0}
    for sign in (1, -1):
        x, v = x0, v0
        h = sign * dt
        for k in (1, 2):
            k1x, k1v = v, acc(x, v)
            k2x, k2v = v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
            k3x, k3v = v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
            k4x, k4v = v + h * k3v, acc(x + h * k3x, v + h * k3v)
            x = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
            v = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
            along[sign * k] = acc(x, v)
    am2, am1, ap1, ap2 = along[-2], along[-1], along[1], along[2]
    d1 = (-ap2 + 8 * ap1 - 8 * am1 + am2) / (12 * dt)
    d2 = (-ap2 + 16 * ap1 - 30 * a0 + 16 * am1 - am2) / (12 * dt**2)
    d3 = (ap2 - 2 * ap1 + 2 * am1 - am2) / (2 * dt**3)
    return np.stack([dt**2 / 2 * a0, dt**3 / 6 * d1, dt**4 / 24 * d2, dt**5 / 120 * d3])


def _blow_up_message(ws: _Workspace, step: int, time: float, dt: float, speed: float,
                     tube: Tube, grains: Grains) -> str:
    """What stopped the run and its likely cause (``speed``: of the disc the kernel named, cm/s)."""
    code, _, i, j = (int(v) for v in ws.err)
    cause = step_limits.likely_cause(tube, grains, dt, speed, ws.max_overlap)
    if code == _int.ERR_NEIGHBOURS:
        return (f"step {step}: a disc has {i} neighbours, more than the list holds ({j}); discs "
                f"overlap far beyond the guard; {cause}")
    if code == _int.ERR_STEP:
        return (f"step {step} (t = {time:.6g} s): two discs may close in by {ws.errval[0]:.4g} cm in one "
                f"step (disc {i}, the farthest from the mean velocity, moves at {speed:.4g} cm/s), more "
                f"than the limit max_step = {ws.max_step:.4g} cm ({ws.max_step / ws.p[P_A]:g} a): beyond it "
                f"discs could pass through each other unseen; {cause}")
    if code == _int.ERR_NONFINITE:
        what = f"disc {i} has a non-finite position or velocity"
    else:
        other = {-1: "the left wall", -2: "the right wall"}.get(j, f"disc {j}")
        what = (f"disc {i} overlaps {other} by {ws.errval[0]:.4g} cm, more than the limit "
                f"{ws.max_overlap:.4g} cm")
    return f"step {step} (t = {time:.6g} s): {what}; {cause}"


def run(state: State, tube: Tube, grains: Grains, *, dt: float, n_steps: int,
        integrator: str = "verlet", sample_every: int = 100, progress: bool = False,
        skin: float | None = None, max_overlap: float = 0.9, max_step: float = MAX_STEP_RADII,
        on_sample: Callable[[State], None] | None = None, keep: bool = True,
        include_start: bool = True, threads: int = 1,
        on_checkpoint: Callable[[State], None] | None = None, checkpoint_every: int = 1,
        gear_c0: float = _int.GEAR5_C0) -> Trajectory:
    """Advance ``state`` by ``n_steps`` steps of ``dt`` with ``integrator`` ("verlet" or "gear5").

    Samples are taken at every step that is a multiple of ``sample_every``, the start included if
    it is one and ``include_start``: each is passed to ``on_sample`` as a copy of time, step,
    positions and velocities (a :class:`State` without history) and, if ``keep``, stored in the
    returned :class:`Trajectory`. ``on_checkpoint`` gets a full copy of the state, integrator
    history included (what :mod:`kinwave.md.checkpoint` saves), at every step that is a multiple of
    ``checkpoint_every`` strictly between the start and the end, after that step's sample if it has
    one. ``skin`` (cm) is the neighbour-list skin (default 0.8 a);
    ``max_overlap`` the overlap, as a fraction of the radius, that stops the run with a
    :class:`BlowUpError`, ``max_step`` how far two discs may close in during one step, in radii,
    before it stops (a step that could step over a contact). Kept frames are checked to fit in
    memory before they are allocated. ``state`` is not modified; the end state is
    ``Trajectory.final``.
    ``threads`` > 1 runs the time loop on that many threads (kinwave.md.parallel, for large N:
    the same numbers to the last bit). ``gear_c0``: Gear-5's corrector coefficient of the position
    (kinwave.md.integrators).
    """
    validate(tube, grains)
    validate_dt(dt)
    if integrator not in _int.INTEGRATORS:
        raise ValueError(f"integrator must be one of {_int.INTEGRATORS}, got {integrator!r}")
    if not (isinstance(n_steps, (int, np.integer)) and n_steps >= 0):
        raise ValueError(f"n_steps must be an integer >= 0, got {n_steps!r}")
    if not (isinstance(sample_every, (int, np.integer)) and sample_every >= 1):
        raise ValueError(f"sample_every must be an integer >= 1, got {sample_every!r}")
    if not (isinstance(checkpoint_every, (int, np.integer)) and checkpoint_every >= 1):
        raise ValueError(f"checkpoint_every must be an integer >= 1, got {checkpoint_every!r}")
    if not (0 < max_overlap < 1):
        raise ValueError(f"max_overlap must be in (0, 1) (a fraction of the radius), got {max_overlap!r}")
    if not (math.isfinite(gear_c0) and 0 < gear_c0 < 1):
        raise ValueError(f"gear_c0 must be in (0, 1), got {gear_c0!r}")
    if not (0 < max_step <= 2):
        raise ValueError(f"max_step must be in (0, 2] (radii a step), got {max_step!r}")
    if not (isinstance(threads, (int, np.integer)) and 1 <= threads <= numba.config.NUMBA_NUM_THREADS):
        raise ValueError(f"threads must be an integer in [1, {numba.config.NUMBA_NUM_THREADS}] "
                         f"(numba's thread pool), got {threads!r}")
    skin = SKIN_RADII * grains.radius if skin is None else skin
    if not (0 < skin <= 2 * grains.radius):
        raise ValueError(f"skin must be in (0, 2a] = (0, {2 * grains.radius:g}], got {skin!r}")
    if (np.ndim(state.positions) != 2 or np.shape(state.positions)[1] != 2
            or np.shape(state.velocities) != np.shape(state.positions) or len(state.positions) < 1):
        raise ValueError(f"state.positions and state.velocities must both be (N, 2) arrays with N >= 1, "
                         f"got {np.shape(state.positions)} and {np.shape(state.velocities)}")
    st = state.copy()
    st.positions = np.ascontiguousarray(st.positions, dtype=np.float64)
    st.velocities = np.ascontiguousarray(st.velocities, dtype=np.float64)
    ws = _workspace(st, tube, grains, skin, max_overlap, threads=threads, max_step=max_step)
    if st.history_of != (integrator, float(dt)) or st.history.shape[1:] != st.positions.shape:
        st.history = _start_history(st, integrator, dt, ws)
        st.history_of = (integrator, float(dt))
    origin = st.time - st.step * dt   # time = origin + step dt, exactly step dt from a fresh start

    end = st.step + n_steps
    start_sampled = int(include_start and st.step % sample_every == 0)
    n_kept = end // sample_every - st.step // sample_every + start_sampled if keep else 0
    n = st.n_particles
    fits_in_memory(f"keeping {n_kept} frames of {n} discs in double precision", n_kept * (n * 32 + 16))
    times, steps = np.empty(n_kept), np.empty(n_kept, dtype=np.int64)
    pos, vel = np.empty((n_kept, n, 2)), np.empty((n_kept, n, 2))
    kept = 0

    def take() -> None:
        nonlocal kept
        if on_sample is not None:
            on_sample(st.copy(history=False))
        if keep:
            times[kept], steps[kept], pos[kept], vel[kept] = st.time, st.step, st.positions, st.velocities
            kept += 1

    stops = (sample_every, checkpoint_every) if on_checkpoint is not None else (sample_every,)
    if start_sampled:
        take()
    bar = None
    if progress:
        from kinwave.io.progress import Progress

        bar = Progress(n_steps, label=f"MD {integrator}", unit="step")
    threads_before = numba.get_num_threads()
    try:
        numba.set_num_threads(threads)
        while st.step < end:
            chunk = min(end - st.step, *(k - st.step % k for k in stops))
            done = _advance(st, integrator, chunk, dt, ws, gear_c0)
            st.step += done
            st.time = origin + st.step * dt
            if bar is not None:
                bar.update(done, note=f"t = {st.time:.3f} s")
            if done < chunk:
                named = st.velocities[int(ws.err[2])] if 0 <= ws.err[2] < n else np.zeros(2)
                raise BlowUpError(_blow_up_message(ws, st.step, st.time, dt, float(np.hypot(*named)), tube, grains))
            if st.step % sample_every == 0:
                take()
            if on_checkpoint is not None and st.step % checkpoint_every == 0 and st.step < end:
                on_checkpoint(st.copy())
    finally:
        numba.set_num_threads(threads_before)
        if bar is not None:
            bar.close()
    return Trajectory(times=times, steps=steps, positions=pos, velocities=vel, final=st)


def _advance(st: State, integrator: str, n_steps: int, dt: float, ws: _Workspace,
             gear_c0: float = _int.GEAR5_C0) -> int:
    args = (n_steps, dt, ws.p, ws.cutoff, ws.half_skin, ws.max_overlap, ws.max_step, ws.cap, ws.off, ws.idx,
            ws.work_i, ws.work_f, ws.xref, ws.worst, ws.partner, ws.err, ws.errval)
    loops = _int
    if ws.threaded:
        from kinwave.md import parallel as loops  # compiles the threaded loops on first use
    if integrator == "verlet":
        return int(loops.verlet_steps(st.positions, st.velocities, st.history, ws.vpred, *args))
    return int(loops.gear5_steps(st.positions, st.velocities, st.history, ws.vpred, ws.acc, gear_c0, *args))


def steps_for(duration: float, dt: float) -> int:
    """The number of steps of ``dt`` in ``duration`` (rounded to the nearest integer)."""
    validate_dt(dt)
    if not (math.isfinite(duration) and duration >= 0):
        raise ValueError(f"duration must be >= 0 s, got {duration!r}")
    return int(round(duration / dt))


def steps_per(interval: float, dt: float, name: str, dt_name: str = "dt") -> int:
    """``interval`` (named ``name`` in the error) as a whole number of steps of ``dt`` (named
    ``dt_name``); ValueError if it is not a positive whole multiple (to 1e-9 relative)."""
    n = int(round(interval / dt))
    if n < 1 or abs(n * dt - interval) > 1e-9 * interval:
        raise ValueError(f"{name} = {interval:g} s must be a positive whole multiple of {dt_name} = {dt:g} s")
    return n
