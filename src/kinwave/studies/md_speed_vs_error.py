"""Speed against error of the MD integrators on the paper's scene (issue 6).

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
    :func:`replicas` independent runs (warm states of different seeds), pooled by :func:`combine`.
    Their dependence on dt is fitted as O(dt) = O_0 + C_integrator dt^p (:func:`fit_dt_bias`), so
    the bias of a setting is measured against the dt -> 0 limit (the reference's own bias
    included), and compared with the statistical error the scene's production run has
    (:func:`bias_table`, :func:`recommend`).

Everything here is a function of arrays and states; the stage ``stages/md_speed_vs_error.py`` runs it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.analysis import fields as kfields
from kinwave.analysis import flux as kflux
from kinwave.md.engine import BlowUpError, run, steps_per
from kinwave.md.forces import contact, wall_forces
from kinwave.md.params import Grains, Tube
from kinwave.md.state import State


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


def combine(values: list[float], errors: list[float],
            weights: list[float] | None = None) -> tuple[float, float]:
    """Weighted mean sum(w v) / sum(w) of independent estimates (equal weights by default) and its
    standard error sqrt(sum(w^2 e^2)) / sum(w). Weights proportional to the sample numbers pool
    ratio estimators (j at one density) as one estimator over all the runs would."""
    v, e = np.asarray(values, dtype=np.float64), np.asarray(errors, dtype=np.float64)
    w = np.ones(len(v)) if weights is None else np.asarray(weights, dtype=np.float64)
    if len(v) < 1 or len(e) != len(v) or len(w) != len(v):
        raise ValueError(f"combine needs >= 1 value and as many errors and weights, got {len(v)}, {len(e)}, {len(w)}")
    if not (np.all(w >= 0) and w.sum() > 0):
        raise ValueError("combine needs weights >= 0 with a positive sum")
    return float(np.sum(w * v) / w.sum()), float(np.sqrt(np.sum(w * w * e * e)) / w.sum())


def scatter_chi2(values: list[float], errors: list[float], mean: float) -> tuple[float, int]:
    """sum ((v - mean) / e)^2 of independent estimates about their pooled mean, and its degrees of
    freedom n - 1: the check that the replicas of a setting scatter as their batch-means errors say
    (chi2/dof ~ 1)."""
    v, e = np.asarray(values, dtype=np.float64), np.asarray(errors, dtype=np.float64)
    return float(np.sum(((v - mean) / e) ** 2)), len(v) - 1


@dataclass(frozen=True)
class BiasFit:
    """O(dt) = limit + slope[integrator] dt^order[integrator], weighted least squares."""

    limit: float
    slope: dict[str, float]
    order: dict[str, float]
    cov: np.ndarray
    names: list[str]
    chi2_dof: float

    def bias(self, integrator: str, dt: float) -> tuple[float, float]:
        """The bias of a setting against the dt -> 0 limit and its standard error."""
        k = 1 + self.names.index(integrator)
        x = dt ** self.order[integrator]
        return self.slope[integrator] * x, float(math.sqrt(self.cov[k, k]) * x)

    @property
    def limit_err(self) -> float:
        return float(math.sqrt(self.cov[0, 0]))

    @property
    def slope_err(self) -> dict[str, float]:
        """The standard error of each integrator's slope C."""
        return {n: float(math.sqrt(self.cov[1 + i, 1 + i])) for i, n in enumerate(self.names)}


