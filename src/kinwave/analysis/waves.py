"""Velocity of density fluctuations measured from the space-time density field (Lee & Leibig 1994,
the paragraph after Eq. (3): "we measure the wave velocities for several values of rho_o").

Method (cross-correlation peak tracking). With d rho(t, k) the density in region k minus its mean
over the record, the space-time correlation

    C(tau, s) = < d rho(t, k) d rho(t + tau, k + s) >_(t, k)        (k + s periodic)

of a pattern travelling rigidly at speed U peaks at s = U tau / dy. For each lag tau = 1, 2, ...
samples we locate the peak in s, refine it below one region by a 3-point parabola through the
maximum and its two neighbours, and unwrap it across the periodic seam by continuity with the
previous lag. U is the least-squares slope of the displacement against tau. Tracking the peak over
increasing lags (rather than a single lag) averages out the sub-bin interpolation error, which is
periodic in the fractional displacement, and uses the whole coherent lifetime of the pattern; lags
stop at ``max_lag`` or when the peak correlation falls below ``min_correlation`` times C(0, 0)
(the pattern has dissolved and the peak is noise). A positive U means the pattern moves up (+y),
in the same lab frame in which the flow velocity is negative.

Fourier phase speeds (dispersion): the mode m of wavelength L/m, rho_m(t) = sum_k rho(t,k)
exp(-i q_m y_k), q_m = 2 pi m / L, of a travelling pattern rotates as exp(-i q_m U tau), so
U_m = -slope of arg <rho_m(t+tau) rho_m(t)*>_t against tau, divided by q_m. Non-dispersive
(kinetic) waves have U_m independent of m.

Errors come from independent blocks of the record (and, one level up, independent seeds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinwave.analysis.flux import block_edges


@dataclass(frozen=True)
class Track:
    """Peak displacement (cm) of the space-time correlation against lag (s), and the fitted U."""

    lags: np.ndarray
    displacement: np.ndarray
    peak: np.ndarray
    U: float


def _check(density: np.ndarray, dt: float) -> np.ndarray:
    d = np.asarray(density, dtype=np.float64)
    if d.ndim != 2 or d.shape[1] < 3:
        raise ValueError(f"density must have shape (T, n_regions >= 3), got {d.shape}")
    if not dt > 0:
        raise ValueError(f"dt must be > 0 s, got {dt}")
    return d


def correlation(density: np.ndarray, lag: int) -> np.ndarray:
    """C(lag, s) for s = 0..n_regions-1 (periodic), from the fluctuation about each region's mean."""
    d = density - density.mean(axis=0)
    f = np.fft.fft(d, axis=1)
    n_t = d.shape[0] - lag
    cross = np.conj(f[:n_t]) * f[lag:lag + n_t]
    return np.fft.ifft(cross.mean(axis=0)).real / d.shape[1]


def peak_position(c: np.ndarray) -> tuple[float, float]:
    """Sub-bin position (in bins, in [0, n)) and height of the periodic maximum of ``c``."""
    n = len(c)
    k = int(np.argmax(c))
    lo, mid, hi = c[(k - 1) % n], c[k], c[(k + 1) % n]
    denom = lo - 2 * mid + hi
    off = 0.5 * (lo - hi) / denom if denom < 0 else 0.0
    return (k + off) % n, float(mid - 0.25 * (lo - hi) * off)


def track_peak(density: np.ndarray, dt: float, region_length: float, *, max_lag: float,
               min_correlation: float) -> Track:
    """Cross-correlation peak displacement against lag and its slope U (cm s^-1)."""
    d = _check(density, dt)
    n_regions = d.shape[1]
    n_lag = int(round(max_lag / dt))
    if n_lag < 2 or n_lag >= d.shape[0] // 2:
        raise ValueError(f"max_lag={max_lag} s must span >= 2 samples and < half the record "
                         f"({d.shape[0]} samples of {dt} s)")
    c0 = correlation(d, 0)[0]
    if not c0 > 0:
        raise ValueError("density field has no fluctuations: wave velocity undefined")
    lags, disp, peaks = [0.0], [0.0], [1.0]
    prev = 0.0
    for lag in range(1, n_lag + 1):
        pos, height = peak_position(correlation(d, lag))
        if height < min_correlation * c0:
            break
        pos += n_regions * np.round((prev - pos) / n_regions)  # unwrap by continuity
        prev = pos
        lags.append(lag * dt)
        disp.append(pos * region_length)
        peaks.append(height / c0)
    if len(lags) < 3:
        raise ValueError(f"correlation peak fell below min_correlation={min_correlation} within 2 lags; "
                         "no coherent travelling pattern to measure")
    lag_arr, disp_arr = np.array(lags), np.array(disp)
    slope = np.polyfit(lag_arr, disp_arr, 1)[0]
    return Track(lag_arr, disp_arr, np.array(peaks), float(slope))


