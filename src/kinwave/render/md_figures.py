"""Figures of the MD evidence for kinetic waves: Fig. 1 (space-time fields), Fig. 2 (j(rho)), the
wave-velocity comparison, and the beyond-the-paper collapse and dispersion plots.

Every function takes its data first (plain arrays, dicts, or an object with the attributes of
``kinwave.analysis.fields.Fields`` or of the Fig. 2 result ``kinwave.analysis.flux_result.FluxDensity``:
typed, but imported for type checking only, so render runs without the analysis), options as
keywords, and returns a matplotlib Figure.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from kinwave.analysis.fields import Fields
    from kinwave.analysis.flux_result import FluxDensity


def _extent(fields: Fields) -> tuple[float, float, float, float]:
    """Time (s) to the right, height (cm) up: one column of boxes per sample, one row per region."""
    return (float(fields.times[0]), float(fields.times[-1] + fields.sample_interval), 0.0, float(fields.length))


def _space_time(fig: Figure, ax: Any, data: np.ndarray, extent: tuple[float, ...], cmap: Any, label: str,
                **norm: float) -> None:
    im = ax.imshow(np.ma.masked_invalid(data.T), origin="lower", aspect="auto", cmap=cmap,
                   interpolation="nearest", extent=extent, **norm)
    ax.set_ylabel("height y (cm)")
    fig.colorbar(im, ax=ax, label=label, pad=0.01)


def _empty_note(velocity: np.ndarray, colour: str) -> str:
    """'; <colour>: empty' when some region is empty at some time (its velocity undefined), else ''."""
    return f"; {colour}: empty" if np.isnan(velocity).any() else ""


def fig1_grayscale(fields: Fields) -> Figure:
    """Paper's Fig. 1: (a) density, (b) velocity, one vertical strip of boxes per sample time, grey
    level proportional to the value as in the paper (white = 0, black = the largest density / the
    largest downward speed -v_y; the rare upward-moving regions, v_y > 0, are white; empty regions,
    whose velocity is undefined, red, named in the colour bar only when there are any), with time (s)
    and height (cm) axes and colour bars in units."""
    fig = Figure(figsize=(9, 5.5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    extent = _extent(fields)
    cmap = matplotlib.colormaps["gray_r"].with_extremes(bad="red")
    empty = _empty_note(fields.velocity, "red")
    for ax, data, label in ((axes[0], fields.density, r"(a) density $\rho$ (cm$^{-2}$)"),
                            (axes[1], -fields.velocity, r"(b) downward speed $-v_y$ (cm s$^{-1}$)" + empty)):
        _space_time(fig, ax, data, extent, cmap, label, vmin=0.0, vmax=float(np.nanmax(data)))
    axes[1].set_xlabel("time t (s)")
    return fig


def fig1_color(fields: Fields) -> Figure:
    """Fig. 1 in colour (density; signed mean v_y, y up; empty regions white, named only when there
    are any), with time/height axes and colour bars."""
    fig = Figure(figsize=(9, 5.5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    extent = _extent(fields)
    for ax, data, cmap, label in (
        (axes[0], fields.density, "viridis", r"(a) density $\rho$ (cm$^{-2}$)"),
        (axes[1], fields.velocity, "coolwarm", r"(b) mean $v_y$ (cm s$^{-1}$, y up)" + _empty_note(fields.velocity, "white")),
    ):
        _space_time(fig, ax, data, extent, matplotlib.colormaps[cmap].with_extremes(bad="white"), label)
    axes[1].set_xlabel("time t (s)")
    return fig


def _curve(ax: Any, curve: Any, min_samples: int, **kw: Any) -> None:
    """The points of a j(rho) curve behind at least ``min_samples`` samples, with error bars;
    ``curve``: a dict of lists or an object with the arrays ``rho``, ``j``, ``j_err``, ``n``."""
    get = curve.__getitem__ if isinstance(curve, dict) else lambda k: getattr(curve, k)
    rho, j, err, n = (np.asarray(get(k), dtype=float) for k in ("rho", "j", "j_err", "n"))
    ok = n >= min_samples
    ax.errorbar(rho[ok], j[ok], yerr=err[ok], fmt="o", ms=3, capsize=2, **kw)


def fig2(result: FluxDensity, *, min_samples: int) -> Figure:
    """Paper's Fig. 2: j(rho) with error bars, both averaging windows and the Eq. (7) fits; points
    behind fewer than ``min_samples`` (region, time) samples are left out."""
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.subplots()
    rho = np.linspace(0, max(result.long.rho.tolist()) * 1.05, 200)
    iterations = result.averaging_window["paper_window"]["iterations"]
    for curve, fit, colour, name in ((result.long, result.fit_long, "k", "long average"),
                                     (result.paper_window, result.fit_paper_window, "tab:orange",
                                      f"paper's window ({iterations:,} iterations)")):
        _curve(ax, curve, min_samples, color=colour, label=name)
        if fit is not None:
            j = fit.J0 * (rho / fit.R) * (1 - rho / fit.R)
            ax.plot(rho, j, "-" if curve is result.long else "--", color=colour, lw=1,
                    label=fr"fit: $J_0$ = {fit.J0:.0f} $\pm$ {fit.J0_err:.0f} cm$^{{-1}}$ s$^{{-1}}$, "
                          fr"R = {fit.R:.1f} $\pm$ {fit.R_err:.1f} cm$^{{-2}}$")
    ax.axvline(result.paper_extremum_rho, color="gray", ls=":", lw=1,
               label=fr"paper: extremum near $\rho$ = {result.paper_extremum_rho:g} cm$^{{-2}}$")
    ax.set_xlabel(r"local density $\rho$ (cm$^{-2}$)")
    ax.set_ylabel(r"local flux $j = \rho\langle v\rangle$ (cm$^{-1}$ s$^{-1}$; y up, flow down: j < 0)")
    ax.legend(fontsize=7)
    return fig


def printed_as(variants: list[tuple[str, Fields, dict[str, list]]], *, min_samples: int,
               paper_extremum_rho: float, title: str) -> Figure:
    """Fig. 1 and Fig. 2 as the paper would print them under each hypothesis, one row each:
    (a) density and (b) mean v_y strips on a shared time axis, (c) j(rho) on a shared flux axis,
    so that band slopes, velocity scale and flux scale can be set beside the published figures.
    ``variants``: (label, the fields as printed, the j(rho) curve as printed)."""
    fig = Figure(figsize=(13, 2.6 * len(variants) + 0.6), layout="constrained")
    axes = fig.subplots(len(variants), 3, squeeze=False, width_ratios=[2.2, 2.2, 1.4])
    t_max = max(float(f.times[-1] + f.sample_interval) for _, f, _ in variants)
    j_lim = max(max(abs(j) for j, n in zip(c["j"], c["n"]) if n >= min_samples) for _, _, c in variants) * 1.1
    v_lo = min(float(np.nanmin(f.velocity)) for _, f, _ in variants)
    v_hi = max(float(np.nanmax(f.velocity)) for _, f, _ in variants)
    for row, (label, f, curve) in zip(axes, variants):
        extent = _extent(f)
        _space_time(fig, row[0], f.density, extent, matplotlib.colormaps["gray_r"], r"density $\rho$ (cm$^{-2}$)",
                    vmin=0.0, vmax=float(np.nanmax(f.density)))
        _space_time(fig, row[1], f.velocity, extent, matplotlib.colormaps["coolwarm"],
                    r"mean $v_y$ (cm s$^{-1}$, y up)" + _empty_note(f.velocity, "white"), vmin=v_lo, vmax=v_hi)
        for ax in row[:2]:
            ax.set_xlim(0.0, t_max)
            ax.set_xlabel("time t as printed (s)")
        row[0].set_title(f"{label}: Fig. 1(a)", fontsize=8, loc="left")
        row[1].set_title(f"Fig. 1(b); a strip every {f.sample_interval * 1e3:g} ms as printed", fontsize=8)
        _curve(row[2], curve, min_samples, color="k")
        row[2].axvline(paper_extremum_rho, color="gray", ls=":", lw=1)
        row[2].set_ylim(-j_lim, 0.05 * j_lim)
        row[2].set_title("Fig. 2 as printed", fontsize=8)
        row[2].set_xlabel(r"local density $\rho$ (cm$^{-2}$)")
        row[2].set_ylabel(r"j (cm$^{-1}$ s$^{-1}$)")
    fig.suptitle(title, fontsize=10)
    return fig


def wave_velocity(table: list[dict[str, Any]], curve_slope: dict[str, np.ndarray]) -> Figure:
    """Measured U against rho0 with the slope dj/drho of the flux curve (Eq. (3)) and the paper's values."""
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.subplots()
    r = np.array([row["rho0"] for row in table])
    for key, err, fmt, label in (("U", "U_err", "ko", "measured U (this work)"),
                                 ("U_paper", "U_paper_err", "rs", "paper's U"),
                                 ("djdrho_curve", "djdrho_curve_err", "b^",
                                  r"dj/d$\rho$ of the j($\rho$) measured at that $\rho_0$")):
        vals = np.array([row[key] for row in table], dtype=float)
        errs = np.array([row[err] for row in table], dtype=float)
        ax.errorbar(r + {"U": 0, "U_paper": 0.25, "djdrho_curve": -0.25}[key], vals, yerr=errs, fmt=fmt,
                    capsize=3, ms=4, label=label + r" (cm s$^{-1}$)")
    ax.fill_between(curve_slope["rho"], curve_slope["slope"] - curve_slope["err"],
                    curve_slope["slope"] + curve_slope["err"], color="tab:blue", alpha=0.2)
    ax.plot(curve_slope["rho"], curve_slope["slope"], "b-", lw=1,
            label=r"dj/d$\rho$ of the Eq. (7) fit to Fig. 2 (cm s$^{-1}$)")
    ax.axhline(0, color="gray", lw=0.5)
    ax.set_xlabel(r"mean density $\rho_0$ (cm$^{-2}$)")
    ax.set_ylabel(r"wave velocity $U$ (cm s$^{-1}$), lab frame, y up")
    ax.legend(fontsize=8)
    return fig


