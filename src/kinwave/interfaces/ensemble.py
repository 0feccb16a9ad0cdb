"""Ensembles of interface-model runs and the numbers read off them for the paper's Figs 3 and 4:
contrast curves, the measured initial slope, the late-time contrast, the crossover time, N(t) at
a fixed time, and fixed-step marching against the exact solver (speed against error).

Every run draws its initial state from its own child of a ``numpy.random.SeedSequence``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinwave.interfaces.march import march
from kinwave.interfaces.model import evolve, initial_state, simulate


@dataclass(frozen=True)
class Ensemble:
    """N(t) and M(t) of independent runs: arrays of shape (runs, times)."""

    times: np.ndarray
    count: np.ndarray
    contrast: np.ndarray

    def mean_and_sem(self) -> tuple[np.ndarray, np.ndarray]:
        """Mean of M(t) - M(0) over runs and its standard error (runs are independent)."""
        d = self.contrast - self.contrast[:, :1]
        return d.mean(axis=0), d.std(axis=0, ddof=1) / np.sqrt(d.shape[0])


def ensemble(
    n0: int, rho_min: float, rho_max: float, times: Sequence[float] | np.ndarray, runs: int,
    seed: np.random.SeedSequence, **model: Any,
) -> Ensemble:
    """``runs`` independent runs of ``simulate`` (no snapshots), seeded by children of ``seed``."""
    t = np.asarray(times, dtype=float)
    count = np.empty((runs, t.size), np.int64)
    contrast = np.empty((runs, t.size))
    for i, child in enumerate(seed.spawn(runs)):
        run = simulate(n0, rho_min, rho_max, t, seed=child, snapshots=False, **model)
        count[i], contrast[i] = run.count, run.contrast
    return Ensemble(t, count, contrast)


def fitted_initial_slope(ens: Ensemble) -> tuple[float, float]:
    """Initial slope of M(t) from a per-run least-squares fit M(t) - M(0) = s t + q t^2 (the t^2
    term absorbs the curvature of the early regime); returns the mean of s and its standard error."""
    t = ens.times[1:]
    design = np.vstack([t, t * t]).T
    d = (ens.contrast - ens.contrast[:, :1])[:, 1:]
    s = np.linalg.lstsq(design, d.T, rcond=None)[0][0]
    return float(s.mean()), float(s.std(ddof=1) / np.sqrt(s.size))


def crossover_time(m0: float, slope: float, m_late: float) -> float:
    """Where the initial tangent M(0) + slope t reaches the late-time contrast."""
    return (m_late - m0) / slope


def _median_seconds(fn: Any, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def marching_comparison(
    n0: int, rho_min: float, rho_max: float, times: np.ndarray, steps: Sequence[int], repeats: int,
    seed: np.random.SeedSequence, *, length: float, j0: float, r: float,
) -> dict[str, Any]:
    """One initial state evolved exactly and by fixed-step marching with dt = times[-1]/steps.

    Errors against the exact run over ``times``: max |M_dt - M|, and max |N_dt - N|/N; costs are
    median wall times of ``repeats`` runs (compilation excluded by a warm-up call).
    """
    x, rho = initial_state(n0, rho_min, rho_max, length=length, r=r, rng=np.random.default_rng(seed))
    model = {"length": length, "j0": j0, "r": r}
    exact = evolve(x, rho, times, snapshots=False, **model)
    rows = []
    march(x, rho, times[:1], float(times[-1]), **model)  # compile
    for n_steps in steps:
        dt = float(times[-1]) / n_steps
        count, contrast = march(x, rho, times, dt, **model)
        rows.append({
            "steps": int(n_steps),
            "dt": dt,
            "max_abs_error_contrast": float(np.max(np.abs(contrast - exact.contrast))),
            "max_rel_error_count": float(np.max(np.abs(count - exact.count) / exact.count)),
            "seconds": _median_seconds(lambda dt=dt: march(x, rho, times, dt, **model), repeats),
        })
    exact_seconds = _median_seconds(lambda: evolve(x, rho, times, snapshots=False, **model), repeats)
    return {"n0": n0, "exact_seconds": exact_seconds, "exact_events": exact.n_events, "marching": rows,
            "exact_contrast": exact.contrast, "exact_count": exact.count}