def mode_speeds(density: np.ndarray, dt: float, length: float, modes: list[int], *,
                max_lag: float) -> np.ndarray:
    """Phase speed U_m (cm s^-1) of each Fourier mode m (wavelength L/m) of the density field."""
    d = _check(density, dt)
    n_regions = d.shape[1]
    top = (n_regions - 1) // 2  # below Nyquist: for even n the mode n/2 is real and has no direction
    if any(m < 1 or m > top for m in modes):
        raise ValueError(f"modes must lie in 1..{top} (below the Nyquist mode of {n_regions} regions), got {modes}")
    n_lag = int(round(max_lag / dt))
    if n_lag < 2 or n_lag >= d.shape[0] // 2:
        raise ValueError(f"max_lag={max_lag} s must span >= 2 samples and < half the record")
    amp = np.fft.fft(d - d.mean(), axis=1)  # amp[:, m] = sum_k rho exp(-2 pi i m k / n)
    lags = np.arange(n_lag + 1)
    out = []
    for m in modes:
        a = amp[:, m]
        phase = np.unwrap([np.angle(np.mean(a[lag:] * np.conj(a[:len(a) - lag]))) for lag in lags])
        q = 2 * np.pi * m / length
        out.append(-np.polyfit(lags * dt, phase, 1)[0] / q)
    return np.array(out)


def blocks(n_samples: int, n_blocks: int) -> list[slice]:
    """``n_blocks`` contiguous, (nearly) equal slices of a record of ``n_samples`` (the batch-means
    blocks, kinwave.analysis.flux.block_edges)."""
    edges = block_edges(n_samples, n_blocks)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:])]


def mean_and_error(values: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error of independent estimates (blocks or seeds) along ``axis``."""
    v = np.asarray(values, dtype=np.float64)
    n = v.shape[axis]
    if n < 2:
        raise ValueError(f"need >= 2 independent estimates for an error bar, got {n}")
    return v.mean(axis=axis), v.std(axis=axis, ddof=1) / np.sqrt(n)


@dataclass(frozen=True)
class BlockMeasurement:
    """Per-block wave speed ``U`` (B,) and Fourier phase speeds ``mode_U`` (B, len(modes)), cm s^-1."""

    U: np.ndarray
    modes: list[int]
    mode_U: np.ndarray
    block_duration: float

    def as_dict(self) -> dict[str, object]:
        u, u_err = mean_and_error(self.U)
        mu, mu_err = mean_and_error(self.mode_U)
        return {"U": float(u), "U_err": float(u_err), "U_blocks": self.U.tolist(), "modes": list(self.modes),
                "mode_U": mu.tolist(), "mode_U_err": mu_err.tolist(), "mode_U_blocks": self.mode_U.tolist(),
                "block_duration": self.block_duration, "n_blocks": len(self.U)}


def measure_blocks(density: np.ndarray, dt: float, length: float, *, n_blocks: int, max_lag: float,
                   min_correlation: float, modes: list[int], mode_max_lag: float) -> BlockMeasurement:
    """Wave speed by peak tracking and mode phase speeds in each of ``n_blocks`` blocks of the record."""
    d = _check(density, dt)
    region_length = length / d.shape[1]
    us, mus = [], []
    for s in blocks(d.shape[0], n_blocks):
        us.append(track_peak(d[s], dt, region_length, max_lag=max_lag, min_correlation=min_correlation).U)
        mus.append(mode_speeds(d[s], dt, length, modes, max_lag=mode_max_lag))
    return BlockMeasurement(np.array(us), list(modes), np.array(mus), d.shape[0] * dt / n_blocks)