def flux_collapse(curves: dict[float, dict[str, list]], *, min_samples: int) -> Figure:
    """j(rho) measured separately in the runs at each rho0, on one plot."""
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.subplots()
    for rho0, curve in sorted(curves.items()):
        _curve(ax, curve, min_samples, label=fr"$\rho_0$ = {rho0:g} cm$^{{-2}}$")
    ax.set_xlabel(r"local density $\rho$ (cm$^{-2}$)")
    ax.set_ylabel(r"local flux $j$ (cm$^{-1}$ s$^{-1}$)")
    ax.legend(fontsize=8)
    return fig


def dispersion(rows: list[dict[str, Any]], *, length: float) -> Figure:
    """Phase speed of each Fourier mode (wavelength ``length``/m, cm) against m, one line per rho0."""
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.subplots()
    for row in rows:
        m = np.asarray(row["modes"])
        ax.errorbar(m, row["mode_U"], yerr=row["mode_U_err"], fmt="o-", capsize=2, ms=3,
                    label=fr"$\rho_0$ = {row['rho0']:g} cm$^{{-2}}$")
    ax.set_xlabel(f"mode m (wavelength {length:g}/m cm)")
    ax.set_ylabel(r"phase speed $U_m$ (cm s$^{-1}$)")
    ax.axhline(0, color="gray", lw=0.5)
    ax.legend(fontsize=8)
    return fig
