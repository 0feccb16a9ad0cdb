"""Does Eq. (3) of Lee & Leibig (1994), U(rho_o) = dj/drho at rho_o, hold in the MD, and at what
scale? The matrix tube length L x region size Delta x background density rho0.

Kinetic-wave theory is a long-wave theory: the paper's tube is L = 15 cm (75 diameters) binned in
regions of Delta = 1 cm (5 diameters). For every (L, rho0) we run seeded MD from the uniform start
(a longer tube needs fewer seeds: the same number of discs x seconds per L), detect the steady
state, and bin the same runs at every Delta (binning costs nothing beside the MD). At each
(L, Delta, rho0) we measure

- U: the correlation-peak speed of the density pattern (kinwave.analysis.waves), mean and error over
  the (seed, block) estimates;
- vbar, the mean velocity, and dj/drho at rho0 by four estimators: the conditional j(rho) =
  rho <v | rho> of the paper and kinwave.analysis.flux (local quadratic of the seeds' pooled curve,
  batch-means errors), and three that counting noise does not bias (kinwave.analysis.kinetic_limit:
  errors in variables with the split-half noise variance, a time-lagged instrument, and the slope of
  the homogeneous flux J(rho0) = rho0 vbar(rho0) across the runs of one L, which has no noise at all);
- the counting-noise variance (split-half and binomial) against the measured variance of rho;
- z = (U - dj/drho) / sigma for each estimator, and U / (dj/drho);
- the collapse chi2/dof of the j(rho) of all rho0 onto one curve, conditional and calibrated.

The runs go to a process pool (longest first); each run is seeded from the config. The result also
sets our U(rho0) against the paper's (kinwave.studies.shape_vs_scale); its text is rendered by
kinwave.render.kinetic_limit_figures.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from kinwave.analysis import fields, flux, pooling, steady, waves
from kinwave.analysis import kinetic_limit as kl
from kinwave.md.scene import Scene
from kinwave.studies import shape_vs_scale
from kinwave.workers import check_workers, map_in_order

ESTIMATORS = ("conditional", "eiv", "iv", "background")


def tasks(lengths: Sequence[float], rho0s: Sequence[float], seeds_per_length: Mapping[Any, int],
          base_seed: int) -> list[tuple[float, float, int]]:
    """Every (L, rho0, seed) run, the most expensive (most discs) first so that the pool ends together."""
    out = []
    for length in lengths:
        n_seeds = int(seeds_per_length[length])
        if n_seeds < 1:
            raise ValueError(f"seeds_per_length[{length}] must be >= 1, got {n_seeds}")
        out += [(float(length), float(r), base_seed + s) for r in rho0s for s in range(n_seeds)]
    return sorted(out, key=lambda t: -t[0] * t[1])


def n_regions_for(length: float, region_size: float) -> int:
    """The number of equal regions closest to ``region_size`` (>= 3: a wave needs three to be tracked)."""
    n = int(round(length / region_size))
    if n < 3:
        raise ValueError(f"region size {region_size} cm gives {n} < 3 regions in a tube of L = {length} cm")
    return n


def measure_run(scene: Scene, rho0: float, seed: int, *, integrator: str, region_sizes: Sequence[float],
                sample_interval: float, steady_cfg: Mapping[str, Any], waves_cfg: Mapping[str, Any],
                n_blocks: int, flux_n_blocks: int, iv_crossings: float, iv_scan_lags: Sequence[int]) -> dict[str, Any]:
    """One run at ``rho0`` (``seed``) of ``scene``, measured at every region size after its steady start."""
    traj = scene.run(rho0, seed, integrator=integrator)
    length, width = scene.tube.length, scene.tube.width

    def binned(n: int) -> fields.Fields:
        return fields.from_trajectory(traj.times, traj.positions, traj.velocities, length=length, width=width,
                                      n_regions=n, sample_interval=sample_interval)

    out: dict[str, Any] = {"L": length, "W": width, "rho0": rho0, "seed": seed, "N": int(traj.positions.shape[1]),
                           "by_region_size": {}}
    try:
        state, _ = steady.steady_part(binned(n_regions_for(length, 1.0)), **steady_cfg)
    except steady.SteadyStateNotReached as exc:  # reported, and the run left out of the pooled rows
        return {**out, "steady_state_time": None, "not_steady": str(exc)}
    out["steady_state_time"] = state.time
    for size in region_sizes:
        n = n_regions_for(length, size)
        half = binned(2 * n).window(state.time)
        rf = kl.from_half_binned(half.counts, half.velocity, length=length, width=width)
        coarse = fields.Fields(half.times, rf.counts, np.where(rf.counts > 0, rf.flux / np.maximum(rf.density, 1e-300),
                                                                 np.nan), length, width)
        dt = half.sample_interval
        vbar = float(rf.flux.sum() / rf.density.sum())
        lag = max(1, math.ceil(iv_crossings * rf.region_length / abs(vbar) / dt))
        blocks = waves.blocks(len(half.times), n_blocks)
        speeds = waves.measure_blocks(coarse.density, dt, length, n_blocks=n_blocks, **waves_cfg)
        out["by_region_size"][str(size)] = {
            "n_regions": n, "region_length": rf.region_length, "iv_lag": lag * dt,
            "U_blocks": speeds.U.tolist(), "mode_U_blocks": speeds.mode_U.tolist(),
            "moments": [kl.moments(dataclasses.replace(rf, half_counts=rf.half_counts[b], half_vsum=rf.half_vsum[b]),
                                   lag=lag, modes=list(waves_cfg["modes"])).tolist() for b in blocks],
            "iv_scan": [kl.lag_moments(dataclasses.replace(rf, half_counts=rf.half_counts[b], half_vsum=rf.half_vsum[b]),
                                       iv_scan_lags).tolist() for b in blocks],
            "flux": flux.flux_density(coarse, n_blocks=flux_n_blocks).as_dict(),
        }
    return out


def _run_task(args: tuple[dict[str, Any], float, float, int, dict[str, Any]]) -> dict[str, Any]:
    md_conf, length, rho0, seed, measure = args
    conf = {**md_conf, "tube": {**md_conf["tube"], "length": length}}
    return measure_run(Scene.from_config(conf), rho0, seed, **measure)


def run_matrix(md_conf: Mapping[str, Any], run_tasks: Sequence[tuple[float, float, int]], *, workers: int,
               measure: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Every run of ``run_tasks`` on a pool of ``workers`` processes (1: in this process)."""
    check_workers(workers)
    args = [(dict(md_conf), L, r, s, dict(measure)) for L, r, s in run_tasks]
    return map_in_order(_run_task, args, workers=workers)


