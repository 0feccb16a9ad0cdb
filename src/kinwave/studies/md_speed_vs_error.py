"""Speed against error of the MD integrators on the paper's scene.

The paper (text after Eqs. (1a)-(1b)) integrates Eqs. (1a)-(1b) by a fifth-order predictor-corrector
at dt = 5e-5 s; the engine offers that (``gear5``) and velocity Verlet (``verlet``). Each setting
(integrator, dt) is measured three ways against a reference run at a much smaller step:

(a) **trajectory deviation**: RMS distance of the discs from the reference's after a horizon short
    enough that chaos has not yet amplified the truncation error by more than a stated factor;
    the horizon follows from the measured divergence rate of two reference runs started a tiny
    distance apart (:func:`divergence_rate`, :func:`horizon`);
(b) **energy balance**: over a short interval sampled at every step, kinetic + Hertz elastic
    energy change plus the potential-energy change in gravity minus the work of the damping forces
    (the dissipation, integrated from the damping power of every contact, Eqs. (1a)-(1b) re-evaluated
    by the engine's own :func:`kinwave.md.forces.contact` with k_n = 0) should vanish;
    :func:`energy_balance` gives its residual relative to the dissipated energy;
(c) **observables**: the steady mean velocity and the flux-density curve j(rho) (Fig. 2, via
    :mod:`kinwave.analysis.flux`) of steady runs, with their batch-means errors; a setting has
    :func:`replicas` independent runs (warm states of different seeds), pooled by
    :func:`kinwave.analysis.dt_bias.combine`. Their dependence on dt is fitted as
    O(dt) = O_0 + C_integrator dt^p (:func:`kinwave.analysis.dt_bias.fit_dt_bias`), so
    the bias of a setting is measured against the dt -> 0 limit (the reference's own bias
    included), and compared with the statistical error the scene's production run has
    (:func:`bias_table`, :func:`kinwave.analysis.dt_bias.recommend`).

:func:`study` runs the whole measurement on one :class:`kinwave.md.scene.Scene`; the stage
``stages/md_speed_vs_error.py`` only reads its config and writes what it returns.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.analysis import dt_bias
from kinwave.analysis import fields as kfields
from kinwave.analysis import flux as kflux
from kinwave.io.progress import Phases
from kinwave.md.engine import BlowUpError, run, steps_per
from kinwave.md.forces import contact, wall_forces
from kinwave.md.init import n_particles
from kinwave.md.params import Grains, Tube
from kinwave.md.scene import Scene
from kinwave.md.state import State
from kinwave.workers import map_in_order


# --------------------------------------------------------------------------- (b) energy balance
@numba.njit(cache=True)
def energy_terms(x: np.ndarray, v: np.ndarray, width: float, length: float, radius: float,
                 mass: float, k_n: float, gamma_n: float, gamma_s: float) -> tuple[float, float, float]:
    """Kinetic energy, Hertz elastic energy (2/5) k_n delta^{5/2} (the potential of Eq. (1a)'s first
    term) and damping power (erg/s, <= 0) of the velocity terms of Eqs. (1a)-(1b), pairs and walls.

    The damping force of a pair is the engine's :func:`kinwave.md.forces.contact` with k_n = 0, its
    power that force times the relative velocity; a wall is at rest, so its power is force times
    the disc velocity. All pairs are visited (O(N^2): 7e4 pairs in the paper scene, ~0.1 ms).
    """
    n = x.shape[0]
    d = 2.0 * radius
    me = 0.5 * mass
    kin = 0.0
    el = 0.0
    pw = 0.0
    for i in range(n):
        kin += 0.5 * mass * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1])
        for j in range(i + 1, n):
            dvx = v[i, 0] - v[j, 0]
            dvy = v[i, 1] - v[j, 1]
            px, py, delta = contact(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], dvx, dvy, length, d,
                                    0.0, gamma_n, gamma_s, me)
            if delta > 0.0:
                el += 0.4 * k_n * delta**2.5
                pw += px * dvx + py * dvy
        fx, fy, _, _ = wall_forces(x[i, 0], v[i, 0], v[i, 1], radius, width, 0.0, gamma_n, gamma_s, mass)
        pw += fx * v[i, 0] + fy * v[i, 1]
        left = radius - x[i, 0]
        right = radius - (width - x[i, 0])
        if left > 0.0:
            el += 0.4 * k_n * left**2.5
        if right > 0.0:
            el += 0.4 * k_n * right**2.5
    return kin, el, pw


@dataclass
class EnergyRecorder:
    """An ``on_sample`` callback for :func:`kinwave.md.run` recording, at every sample, the time,
    the kinetic and elastic energies, the damping power, and the summed vertical displacement of
    all discs since the first sample (unwrapped across the periodic seam by the minimum image, so
    samples must be closer than L/2 of travel apart)."""

    tube: Tube
    grains: Grains
    times: list[float] = field(default_factory=list)
    kinetic: list[float] = field(default_factory=list)
    elastic: list[float] = field(default_factory=list)
    power: list[float] = field(default_factory=list)
    drop: list[float] = field(default_factory=list)
    _last_y: np.ndarray | None = None

    def __call__(self, s: State) -> None:
        g, t = self.grains, self.tube
        k, e, p = energy_terms(s.positions, s.velocities, t.width, t.length, g.radius, g.mass,
                               g.k_n, g.gamma_n, g.gamma_s)
        y = s.positions[:, 1].copy()
        if self._last_y is None:
            dy = 0.0
        else:
            step = y - self._last_y
            step -= t.length * np.round(step / t.length)
            dy = float(step.sum())
        self._last_y = y
        self.times.append(s.time)
        self.kinetic.append(k)
        self.elastic.append(e)
        self.power.append(p)
        self.drop.append((self.drop[-1] if self.drop else 0.0) + dy)

    def arrays(self, every: int = 1) -> dict[str, np.ndarray]:
        """The records as arrays, every ``every``-th sample (the displacement stays cumulative)."""
        return {k: np.asarray(getattr(self, k))[::every]
                for k in ("times", "kinetic", "elastic", "power", "drop")}


@dataclass(frozen=True)
class EnergyBalance:
    """Terms of the balance over [t_0, t_1] (erg): kinetic and elastic change, gravity's work,
    the (negative) work of the damping forces, and the residual of
    dK + dU_el = W_gravity + W_damping."""

    kinetic_change: float
    elastic_change: float
    gravity_work: float
    damping_work: float

    @property
    def residual(self) -> float:
        return self.kinetic_change + self.elastic_change - self.gravity_work - self.damping_work

    @property
    def relative_error(self) -> float:
        """|residual| / |damping work|: the error of the energy bookkeeping per unit dissipated."""
        return abs(self.residual) / abs(self.damping_work)

    def as_dict(self) -> dict[str, float]:
        return {"kinetic_change_erg": self.kinetic_change, "elastic_change_erg": self.elastic_change,
                "gravity_work_erg": self.gravity_work, "damping_work_erg": self.damping_work,
                "residual_erg": self.residual, "relative_error": self.relative_error}


def energy_balance(rec: dict[str, np.ndarray], mass: float, gravity: float) -> EnergyBalance:
    """The balance from dense samples (``EnergyRecorder.arrays``): the damping work is the
    trapezoid integral of the damping power; gravity's work is -m g (summed displacement).

    The damping force of Eq. (1a) jumps when a contact opens or closes (the velocity term switches
    on at delta = 0 with v.n != 0), so both the quadrature and the integrators commit an O(dt)
    error per contact event: the residual of an exact trajectory sampled at spacing dt is reported
    next to it by the stage (the quadrature floor) so the integrator's share can be read off.
    """
    t = np.asarray(rec["times"])
    if len(t) < 2:
        raise ValueError(f"energy_balance needs >= 2 samples, got {len(t)}")
    p = np.asarray(rec["power"])
    damping = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
    return EnergyBalance(kinetic_change=float(rec["kinetic"][-1] - rec["kinetic"][0]),
                         elastic_change=float(rec["elastic"][-1] - rec["elastic"][0]),
                         gravity_work=-mass * gravity * float(rec["drop"][-1] - rec["drop"][0]),
                         damping_work=damping)


# --------------------------------------------------------------------------- (a) trajectories
def rms_deviation(a: np.ndarray, b: np.ndarray, length: float) -> float:
    """RMS over discs of the distance between two configurations (N, 2), minimum image in y (cm)."""
    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    d[:, 1] -= length * np.round(d[:, 1] / length)
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def divergence_rate(times: np.ndarray, separation: np.ndarray, *, ceiling: float) -> float:
    """Exponential growth rate (s^-1) of the separation of two nearby runs: least-squares slope of
    log(separation) against time over the samples before it first exceeds ``ceiling`` (cm), where
    the growth is still linear in the perturbation."""
    t = np.asarray(times, dtype=np.float64)
    s = np.asarray(separation, dtype=np.float64)
    over = np.nonzero(s > ceiling)[0]
    end = int(over[0]) if len(over) else len(s)
    use = slice(0, end)
    if end < 3 or np.any(s[use] <= 0):
        raise ValueError(f"divergence_rate needs >= 3 positive separations below ceiling={ceiling} cm, got {end}")
    return float(np.polyfit(t[use], np.log(s[use]), 1)[0])


def horizon(rate: float, amplification: float) -> float:
    """The time (s) over which a perturbation grows by ``amplification`` at ``rate`` (s^-1)."""
    if not (rate > 0 and amplification > 1):
        raise ValueError(f"horizon needs rate > 0 and amplification > 1, got {rate}, {amplification}")
    return math.log(amplification) / rate


def log_slope(x: np.ndarray, y: np.ndarray) -> float:
    """Least-squares slope of log y against log x (the order of an error in dt)."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    ok = (x > 0) & (y > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