def _design(integrators: list[str], dts: list[float], values: list[float], errors: list[float],
            order: dict[str, float], extra: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    names = sorted(set(integrators))
    y, e = np.asarray(values, dtype=np.float64), np.asarray(errors, dtype=np.float64)
    if len(y) < len(names) + 2 + extra:
        raise ValueError(f"fit_dt_bias needs >= {len(names) + 2 + extra} settings, got {len(y)}")
    if not np.all(e > 0):
        raise ValueError("fit_dt_bias needs errors > 0")
    design = np.zeros((len(y), 1 + len(names) + extra))
    design[:, 0] = 1.0
    for r, (name, dt) in enumerate(zip(integrators, dts)):
        design[r, 1 + names.index(name)] = dt ** order[name]
    return design, y, e, names


def _wls(design: np.ndarray, y: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Weighted least squares: coefficients, covariance (scaled by chi2/dof when > 1), chi2/dof."""
    w = design / e[:, None]
    coef, *_ = np.linalg.lstsq(w, y / e, rcond=None)
    cov = np.linalg.inv(w.T @ w)
    chi2_dof = float(np.sum((w @ coef - y / e) ** 2)) / (len(y) - design.shape[1])
    return coef, cov * max(1.0, chi2_dof), chi2_dof


def fit_dt_bias(integrators: list[str], dts: list[float], values: list[float], errors: list[float],
                order: dict[str, float]) -> BiasFit:
    """Joint fit of one observable over all settings: a common dt -> 0 limit (both integrators
    solve the same equations) and a slope per integrator for the given orders. The covariance is
    scaled by chi2/dof when that exceeds 1."""
    design, y, e, names = _design(integrators, dts, values, errors, order, 0)
    coef, cov, chi2_dof = _wls(design, y, e)
    return BiasFit(float(coef[0]), {n: float(coef[1 + i]) for i, n in enumerate(names)},
                   dict(order), cov, names, chi2_dof)


def line_check(integrators: list[str], dts: list[float], values: list[float], errors: list[float],
               order: dict[str, float], integrator: str) -> dict[str, float]:
    """The fit of :func:`fit_dt_bias` with one more term D dt^(2 p) for ``integrator``: D, its
    error, z = D / error (|z| >~ 2: the data question the straight line over the fitted range), the
    chi2/dof, and that integrator's slope C under this model (what the straight line's C becomes
    if the curvature is real). A diagnostic: the recommendation uses the straight line."""
    design, y, e, names = _design(integrators, dts, values, errors, order, 1)
    for r, (name, dt) in enumerate(zip(integrators, dts)):
        if name == integrator:
            design[r, -1] = dt ** (2 * order[name])
    coef, cov, chi2_dof = _wls(design, y, e)
    k = 1 + names.index(integrator)
    return {"integrator": integrator, "D": float(coef[-1]), "D_err": float(math.sqrt(cov[-1, -1])),
            "z": float(coef[-1] / math.sqrt(cov[-1, -1])), "chi2_dof": chi2_dof,
            "slope": float(coef[k]), "slope_err": float(math.sqrt(cov[k, k]))}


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


# --------------------------------------------------------------------------- recommendation
def recommend(rows: list[dict[str, object]], *, fraction: float,
              accept: Callable[[dict[str, object]], bool] | None = None) -> dict[str, object] | None:
    """The cheapest row (``cost``: s per simulated s) whose ``worst`` bias bound over the
    observables, in units of their statistical error, is below ``fraction`` and which ``accept``
    (e.g. a stability check; tried cheapest first) admits; None if none is."""
    ok = sorted((r for r in rows if float(r["worst"]) < fraction),  # type: ignore[arg-type]
                key=lambda r: float(r["cost"]))  # type: ignore[arg-type]
    return next((r for r in ok if accept is None or accept(r)), None)


def verdict(row: dict[str, object], *, fraction: float) -> str:
    """"accepted" (bound ``worst`` below ``fraction``), "biased" (the point estimate alone,
    ``worst_point_over_stat``, is not below it: more data would not help) or "unresolved" (only
    the error bar fails it: more data could)."""
    if float(row["worst"]) < fraction:  # type: ignore[arg-type]
        return "accepted"
    return "biased" if float(row["worst_point_over_stat"]) >= fraction else "unresolved"  # type: ignore[arg-type]


def unresolved_cheaper(rows: list[dict[str, object]], chosen: dict[str, object] | None, *,
                       fraction: float) -> list[str]:
    """Keys of the rows cheaper than ``chosen`` (all rows if None) that are "unresolved"
    (:func:`verdict`), cheapest first: the recommendation is resolution-limited when there are any."""
    cheaper = [r for r in rows if chosen is None or float(r["cost"]) < float(chosen["cost"])]  # type: ignore[arg-type]
    return [str(r["key"]) for r in sorted(cheaper, key=lambda r: float(r["cost"]))  # type: ignore[arg-type]
            if verdict(r, fraction=fraction) == "unresolved"]

# --------------------------------------------------------------------------- the measurements
Setting = tuple[str, float]  # (integrator, dt)


def key(setting: Setting) -> str:
    """A setting's name in the outputs, e.g. ``verlet@5e-05``."""
    return f"{setting[0]}@{setting[1]:.6g}"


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
                    n_regions: int, n_blocks: int, **engine: float) -> dict[str, list[Observables] | str]:
    """The observables of ``counts[key(s)]`` runs of ``duration`` s of each setting s, run r from
    ``states[r]`` (the first ``settle`` s of each dropped); a setting one of whose runs blows up
    gets the guard's message instead."""
    out: dict[str, list[Observables] | str] = {}
    for s in settings:
        n = counts[key(s)]
        if n > len(states):
            raise ValueError(f"{key(s)} needs {n} warm states, got {len(states)}")
        every = max(1, int(round(sample_interval / s[1])))
        runs: list[Observables] = []
        for state in states[:n]:
            try:
                tr = run(state, tube, grains, dt=s[1], n_steps=_steps(duration, s[1]), integrator=s[0],
                         sample_every=every, **engine)
            except BlowUpError as exc:
                out[key(s)] = f"replica {len(runs)}: {exc}"
                break
            use = tr.times - tr.times[0] >= settle - 1e-12
            runs.append(observables(tr.times[use], tr.positions[use], tr.velocities[use], tube,
                                    n_regions=n_regions, n_blocks=n_blocks))
        else:
            out[key(s)] = runs
    return out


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
    """Pool each setting's replicas (:func:`combine`), fit every observable over the settings
    (:func:`fit_dt_bias`, each setting weighted by its own pooled error) and express each setting's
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
        pooled = {k: combine(v, e, w) for k, (v, e, w) in raw.items()}
        points = ([s[0] for s in settings], [s[1] for s in settings],
                  [pooled[key(s)][0] for s in settings], [pooled[key(s)][1] for s in settings])
        fit = fit_dt_bias(*points, order)
        stat = pooled[key(reference)][1] * scale[key(reference)]
        lines = {i: line_check(*points, order, i)
                 for i in fit.names
                 if sum(s[0] == i for s in settings) >= 3 and len(settings) >= len(fit.names) + 3}
        chi2, dof = map(sum, zip(*(scatter_chi2(v, e, pooled[k][0]) for k, (v, e, _) in raw.items())))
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
