"""How the measured wave velocity U(rho0) depends on what the paper leaves open (Lee & Leibig 1994,
paragraph after Eq. (3): "(10.0, -41 +- 2), (15.0, 5 +- 9), (18.7, 12 +- 11) and (22.5, 113.0 +- 4)").

Each variant changes the baseline scene (conf/md_run.yaml) in what it names, at the paper's four
densities:

1. the disc mass m (not given in the paper). In Eqs. (1a)-(1b) the damping is gamma m_e, so m enters
   only through k_n / m: a heavier disc has longer, deeper, more dissipative contacts;
2. readings of the stated model: both damping constants gamma_n, gamma_s scaled; the damping of a
   disc-disc contact on the disc mass m instead of the reduced mass m/2; the wall's effective mass
   m/2 or 2m instead of m; Gear-5's corrector coefficient c_0 = 3/16 (for forces of the position
   alone) instead of 3/20; the time step;
3. the integrator (the paper's fifth-order predictor-corrector ``gear5`` vs velocity ``verlet``);
4. the measurement window: the steady state (kinwave.analysis.steady) vs the pattern as it forms, in short
   windows from the uniform start;
5. the method: peak tracking of the space-time correlation (kinwave.analysis.waves) vs following the densest
   region along the tube, as a reader of Fig. 1 would (:func:`densest_track`).

Each run also gives its own mean flow velocity and its own j(rho), so the kinetic-wave relation
U = dj/drho (Eq. (3)) is checked inside every run. Per variant, :func:`paper_scale` asks whether the
paper's U is a uniform multiple of ours and whether the zero of U falls where the paper's does.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinwave import md
from kinwave.analysis import fields, flux, pooling, steady, waves
from kinwave.md import collision
from kinwave.md.scene import Scene
from kinwave.studies import shape_vs_scale
from kinwave.workers import map_in_order


def scaled_mass(grains: md.Grains, mass_factor: float) -> md.Grains:
    """The discs with their mass m scaled by ``mass_factor`` (> 0), all else as given."""
    if not mass_factor > 0:
        raise ValueError(f"mass_factor must be > 0, got {mass_factor}")
    return dataclasses.replace(grains, mass=grains.mass * mass_factor)


def variant_grains(grains: md.Grains, variant: dict[str, Any]) -> md.Grains:
    """The discs of a variant: mass x ``mass_factor``, gamma_n and gamma_s x ``gamma_factor``, the
    damping's effective mass m_e / m of a disc-disc (``pair_mass``) and a disc-wall contact
    (``wall_mass``); a key the variant leaves out keeps the baseline's value. The factors' ranges
    are checked where conf/wave_sensitivity.yaml's schema declares them."""
    g = scaled_mass(grains, variant["mass_factor"])
    gamma = variant.get("gamma_factor", 1.0)
    return dataclasses.replace(g, gamma_n=g.gamma_n * gamma, gamma_s=g.gamma_s * gamma,
                               pair_mass=variant.get("pair_mass", g.pair_mass),
                               wall_mass=variant.get("wall_mass", g.wall_mass))


def variant_scene(scene: Scene, variant: dict[str, Any]) -> Scene:
    """The scene of a variant: its discs (:func:`variant_grains`), its time step ``dt`` and Gear-5's
    ``gear_c0`` where it names them (the baseline's otherwise)."""
    return dataclasses.replace(scene, grains=variant_grains(scene.grains, variant),
                               dt=variant.get("dt", scene.dt), gear_c0=variant.get("gear_c0", scene.gear_c0))


def simulate(scene: Scene, rho0: float, seed: int, *, variant: dict[str, Any], n_regions: int,
             sample_interval: float) -> fields.Fields:
    """One MD run of a variant (:func:`variant_scene`, with its ``integrator``) from the seeded
    uniform start, binned into ``n_regions`` regions every ``sample_interval`` s
    (kinwave.analysis.fields.from_md_run)."""
    return fields.from_md_run(variant_scene(scene, variant), rho0, seed, integrator=variant["integrator"],
                              n_regions=n_regions, sample_interval=sample_interval)


