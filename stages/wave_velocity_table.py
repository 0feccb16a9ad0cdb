"""Stage wave_velocity_table: pool the (rho0, seed) wave runs -> wave_velocity.csv/.md/.png, and the
beyond-the-paper checks flux_collapse.json/.png and dispersion.csv/.png."""

import json
from pathlib import Path

import hydra
import numpy as np
import pandas as pd
from omegaconf import DictConfig

from kinwave.analysis import flux, pooling
from kinwave.io import safe_write
from kinwave.pipeline import stage_wrapper
from kinwave.render import md_figures

COLUMNS = ["rho0", "U", "U_err", "djdrho_curve", "djdrho_curve_err", "djdrho_fit", "djdrho_fit_err",
           "U_paper", "U_paper_err", "agrees"]


def _beyond(collapse: dict, disp: list[dict]) -> str:
    lines = ["", "## Beyond the paper", "",
             "One j(rho)? The j(rho) measured separately at each rho0 (seeds pooled), compared at the "
             f"{len(collapse['shared_densities'])} densities every curve samples well: chi2/dof = "
             f"{collapse['chi2_dof']:.3g} for one common curve ({collapse['dof']} dof); the largest spread "
             f"max-min over the curves is {100 * collapse['max_relative_spread']:.0f} % of |j| "
             "(flux_collapse.json/.png).", "",
             "Dispersion: phase speed U_m of the Fourier mode of wavelength L/m (dispersion.csv/.png).", "",
             "| rho0 | U_1 | U_2 | U_3 | spread max-min over modes | chi2/dof of U_m = const |", "|---|---|---|---|---|---|"]
    for d in disp:
        u = [f"{x:.1f} ± {e:.1f}" for x, e in zip(d["mode_U"][:3], d["mode_U_err"][:3])]
        lines.append(f"| {d['rho0']:g} | {' | '.join(u)} | {d['spread']:.1f} | {d['chi2_dof_const']:.3g} |")
    return "\n".join(lines) + "\n"


def _markdown(frame: pd.DataFrame, n_sigma: float) -> str:
    lines = ["# Wave velocity U(rho0): measured vs kinetic-wave prediction dj/drho (Eq. (3)) vs the paper", "",
             "Lab frame, y up, flow downward (j < 0); U > 0 is a pattern moving up. Units cm s^-1.",
             f"'agrees' = |U - U_paper| <= {n_sigma:g} x combined error; 'kinetic' = |U - dj/drho (own curve)|"
             f" <= {n_sigma:g} x combined error.", "",
             "U: statistical error; 'track-length spread' = max - min of U over correlation tracks of "
             "0.1-0.8 s (systematics of the method, not in the error bar).", "",
             "| rho0 | U (this work) | track-length spread | dj/drho, own curve | dj/drho, Eq. (7) fit of Fig. 2 "
             "| U paper | agrees | kinetic |",
             "|---|---|---|---|---|---|---|---|"]
    for _, r in frame.iterrows():
        paper = "n/a" if np.isnan(r.U_paper) else f"{r.U_paper:.1f} ± {r.U_paper_err:.1f}"
        agrees = "n/a" if np.isnan(r.U_paper) else ("yes" if r.agrees else "no") + f" (z = {r.z_paper:.1f})"
        lines.append(f"| {r.rho0:g} | {r.U:.1f} ± {r.U_err:.1f} | {r.U_lag_spread:.1f} | {r.djdrho_curve:.1f} ± {r.djdrho_curve_err:.1f} | "
                     f"{r.djdrho_fit:.1f} ± {r.djdrho_fit_err:.1f} | {paper} | {agrees} | "
                     f"{'yes' if r.agrees_kinetic else 'no'} (z = {r.z_kinetic:.1f}) |")
    off = frame[frame.agrees == False]  # noqa: E712 - NaN-aware: rows without a paper value are None
    if len(off):
        lines += ["", "Disagreements with the paper (U - U_paper, combined error, ratio U / U_paper):", ""]
        lines += [f"- rho0 = {r.rho0:g}: {r.U - r.U_paper:+.1f} ± {np.hypot(r.U_err, r.U_paper_err):.1f} cm/s, "
                  f"U / U_paper = {r.U / r.U_paper:.2f}" for _, r in off.iterrows()]
    return "\n".join(lines) + "\n"


@hydra.main(config_path="../conf", config_name="wave_velocity_table", version_base="1.3")
def main(cfg: DictConfig) -> None:
    scene = json.loads(Path(cfg.flux_density).read_text())
    scene_curve = pooling.curve_from_dict(scene["long"])
    scene_fit = flux.fit_parabola(scene_curve, min_samples=scene["min_samples"])
    runs: dict[float, list[dict]] = {}
    for path in sorted(Path().glob(cfg.runs_glob)):
        run = json.loads(path.read_text())
        runs.setdefault(float(run["rho0"]), []).append(run)
    if not runs:
        raise ValueError(f"runs_glob={cfg.runs_glob!r} matches no wave.json (run stage wave_velocity first)")
    rho0s = sorted(runs)
    rows = [pooling.comparison_row(r, runs[r], scene_curve, scene_fit,
                                      tuple(cfg.paper_U.get(f"{r:.1f}", [float("nan")] * 2)),
                                      n_sigma=cfg.agreement_sigma, **cfg.slope) for r in rho0s]
    frame = pd.DataFrame(rows)
    frame = frame[COLUMNS + [c for c in frame.columns if c not in COLUMNS]]
    figs = Path(cfg.figures_dir)
    grid = np.linspace(min(rho0s) - 1, max(rho0s) + 1, 100)
    slope, err = np.array([scene_fit.slope(x) for x in grid]).T
    with safe_write.atomic_path(figs / "wave_velocity.csv") as tmp:
        frame.to_csv(tmp, index=False)
    paths = [figs / "wave_velocity.csv",
             figs / "wave_velocity.md",
             md_figures.wave_velocity(rows, {"rho": grid, "slope": slope, "err": err},
                                          figs / "wave_velocity.png")]
    own = {r: pooling.pool_curves([run["flux"] for run in runs[r]]) for r in rho0s}
    collapse = pooling.collapse(own, min_samples=cfg.slope.min_samples)
    collapse["curves"] = {str(r): c.as_dict() for r, c in own.items()}
    paths += [safe_write.write_json(figs / "flux_collapse.json", collapse),
              md_figures.flux_collapse({r: c.as_dict() for r, c in own.items()}, cfg.slope.min_samples,
                                           figs / "flux_collapse.png")]
    disp = [{"rho0": r, **pooling.pooled_modes(runs[r])} for r in rho0s]
    safe_write.write_text(figs / "wave_velocity.md", _markdown(frame, cfg.agreement_sigma) + _beyond(collapse, disp))
    length = float(scene["md_parameters"]["L"])
    disp_frame = pd.DataFrame([{"rho0": d["rho0"], "mode": m, "wavelength": length / m, "U_m": u, "U_m_err": e,
                                "chi2_dof_const": d["chi2_dof_const"]}
                               for d in disp for m, u, e in zip(d["modes"], d["mode_U"], d["mode_U_err"])])
    with safe_write.atomic_path(figs / "dispersion.csv") as tmp:
        disp_frame.to_csv(tmp, index=False)
    paths += [figs / "dispersion.csv", md_figures.dispersion(disp, length, figs / "dispersion.png")]
    stage_wrapper.register_all(paths, stage="wave_velocity_table", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
