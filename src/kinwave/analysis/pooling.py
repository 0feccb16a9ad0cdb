"""Combining per-(rho0, seed) wave measurements into the paper's comparison (Eq. (3) and the
paragraph after it), and the beyond-the-paper checks: one j(rho)? non-dispersive waves?

Conventions: lab frame, y up, flow downward, so j < 0; U > 0 is a pattern moving up. The paper's
values, U(10) = -41 < 0 and U(22.5) = +113 > 0 with "zero velocity at rho_o ~ 15", are the slope
of a flux curve with a minimum near 15 in exactly this frame: below the minimum dj/drho < 0 (waves
move down), above it dj/drho > 0 (waves move up, against the flow, as traffic jams). So the
paper's U is compared with ours without a change of sign.

:func:`wave_table` does all of it for the sweep (stage wave_velocity_table).
"""

from __future__ import annotations

import glob
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kinwave.analysis import flux, waves
from kinwave.analysis.flux_result import FluxDensity


def pool_curves(curves: list[dict[str, list]]) -> flux.FluxCurve:
    """Inverse-variance weighted mean of j(rho) curves from independent runs (seeds), point by point."""
    rhos = np.unique(np.concatenate([np.asarray(c["rho"], float) for c in curves]))
    j, err, n = [], [], []
    for r in rhos:
        vals = [(cj, ce, cn) for c in curves for cr, cj, ce, cn in zip(c["rho"], c["j"], c["j_err"], c["n"])
                if cr == r and ce is not None and np.isfinite(ce) and ce > 0]
        if not vals:
            j.append(np.nan), err.append(np.nan), n.append(0)
            continue
        w = np.array([1 / v[1] ** 2 for v in vals])
        j.append(float(np.sum(w * np.array([v[0] for v in vals])) / w.sum()))
        err.append(float(1 / np.sqrt(w.sum())))
        n.append(int(sum(v[2] for v in vals)))
    j_arr, e_arr = np.array(j), np.array(err)
    return flux.FluxCurve(rhos, j_arr, e_arr, np.array(n), j_arr / rhos, e_arr / rhos, 0)


def pooled_speed(runs: list[dict[str, Any]]) -> dict[str, float]:
    """U and its error from every (seed, block) estimate, and the seed-to-seed error for comparison."""
    blocks = np.concatenate([np.asarray(r["U_blocks"], float) for r in runs])
    u, u_err = waves.mean_and_error(blocks)
    out = {"U": float(u), "U_err": float(u_err), "n_estimates": int(len(blocks)), "n_seeds": len(runs)}
    if len(runs) >= 2:
        _, seed_err = waves.mean_and_error(np.array([r["U"] for r in runs]))
        out["U_err_seeds"] = float(seed_err)
    return out


