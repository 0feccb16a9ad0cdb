"""Figures of the interface model: the paper's Fig 3 (density strips) and Fig 4 (contrast), and
the speed-against-error plot of fixed-step marching."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from kinwave.io import safe_write  # noqa: E402

DPI = 100




def density_strips(path: str | Path, strips: list[tuple[np.ndarray, np.ndarray, str]], *,
                   length: float, r: float) -> Path:
    """Fig 3: one horizontal strip per (positions, densities, label); linear grayscale, white = 0,
    black = R, as the paper's caption says."""
    fig, axes = plt.subplots(len(strips), 1, figsize=(8, 1.3 * len(strips) + 0.4), squeeze=False)
    for ax, (pos, den, label) in zip(axes[:, 0], strips):
        # a region of density rho_i spans [x_i, x_{i+1}); the one before x_0 wraps from the last
        edges = np.concatenate([[0.0], pos, [length]])
        values = np.concatenate([[den[-1]], den])[None, :]
        ax.pcolormesh(edges, [0, 1], values, cmap="gray_r", vmin=0.0, vmax=r, shading="flat")
        ax.set_yticks([])
        ax.set_xlim(0, length)
        ax.set_title(label, fontsize=9, loc="left")
    axes[-1, 0].set_xlabel("x / L")
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)


def contrast_figure(path: str | Path, *, few: dict[str, Any], many: dict[str, Any]) -> Path:
    """Fig 4: (a) M(t) - M(0), mean of few runs, with the first-generation curve (dashed) and the
    initial tangent (dotted); (b) the mean of many runs with error bands, log time axis."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    a.plot(few["t"], few["mean"], "k-", lw=1.2, label=f"simulation, mean of {few['runs']} runs")
    a.plot(few["t"], few["theory"], "k--", lw=1.0, label="first-generation collapses (analytic)")
    a.plot(few["t"], few["tangent"], "k:", lw=1.0, label="exact initial slope")
    a.set_ylim(0, 1.15 * np.max(few["mean"]))
    a.set_xlim(0, few["t"][-1])
    a.set_xlabel("t  [R L / J0]")
    a.set_ylabel("M(t) - M(0)")
    a.set_title(f"(a) N0 = {few['n0']}, densities in [{few['rho_min']}, {few['rho_max']}]", fontsize=9)
    a.legend(fontsize=8, loc="lower right")
    t = many["t"][1:]
    mean, sem, sd = many["mean"][1:], many["sem"][1:], many["sd"][1:]
    b.fill_between(t, mean - sd, mean + sd, color="0.85", label="±1 sd of one run")
    b.fill_between(t, mean - 2 * sem, mean + 2 * sem, color="0.55", label="±2 s.e. of the mean")
    b.plot(t, mean, "k-", lw=1.0, label=f"mean of {many['runs']} runs")
    b.plot(t, many["theory"][1:], "k--", lw=1.0, label="first-generation collapses (analytic)")
    b.plot(t, many["tangent"][1:], "k:", lw=1.0, label="exact initial slope")
    b.axhline(many["two_w"] - many["m0"], color="0.4", lw=0.8, ls="-.", label="2W - M(0) (paper: M -> 2W)")
    b.set_xscale("log")
    b.set_ylim(0, 1.1 * (many["two_w"] - many["m0"]))
    b.set_xlim(t[0], t[-1])
    b.set_xlabel("t  [R L / J0]")
    b.set_title(f"(b) N0 = {many['n0']}, {many['runs']} runs", fontsize=9)
    b.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)


def speed_vs_error(path: str | Path, comparison: dict[str, Any]) -> Path:
    """Error of fixed-step marching against the exact event-driven result, against wall time."""
    rows = comparison["marching"]
    cost = [row["seconds"] for row in rows]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.loglog(cost, [row["max_abs_error_contrast"] for row in rows], "ko-", label="max |M_dt - M|")
    ax.loglog(cost, [row["max_rel_error_count"] for row in rows], "s--", color="0.5", label="max |N_dt - N| / N")
    for row in rows:
        ax.annotate(f"{row['steps']}", (row["seconds"], row["max_abs_error_contrast"]), fontsize=7,
                    xytext=(3, 3), textcoords="offset points")
    ax.axvline(comparison["exact_seconds"], color="k", lw=0.8, ls=":",
               label="exact event-driven (error 0 by construction)")
    ax.set_xlabel("wall time of one run [s] (shared machine)")
    ax.set_ylabel("error against the exact run")
    ax.set_title(f"fixed-step marching, N0 = {comparison['n0']} (labels: number of steps)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return safe_write.save_figure(fig, path, DPI)
