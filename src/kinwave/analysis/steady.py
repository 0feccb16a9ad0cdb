"""Detecting the steady state from the data ("once the system has reached a steady state", text
before Fig. 2 of Lee & Leibig 1994).

Criterion (a Geweke-type comparison of the start of the record with its end). The signal is the
centre-of-mass vertical velocity V(t) (mean v_y over all particles). For a candidate start t_c let
A be the ``probe`` seconds right after t_c and B the last ``last_fraction`` of the record after t_c.
Then

    z(t_c) = (mean_A - mean_B) / sqrt(SE_A^2 + SE_B^2),

where SE_B is the batch-means error of mean_B (``n_batches`` batches) and SE_A the standard
deviation of the means of consecutive ``probe``-long blocks of B: the scatter a probe-long mean has
in the steady state, time correlation included. (Estimating SE_A from A itself would let a
transient inflate its own error bar and hide.) The steady state starts at the first candidate t_c
(on a grid of spacing ``step``) with |z| <= ``z_max`` and at least ``min_remaining`` seconds of
data after it: its first ``probe`` seconds are statistically indistinguishable from its end, so no
relaxation transient is averaged even in a window as short as the probe. A still-accelerating flow
(the paper's very small rho0, where "a steady state is not reached") or a record too short to relax
gives |z| > z_max at every candidate and raises :class:`SteadyStateNotReached`, whose message
states the criterion.

A second condition guards the reference itself: the last part B must show no linear trend. The
``n_batches`` batch means of B are regressed on time, and the slope's t statistic (``n_batches - 2``
degrees of freedom) must not exceed the two-sided quantile of the same false-alarm rate as
``z_max``. Without it a record whose end is still drifting, e.g. discs that stop colliding and fall
freely, passes the Geweke test, because the drift inflates the error bar of B it is compared with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from kinwave.analysis.fields import Fields
from kinwave.analysis.flux import batch_means_ratio


class SteadyStateNotReached(RuntimeError):
    """The run never satisfies the steady-state criterion (message names the criterion)."""


@dataclass(frozen=True)
class SteadyState:
    time: float           # s, start of the steady state
    index: int            # first sample index in the steady state
    z: float              # the criterion's statistic at that start
    criterion: str

    def as_dict(self) -> dict[str, object]:
        return {"time": self.time, "index": self.index, "z": self.z, "criterion": self.criterion}


def _criterion(probe: float, last_fraction: float, n_batches: int, z_max: float) -> str:
    return (f"|z| <= {z_max}, z = (mean over the first {probe:g} s after t_s - mean over the last "
            f"{last_fraction:g} of the record) / their steady-state error (from blocks of the last part, "
            f"{n_batches} batches), and no linear trend in the last part (|t| of the slope of its "
            f"{n_batches} batch means <= {_t_max(n_batches, z_max):.3g}), signal = centre-of-mass v_y")


def _t_max(n_batches: int, z_max: float) -> float:
    """The t-quantile with n_batches - 2 dof of the same two-sided false-alarm rate as |z| <= z_max."""
    return float(special.stdtrit(n_batches - 2, special.ndtr(z_max)))  # t quantile at the normal CDF of z_max


def trend_t(signal: np.ndarray, *, last_fraction: float, n_batches: int) -> float:
    """t statistic of the slope of the batch means of the last part of ``signal`` against time."""
    x = np.asarray(signal, dtype=np.float64)
    b = x[len(x) - int(round(last_fraction * len(x))):]
    size = len(b) // n_batches  # equal batches, the remainder dropped (not flux.block_edges, which covers it)
    means = b[: size * n_batches].reshape(n_batches, size).mean(axis=1)
    centre = np.arange(n_batches) - (n_batches - 1) / 2
    slope = float(centre @ means / (centre @ centre))
    resid = means - means.mean() - slope * centre
    s2 = float(resid @ resid) / (n_batches - 2)
    se = np.sqrt(s2 / float(centre @ centre))
    if se == 0.0:
        return 0.0 if slope == 0.0 else float("inf")
    return slope / se


def geweke_z(signal: np.ndarray, *, n_probe: int, last_fraction: float, n_batches: int) -> float:
    """z statistic comparing the first ``n_probe`` samples of ``signal`` with its last part."""
    x = np.asarray(signal, dtype=np.float64)
    b = x[len(x) - int(round(last_fraction * len(x))):]
    n_blocks = len(b) // n_probe
    if n_blocks < 2:
        raise ValueError(f"the last part ({len(b)} samples) holds fewer than 2 probes of {n_probe} samples")
    mb, sb = batch_means_ratio(b, np.ones(len(b)), n_batches)
    sa = float(np.std(b[: n_blocks * n_probe].reshape(n_blocks, n_probe).mean(axis=1), ddof=1))
    se = np.hypot(sa, sb)
    ma = float(x[:n_probe].mean())
    return float((ma - mb) / se) if se > 0 else (0.0 if ma == mb else float("inf"))


def detect(times: np.ndarray, signal: np.ndarray, *, step: float, min_remaining: float, probe: float = 0.5,
           last_fraction: float = 0.5, n_batches: int = 5, z_max: float = 3.0) -> SteadyState:
    """Start of the steady state of ``signal`` (e.g. centre-of-mass velocity) sampled at ``times``."""
    if not step > 0:
        raise ValueError(f"step must be > 0 s, got {step}")
    if not probe > 0:
        raise ValueError(f"probe must be > 0 s, got {probe}")
    if not 0 < last_fraction < 1:
        raise ValueError(f"last_fraction must be in (0, 1), got {last_fraction}")
    if not min_remaining >= 4 * probe / last_fraction:
        raise ValueError(f"min_remaining must be >= 4 probe / last_fraction = {4 * probe / last_fraction:g} s "
                         f"(the last part must hold several probes), got {min_remaining}")
    if n_batches < 3:
        raise ValueError(f"n_batches must be >= 3 (the trend test fits a line to the batch means), got {n_batches}")
    if not z_max > 0:
        raise ValueError(f"z_max must be > 0, got {z_max}")
    t = np.asarray(times, dtype=np.float64)
    x = np.asarray(signal, dtype=np.float64)
    n_probe = max(1, int(round(probe / float(np.median(np.diff(t))))))
    crit = _criterion(probe, last_fraction, n_batches, z_max)
    t_max = _t_max(n_batches, z_max)
    zs = []
    for t_c in np.arange(t[0], t[-1] - min_remaining + 1e-12, step):
        i = int(np.searchsorted(t, t_c - 1e-12))
        z = geweke_z(x[i:], n_probe=n_probe, last_fraction=last_fraction, n_batches=n_batches)
        drifting = abs(trend_t(x[i:], last_fraction=last_fraction, n_batches=n_batches)) > t_max
        if abs(z) <= z_max and not drifting:
            return SteadyState(float(t[i]), i, z, crit)
        zs.append(float("inf") if drifting else abs(z))
    if not zs:
        raise SteadyStateNotReached(
            f"record of {t[-1] - t[0]:.3g} s is too short for min_remaining = {min_remaining} s: {crit}")
    raise SteadyStateNotReached(
        f"steady state never reached: smallest |z| = {min(zs):.3g} (inf: the last part drifts) over starts "
        f"{t[0]:.3g}..{t[0] + step * (len(zs) - 1):.3g} s (min_remaining = {min_remaining} s): {crit}")


def steady_part(fields: Fields, *, min_remaining: float, step: float, probe: float,
                last_fraction: float, n_batches: int, z_max: float) -> tuple[SteadyState, Fields]:
    """Detect the steady state of the centre-of-mass velocity of ``fields`` and return the part after it."""
    state = detect(fields.times, fields.centre_of_mass_velocity(), step=step, min_remaining=min_remaining,
                   probe=probe, last_fraction=last_fraction, n_batches=n_batches,
                   z_max=z_max)
    return state, fields.window(state.time)