def contacts(grains: md.Grains, variant: dict[str, Any], speeds: list[float]) -> list[dict[str, Any]]:
    """What a variant does to a head-on contact (Eq. (1a), the damped ODE of
    kinwave.md.collision, independent of the engine): restitution, duration and deepest overlap
    (over the radius), disc-disc and disc-wall, at each impact speed (cm s^-1)."""
    g = variant_grains(grains, variant)
    out = []
    for wall in (False, True):
        for v in speeds:
            c = collision.contact_ode(g, v, wall)
            out.append({"contact": "disc-wall" if wall else "disc-disc", "speed": v, "restitution": c.restitution,
                        "duration": c.duration, "max_overlap_over_radius": c.max_overlap / g.radius})
    return out


@dataclass(frozen=True)
class DensestTrack:
    """Speed of the densest region: ``U`` (cm s^-1), the slopes and durations of the followed
    segments, and the fraction of the record they cover."""

    U: float
    segment_U: np.ndarray
    segment_duration: np.ndarray
    coverage: float


def densest_track(density: np.ndarray, dt: float, region_length: float, *, smooth: int, max_step: float,
                  min_duration: float) -> DensestTrack:
    """Follow the densest region along the tube, as one follows a dark band in Fig. 1.

    At each sample the density is smoothed by a periodic running mean over ``smooth`` regions (odd)
    and the position of its maximum is refined below one region by a parabola through the maximum
    and its neighbours. Successive positions (unwrapped across the periodic seam) belong to the same
    band while they move by at most ``max_step`` regions per sample; a larger move means another
    region has become the densest, and a new segment starts. U is the duration-weighted mean slope
    of the segments lasting at least ``min_duration`` s (a least-squares line each).
    """
    d = np.asarray(density, dtype=np.float64)
    if d.ndim != 2 or d.shape[1] < 3:
        raise ValueError(f"density must have shape (T, n_regions >= 3), got {d.shape}")
    if smooth < 1 or smooth % 2 == 0 or smooth > d.shape[1]:
        raise ValueError(f"smooth must be an odd number of regions in 1..{d.shape[1]}, got {smooth}")
    if not 0 < max_step < d.shape[1] / 2:
        raise ValueError(f"max_step must be in (0, {d.shape[1] / 2}) regions per sample, got {max_step}")
    if not min_duration >= 2 * dt:
        raise ValueError(f"min_duration must be >= 2 samples ({2 * dt} s), got {min_duration}")
    n = d.shape[1]
    half = smooth // 2
    s = sum(np.roll(d, k, axis=1) for k in range(-half, half + 1)) / smooth
    pos = np.array([waves.peak_position(row)[0] for row in s])
    step = (np.diff(pos) + n / 2) % n - n / 2
    breaks = np.flatnonzero(np.abs(step) > max_step) + 1
    slopes, durations = [], []
    for seg_start, seg_end in zip(np.r_[0, breaks], np.r_[breaks, len(pos)]):
        if (seg_end - seg_start - 1) * dt < min_duration:
            continue
        y = pos[seg_start] + np.r_[0.0, np.cumsum(step[seg_start:seg_end - 1])]
        t = np.arange(seg_end - seg_start) * dt
        slopes.append(np.polyfit(t, y * region_length, 1)[0])
        durations.append(t[-1])
    if not slopes:
        raise ValueError(f"no densest-region segment lasts min_duration={min_duration} s")
    sl, du = np.array(slopes), np.array(durations)
    return DensestTrack(float(np.sum(sl * du) / du.sum()), sl, du, float(du.sum() / ((len(pos) - 1) * dt)))


def _densest_or_none(density: np.ndarray, dt: float, region_length: float,
                     densest: dict[str, Any]) -> DensestTrack | None:
    """:func:`densest_track`, or None where no band lasts ``min_duration`` (a weak or forming
    pattern: that block's densest-region U is then NaN, reported as n/a)."""
    try:
        return densest_track(density, dt, region_length, **densest)
    except ValueError as exc:
        if "no densest-region segment" not in str(exc):
            raise
        return None


def _peak_or_nan(density: np.ndarray, dt: float, region_length: float, max_lag: float,
                 min_correlation: float) -> float:
    """U of the correlation peak (kinwave.analysis.waves.track_peak), or NaN where the peak fades
    below ``min_correlation`` within two lags (no pattern to follow in that block or window)."""
    try:
        return waves.track_peak(density, dt, region_length, max_lag=max_lag, min_correlation=min_correlation).U
    except ValueError as exc:
        if "fell below min_correlation" not in str(exc):
            raise
        return float("nan")


