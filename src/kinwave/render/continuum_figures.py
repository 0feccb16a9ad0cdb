"""Figures of the Bagnold study (Eqs. (4)-(7)): each function takes its data first and returns a
matplotlib Figure."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.ticker
import numpy as np
from matplotlib.figure import Figure


def wave_speed_figure(curves: Sequence[dict], *, md: dict | None, paper: np.ndarray) -> Figure:
    """U(rho0) of Eq. (7) (one curve per calibration, shaded 1 sigma) against MD and the paper's values."""
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.subplots()
    for c in curves:
        ax.plot(c["rho"], c["U"], label=c["label"])
        ax.fill_between(c["rho"], c["U"] - c["U_err"], c["U"] + c["U_err"], alpha=0.25)
    if md is not None:
        ax.errorbar(md["rho0"], md["U"], md["U_err"], fmt="s", color="k", label="MD wave velocity")
        if md.get("djdrho") is not None:
            ax.errorbar(md["rho0"], md["djdrho"], md["djdrho_err"], fmt="^", mfc="none", color="0.4",
                        label="MD slope dj/d$\\rho$ of flux curve")
    ax.errorbar(paper[:, 0], paper[:, 1], paper[:, 2], fmt="o", color="C3", mfc="none", label="paper (text after Eq. 3)")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel(r"$\rho_0$ (particles cm$^{-2}$)")
    ax.set_ylabel(r"$U(\rho_0)$ (cm s$^{-1}$)")
    ax.set_title("Kinetic wave speed: Bagnold continuum Eq. (7) vs MD")
    ax.legend(fontsize=7)
    return fig


def dispersion_figure(branches: Sequence[dict], *, k: np.ndarray) -> Figure:
    """Phase speed Re w/k and growth rate Im w of both branches against k for several rho0."""
    fig = Figure(figsize=(9.0, 4.0), layout="constrained")
    a1, a2 = fig.subplots(1, 2)
    for i, b in enumerate(branches):
        col = f"C{i}"
        a1.semilogx(k, b["kin"].real / k, color=col, label=f"$\\rho_0$ = {b['rho0']:g} cm$^{{-2}}$")
        a1.semilogx(k, b["rel"].real / k, color=col, ls="--")
        a1.axhline(b["U"], color=col, ls=":", lw=0.8)
        a2.semilogx(k, b["kin"].imag, color=col)
        a2.semilogx(k, b["rel"].imag, color=col, ls="--")
    a1.set_xlabel("k (rad cm$^{-1}$)")
    a1.set_ylabel("phase speed Re $\\omega$/k (cm s$^{-1}$)")
    for style, name in (("-", "kinetic branch"), ("--", "relaxation branch"), (":", "U of Eq. (7)")):
        a1.plot([], [], color="0.3", ls=style, label=name)
    a1.legend(fontsize=7)
    a2.set_xlabel("k (rad cm$^{-1}$)")
    a2.set_ylabel("growth rate Im $\\omega$ (s$^{-1}$)")
    a2.axhline(0.0, color="0.6", lw=0.8)
    a2.set_yscale("symlog", linthresh=1.0)
    return fig


def stability_figure(growth: np.ndarray, *, rho: np.ndarray, k: np.ndarray, boundaries: Sequence[float],
                     md_rho: Sequence[float], k_tube: float,
                     other_boundaries: Sequence[tuple[float, str]] = ()) -> Figure:
    """Growth rate of the kinetic branch over (rho0, k), zero contour, the MD densities with waves, and
    Whitham boundaries of other closures (vertical dashed lines with labels)."""
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.subplots()
    lim = float(np.nanmax(np.abs(growth)))
    mesh = ax.pcolormesh(rho, k, growth.T, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto")
    if np.nanmin(growth) < 0.0 < np.nanmax(growth):
        ax.contour(rho, k, growth.T, levels=[0.0], colors="k", linewidths=1.0)
    for i, b in enumerate(boundaries):
        ax.axvline(b, color="k", ls=":", lw=0.8, label=None if i else "Whitham boundary, calibrated closure")
    for i, (b, label) in enumerate(other_boundaries):
        ax.axvline(b, color=f"C{i + 2}", ls="--", lw=1.2, label=label)
    ax.axhline(k_tube, color="0.3", ls="--", lw=0.8)
    ax.plot(md_rho, np.full(len(md_rho), k_tube), "k*", ms=10, label="MD: density waves seen")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\rho_0$ (particles cm$^{-2}$)")
    ax.set_ylabel("k (rad cm$^{-1}$)")
    fig.colorbar(mesh, ax=ax, label="Im $\\omega$, kinetic branch (s$^{-1}$; > 0: unstable)")
    ax.legend(fontsize=7, loc="lower right")
    return fig


def solver_figure(rows: Sequence[dict]) -> Figure:
    """Grid size against error of w, and error against cost (cell updates, steps x cells x 2 RK stages)."""
    n = np.array([r["cells"] for r in rows], dtype=float)
    err = np.array([r["rel_error"] for r in rows])
    updates = np.array([r["cell_updates"] for r in rows], dtype=float)
    fig = Figure(figsize=(9.0, 4.0), layout="constrained")
    a1, a2 = fig.subplots(1, 2)
    phase = np.array([r["phase_speed_error"] / abs(r["phase_speed"]) for r in rows])
    growth = np.array([r["growth_rate_error"] / abs(r["growth_rate"]) for r in rows])
    a1.loglog(n, err, "o-", label="|$\\Delta\\omega$|/|$\\omega$| (complex)")
    a1.loglog(n, phase, "^-", label="relative phase-speed error")
    a1.loglog(n, growth, "v:", label="relative growth-rate error (changes sign)")
    a1.loglog(n, err[-1] * (n / n[-1]) ** -2.0, "k--", lw=0.8, label="N$^{-2}$")
    a1.set_xlabel("cells N")
    a1.set_ylabel("relative error of $\\omega$")
    a1.legend(fontsize=8)
    a2.loglog(updates, err, "s-")
    for x, y, c in zip(updates, err, n):
        a2.annotate(f"{int(c)}", (x, y), fontsize=7)
    a2.set_xlabel("cost: cell updates per run")
    a2.set_ylabel("relative error of $\\omega$")
    for ax in (a1, a2):
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    fig.suptitle("FV solver (MUSCL + Rusanov + SSP-RK2): error and cost", fontsize=10)
    return fig


def flux_fit_figure(rho: np.ndarray, j: np.ndarray, j_err: np.ndarray, *, fits: Sequence[dict]) -> Figure:
    """MD flux-density curve with the calibrated continuum fluxes (top) and normalised residuals (bottom)."""
    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    a1.errorbar(rho, j, j_err, fmt=".", color="k", ms=3, label="MD flux curve")
    for i, f in enumerate(fits):
        a1.plot(f["rho_curve"], f["j_curve"], color=f"C{i}", label=f["label"])
        a2.plot(f["rho"], f["residuals"], "o", ms=3, color=f"C{i}")
    a2.axhline(0.0, color="0.5", lw=0.8)
    a1.set_ylabel(r"$j$ (cm$^{-1}$ s$^{-1}$)")
    a1.legend(fontsize=7)
    a1.set_title("Calibration of $f_{xy}$ = A $\\lambda^2$ on the MD flux curve (Eq. 6)", fontsize=9)
    a2.set_xlabel(r"$\rho$ (particles cm$^{-2}$)")
    a2.set_ylabel("(data - fit)/err")
    return fig