def _z(u: tuple[float, float], s: tuple[float, float]) -> tuple[float, float]:
    z = (u[0] - s[0]) / math.hypot(u[1], s[1])
    return float(z), float(u[0] / s[0])


def instrument_scan(units: np.ndarray, scan: np.ndarray, lags: Sequence[int], *, n_modes: int, region_length: float,
                    length: float, min_instrument: float) -> dict[str, Any]:
    """The instrument slope at every lag of ``lags`` (samples) with its jackknife error over the units
    (``scan``: per unit, the :func:`kinwave.analysis.kinetic_limit.lag_moments` of each lag), and the
    spread (max - min) over the lags where it is strong (correlation >= ``min_instrument``): with no
    plateau in the lag, half that spread is the instrument's systematic."""
    slopes, errs, corr = [], [], []
    for i in range(len(lags)):
        est = kl.jackknife(np.array([kl.with_lag(u, s[i]) for u, s in zip(units, scan)]),
                           lambda x: kl.estimates(x, n_modes=n_modes, region_length=region_length, length=length))
        slopes.append(est["slope_iv"][0])
        errs.append(est["slope_iv"][1])
        corr.append(est["iv_correlation"][0])
    strong = [v for v, c in zip(slopes, corr) if c >= min_instrument]
    return {"iv_scan_lags": [int(x) for x in lags], "iv_scan_slope": slopes, "iv_scan_err": errs,
            "iv_scan_correlation": corr,
            "iv_lag_spread": float(max(strong) - min(strong)) if len(strong) > 1 else float("nan")}