def _blockwise(values: list[float]) -> dict[str, Any]:
    """Mean and error of the finite block estimates (NaN: that block had no pattern to follow)."""
    finite = np.asarray([v for v in values if np.isfinite(v)])
    mean, err = waves.mean_and_error(finite) if len(finite) >= 2 else (np.nan, np.nan)
    return {"U": float(mean), "U_err": float(err), "U_blocks": [float(v) for v in finite]}


def measure_run(f: fields.Fields, rho0: float, *, steady_cfg: dict[str, Any], n_blocks: int, max_lag: float,
                min_correlation: float, densest: dict[str, Any], transient_windows: list[list[float]],
                transient_max_lag: float, flux_n_blocks: int, half_width: float,
                min_samples: int) -> dict[str, Any]:
    """Everything one run says: U by both methods in the steady state (per block), U in the early
    windows from the start, the mean flow velocity, and dj/drho at rho0 from the run's own j(rho)."""
    state, kept = steady.steady_part(f, **steady_cfg)
    dt, rl = kept.sample_interval, kept.region_length
    corr, dens, cover = [], [], []
    for sl in waves.blocks(len(kept.times), n_blocks):
        corr.append(_peak_or_nan(kept.density[sl], dt, rl, max_lag, min_correlation))
        track = _densest_or_none(kept.density[sl], dt, rl, densest)
        dens.append(float("nan") if track is None else track.U)
        cover.append(0.0 if track is None else track.coverage)
    transient = []
    for t0, t1 in transient_windows:
        w = f.window(t0, t1)
        u_corr = _peak_or_nan(w.density, dt, rl, transient_max_lag, min_correlation)
        track = _densest_or_none(w.density, dt, rl, densest)
        u_dens = float("nan") if track is None else track.U
        transient.append({"window": [t0, t1], "U_correlation": u_corr, "U_densest": u_dens,
                          "v_mean": float(w.centre_of_mass_velocity().mean())})
    v = kept.centre_of_mass_velocity()
    v_mean, v_err = flux.batch_means_ratio(v, np.ones(len(v)), n_blocks)
    curve = flux.flux_density(kept, n_blocks=flux_n_blocks)
    slope, slope_err = pooling.slope_or_nan(curve, rho0, half_width, min_samples)
    correlation = _blockwise(corr)
    return {"steady_state": state.as_dict(), "correlation": correlation,
            "densest": {**_blockwise(dens), "coverage": float(np.mean(cover))},
            "transient": transient, "v_mean": float(v_mean), "v_mean_err": float(v_err),
            "slope": slope, "slope_err": slope_err,
            "kinetic_z": float((correlation["U"] - slope) / np.hypot(correlation["U_err"], slope_err)),
            "flux": curve.as_dict()}


def _pooled_or_nan(estimates: list[dict[str, Any]]) -> dict[str, float]:
    """kinwave.analysis.pooling.pooled_speed, NaN with fewer than two finite (seed, block) estimates."""
    if sum(len(e["U_blocks"]) for e in estimates) < 2:
        return {"U": float("nan"), "U_err": float("nan")}
    return pooling.pooled_speed(estimates)


def pool_point(runs: list[dict[str, Any]], rho0: float, *, half_width: float, min_samples: int) -> dict[str, Any]:
    """One (variant, rho0) point from its seeds: U by both methods from all (seed, block) estimates,
    the mean flow velocity (seed mean, error from the per-seed errors), dj/drho from the pooled
    j(rho), and the early-window speeds (mean and seed-to-seed error)."""
    corr, dens = (_pooled_or_nan([r[k] for r in runs]) for k in ("correlation", "densest"))
    v = np.array([r["v_mean"] for r in runs])
    v_err = np.array([r["v_mean_err"] for r in runs])
    curve = pooling.pool_curves([r["flux"] for r in runs])
    slope, slope_err = pooling.slope_or_nan(curve, rho0, half_width, min_samples)
    transient = []
    for k, win in enumerate(runs[0]["transient"]):
        row: dict[str, Any] = {"window": win["window"]}
        for key in ("U_correlation", "U_densest", "v_mean"):
            m, e = waves.mean_and_error(np.array([r["transient"][k][key] for r in runs]))
            row[key], row[key + "_err"] = float(m), float(e)
        transient.append(row)
    return {"U": corr["U"], "U_err": corr["U_err"], "U_densest": dens["U"], "U_densest_err": dens["U_err"],
            "densest_coverage": float(np.mean([r["densest"]["coverage"] for r in runs])),
            "v_mean": float(v.mean()), "v_mean_err": float(np.sqrt(np.sum(v_err**2)) / len(v)),
            "slope": slope, "slope_err": slope_err,
            "kinetic_z": float((corr["U"] - slope) / np.hypot(corr["U_err"], slope_err)),
            "run_kinetic_z": [r["kinetic_z"] for r in runs],
            "steady_state_times": [r["steady_state"]["time"] for r in runs],
            "transient": transient}


