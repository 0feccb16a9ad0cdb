"""(a) Trajectory deviation and chaos: the distance of two configurations, the growth rate of the
separation of two nearby runs and the horizon it sets, and the order of an error in dt."""

from __future__ import annotations

import math

import numpy as np


def rms_deviation(a: np.ndarray, b: np.ndarray, length: float) -> float:
    """RMS over discs of the distance between two configurations (N, 2), minimum image in y (cm)."""
    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    d[:, 1] -= length * np.round(d[:, 1] / length)
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def divergence_rate(times: np.ndarray, separation: np.ndarray, *, ceiling: float) -> float:
    """Exponential growth rate (s^-1) of the separation of two nearby runs: least-squares slope of
    log(separation) against time over the samples before it first exceeds ``ceiling`` (cm), where
    the growth is still linear in the perturbation."""
    t = np.asarray(times, dtype=np.float64)
    s = np.asarray(separation, dtype=np.float64)
    over = np.nonzero(s > ceiling)[0]
    end = int(over[0]) if len(over) else len(s)
    use = slice(0, end)
    if end < 3 or np.any(s[use] <= 0):
        raise ValueError(f"divergence_rate needs >= 3 positive separations below ceiling={ceiling} cm, got {end}")
    return float(np.polyfit(t[use], np.log(s[use]), 1)[0])


def horizon(rate: float, amplification: float) -> float:
    """The time (s) over which a perturbation grows by ``amplification`` at ``rate`` (s^-1)."""
    if not (rate > 0 and amplification > 1):
        raise ValueError(f"horizon needs rate > 0 and amplification > 1, got {rate}, {amplification}")
    return math.log(amplification) / rate


def log_slope(x: np.ndarray, y: np.ndarray) -> float:
    """Least-squares slope of log y against log x (the order of an error in dt)."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    ok = (x > 0) & (y > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])