def pool_point(runs: list[dict[str, Any]], size: str, *, modes: Sequence[int], half_width: float,
               half_width_steps: float, min_samples: int, min_reliability: float,
               min_instrument: float, iv_scan_lags: Sequence[int]) -> dict[str, Any]:
    """One row of the matrix (one L, Delta, rho0) from its seeds' runs (no background slope yet).

    The errors-in-variables slope is left out (NaN) where the noise leaves a reliability
    1 - sigma_e^2/Var(rho) below ``min_reliability`` (the correction would divide by it), the
    instrument's where its correlation with the density, Cov(rho(t), rho(t+tau))/Var(rho), is below
    ``min_instrument`` (a weak instrument: the ratio's error is no longer Gaussian). The instrument's
    error includes half its spread over the lags of ``iv_scan_lags`` (its systematic)."""
    meas = [r["by_region_size"][size] for r in runs]
    L, rho0, width = runs[0]["L"], runs[0]["rho0"], runs[0]["W"]
    region_length = meas[0]["region_length"]
    u, u_err = waves.mean_and_error(np.concatenate([m["U_blocks"] for m in meas]))
    mode_u, mode_err = waves.mean_and_error(np.concatenate([m["mode_U_blocks"] for m in meas], axis=0))
    units = np.array([b for m in meas for b in m["moments"]])
    scan = instrument_scan(units, np.array([b for m in meas for b in m["iv_scan"]]), iv_scan_lags,
                           n_modes=len(modes), region_length=region_length, length=L, min_instrument=min_instrument)
    est = kl.jackknife(units, lambda x: kl.estimates(x, n_modes=len(modes), region_length=region_length, length=L))
    curve = pooling.pool_curves([m["flux"] for m in meas])
    step = 1.0 / (region_length * width)
    s_cond = pooling.slope_or_nan(curve, rho0, max(half_width, half_width_steps * step), min_samples)
    row: dict[str, Any] = {
        "L": L, "W": width, "region_size": region_length, "rho0": rho0, "N": runs[0]["N"], "seeds": len(runs),
        "U": float(u), "U_err": float(u_err),
        "v_mean": est["v_mean"][0], "v_mean_err": est["v_mean"][1],
        "djdrho_conditional": s_cond[0], "djdrho_conditional_err": s_cond[1],
        "djdrho_ols": est["slope_ols"][0], "djdrho_ols_err": est["slope_ols"][1],
        "djdrho_eiv": est["slope_eiv"][0], "djdrho_eiv_err": est["slope_eiv"][1],
        "djdrho_iv": est["slope_iv"][0],
        "djdrho_iv_err": math.hypot(est["slope_iv"][1], 0.5 * np.nan_to_num(scan["iv_lag_spread"])),
        "djdrho_iv_stat_err": est["slope_iv"][1], **scan,
        "iv_lag": float(np.mean([m["iv_lag"] for m in meas])), "iv_correlation": est["iv_correlation"][0],
        "var_rho": est["var_rho"][0], "noise_var": est["noise_var"][0], "noise_var_err": est["noise_var"][1],
        "binomial_var": kl.binomial_variance(rho0, region_length, L, width),
        "lambda_noise": est["lambda_noise"][0], "lambda_noise_err": est["lambda_noise"][1],
        "steady_state_time_max": max(r["steady_state_time"] for r in runs),
    }
    for i, m in enumerate(modes):
        row[f"mode{m}_U"], row[f"mode{m}_U_err"] = float(mode_u[i]), float(mode_err[i])
        row[f"mode{m}_ratio"], row[f"mode{m}_ratio_err"] = est[f"mode_ratio_{i}"]
        row[f"mode{m}_ratio_corrected"], row[f"mode{m}_ratio_corrected_err"] = est[f"mode_ratio_corrected_{i}"]
        row[f"mode{m}_lambda"] = est[f"mode_lambda_{i}"][0]
    # the dilution the data show, (s_cond - vbar) / (U - vbar), beside the one the noise predicts
    if not row["lambda_noise"] >= min_reliability:
        row["djdrho_eiv"], row["djdrho_eiv_err"] = float("nan"), float("nan")
    if not row["iv_correlation"] >= min_instrument:
        row["djdrho_iv"], row["djdrho_iv_err"] = float("nan"), float("nan")
    row["lambda_measured"] = float((s_cond[0] - row["v_mean"]) / (u - row["v_mean"]))
    row["lambda_measured_ols"] = float((row["djdrho_ols"] - row["v_mean"]) / (u - row["v_mean"]))
    row["curve"] = curve.as_dict()
    return row


def add_background(rows: list[dict[str, Any]]) -> None:
    """dj/drho of the homogeneous flux J(rho0) = rho0 vbar across the rho0 of each (L, Delta), in place;
    then z and U/(dj/drho) of every estimator."""
    for key in {(r["L"], r["region_size"]) for r in rows}:
        group = sorted((r for r in rows if (r["L"], r["region_size"]) == key), key=lambda r: r["rho0"])
        # J = N vbar / (W L): the run's exact mean density N/(W L), not the nominal rho0
        dens = [r["N"] / (r["L"] * r["W"]) for r in group]
        J = [d * r["v_mean"] for d, r in zip(dens, group)]
        J_err = [d * r["v_mean_err"] for d, r in zip(dens, group)]
        for r, d in zip(group, dens):
            if len(group) >= 3:
                r["djdrho_background"], r["djdrho_background_err"] = kl.background_slope(dens, J, J_err, d)
            else:
                r["djdrho_background"], r["djdrho_background_err"] = float("nan"), float("nan")
    for r in rows:
        for e in ESTIMATORS:
            s = (r[f"djdrho_{e}"], r[f"djdrho_{e}_err"])
            r[f"z_{e}"], r[f"U_over_{e}"] = _z((r["U"], r["U_err"]), s) if np.isfinite(s[0]) else (float("nan"),) * 2