def pooled_modes(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Phase speed of every mode from all (seed, block) estimates; chi2/dof of 'U_m = const'."""
    blocks = np.concatenate([np.asarray(r["mode_U_blocks"], float) for r in runs], axis=0)
    mean, err = waves.mean_and_error(blocks)
    w = 1 / err**2
    const = float(np.sum(w * mean) / w.sum())
    chi2 = float(np.sum(w * (mean - const) ** 2))
    return {"modes": runs[0]["modes"], "mode_U": mean.tolist(), "mode_U_err": err.tolist(),
            "U_const": const, "chi2_dof_const": chi2 / (len(mean) - 1),
            "spread": float(mean.max() - mean.min())}


def slope_or_nan(curve: flux.FluxCurve, rho0: float, half_width: float, min_samples: int) -> tuple[float, float]:
    try:
        return flux.local_slope(curve, rho0, half_width=half_width, min_samples=min_samples)
    except ValueError:  # the curve has too few well-sampled points around rho0
        return float("nan"), float("nan")


def comparison_row(rho0: float, runs: list[dict[str, Any]], paper_curve: flux.FluxCurve,
                   paper_fit: flux.ParabolaFit, paper_u: tuple[float, float], *, half_width: float,
                   min_samples: int, n_sigma: float) -> dict[str, Any]:
    """One row of the wave-velocity table (columns documented in the stage config)."""
    speed = pooled_speed(runs)
    own = pool_curves([r["flux"] for r in runs])
    s_own, e_own = slope_or_nan(own, rho0, half_width, min_samples)
    s_scene, e_scene = slope_or_nan(paper_curve, rho0, half_width, min_samples)
    s_fit, e_fit = paper_fit.slope(rho0)
    u_p, e_p = paper_u
    z_paper = (speed["U"] - u_p) / np.hypot(speed["U_err"], e_p)
    z_kin = (speed["U"] - s_own) / np.hypot(speed["U_err"], e_own)
    return {
        "rho0": rho0, "U": speed["U"], "U_err": speed["U_err"],
        "djdrho_curve": s_own, "djdrho_curve_err": e_own,
        "djdrho_fit": s_fit, "djdrho_fit_err": e_fit,
        "U_paper": u_p, "U_paper_err": e_p,
        "agrees": bool(abs(z_paper) <= n_sigma) if np.isfinite(z_paper) else None,  # None: no paper value
        "z_paper": float(z_paper),
        "agrees_kinetic": bool(abs(z_kin) <= n_sigma) if np.isfinite(z_kin) else False,
        "z_kinetic": float(z_kin),
        "djdrho_scene_curve": s_scene, "djdrho_scene_curve_err": e_scene,
        "U_err_seeds": speed.get("U_err_seeds", float("nan")),
        "n_seeds": speed["n_seeds"], "n_estimates": speed["n_estimates"],
        "steady_state_time_max": max(r["steady_state_time"] for r in runs),
        **_lag_systematics(runs),
    }


def _lag_systematics(runs: list[dict[str, Any]]) -> dict[str, float]:
    """Seed-averaged U for every track length of ``U_by_max_lag``, and their spread (method systematics)."""
    lags = sorted(runs[0]["U_by_max_lag"], key=float)
    means = {lag: float(np.mean([r["U_by_max_lag"][lag] for r in runs])) for lag in lags}
    out = {f"U_max_lag_{lag}": u for lag, u in means.items()}
    out["U_lag_spread"] = max(means.values()) - min(means.values())
    return out


def collapse(curves: dict[float, flux.FluxCurve], *, min_samples: int) -> dict[str, Any]:
    """Do the j(rho) curves of different rho0 agree? chi2 of one common j at each shared density."""
    rhos = sorted(set.intersection(*[set(c.rho[(c.n >= min_samples) & np.isfinite(c.j_err)].tolist())
                                     for c in curves.values()])) if len(curves) > 1 else []
    pair_rows, chi2, dof = [], 0.0, 0
    for r in rhos:
        vals = [(k, float(c.j[c.rho == r][0]), float(c.j_err[c.rho == r][0])) for k, c in curves.items()]
        j = np.array([v[1] for v in vals])
        e = np.array([v[2] for v in vals])
        w = 1 / e**2
        jm = float(np.sum(w * j) / w.sum())
        chi2 += float(np.sum(w * (j - jm) ** 2))
        dof += len(j) - 1
        pair_rows.append({"rho": r, "j_by_rho0": {str(v[0]): v[1] for v in vals},
                          "j_err_by_rho0": {str(v[0]): v[2] for v in vals},
                          "max_minus_min": float(j.max() - j.min()),
                          "relative_spread": float((j.max() - j.min()) / abs(jm))})
    return {"shared_densities": rhos, "chi2": chi2, "dof": dof,
            "chi2_dof": chi2 / dof if dof else float("nan"), "by_density": pair_rows,
            "max_relative_spread": max((p["relative_spread"] for p in pair_rows), default=float("nan"))}


# Leading columns of wave_velocity.csv, in this order (the rest follow as comparison_row gives them)
COLUMNS = ["rho0", "U", "U_err", "djdrho_curve", "djdrho_curve_err", "djdrho_fit", "djdrho_fit_err",
           "U_paper", "U_paper_err", "agrees"]


def load_runs(pattern: str) -> dict[float, list[dict[str, Any]]]:
    """Every wave.json of stage wave_velocity matching the glob ``pattern``, grouped by its rho0
    (files in sorted order within a group)."""
    runs: dict[float, list[dict[str, Any]]] = {}
    for path in sorted(glob.glob(pattern)):
        run = json.loads(Path(path).read_text())
        runs.setdefault(float(run["rho0"]), []).append(run)
    if not runs:
        raise ValueError(f"runs_glob={pattern!r} matches no wave.json (run stage wave_velocity first)")
    return runs


@dataclass(frozen=True)
class WaveTable:
    """The pooled sweep: ``frame`` (one row per rho0, wave_velocity.csv), ``slope_curve`` (dj/drho of
    the scene's Eq. (7) fit on a grid: rho, slope, err), ``own_curves`` (each rho0's pooled j(rho)),
    ``collapse`` (:func:`collapse` of them, with the curves), ``dispersion`` (:func:`pooled_modes` per
    rho0) and its long form ``dispersion_frame`` (one row per mode), ``length`` (L of the scene, cm)."""

    frame: pd.DataFrame
    slope_curve: dict[str, np.ndarray]
    own_curves: dict[float, dict[str, Any]]
    collapse: dict[str, Any]
    dispersion: list[dict[str, Any]]
    dispersion_frame: pd.DataFrame
    length: float


def wave_table(runs: dict[float, list[dict[str, Any]]], scene: FluxDensity,
               paper: list[list[float]] | list[tuple[float, float, float]], *, half_width: float,
               min_samples: int, n_sigma: float) -> WaveTable:
    """U(rho0) of the sweep (``runs``: wave.json records by rho0, :func:`load_runs`) against the slope
    dj/drho of Eq. (3), of each rho0's own pooled j(rho) and of the paper scene's curve and its Eq. (7)
    fit (``scene``: the paper scene's Fig. 2, flux_density.json), and against the paper's (rho0, U, U_err) rows ``paper``
    (rho0 without a paper value get NaN); plus one j(rho)? (:func:`collapse`) and the dispersion of
    the Fourier modes (:func:`pooled_modes`)."""
    scene_curve = scene.long
    scene_fit = flux.fit_parabola(scene_curve, min_samples=scene.min_samples)
    paper_u = {f"{float(r):.1f}": (float(u), float(e)) for r, u, e in paper}
    rho0s = sorted(runs)
    rows = [comparison_row(r, runs[r], scene_curve, scene_fit, paper_u.get(f"{r:.1f}", (float("nan"),) * 2),
                           half_width=half_width, min_samples=min_samples, n_sigma=n_sigma) for r in rho0s]
    frame = pd.DataFrame(rows)
    frame = frame[COLUMNS + [c for c in frame.columns if c not in COLUMNS]]
    grid = np.linspace(min(rho0s) - 1, max(rho0s) + 1, 100)
    slope, err = np.array([scene_fit.slope(x) for x in grid]).T
    own = {r: pool_curves([run["flux"] for run in runs[r]]) for r in rho0s}
    coll = collapse(own, min_samples=min_samples)
    coll["curves"] = {str(r): c.as_dict() for r, c in own.items()}
    disp = [{"rho0": r, **pooled_modes(runs[r])} for r in rho0s]
    length = float(scene.md_parameters["L"])
    disp_frame = pd.DataFrame([{"rho0": d["rho0"], "mode": m, "wavelength": length / m, "U_m": u, "U_m_err": e,
                                "chi2_dof_const": d["chi2_dof_const"]}
                               for d in disp for m, u, e in zip(d["modes"], d["mode_U"], d["mode_U_err"])])
    return WaveTable(frame, {"rho": grid, "slope": slope, "err": err}, {r: c.as_dict() for r, c in own.items()},
                     coll, disp, disp_frame, length)
