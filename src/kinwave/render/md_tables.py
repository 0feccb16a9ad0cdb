"""The tables of the MD wave-velocity comparison (Eq. (3); kinwave.analysis.pooling.wave_table) as
Markdown text."""

from __future__ import annotations

import numpy as np
import pandas as pd


def wave_velocity(frame: pd.DataFrame, *, collapse: dict, dispersion: list[dict], n_sigma: float) -> str:
    """wave_velocity.md: U(rho0) of ``frame`` (wave_velocity.csv) against dj/drho and the paper's
    values ('agrees' within ``n_sigma`` combined errors), then the collapse and dispersion checks."""
    return _comparison(frame, n_sigma) + _beyond(collapse, dispersion)


def _beyond(collapse: dict, disp: list[dict]) -> str:
    """The beyond-the-paper section: one j(rho)? and the phase speed of each Fourier mode."""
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


def _comparison(frame: pd.DataFrame, n_sigma: float) -> str:
    """U(rho0) against dj/drho (Eq. (3)) and the paper, one row per rho0 of ``frame``."""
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