def collapse(rows: list[dict[str, Any]], *, half_width: float, min_samples: int, degree: int) -> list[dict[str, Any]]:
    """Per (L, Delta): chi2/dof of one polynomial through the conditional j(rho) of all rho0 (points
    within ``half_width`` of each rho0), and through the same points calibrated for the measured noise."""
    out = []
    for key in sorted({(r["L"], r["region_size"]) for r in rows}):
        raw, cal = [], []
        for r in (x for x in rows if (x["L"], x["region_size"]) == key):
            c = flux.FluxCurve.from_dict(r["curve"])
            use = (c.n >= min_samples) & np.isfinite(c.j_err) & (c.j_err > 0) & (np.abs(c.rho - r["rho0"]) <= half_width)
            if use.sum() == 0 or not 0 < r["lambda_noise"] <= 1:
                continue
            raw.append((c.rho[use], c.j[use], c.j_err[use]))
            rho_hat, j_hat = kl.calibrated_curve(c.rho[use], c.j[use], r["rho0"], r["lambda_noise"])
            cal.append((rho_hat, j_hat, c.j_err[use] * rho_hat / c.rho[use]))
        item: dict[str, Any] = {"L": key[0], "region_size": key[1], "curves": len(raw)}
        for name, pts in (("conditional", raw), ("calibrated", cal)):
            try:
                item[f"chi2_dof_{name}"], item["dof"] = kl.collapse_chi2(pts, degree) if len(pts) > 1 else (float("nan"), 0)
            except ValueError:  # too few points for the polynomial
                item[f"chi2_dof_{name}"], item["dof"] = float("nan"), 0
        out.append(item)
    return out


