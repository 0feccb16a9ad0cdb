"""Figures of the interface model: the paper's Fig 3 (density strips) and Fig 4 (contrast), and
the speed-against-error plot of fixed-step marching. Units of the model: densities in R, positions
in L, times in R L / J0. Each function takes its data first and returns a matplotlib Figure."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure


def density_strips(strips: list[tuple[np.ndarray, np.ndarray, str]], *, length: float, r: float) -> Figure:
    """Fig 3: one horizontal strip per (positions, densities, label); linear grayscale, white = 0,
    black = R, as the paper's caption says, with a colour bar in units of R."""
    fig = Figure(figsize=(8, 1.3 * len(strips) + 0.9), layout="constrained")
    axes = fig.subplots(len(strips), 1, squeeze=False)[:, 0]
    mesh = None
    for ax, (pos, den, label) in zip(axes, strips):
        # a region of density rho_i spans [x_i, x_{i+1}); the one before x_0 wraps from the last
        edges = np.concatenate([[0.0], pos, [length]])
        values = np.concatenate([[den[-1]], den])[None, :]
        mesh = ax.pcolormesh(edges, [0, 1], values, cmap=matplotlib.colormaps["gray_r"], vmin=0.0, vmax=r,
                             shading="flat")
        ax.set_yticks([])
        ax.set_xlim(0, length)
        ax.set_title(label, fontsize=9, loc="left")
    axes[-1].set_xlabel("position x (units of L)")
    fig.colorbar(mesh, ax=list(axes), label=r"density $\rho$ (units of R)", pad=0.01)
    return fig


def contrast_figure(few: dict[str, Any], many: dict[str, Any]) -> Figure:
    """Fig 4: (a) M(t) - M(0), mean of few runs, with the first-generation curve (dashed) and the
    initial tangent (dotted); (b) the mean of many runs with error bands, log time axis."""
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    a, b = fig.subplots(1, 2)
    a.plot(few["t"], few["mean"], "k-", lw=1.2, label=f"simulation, mean of {few['runs']} runs")
    a.plot(few["t"], few["theory"], "k--", lw=1.0, label="first-generation collapses (analytic)")
    a.plot(few["t"], few["tangent"], "k:", lw=1.0, label=r"exact initial slope (units of J$_0$/L)")
    a.set_ylim(0, 1.15 * np.max(few["mean"]))
    a.set_xlim(0, few["t"][-1])
    a.set_xlabel(r"time t (units of R L / J$_0$)")
    a.set_ylabel("M(t) - M(0) (units of R)")
    a.set_title(f"(a) N0 = {few['n0']}, densities in [{few['rho_min']}, {few['rho_max']}] R", fontsize=9)
    a.legend(fontsize=8, loc="lower right")
    t = many["t"][1:]
    mean, sem, sd = many["mean"][1:], many["sem"][1:], many["sd"][1:]
    b.fill_between(t, mean - sd, mean + sd, color="0.85", label="±1 sd of one run")
    b.fill_between(t, mean - 2 * sem, mean + 2 * sem, color="0.55", label="±2 s.e. of the mean")
    b.plot(t, mean, "k-", lw=1.0, label=f"mean of {many['runs']} runs")
    b.plot(t, many["theory"][1:], "k--", lw=1.0, label="first-generation collapses (analytic)")
    b.plot(t, many["tangent"][1:], "k:", lw=1.0, label="exact initial slope")
    b.axhline(many["two_w"] - many["m0"], color="0.4", lw=0.8, ls="-.",
              label=f"2W - M(0) = {many['two_w'] - many['m0']:.3g} R (paper: M -> 2W)")
    b.set_xscale("log")
    b.set_ylim(0, 1.1 * (many["two_w"] - many["m0"]))
    b.set_xlim(t[0], t[-1])
    b.set_xlabel(r"time t (units of R L / J$_0$)")
    b.set_ylabel("M(t) - M(0) (units of R)")
    b.set_title(f"(b) N0 = {many['n0']}, {many['runs']} runs", fontsize=9)
    b.legend(fontsize=7, loc="upper left")
    return fig


def speed_vs_error(comparison: dict[str, Any], *, cost: Sequence[float], cost_label: str,
                   exact_cost: float | None = None) -> Figure:
    """Error of fixed-step marching against the exact event-driven result, against the ``cost`` of
    each row of ``comparison["marching"]`` (labelled ``cost_label``), and the exact solver's
    ``exact_cost`` as a vertical line where it is on the same axis."""
    rows = comparison["marching"]
    fig = Figure(figsize=(6, 4.2), layout="constrained")
    ax = fig.subplots()
    ax.loglog(cost, [row["max_abs_error_contrast"] for row in rows], "ko-", label="max |M_dt - M| (units of R)")
    ax.loglog(cost, [row["max_rel_error_count"] for row in rows], "s--", color="0.5", label="max |N_dt - N| / N")
    for x, row in zip(cost, rows):
        ax.annotate(f"{row['steps']}", (x, row["max_abs_error_contrast"]), fontsize=7,
                    xytext=(3, 3), textcoords="offset points")
    exact = f"exact event-driven solver: error 0 by construction, {comparison['exact_events']} events"
    if exact_cost is not None:
        ax.axvline(exact_cost, color="k", lw=0.8, ls=":", label=exact)
    else:
        ax.text(0.02, 0.02, exact, transform=ax.transAxes, fontsize=7)
    ax.set_xlabel(cost_label)
    ax.set_ylabel("error against the exact run")
    ax.set_title(f"fixed-step marching, N0 = {comparison['n0']} (labels: number of steps)", fontsize=9)
    ax.legend(fontsize=8)
    return fig
