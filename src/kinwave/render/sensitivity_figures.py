"""Table and figure of the wave-velocity sensitivity study (kinwave.studies.wave_sensitivity)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure


def _pm(value: float, err: float, digits: int = 1) -> str:
    if value is None or not np.isfinite(value):
        return "n/a"
    return f"{value:.{digits}f} ± {err:.{digits}f}"


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def markdown(result: dict[str, Any]) -> str:
    """The study as a markdown table: one row per (variant, rho0), the paper's U beside it."""
    lines = [
        "# Wave velocity: sensitivity to mass, readings of the model, integrator, window and method",
        "",
        "Lab frame, y up, flow downward; cm s^-1. U: correlation-peak tracking in the steady state "
        "(kinwave.analysis.waves); U_densest: following the densest region (kinwave.studies.wave_sensitivity.densest_track); "
        "v_mean: centre-of-mass velocity; dj/drho at rho0 from the variant's own pooled j(rho); "
        "z_kin = (U - dj/drho) / combined error. "
        f"Seeds {result['seeds']}, {result['duration']:g} s per run; errors from the (seed, block) estimates.",
        "",
        "| variant | rho0 | U | U_densest | v_mean | dj/drho | z_kin | U paper | U / U_paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, points in result["variants"].items():
        for key, p in points.items():
            pu, pe = result["paper_U"][key]
            lines.append(f"| {name} | {key} | {_pm(p['U'], p['U_err'])} | {_pm(p['U_densest'], p['U_densest_err'])} "
                         f"| {_pm(p['v_mean'], p['v_mean_err'])} | {_pm(p['slope'], p['slope_err'])} "
                         f"| {p['kinetic_z']:.1f} | {pu:g} ± {pe:g} | {p['U'] / pu:.2f} |")
    keys = list(next(iter(result["paper_scale"].values()))["ratios"])
    lines += ["", "## Is the paper's U a uniform multiple of ours, with its zero? s = U_paper / U", "",
              "s per density; the fit U_paper = s U over all of them, its error scaled by sqrt(chi2/dof) "
              "where chi2/dof > 1; the largest residual |U_paper - s U| / combined error; the zero of U "
              "(linear between the densities around it) against the paper's. "
              f"Verdicts within {result['agreement_sigma']:g} combined errors.",
              "",
              "| variant | " + " | ".join(f"s({k})" for k in keys)
              + f" | fit s | chi2/dof | max residual z | s vs {result['factor']:g} | zero of U | uniform, "
              f"x{result['factor']:g}, zero |",
              "|---|" + "---|" * (len(keys) + 6)]
    for name, sc in result["paper_scale"].items():
        cells = " | ".join(_pm(r["s"], r["s_err"], 2) for r in sc["ratios"].values())
        fit = sc.get("fit")
        scale = "n/a | n/a | n/a | n/a" if fit is None else (
            f"{_pm(fit['s'], fit['s_err_scaled'], 2)} | {fit['chi2_dof']:.1f} ({fit['dof']} dof) "
            f"| {max(fit['residual_z'].values(), key=abs):+.1f} | {sc['times_factor_z']:+.1f} σ")
        lines.append(f"| {name} | {cells} | {scale} | {_pm(sc['zero'], sc['zero_err'], 1)} ({sc['zero_z']:+.1f} σ) "
                     f"| {_yes(sc.get('uniform', False))}, {_yes(sc.get('times_factor', False))}, "
                     f"{_yes(sc['zero_agrees'])} |")
    first = next(iter(result["paper_scale"].values()))
    lines += ["", f"The paper's zero of U: {_pm(first['paper_zero'], first['paper_zero_err'], 1)} cm^-2 "
              "(its own four points, the same interpolation)."]
    lines += ["", "## What each variant does to a head-on contact (damped ODE of Eq. (1a), kinwave.md.collision)", "",
              "| variant | contact | speed (cm/s) | restitution | duration (ms) | max overlap / a |",
              "|---|---|---|---|---|---|"]
    for name, rows in result["contacts"].items():
        for c in rows:
            lines.append(f"| {name} | {c['contact']} | {c['speed']:g} | {c['restitution']:.3f} "
                         f"| {1e3 * c['duration']:.2f} | {c['max_overlap_over_radius']:.3f} |")
    lines += ["", "## The pattern as it forms (windows from the uniform start, seed mean ± seed scatter)", "",
              "| variant | rho0 | window (s) | U correlation | U densest | v_mean |", "|---|---|---|---|---|---|"]
    for name, points in result["variants"].items():
        for key, p in points.items():
            for w in p["transient"]:
                lines.append(f"| {name} | {key} | {w['window'][0]:g}-{w['window'][1]:g} "
                             f"| {_pm(w['U_correlation'], w['U_correlation_err'])} "
                             f"| {_pm(w['U_densest'], w['U_densest_err'])} | {_pm(w['v_mean'], w['v_mean_err'])} |")
    return "\n".join(lines) + "\n"


def plot(result: dict[str, Any]) -> Figure:
    """U (both methods) and dj/drho per variant at each rho0, with the paper's U as a band."""
    keys = list(next(iter(result["variants"].values())).keys())
    names = list(result["variants"])
    fig = Figure(figsize=(4.2 * len(keys), 4.6), layout="constrained")
    axes = fig.subplots(1, len(keys), squeeze=False)
    x = np.arange(len(names))
    for ax, key in zip(axes[0], keys):
        pts = [result["variants"][n][key] for n in names]
        for off, field, err, label, marker in ((-0.2, "U", "U_err", "U, correlation", "o"),
                                               (0.0, "U_densest", "U_densest_err", "U, densest region", "s"),
                                               (0.2, "slope", "slope_err", "dj/drho (own j)", "^")):
            ax.errorbar(x + off, [p[field] for p in pts], [p[err] for p in pts], fmt=marker, ms=4,
                        capsize=2, label=f"{label} (cm/s)")
        pu, pe = result["paper_U"][key]
        ax.axhspan(pu - pe, pu + pe, color="0.8", label="paper U (cm/s)")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xticks(x, names, rotation=60, ha="right", rotation_mode="anchor", fontsize=8)
        ax.set_title(f"rho0 = {key} cm$^{{-2}}$", fontsize=9)
        ax.set_ylabel("cm s$^{-1}$")
    axes[0][0].legend(fontsize=7)
    return fig