def pool(runs: list[dict[str, Any]], *, region_sizes: Sequence[float], modes: Sequence[int], slope: Mapping[str, Any],
         collapse_cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The matrix's rows (one per L, Delta, rho0) and its collapse table, from every run."""
    rows = []
    steady_runs = [r for r in runs if "not_steady" not in r]
    for key in sorted({(r["L"], r["rho0"]) for r in steady_runs}):
        group = [r for r in steady_runs if (r["L"], r["rho0"]) == key]
        for size in region_sizes:
            rows.append({"region_size_nominal": float(size), **pool_point(group, str(size), modes=modes, **slope)})
    add_background(rows)
    return {"rows": rows, "collapse": collapse(rows, min_samples=slope["min_samples"], **collapse_cfg)}


def study(md_conf: Mapping[str, Any], *, lengths: Sequence[float], region_sizes: Sequence[float],
          rho0s: Sequence[float], seeds_per_length: Mapping[Any, int], base_seed: int, workers: int,
          measure: Mapping[str, Any], slope: Mapping[str, Any], collapse_cfg: Mapping[str, Any],
          agreement_sigma: float, sweep_rows: list[Mapping[str, Any]], sensitivity: Mapping[str, Any],
          paper_u: Mapping[str, tuple[float, float]]) -> dict[str, Any]:
    """Run and pool the whole matrix, and set our U(rho0) against the paper's
    (kinwave.studies.shape_vs_scale, from the sweep's ``sweep_rows``, the ``sensitivity`` study and
    ``paper_u``): the stage's one library call. The result holds rows, collapse, particle_steps,
    runs, verdict and shape; the report's text is rendered from it (kinwave.render.kinetic_limit_figures)."""
    run_tasks = tasks(lengths, rho0s, seeds_per_length, base_seed)
    runs = run_matrix(md_conf, run_tasks, workers=workers, measure={**measure, "region_sizes": list(region_sizes)})
    result = pool(runs, region_sizes=region_sizes, modes=list(measure["waves_cfg"]["modes"]),
                  slope={**slope, "iv_scan_lags": list(measure["iv_scan_lags"])}, collapse_cfg=collapse_cfg)
    result["particle_steps"] = int(sum(r["N"] for r in runs) * round(md_conf["duration"] / md_conf["dt"]))
    result["runs"] = [{k: r.get(k) for k in ("L", "rho0", "seed", "N", "steady_state_time", "not_steady")}
                      for r in runs]
    result["verdict"] = verdict(result, agreement_sigma=agreement_sigma)
    result["shape"] = shape_vs_scale.study(sweep_rows, sensitivity, result["rows"], paper_u)
    return result


def pooled_over_lengths(rows: Sequence[Mapping[str, Any]], estimator: str) -> dict[str, float]:
    """U - dj/drho of ``estimator`` pooled over the tube lengths of ``rows`` (one rho0, one Delta):
    the inverse-variance mean difference, its error, its z, and chi2 of the lengths about it (are
    the lengths alike?) with its degrees of freedom."""
    pts = [(r["U"] - r[f"djdrho_{estimator}"], math.hypot(r["U_err"], r[f"djdrho_{estimator}_err"]))
           for r in rows if np.isfinite(r[f"djdrho_{estimator}"])]
    if not pts:
        return {"difference": float("nan"), "error": float("nan"), "z": float("nan"), "chi2": float("nan"), "dof": 0,
                "lengths": 0}
    d, e = np.array(pts).T
    w = 1.0 / e**2
    mean, err = float(np.sum(w * d) / w.sum()), float(1.0 / np.sqrt(w.sum()))
    return {"difference": mean, "error": err, "z": mean / err, "chi2": float(np.sum(w * (d - mean) ** 2)),
            "dof": len(d) - 1, "lengths": len(d)}


def verdict(result: Mapping[str, Any], *, agreement_sigma: float) -> dict[str, Any]:
    """What the matrix says, for the report, by the one rule |z| <= ``agreement_sigma`` applied to
    every estimator alike: per estimator, the share of (L, Delta, rho0) that pass (all, at the
    paper's Delta = 1, and per L); per rho0 at Delta = 1, U - dj/drho pooled over L; the paper-scale
    bias of the conditional dj/drho; the noise variances against the measured one per Delta."""
    rows = result["rows"]
    paper_scale = [r for r in rows if r["L"] == 15.0 and abs(r["region_size"] - 1.0) < 1e-9]
    out: dict[str, Any] = {"agreement_sigma": agreement_sigma, "agreement": {}, "pooled_over_L": []}
    for e in ESTIMATORS:
        zs = [(r["L"], r["region_size"], r[f"z_{e}"]) for r in rows if np.isfinite(r[f"z_{e}"])]
        by_length = {}
        for length in sorted({z[0] for z in zs}):
            sel = [abs(z[2]) <= agreement_sigma for z in zs if z[0] == length]
            by_length[str(length)] = [int(sum(sel)), len(sel)]
        one_cm = [abs(z[2]) <= agreement_sigma for z in zs if abs(z[1] - 1.0) < 0.2]
        out["agreement"][e] = {"all": [int(sum(abs(z[2]) <= agreement_sigma for z in zs)), len(zs)],
                               "delta_1": [int(sum(one_cm)), len(one_cm)], "by_length": by_length,
                               "median_abs_z": float(np.median([abs(z[2]) for z in zs])) if zs else float("nan")}
    one_cm_rows = [r for r in rows if abs(r["region_size"] - 1.0) < 0.2]
    for rho0 in sorted({r["rho0"] for r in one_cm_rows}):
        g = [r for r in one_cm_rows if r["rho0"] == rho0]
        for e in ESTIMATORS:
            p = pooled_over_lengths(g, e)
            out["pooled_over_L"].append({"rho0": rho0, "estimator": e, **p,
                                         "holds": bool(abs(p["z"]) <= agreement_sigma) if np.isfinite(p["z"]) else None})
    out["paper_scale_bias"] = [
        {"rho0": r["rho0"], "U": r["U"], "U_err": r["U_err"], "conditional": r["djdrho_conditional"],
         "conditional_err": r["djdrho_conditional_err"], "eiv": r["djdrho_eiv"], "eiv_err": r["djdrho_eiv_err"],
         "iv": r["djdrho_iv"], "iv_err": r["djdrho_iv_err"], "background": r["djdrho_background"],
         "background_err": r["djdrho_background_err"], "v_mean": r["v_mean"],
         "lambda_measured": r["lambda_measured"], "lambda_measured_ols": r["lambda_measured_ols"],
         "lambda_noise": r["lambda_noise"]} for r in paper_scale]
    out["not_steady"] = [{k: r[k] for k in ("L", "rho0", "seed")} for r in result["runs"] if r.get("not_steady")]
    noise = []
    for key in sorted({(r["L"], r["region_size"]) for r in rows}):
        g = [r for r in rows if (r["L"], r["region_size"]) == key]
        noise.append({"L": key[0], "region_size": key[1],
                      "split_half_over_var": [r["noise_var"] / r["var_rho"] for r in g],
                      "binomial_over_var": [r["binomial_var"] / r["var_rho"] for r in g],
                      "rho0": [r["rho0"] for r in g]})
    out["noise"] = noise
    return out