def paper_scale(points: dict[str, dict[str, Any]], paper_u: dict[str, list[float]], *, factor: float,
                sigma: float) -> dict[str, Any]:
    """Is the paper's U ``factor`` times ours, uniformly, with the zero of U where the paper's is?

    ``ratios``: s = U_paper / U at each rho0 (errors propagated from both). ``fit``: over the
    densities with a finite U (``fitted``), the one factor s of U_paper = s U (kinwave.studies.shape_vs_scale.scale_fit) with ``s_err_scaled`` = s_err x
    sqrt(chi2/dof) where chi2/dof > 1, and each point's residual z = (U_paper - s U) / combined
    error. ``zero``/``paper_zero``: where U rises through zero, ours and the paper's
    (:func:`kinwave.studies.shape_vs_scale.zero_crossing`).
    Verdicts, each by one rule, agreement within ``sigma`` combined errors: ``uniform`` (every
    residual), ``times_factor`` (s against ``factor``), ``zero_agrees``; ``explains`` all three."""
    ratios = {}
    for key, p in points.items():
        up, ue = paper_u[key]
        s = up / p["U"]
        ratios[key] = {"s": s, "s_err": abs(s) * float(np.hypot(ue / up, p["U_err"] / p["U"]))}
    ours = {k: (p["U"], p["U_err"]) for k, p in points.items() if np.isfinite(p["U"]) and np.isfinite(p["U_err"])}
    paper = {k: tuple(paper_u[k]) for k in ours}
    out: dict[str, Any] = {"ratios": ratios, "fitted": list(ours)}
    if len(ours) >= 2:
        fit = shape_vs_scale.scale_fit([paper[k] for k in ours], [ours[k] for k in ours])
        fit["s_err_scaled"] = fit["s_err"] * float(np.sqrt(max(1.0, fit["chi2_dof"])))
        fit["residual_z"] = {k: float((paper[k][0] - fit["s"] * ours[k][0])
                                      / np.hypot(paper[k][1], fit["s"] * ours[k][1])) for k in ours}
        out["fit"] = fit
        out["uniform"] = bool(max(abs(z) for z in fit["residual_z"].values()) <= sigma)
        out["times_factor_z"] = float((fit["s"] - factor) / fit["s_err_scaled"])
        out["times_factor"] = bool(abs(out["times_factor_z"]) <= sigma)
    zero, zero_err = shape_vs_scale.zero_crossing(ours)
    paper_zero, paper_zero_err = shape_vs_scale.zero_crossing(paper)
    out.update({"zero": zero, "zero_err": zero_err, "paper_zero": paper_zero, "paper_zero_err": paper_zero_err})
    out["zero_z"] = float((zero - paper_zero) / np.hypot(zero_err, paper_zero_err))
    out["zero_agrees"] = bool(abs(out["zero_z"]) <= sigma)
    out["explains"] = bool(out.get("uniform", False) and out.get("times_factor", False) and out["zero_agrees"])
    return out


