"""Figures of the MD evidence for kinetic waves: Fig. 1 (space-time fields), Fig. 2 (j(rho)), the
wave-velocity comparison, and the beyond-the-paper collapse and dispersion plots.

Every function takes plain arrays/dicts and a path, and writes the PNG atomically.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from kinwave.analysis.fields import Fields  # noqa: E402
from kinwave.io import safe_write  # noqa: E402

DPI = 100




def fig1_grayscale(fields: Fields, path: str | Path) -> Path:
    """Paper's Fig. 1: (a) density, (b) velocity, one vertical strip of boxes per sample time (time
    to the right, height up), grey level proportional to the value: white = 0, black = the largest
    density / the largest downward speed -v_y (the rare upward-moving regions, v_y > 0, are white;
    empty regions, whose velocity is undefined, red). No axes, as the paper's strips."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 4.2))
    for ax, data, label in ((axes[0], fields.density, "(a)"), (axes[1], -fields.velocity, "(b)")):
        cmap = plt.get_cmap("gray_r").with_extremes(bad="red")
        ax.imshow(np.ma.masked_invalid(data.T), origin="lower", aspect="auto", cmap=cmap,
                  interpolation="nearest", vmin=0.0, vmax=float(np.nanmax(data)))
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_ylabel(label, rotation=0, labelpad=14)
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)


def fig1_color(fields: Fields, path: str | Path) -> Path:
    """Fig. 1 in colour with time/height axes and colour bars, for reading values."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    t0, t1 = fields.times[0], fields.times[-1] + fields.sample_interval
    extent = (t0, t1, 0.0, fields.length)
    for ax, data, cmap, label in (
        (axes[0], fields.density, "viridis", r"density $\rho$ (cm$^{-2}$)"),
        (axes[1], fields.velocity, "coolwarm", r"mean $v_y$ (cm s$^{-1}$); white: empty region"),
    ):
        cm = plt.get_cmap(cmap).with_extremes(bad="white")
        im = ax.imshow(np.ma.masked_invalid(data.T), origin="lower", aspect="auto", cmap=cm,
                       interpolation="nearest", extent=extent)
        ax.set_ylabel("height y (cm)")
        fig.colorbar(im, ax=ax, label=label, pad=0.01)
    axes[1].set_xlabel("time t (s)")
    axes[0].set_title(f"L = {fields.length:g} cm, W = {fields.width:g} cm, "
                      f"rho0 = {fields.parameters.get('rho0', '?')}, {fields.n_regions} regions, "
                      f"every {1e3 * fields.sample_interval:g} ms")
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)


def _curve(ax: Any, curve: dict[str, list], min_samples: int, **kw: Any) -> None:
    rho, j, err, n = (np.asarray(curve[k], dtype=float) for k in ("rho", "j", "j_err", "n"))
    ok = n >= min_samples
    ax.errorbar(rho[ok], j[ok], yerr=err[ok], fmt="o", ms=3, capsize=2, **kw)


def fig2(result: dict[str, Any], min_samples: int) -> Any:
    """Paper's Fig. 2: j(rho) with error bars, both averaging windows and the Eq. (7) fits."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    rho = np.linspace(0, max(result["long"]["rho"]) * 1.05, 200)
    for key, fit_key, colour, name in (("long", "fit_long", "k", "long average"),
                                       ("paper_window", "fit_paper_window", "tab:orange",
                                        "paper's window (10,000 iterations)")):
        _curve(ax, result[key], min_samples, color=colour, label=f"{name}")
        fit = result[fit_key]
        if fit is not None:
            j = fit["J0"] * (rho / fit["R"]) * (1 - rho / fit["R"])
            ax.plot(rho, j, "-" if key == "long" else "--", color=colour, lw=1,
                    label=fr"fit: $J_0$ = {fit['J0']:.0f} $\pm$ {fit['J0_err']:.0f}, "
                          fr"R = {fit['R']:.1f} $\pm$ {fit['R_err']:.1f}")
    ax.axvline(result["paper_extremum_rho"], color="gray", ls=":", lw=1, label="paper: extremum near 15")
    ax.set_xlabel(r"local density $\rho$ (cm$^{-2}$)")
    ax.set_ylabel(r"local flux $j = \rho\langle v\rangle$ (cm$^{-1}$ s$^{-1}$)")
    ax.set_title(f"points with n >= {min_samples} samples; y up, flow downward (j < 0)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def wave_velocity(table: list[dict[str, Any]], curve_slope: dict[str, np.ndarray], path: str | Path) -> Path:
    """Measured U against rho0 with the slope dj/drho of the flux curve (Eq. (3)) and the paper's values."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    r = np.array([row["rho0"] for row in table])
    for key, err, fmt, label in (("U", "U_err", "ko", "measured U (this work)"),
                                 ("U_paper", "U_paper_err", "rs", "paper's U"),
                                 ("djdrho_curve", "djdrho_curve_err", "b^",
                                  r"dj/d$\rho$ of the j($\rho$) measured at that $\rho_0$")):
        vals = np.array([row[key] for row in table], dtype=float)
        errs = np.array([row[err] for row in table], dtype=float)
        ax.errorbar(r + {"U": 0, "U_paper": 0.25, "djdrho_curve": -0.25}[key], vals, yerr=errs, fmt=fmt,
                    capsize=3, ms=4, label=label)
    ax.fill_between(curve_slope["rho"], curve_slope["slope"] - curve_slope["err"],
                    curve_slope["slope"] + curve_slope["err"], color="tab:blue", alpha=0.2)
    ax.plot(curve_slope["rho"], curve_slope["slope"], "b-", lw=1,
            label=r"dj/d$\rho$ of the Eq. (7) fit to Fig. 2 ($\rho_0$ = 25)")
    ax.axhline(0, color="gray", lw=0.5)
    ax.set_xlabel(r"mean density $\rho_0$ (cm$^{-2}$)")
    ax.set_ylabel(r"wave velocity $U$ (cm s$^{-1}$), lab frame, y up")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)


def flux_collapse(curves: dict[float, dict[str, list]], min_samples: int, path: str | Path) -> Path:
    """j(rho) measured separately in the runs at each rho0, on one plot."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for rho0, curve in sorted(curves.items()):
        _curve(ax, curve, min_samples, label=fr"$\rho_0$ = {rho0:g}")
    ax.set_xlabel(r"local density $\rho$ (cm$^{-2}$)")
    ax.set_ylabel(r"local flux $j$ (cm$^{-1}$ s$^{-1}$)")
    ax.set_title("is there one j(rho)? curves from runs at different mean densities", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)


def dispersion(rows: list[dict[str, Any]], length: float, path: str | Path) -> Path:
    """Phase speed of each Fourier mode (wavelength L/m) against m, one line per rho0."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for row in rows:
        m = np.asarray(row["modes"])
        ax.errorbar(m, row["mode_U"], yerr=row["mode_U_err"], fmt="o-", capsize=2, ms=3,
                    label=fr"$\rho_0$ = {row['rho0']:g}")
    ax.set_xlabel(f"mode m (wavelength {length:g}/m cm)")
    ax.set_ylabel(r"phase speed $U_m$ (cm s$^{-1}$)")
    ax.axhline(0, color="gray", lw=0.5)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)