# --------------------------------------------------------------------------- (c) observables
@dataclass(frozen=True)
class Observables:
    """Steady mean velocity (cm/s) with its batch-means error and the flux-density curve."""

    mean_velocity: float
    mean_velocity_err: float
    curve: kflux.FluxCurve
    duration: float

    def as_dict(self) -> dict[str, object]:
        return {"mean_velocity": self.mean_velocity, "mean_velocity_err": self.mean_velocity_err,
                "duration_s": self.duration, "flux_density": self.curve.as_dict()}


def observables(times: np.ndarray, positions: np.ndarray, velocities: np.ndarray, tube: Tube, *,
                n_regions: int, n_blocks: int) -> Observables:
    """The paper's observables of a steady record (frames (T, N, 2)): the centre-of-mass velocity
    averaged over the record, and j(rho) of the 15 regions (paper, text before Fig. 2), both with
    batch-means errors over ``n_blocks`` blocks."""
    f = kfields.bin_fields(times, positions, velocities, length=tube.length, width=tube.width,
                           n_regions=n_regions)
    vcm = f.centre_of_mass_velocity()
    v, v_err = kflux.batch_means_ratio(vcm, np.ones(len(vcm)), n_blocks)
    return Observables(v, v_err, kflux.flux_density(f, n_blocks=n_blocks),
                       float(times[-1] - times[0]))