def study(scene: Scene, conf: dict[str, Any], paper: list[list[float]]) -> dict[str, Any]:
    """U(rho0), v_mean and dj/drho at each of ``conf["rho0s"]`` for every variant of
    ``conf["variants"]`` (mass_factor, integrator), ``conf["seeds"]`` runs of ``scene`` each, measured
    in the steady state and in the early windows, against the paper's (rho0, U, U_err) rows ``paper``;
    with the factor U_paper / U per variant (:func:`paper_scale`, against ``conf["scale"]["factor"]``
    by the verdict rule ``conf["verdict"]["agreement_sigma"]``) and what the variant does to a contact.
    ``conf``: the options of conf/wave_sensitivity.yaml (fields, steady, waves, densest,
    transient_windows, transient_max_lag, flux_n_blocks, slope, contact_speeds, workers: the runs are
    spread over that many processes, with the same numbers as on one)."""
    paper_u = {f"{float(r):.1f}": [float(u), float(e)] for r, u, e in paper}
    keys = [f"{float(r):.1f}" for r in conf["rho0s"]]
    missing = [k for k in keys if k not in paper_u]
    if missing:
        raise ValueError(f"rho0s={list(conf['rho0s'])}: the paper gives no U at rho0 = {missing} "
                         f"(it does at {sorted(paper_u)})")
    wv, slope = conf["waves"], conf["slope"]
    measure = dict(steady_cfg=dict(conf["steady"]), n_blocks=wv["n_blocks"], max_lag=wv["max_lag"],
                   min_correlation=wv["min_correlation"], densest=dict(conf["densest"]),
                   transient_windows=[list(w) for w in conf["transient_windows"]],
                   transient_max_lag=conf["transient_max_lag"], flux_n_blocks=conf["flux_n_blocks"], **slope)
    result: dict[str, Any] = {"seeds": list(conf["seeds"]), "duration": scene.duration,
                              "factor": conf["scale"]["factor"], "agreement_sigma": conf["verdict"]["agreement_sigma"],
                              "paper_U": {k: paper_u[k] for k in keys}, "variants": {}, "runs": {},
                              "contacts": {}, "paper_scale": {}}
    tasks = [(dict(var), float(rho0), int(seed))
             for var in conf["variants"].values() for rho0 in conf["rho0s"] for seed in conf["seeds"]]
    one = functools.partial(_measured_run, scene=scene, fields_cfg=dict(conf["fields"]), measure=measure)
    measured = iter(map_in_order(one, tasks, workers=conf.get("workers", 1)))
    for name, var in conf["variants"].items():
        result["variants"][name], result["runs"][name] = {}, {}
        for rho0, key in zip(conf["rho0s"], keys):
            runs = [next(measured) for _ in conf["seeds"]]
            result["runs"][name][key] = runs
            result["variants"][name][key] = pool_point(runs, float(rho0), **slope)
        result["paper_scale"][name] = paper_scale(result["variants"][name], result["paper_U"],
                                                  factor=conf["scale"]["factor"],
                                                  sigma=conf["verdict"]["agreement_sigma"])
        result["contacts"][name] = contacts(scene.grains, dict(var), list(conf["contact_speeds"]))
    return result


def _measured_run(task: tuple[dict[str, Any], float, int], *, scene: Scene, fields_cfg: dict[str, Any],
                  measure: dict[str, Any]) -> dict[str, Any]:
    """One run of :func:`study` (variant, rho0, seed), simulated and measured."""
    variant, rho0, seed = task
    return measure_run(simulate(scene, rho0, seed, variant=variant, **fields_cfg), rho0, **measure)


def as_printed(f: fields.Fields, *, stride: int, time_factor: float, velocity_factor: float,
               strips: int) -> fields.Fields:
    """Fig. 1's fields as the paper would print them under a bookkeeping hypothesis: every
    ``stride``-th frame, its time x ``time_factor`` and every velocity x ``velocity_factor``, the
    first ``strips`` frames. A time-base slip (frames 10 ms apart labelled 5 ms): stride 2, time x 1/2,
    velocities as measured (the MD's own clock); a clock at half its label: stride 2, time x 1/2,
    velocity x 2. Either doubles the apparent band speed; only the second doubles v and j. The
    ranges (``stride`` >= 1, factors > 0, ``strips`` >= 2) are checked where conf/scale_hypotheses.yaml's
    schema declares them; what this checks is that the fields hold enough frames."""
    keep = slice(0, stride * strips, stride)
    if len(f.times[keep]) < strips:
        raise ValueError(f"the fields hold {len(f.times)} frames, {stride * strips} needed for {strips} strips")
    return dataclasses.replace(f, times=(f.times[keep] - f.times[0]) * time_factor, counts=f.counts[keep],
                               velocity=f.velocity[keep] * velocity_factor)


def flux_as_printed(curve: dict[str, list[float]], velocity_factor: float) -> dict[str, list[float]]:
    """Fig. 2's j(rho) under a hypothesis that multiplies every velocity by ``velocity_factor``
    (j = rho v: j and its error scale alike; rho and the sample counts do not; a point without an
    error, too few samples for one, keeps none)."""
    return {**curve, "j": [j * velocity_factor for j in curve["j"]],
            "j_err": [None if e is None else e * velocity_factor for e in curve["j_err"]]}