def replicas(dt: float, replica_dt: float) -> int:
    """The number of independent runs of a setting at step ``dt``: dt / ``replica_dt`` rounded,
    at least 1, so every setting takes about the same number of steps (the CPU time of a step
    barely depends on dt) and the settings at large dt, which carry the lever arm of the bias fit,
    get the longest effective duration."""
    if not (dt > 0 and replica_dt > 0):
        raise ValueError(f"replicas needs dt > 0 and replica_dt > 0, got {dt}, {replica_dt}")
    return max(1, int(round(dt / replica_dt)))


def common_densities(runs: list[list[kflux.FluxCurve]], min_samples: int) -> np.ndarray:
    """Densities compared across settings: present with a finite error in every run of every
    setting (``runs``: one list of replica curves per setting), and with at least ``min_samples``
    samples per run, on average over its replicas, in every setting."""
    sets = []
    for curves in runs:
        present = set.intersection(*[set(c.rho[np.isfinite(c.j_err) & (c.j_err > 0)].tolist()) for c in curves])
        sets.append({r for r in present if np.mean([at_density(c, r)[2] for c in curves]) >= min_samples})
    return np.array(sorted(set.intersection(*sets))) if sets else np.empty(0)


def at_density(curve: kflux.FluxCurve, rho: float) -> tuple[float, float, int]:
    """j, its error and the number of samples at density ``rho`` of a curve."""
    k = int(np.nonzero(np.isclose(curve.rho, rho))[0][0])
    return float(curve.j[k]), float(curve.j_err[k]), int(curve.n[k])


# --------------------------------------------------------------------------- cost, stability
def interleaved_costs(runs: dict[str, Callable[[], float]], repeats: int) -> dict[str, dict[str, float]]:
    """Wall (and CPU) seconds per simulated second of each of ``runs`` (each runs once and returns
    the simulated seconds it covered): median, min and max over ``repeats`` rounds, the runs
    interleaved within a round (A B C .. A B C ..) so a change of load on a shared machine hits all."""
    wall: dict[str, list[float]] = {k: [] for k in runs}
    cpu: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(repeats):
        for key, fn in runs.items():
            t0, c0 = time.perf_counter(), time.process_time()
            simulated = fn()
            wall[key].append((time.perf_counter() - t0) / simulated)
            cpu[key].append((time.process_time() - c0) / simulated)
    return {k: {"s_per_simulated_s": float(np.median(wall[k])), "min": float(np.min(wall[k])),
                "max": float(np.max(wall[k])), "cpu_s_per_simulated_s": float(np.median(cpu[k])),
                "repeats": repeats} for k in runs}


def survives(state: State, tube: Tube, grains: Grains, *, integrator: str, dt: float,
             duration: float, max_overlap: float) -> tuple[bool, str]:
    """Whether ``duration`` s from ``state`` run without the engine's blow-up guard firing; the
    guard's message if it fires."""
    n = max(1, int(round(duration / dt)))
    try:
        run(state, tube, grains, dt=dt, n_steps=n, integrator=integrator, sample_every=n, keep=False,
            max_overlap=max_overlap)
    except BlowUpError as exc:
        return False, str(exc)
    return True, ""


def stability_limit(state: State, tube: Tube, grains: Grains, *, integrator: str, dts: list[float],
                    duration: float, max_overlap: float) -> dict[str, object]:
    """Scan increasing ``dts``; the limit lies between the largest that survives ``duration`` and
    the first that blows up (every dt below that is tried too)."""
    rows = []
    for dt in sorted(dts):
        ok, msg = survives(state, tube, grains, integrator=integrator, dt=dt, duration=duration,
                           max_overlap=max_overlap)
        rows.append({"dt": dt, "stable": ok, "message": msg})
        if not ok:
            break
    stable = [r["dt"] for r in rows if r["stable"]]
    unstable = [r for r in rows if not r["stable"]]
    return {"integrator": integrator, "tested": rows, "duration_s": duration,
            "largest_stable_dt": max(stable) if stable else None,
            "first_unstable_dt": unstable[0]["dt"] if unstable else None,
            "blow_up_message": unstable[0]["message"] if unstable else None}


# --------------------------------------------------------------------------- the measurements
Setting = tuple[str, float]  # (integrator, dt)


def key(setting: Setting) -> str:
    """A setting's name in the outputs, e.g. ``verlet@5e-05``."""
    return f"{setting[0]}@{setting[1]:.6g}"


COST_UNIT = "Verlet steps per simulated s"


def model_cost(setting: Setting, step_cost: Mapping[str, float]) -> float:
    """The cost the recommendation ranks by: ``step_cost[integrator] / dt``, in velocity-Verlet steps
    per simulated second (a step's CPU time relative to a Verlet step's, conf cost.step_cost).
    Unlike a measured time it is the same on every run and machine."""
    return float(step_cost[setting[0]]) / setting[1]


def measured_step_cost(costs: Mapping[str, Mapping[str, float]], settings: list[Setting]) -> dict[str, float | None]:
    """The CPU time of one step of each integrator relative to one Verlet step, from the measured
    ``costs`` (CPU s per simulated s of each setting): the median over the dts both were measured at
    of the ratio to Verlet's at the same dt (a step's cost grows with dt, as the neighbour list is
    rebuilt more often), the check of conf cost.step_cost; None for an integrator that shares no dt."""
    cpu = {s: costs[key(s)]["cpu_s_per_simulated_s"] for s in settings}
    out: dict[str, float | None] = {}
    for integrator in sorted({s[0] for s in settings}):
        ratios = [c / cpu[("verlet", s[1])] for s, c in cpu.items() if s[0] == integrator and ("verlet", s[1]) in cpu]
        out[integrator] = float(np.median(ratios)) if ratios else None
    return out


def ranks_alike(model: Mapping[str, float], measured: Mapping[str, float]) -> bool:
    """Whether ``model`` orders the settings by cost as ``measured`` does (every pair alike)."""
    keys = sorted(model)
    return all((model[a] < model[b]) == (measured[a] < measured[b]) for a in keys for b in keys if a != b)


def _steps(duration: float, dt: float) -> int:
    return max(1, int(round(duration / dt)))


def _multiple(dt: float, base: float) -> int:
    """How many reference steps of ``base`` make one step of ``dt``."""
    return steps_per(dt, base, "dt", "the reference dt")


def measure_divergence(state: State, tube: Tube, grains: Grains, *, integrator: str, dt: float,
                       duration: float, perturbation: float, ceiling: float, samples: int = 150,
                       **engine: float) -> dict[str, object]:
    """Two runs from ``state``, one with disc 0 moved by ``perturbation`` cm along x: their RMS
    separation against time and its exponential growth rate (:func:`divergence_rate`)."""
    n = _steps(duration, dt)
    every = max(1, n // samples)
    kicked = state.copy()
    kicked.positions[0, 0] += perturbation
    a = run(state, tube, grains, dt=dt, n_steps=n, integrator=integrator, sample_every=every, **engine)
    b = run(kicked, tube, grains, dt=dt, n_steps=n, integrator=integrator, sample_every=every, **engine)
    sep = np.array([rms_deviation(p, q, tube.length) for p, q in zip(a.positions, b.positions)])
    rate = divergence_rate(a.times - a.times[0], sep, ceiling=ceiling)
    return {"times_s": (a.times - a.times[0]).tolist(), "separation_cm": sep.tolist(), "rate_per_s": rate,
            "integrator": integrator, "dt": dt, "perturbation_cm": perturbation, "ceiling_cm": ceiling}


def trajectory_deviations(state: State, tube: Tube, grains: Grains, settings: list[Setting], *,
                          horizon_s: float, reference: Setting, **engine: float) -> dict[str, dict[str, float]]:
    """RMS deviation (cm) from the reference run at the step of each setting nearest ``horizon_s``."""
    ref_int, ref_dt = reference
    want = {s: _steps(horizon_s, s[1]) for s in settings}
    ref_steps = {s: n * _multiple(s[1], ref_dt) for s, n in want.items()}
    every = math.gcd(*ref_steps.values())
    keep: dict[int, np.ndarray] = {}

    def grab(snap: State) -> None:
        if snap.step in ref_steps.values():
            keep[snap.step] = snap.positions.copy()

    run(state, tube, grains, dt=ref_dt, n_steps=max(ref_steps.values()), integrator=ref_int,
        sample_every=every, keep=False, on_sample=grab, include_start=False, **engine)
    out = {}
    for s, n in want.items():
        end = run(state, tube, grains, dt=s[1], n_steps=n, integrator=s[0], sample_every=n, keep=False,
                  **engine).final
        out[key(s)] = {"integrator": s[0], "dt": s[1], "time_s": n * s[1],
                       "rms_deviation_cm": rms_deviation(end.positions, keep[ref_steps[s]], tube.length)}
    return out


def _record(state: State, tube: Tube, grains: Grains, setting: Setting, n: int, **engine: float) -> EnergyRecorder:
    rec = EnergyRecorder(tube, grains)
    run(state, tube, grains, dt=setting[1], n_steps=n, integrator=setting[0], sample_every=1, keep=False,
        on_sample=rec, **engine)
    return rec


def energy_errors(state: State, tube: Tube, grains: Grains, settings: list[Setting], *, duration: float,
                  reference: Setting, **engine: float) -> dict[str, dict[str, object]]:
    """The energy balance of each setting over ~``duration`` s sampled at every step, with the
    quadrature floor (the balance of the reference trajectory sampled at the setting's spacing) and
    the dissipation error (its damping work against the reference's over the same interval, which
    is shorter than the chaos horizon, so the two runs still follow one another)."""
    ref_dt = reference[1]
    spans = {s: _steps(duration, s[1]) for s in settings}
    ref_n = max(n * _multiple(s[1], ref_dt) for s, n in spans.items())
    ref = _record(state, tube, grains, reference, ref_n, **engine).arrays()
    out: dict[str, dict[str, object]] = {"reference": energy_balance(ref, grains.mass, tube.gravity).as_dict()}
    for s, n in spans.items():
        k = _multiple(s[1], ref_dt)
        floor = energy_balance({name: arr[: n * k + 1: k] for name, arr in ref.items()}, grains.mass,
                               tube.gravity)
        exact = energy_balance({name: arr[: n * k + 1] for name, arr in ref.items()}, grains.mass, tube.gravity)
        bal = energy_balance(_record(state, tube, grains, s, n, **engine).arrays(), grains.mass, tube.gravity)
        out[key(s)] = {"integrator": s[0], "dt": s[1], "time_s": n * s[1], **bal.as_dict(),
                       "quadrature_floor": floor.relative_error,
                       "dissipation_error": abs(bal.damping_work - exact.damping_work) / abs(exact.damping_work)}
    return out


def observable_runs(states: list[State], tube: Tube, grains: Grains, settings: list[Setting], *,
                    counts: dict[str, int], duration: float, settle: float, sample_interval: float,
                    n_regions: int, n_blocks: int, workers: int = 1,
                    **engine: float) -> dict[str, list[Observables] | str]:
    """The observables of ``counts[key(s)]`` runs of ``duration`` s of each setting s, run r from
    ``states[r]`` (the first ``settle`` s of each dropped), on ``workers`` processes; a setting one
    of whose runs blows up gets the guard's message of its first such run instead."""
    tasks = []
    for s in settings:
        n = counts[key(s)]
        if n > len(states):
            raise ValueError(f"{key(s)} needs {n} warm states, got {len(states)}")
        tasks += [(state, s) for state in states[:n]]
    one = functools.partial(_observable_run, tube=tube, grains=grains, duration=duration, settle=settle,
                            sample_interval=sample_interval, n_regions=n_regions, n_blocks=n_blocks, engine=engine)
    results = iter(map_in_order(one, tasks, workers=workers))
    out: dict[str, list[Observables] | str] = {}
    for s in settings:
        runs = [next(results) for _ in range(counts[key(s)])]
        failed = [(r, msg) for r, msg in enumerate(runs) if isinstance(msg, str)]
        out[key(s)] = f"replica {failed[0][0]}: {failed[0][1]}" if failed else runs
    return out


def _observable_run(task: tuple[State, Setting], *, tube: Tube, grains: Grains, duration: float, settle: float,
                    sample_interval: float, n_regions: int, n_blocks: int, engine: dict[str, float]) -> Observables | str:
    """The observables of one run (one task of :func:`observable_runs`), or the guard's message."""
    state, (integrator, dt) = task
    try:
        tr = run(state, tube, grains, dt=dt, n_steps=_steps(duration, dt), integrator=integrator,
                 sample_every=max(1, int(round(sample_interval / dt))), **engine)
    except BlowUpError as exc:
        return str(exc)
    use = tr.times - tr.times[0] >= settle - 1e-12
    return observables(tr.times[use], tr.positions[use], tr.velocities[use], tube, n_regions=n_regions,
                       n_blocks=n_blocks)


def _pooled_getters(rhos: np.ndarray) -> dict[str, Callable[[list[Observables]], tuple[list[float], list[float], list[float]]]]:
    """Per observable: (values, errors, pooling weights) over a setting's replicas: equal weights for
    the mean velocity (equal-length runs), the sample numbers for j(rho)."""
    def velocity(runs: list[Observables]):
        return [o.mean_velocity for o in runs], [o.mean_velocity_err for o in runs], [1.0] * len(runs)

    def flux(rho: float):
        def get(runs: list[Observables]):
            v, e, n = zip(*(at_density(o.curve, rho) for o in runs))
            return list(v), list(e), [float(x) for x in n]
        return get

    return {"mean_velocity": velocity, **{f"j(rho={r:g})": flux(float(r)) for r in rhos}}


def bias_table(settings: list[Setting], obs: dict[str, list[Observables]], *, reference: Setting,
               min_samples: int, order: dict[str, float], run_length: float,
               production_length: float) -> dict[str, object]:
    """Pool each setting's replicas (:func:`kinwave.analysis.dt_bias.combine`), fit every observable over the settings
    (:func:`kinwave.analysis.dt_bias.fit_dt_bias`, each setting weighted by its own pooled error) and express each setting's
    bias, and its bound |bias| + 2 sigma, in units of sigma_stat, the statistical error of the
    scene's production run: the reference's pooled error times sqrt(its effective duration /
    ``production_length``), the effective duration being (replicas) x ``run_length`` (s of steady
    record per run; ``production_length`` that of the production run)."""
    scale = {key(s): math.sqrt(len(obs[key(s)]) * run_length / production_length) for s in settings}
    rhos = common_densities([[o.curve for o in obs[key(s)]] for s in settings], min_samples)
    rows: dict[str, dict] = {key(s): {"integrator": s[0], "dt": s[1], "replicas": len(obs[key(s)]),
                                      "effective_duration_s": len(obs[key(s)]) * run_length,
                                      "stat_scale": scale[key(s)], "value": {}, "bias": {},
                                      "bias_over_stat": {}} for s in settings}
    fits = {}
    for name, get in _pooled_getters(rhos).items():
        raw = {key(s): get(obs[key(s)]) for s in settings}
        pooled = {k: dt_bias.combine(v, e, w) for k, (v, e, w) in raw.items()}
        points = ([s[0] for s in settings], [s[1] for s in settings],
                  [pooled[key(s)][0] for s in settings], [pooled[key(s)][1] for s in settings])
        fit = dt_bias.fit_dt_bias(*points, order)
        stat = pooled[key(reference)][1] * scale[key(reference)]
        lines = {i: dt_bias.line_check(*points, order, i)
                 for i in fit.names
                 if sum(s[0] == i for s in settings) >= 3 and len(settings) >= len(fit.names) + 3}
        chi2, dof = map(sum, zip(*(dt_bias.scatter_chi2(v, e, pooled[k][0]) for k, (v, e, _) in raw.items())))
        per_run = [x * math.sqrt(run_length / production_length) for _, e, _ in raw.values() for x in e]
        fits[name] = {"limit": fit.limit, "limit_err": fit.limit_err, "slope": fit.slope,
                      "slope_err": fit.slope_err, "order": fit.order, "chi2_dof": fit.chi2_dof,
                      "dof": len(settings) - 1 - len(fit.names), "sigma_stat": stat,
                      # diagnostics: sigma_stat from every run, and the replicas' scatter against their errors
                      "sigma_stat_all_runs": float(np.sqrt(np.mean(np.square(per_run)))),
                      "replica_chi2_dof": chi2 / dof if dof else float("nan"), "replica_dof": dof,
                      "line_check": lines}
        for s in settings:
            k = key(s)
            b, e = fit.bias(s[0], s[1])
            rows[k]["value"][name] = {"value": pooled[k][0], "err": pooled[k][1]}
            rows[k]["bias"][name] = {"bias": b, "bias_err": e, "sigma_stat": stat,
                                     "point_over_stat": abs(b) / stat,
                                     "own_sigma_stat": pooled[k][1] * scale[k]}
            rows[k]["bias_over_stat"][name] = (abs(b) + 2 * e) / stat
    for r in rows.values():
        r["worst_observable"] = max(r["bias_over_stat"], key=r["bias_over_stat"].get)
        r["worst"] = r["bias_over_stat"][r["worst_observable"]]
        r["worst_point_observable"] = max(r["bias"], key=lambda n: r["bias"][n]["point_over_stat"])
        r["worst_point_over_stat"] = r["bias"][r["worst_point_observable"]]["point_over_stat"]
    checks = [(n, c) for n, f in fits.items() for c in f["line_check"].values()]
    worst_line = {i: max(((n, c) for n, c in checks if c["integrator"] == i), key=lambda x: abs(x[1]["z"]))
                  for i in {c["integrator"] for _, c in checks}}
    return {"fits": fits, "settings": rows, "compared_densities": rhos.tolist(),
            "line_check_worst": {i: {"observable": n, "z": c["z"], "chi2_dof": c["chi2_dof"]}
                                 for i, (n, c) in sorted(worst_line.items())}}


# --------------------------------------------------------------------------- the whole study
def _safe_choice(rows: list[dict], state: State, scene: Scene, conf: Mapping[str, Any]) -> dict | None:
    """The cheapest accepted row whose integrator still survives at stability_margin x its dt."""
    rec_conf = conf["recommendation"]

    def survives_margin(r: dict) -> bool:
        return survives(state, scene.tube, scene.grains, integrator=r["integrator"],
                        dt=r["dt"] * rec_conf["stability_margin"], duration=conf["stability"]["duration"],
                        max_overlap=scene.max_overlap)[0]

    r = dt_bias.recommend(rows, fraction=rec_conf["fraction"], accept=survives_margin)
    return None if r is None else {"key": r["key"], "integrator": r["integrator"], "dt": r["dt"],
                                   "worst_bias_over_stat": r["worst"], "worst_observable": r["worst_observable"]}


def study(scene: Scene, *, rho0: float, seed: int, integrator: str,
          conf: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Speed against error of the integrators on ``scene`` at ``rho0`` (seed ``seed``; the scene's
    production run uses ``integrator`` at ``scene.dt`` for ``scene.duration`` s), with the options of
    conf/md_speed_vs_error.yaml in ``conf`` (integrators, dts, warmup, stability, trajectory,
    energy, observables, cost, recommendation).

    Returns the result (everything the inputs determine: stability limits, the three error measures,
    the dt-bias fits and verdicts, the recommended setting per scene) and the measured costs (CPU and
    wall seconds per simulated second, which vary from run to run, and the per-step cost ratio they
    imply, the check of the cost model the recommendation ranks by: :func:`model_cost`)."""
    tube, grains = scene.tube, scene.grains
    engine = {"skin": scene.skin, "max_overlap": scene.max_overlap}
    integrators, dts = list(conf["integrators"]), conf["dts"]
    warm = float(conf["warmup"]["duration"])
    phases = Phases("md_speed_vs_error")
    state = scene.warmed(rho0, seed, integrator=integrator, duration=warm)
    phases.mark("warm-up")

    stab_s = conf["stability"]["duration"]
    stability = {i: stability_limit(state, tube, grains, integrator=i, dts=list(dts[i]), duration=stab_s,
                                    max_overlap=scene.max_overlap) for i in integrators}
    settings = [(i, float(dt)) for i in integrators for dt in dts[i]
                if stability[i]["largest_stable_dt"] is not None and dt <= stability[i]["largest_stable_dt"]]
    phases.mark("stability scan")

    t = conf["trajectory"]
    reference = (t["reference_integrator"], t["reference_dt"])
    divergence = measure_divergence(state, tube, grains, integrator=t["reference_integrator"],
                                    dt=t["divergence_dt"], duration=t["divergence_duration"],
                                    perturbation=t["perturbation"], ceiling=t["ceiling"], **engine)
    horizon_s = horizon(divergence["rate_per_s"], t["amplification"])
    phases.mark("divergence of two runs")
    traj = trajectory_deviations(state, tube, grains, settings, horizon_s=horizon_s, reference=reference, **engine)
    for r in traj.values():
        r["rms_deviation_over_radius"] = r["rms_deviation_cm"] / grains.radius
    phases.mark("trajectory deviations")
    energy = energy_errors(state, tube, grains, settings, duration=conf["energy"]["duration"], reference=reference,
                           **engine)
    phases.mark("energy balance")
    measured = {k: r for k, r in energy.items() if k != "reference"}
    order = {i: log_slope([r["dt"] for r in traj.values() if r["integrator"] == i],
                          [r["rms_deviation_cm"] for r in traj.values() if r["integrator"] == i]) for i in integrators}
    energy_order = {i: log_slope([r["dt"] for r in measured.values() if r["integrator"] == i],
                                 [r["relative_error"] for r in measured.values() if r["integrator"] == i])
                    for i in integrators}

    o = conf["observables"]
    obs_ref = (o["reference_integrator"], float(o["reference_dt"]))
    obs_settings = [obs_ref] + [s for s in settings if s != obs_ref
                                and energy[key(s)]["relative_error"] < o["asymptotic_energy_error"]]
    # run r of every setting starts from the warm state of seed `seed` + r (r = 0: `state`)
    counts = {key(s): replicas(s[1], o["replica_dt"]) for s in obs_settings}
    counts[key(obs_ref)] = max(counts[key(obs_ref)], o["reference_runs"])
    seeds = [int(seed) + r for r in range(max(counts.values()))]
    states = [state] + [scene.warmed(rho0, q, integrator=integrator, duration=warm) for q in seeds[1:]]
    phases.mark("warm-up of the other seeds")
    phases.start(f"observables: {sum(counts.values())} runs of {o['duration']:g} s on {o['workers']} processes")
    runs = observable_runs(states, tube, grains, obs_settings, counts=counts, duration=o["duration"],
                           settle=o["settle"], sample_interval=o["sample_interval"], n_regions=o["n_regions"],
                           n_blocks=o["n_blocks"], workers=o["workers"], **engine)
    phases.mark("observables")
    blown = {k: v for k, v in runs.items() if isinstance(v, str)}
    if key(obs_ref) in blown:
        raise RuntimeError(f"the observables' reference run blew up: {blown[key(obs_ref)]}")
    fitted = [s for s in obs_settings if key(s) not in blown]
    bias = bias_table(fitted, {k: v for k, v in runs.items() if k not in blown}, reference=obs_ref,
                      min_samples=o["min_samples"], order={i: o["bias_order"] for i in integrators},
                      run_length=o["duration"] - o["settle"], production_length=scene.duration - o["settle"])
    rec_conf = conf["recommendation"]
    for r in bias["settings"].values():
        r["seeds"] = seeds[: r["replicas"]]
        r["run_duration_s"] = o["duration"]
        r["verdict"] = dt_bias.verdict(r, fraction=rec_conf["fraction"])

    def timed(s: Setting) -> Callable[[], float]:
        n = _steps(conf["cost"]["duration"], s[1])
        return lambda: (run(state, tube, grains, dt=s[1], n_steps=n, integrator=s[0], sample_every=n,
                            keep=False, **engine), n * s[1])[1]

    measured_cost = interleaved_costs({key(s): timed(s) for s in [obs_ref] + settings}, conf["cost"]["repeats"])
    step_cost = {i: float(conf["cost"]["step_cost"][i]) for i in integrators}
    cost = {key(s): model_cost(s, step_cost) for s in [obs_ref] + settings}
    rows = [{"key": k, **r, "cost": cost[k]} for k, r in bias["settings"].items()]
    phases.mark("cost timing")

    recommendation: dict[str, Any] = {
        "fraction": rec_conf["fraction"], "stability_margin": rec_conf["stability_margin"],
        "rule": (f"cheapest setting ({COST_UNIT}: step_cost / dt) whose fitted |bias| + 2 sigma is below "
                 f"{rec_conf['fraction']} x the statistical error of the scene's {scene.duration:g} s production "
                 f"run for the mean velocity and every compared j(rho), and whose integrator survives "
                 f"{rec_conf['stability_margin']} x its dt for {stab_s:g} s from the scene's steady state"),
        "paper_scene": _safe_choice(rows, state, scene, conf), "sweep_scenes": {}}
    for other in rec_conf["sweep_rho0"]:
        if float(other) != float(rho0):  # the scene itself is `paper_scene`
            s_rho = scene.warmed(float(other), seed, integrator=integrator, duration=warm)
            recommendation["sweep_scenes"][f"rho0={float(other):g}"] = _safe_choice(rows, s_rho, scene, conf)
    phases.mark("recommendation (stability margin of each scene)")
    rec = recommendation["paper_scene"]
    chosen = None if rec is None else next(r for r in rows if r["key"] == rec["key"])
    # Resolution-limited: a cheaper setting than the choice fails only by its error bar (its point
    # estimate of |bias| is below the fraction), so more data could still change the choice. (The
    # reference has the smallest bias bound by construction; it is a genuine choice only when every
    # cheaper setting is biased by its point estimate alone.)
    unresolved = dt_bias.unresolved_cheaper(rows, chosen, fraction=rec_conf["fraction"])
    recommendation["resolution_limited"] = bool(unresolved)
    recommendation["unresolved_cheaper"] = unresolved
    recommendation["is_reference"] = rec is not None and rec["key"] == key(obs_ref)
    # Diagnostic, not part of the rule: the largest |z| of a dt^2 term added to each integrator's line
    recommendation["line_check"] = bias["line_check_worst"]
    cur = key((integrator, float(scene.dt)))
    row_cur = bias["settings"].get(cur)
    current = {"key": cur, "integrator": integrator, "dt": float(scene.dt),
               "matches_recommendation": rec is not None and rec["key"] == cur,
               "cost_over_recommended": cost[cur] / cost[rec["key"]] if rec is not None and cur in cost else None,
               "accepted": row_cur is not None and row_cur["verdict"] == "accepted",
               **({f: row_cur[f] for f in ("verdict", "worst", "worst_observable", "worst_point_over_stat",
                                           "worst_point_observable")} if row_cur is not None else {})}

    result = {
        "scene": {"rho0": rho0, "W": tube.width, "L": tube.length, "N": n_particles(tube, rho0), "seed": seed,
                  "warmup_s": warm},
        "stability": stability,
        "divergence": divergence, "horizon_s": horizon_s, "amplification": t["amplification"],
        "trajectory": traj, "trajectory_order": order,
        "energy": energy, "energy_order": energy_order,
        "observables": {"runs": {k: (v if isinstance(v, str) else {"seeds": seeds[: len(v)],
                                                                   "replicas": [x.as_dict() for x in v]})
                                 for k, v in runs.items()},
                        "replica_dt": o["replica_dt"], "seeds": seeds,
                        "stat_scale": bias["settings"][key(obs_ref)]["stat_scale"],
                        "blown_up": blown, "bias": bias,
                        "outside_asymptotic_range": sorted(k for k, r in measured.items()
                                                           if r["relative_error"] >= o["asymptotic_energy_error"])},
        "cost": {"unit": COST_UNIT, "step_cost": step_cost, "settings": cost},
        "recommendation": recommendation,
        "current_config": current,
    }
    timings = {"note": "medians of interleaved repeats on a machine that may be shared with other jobs",
               "cost": measured_cost, "step_cost_measured": measured_step_cost(measured_cost, settings + [obs_ref]),
               "step_cost_model": step_cost,
               "model_ranks_as_measured": ranks_alike(cost, {k: c["cpu_s_per_simulated_s"] for k, c in measured_cost.items()}),
               "phase_seconds": phases.seconds}
    return result, timings
