"""What a region of size Delta measures: counting noise and noise-robust estimators of dj/drho
(the test of Eq. (3) of Lee & Leibig 1994, U(rho_o) = dj/drho at rho_o).

The model tested (not assumed). A region of length Delta and width W (area A) at time t holds n
particles: its density rho = n/A = rho_s + e is a long-wave part rho_s (what kinetic-wave theory
calls the density) plus counting noise e (where the discs happen to sit), and its flux
j = sum(v_y)/A. If the flux is kinetic, j = J(rho_s) + (noise carried by the grains), and grains
that make the noise e move at the mean velocity vbar, so to first order about rho_o

    j - jbar = J'(rho_o) (rho_s - rho_o) + vbar e + (velocity noise, uncorrelated with rho).

Regressing j on the measured rho then gives (regression dilution)

    s_OLS = Cov(j, rho) / Var(rho) = vbar + lambda (J' - vbar),  lambda = 1 - sigma_e^2 / Var(rho),

and the conditional mean <v | rho> of kinwave.analysis.flux inherits the same attenuation of
rho dv/drho. Three estimators that the noise does not bias:

- errors in variables (EIV), with the noise variance sigma_e^2 measured by splitting each region
  in two halves of counts n_a (lower), n_b (upper): the long-wave part is nearly the same in both and
  the noise independent, so d = (n_a - n_b) / A is noise plus the wave's own gradient across the
  halves, -Delta rho'/4. That gradient term is removed with the neighbouring regions, whose noise is
  independent of d's: G = -(rho_{k+1} - rho_{k-1}) / 8 carries the same gradient, so
  ``sigma_e^2 = (1 - Delta/L) (<d^2> - <d G>)`` (the factor: the tube holds a fixed N, so a region's
  count noise is that of N p (1 - p) with p = Delta/L, where the halves' difference has N p).
  ``J'_EIV = (Cov(j, rho) - vbar sigma_e^2) / (Var(rho) - sigma_e^2)``;
- an instrument: the same region's density a time tau later, whose counting noise has been
  replaced (the grains have moved on) while the long-wave part persists:
  ``J'_IV = Cov(j(t), rho(t + tau)) / Cov(rho(t), rho(t + tau))``;
- the long-wave Fourier ratio ``Re<j_m rho_m*> / <|rho_m|^2>`` of mode m (wavelength L/m). By mass
  conservation (d rho_m/dt = -i q_m j_m) it is the *instantaneous* phase speed of the mode, which
  mixes the travelling wave with the counting noise that falls into mode m (white noise: n sigma_e^2
  of its power, n regions) and is carried at vbar: ratio = vbar + lambda_m (U_m - vbar) with
  lambda_m = 1 - n sigma_e^2 / <|rho_m|^2>. The corrected ratio, vbar + (ratio - vbar) / lambda_m,
  is the wave's speed if the dilution model holds; the raw one checks U and the flux bookkeeping.

The noise variance of independent random placement, for comparison: N = rho_o W L discs placed
independently give a binomial count, Var(rho) = rho_o (1 - Delta/L) / (Delta W); discs that exclude
each other give less.

Every estimator is a smooth function of sums (moments) over (time, region) samples accumulated per
independent unit (a block of a run, or a seed); errors are jackknife errors over the units.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

MOMENTS = ("n", "rho", "j", "rho2", "rhoj", "half_diff2", "half_diff_grad", "n_lag", "j_rho_lag", "rho_rho_lag", "n_t")


@dataclass(frozen=True)
class RegionFields:
    """Counts and summed v_y per half region, shape (T, 2 n_regions): regions of length
    ``region_length`` are the pairs (2k, 2k + 1). ``width`` W (cm), ``length`` L of the tube (cm)."""

    half_counts: np.ndarray
    half_vsum: np.ndarray
    region_length: float
    width: float
    length: float

    def __post_init__(self) -> None:
        c = np.asarray(self.half_counts)
        if c.ndim != 2 or c.shape[1] % 2 or c.shape[1] < 6:
            raise ValueError(f"half_counts must have shape (T, 2 n_regions) with n_regions >= 3, got {c.shape}")
        if np.shape(self.half_vsum) != c.shape:
            raise ValueError(f"half_vsum shape {np.shape(self.half_vsum)} differs from half_counts {c.shape}")
        for name in ("region_length", "width", "length"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 (cm), got {getattr(self, name)}")

    @property
    def area(self) -> float:
        return self.region_length * self.width

    @property
    def counts(self) -> np.ndarray:
        return self.half_counts[:, 0::2] + self.half_counts[:, 1::2]

    @property
    def density(self) -> np.ndarray:
        return self.counts / self.area

    @property
    def flux(self) -> np.ndarray:
        return (self.half_vsum[:, 0::2] + self.half_vsum[:, 1::2]) / self.area

    @property
    def half_difference(self) -> np.ndarray:
        """(n_a - n_b) / A, lower half minus upper: noise plus the gradient term (cm^-2)."""
        return (self.half_counts[:, 0::2] - self.half_counts[:, 1::2]) / self.area

    @property
    def neighbour_gradient(self) -> np.ndarray:
        """G = -(rho_{k+1} - rho_{k-1}) / 8 (periodic): the gradient term of the half difference,
        from the neighbours (cm^-2)."""
        rho = self.density
        return -(np.roll(rho, -1, axis=1) - np.roll(rho, 1, axis=1)) / 8.0


def from_half_binned(counts: np.ndarray, velocity: np.ndarray, *, length: float, width: float) -> RegionFields:
    """Region fields from counts and mean velocities binned in 2 n regions (kinwave.analysis.fields)."""
    c = np.asarray(counts)
    vsum = np.where(c > 0, np.nan_to_num(np.asarray(velocity, dtype=np.float64)) * c, 0.0)
    return RegionFields(c, vsum, 2.0 * length / c.shape[1], width, length)


def mode_decomposition(f: RegionFields) -> dict[str, np.ndarray | float]:
    """The regression slope Cov(j, rho)/Var(rho) over all (time, region) samples, and the same slope
    rebuilt from the Fourier modes: with N fixed the spatial mean of rho is constant, so by Parseval

        Cov(j, rho) / Var(rho) = sum_m P_m c_m / sum_m P_m,  P_m = <|rho_m|^2>,  c_m = Re<j_m rho_m*> / P_m,

    m = 1 .. n - 1 (the modes m and n - m alike). By continuity (d rho_m/dt = -i q_m j_m, exact for
    region averages) c_m is mode m's power-weighted instantaneous phase speed, so the slope is a
    power-weighted mean of phase speeds: it equals the pattern speed wherever the pattern is
    non-dispersive, whether or not a constitutive j(rho) exists (docs/kinetic_limit.md). Returns
    ``slope``, ``slope_from_modes``, and per mode m = 1 .. n // 2 ``power`` (both halves) and ``ratio``."""
    rho, j = f.density, f.flux
    if np.ptp(rho.sum(axis=1)) > 1e-9 * np.abs(rho.sum(axis=1)).max():
        raise ValueError("the total count changes in time: the mode decomposition needs a fixed N")
    n = rho.shape[1]
    cov = float(np.mean(rho * j) - rho.mean() * j.mean())
    var = float(np.var(rho))
    rk, jk = np.fft.rfft(rho, axis=1), np.fft.rfft(j, axis=1)
    m = np.arange(1, n // 2 + 1)
    both = np.where(2 * m == n, 1.0, 2.0)   # the Nyquist mode of an even n has no partner
    power = both * np.mean(np.abs(rk[:, m]) ** 2, axis=0)
    cross = both * np.mean((jk[:, m] * np.conj(rk[:, m])).real, axis=0)
    return {"slope": cov / var, "slope_from_modes": float(cross.sum() / power.sum()), "modes": m,
            "power": power, "ratio": cross / power}


def binomial_variance(rho0: float, region_length: float, length: float, width: float) -> float:
    """Var(rho) of a region when N = rho0 W L discs are placed independently (binomial count), cm^-4."""
    if not 0 < region_length <= length:
        raise ValueError(f"region_length must be in (0, L = {length}] cm, got {region_length}")
    return rho0 * (1.0 - region_length / length) / (region_length * width)


def moments(f: RegionFields, *, lag: int, modes: Sequence[int]) -> np.ndarray:
    """The sums every estimator here is built from, over all (time, region) samples of ``f``:
    ``MOMENTS`` then, per mode m, sum_t Re(j_m rho_m*) and sum_t |rho_m|^2 (``lag`` in samples, for
    the instrument)."""
    if lag < 1 or lag >= f.half_counts.shape[0]:
        raise ValueError(f"lag must be in 1..{f.half_counts.shape[0] - 1} samples, got {lag}")
    n_regions = f.half_counts.shape[1] // 2
    if any(m < 1 or m > (n_regions - 1) // 2 for m in modes):
        raise ValueError(f"modes must lie in 1..{(n_regions - 1) // 2} for {n_regions} regions, got {list(modes)}")
    rho, j, d = f.density, f.flux, f.half_difference
    base = [rho.size, rho.sum(), j.sum(), (rho * rho).sum(), (rho * j).sum(), (d * d).sum(),
            (d * f.neighbour_gradient).sum(),
            rho[lag:].size, (j[:-lag] * rho[lag:]).sum(), (rho[:-lag] * rho[lag:]).sum(), rho.shape[0]]
    rk, jk = np.fft.rfft(rho, axis=1), np.fft.rfft(j, axis=1)
    per_mode = [x for m in modes for x in ((jk[:, m] * np.conj(rk[:, m])).real.sum(), (np.abs(rk[:, m]) ** 2).sum())]
    return np.array(base + per_mode, dtype=np.float64)


LAG_MOMENTS = ("n_lag", "j_rho_lag", "rho_rho_lag")


def lag_moments(f: RegionFields, lags: Sequence[int]) -> np.ndarray:
    """The instrument's sums (``LAG_MOMENTS``) at each lag of ``lags`` (samples), shape (len(lags), 3):
    put in place of a :func:`moments` vector's own they give the instrument at that lag."""
    rho, j = f.density, f.flux
    if any(lag < 1 or lag >= rho.shape[0] for lag in lags):
        raise ValueError(f"lags must lie in 1..{rho.shape[0] - 1} samples, got {list(lags)}")
    return np.array([[rho[lag:].size, (j[:-lag] * rho[lag:]).sum(), (rho[:-lag] * rho[lag:]).sum()] for lag in lags],
                    dtype=np.float64)


def with_lag(m: np.ndarray, lag_sums: np.ndarray) -> np.ndarray:
    """The moment vector ``m`` (:func:`moments`) with its instrument sums replaced by ``lag_sums``."""
    out = np.array(m, dtype=np.float64)
    out[[MOMENTS.index(k) for k in LAG_MOMENTS]] = lag_sums
    return out


def estimates(m: np.ndarray, *, n_modes: int, region_length: float, length: float) -> dict[str, float]:
    """Every quantity of the module docstring from summed moments ``m`` (:func:`moments`) of regions
    of ``region_length`` in a tube of ``length``."""
    k = dict(zip(MOMENTS, m[: len(MOMENTS)]))
    rho_bar, j_bar = k["rho"] / k["n"], k["j"] / k["n"]
    vbar = k["j"] / k["rho"]
    var = k["rho2"] / k["n"] - rho_bar**2
    cov = k["rhoj"] / k["n"] - rho_bar * j_bar
    noise = (k["half_diff2"] - k["half_diff_grad"]) / k["n"] * (1.0 - region_length / length)
    iv_num = k["j_rho_lag"] / k["n_lag"] - j_bar * rho_bar
    iv_den = k["rho_rho_lag"] / k["n_lag"] - rho_bar**2
    out = {"rho_mean": rho_bar, "v_mean": vbar, "var_rho": var, "noise_var": noise,
           "gradient_share": k["half_diff_grad"] / k["half_diff2"],
           "lambda_noise": 1.0 - noise / var, "slope_ols": cov / var,
           "slope_eiv": (cov - vbar * noise) / (var - noise), "slope_iv": iv_num / iv_den,
           "iv_correlation": iv_den / var}
    tail = m[len(MOMENTS):]
    n_regions = k["n"] / k["n_t"]
    for i in range(n_modes):
        ratio = tail[2 * i] / tail[2 * i + 1]
        lam = 1.0 - n_regions * noise / (tail[2 * i + 1] / k["n_t"])
        out[f"mode_ratio_{i}"] = ratio
        out[f"mode_lambda_{i}"] = lam
        out[f"mode_ratio_corrected_{i}"] = vbar + (ratio - vbar) / lam
    return out


def jackknife(units: np.ndarray, fn: Callable[[np.ndarray], dict[str, float]]) -> dict[str, tuple[float, float]]:
    """``fn`` of the summed moments of all units (rows of ``units``) and its jackknife error over
    the units (leave one out): (value, error) per key."""
    u = np.asarray(units, dtype=np.float64)
    if u.ndim != 2 or u.shape[0] < 2:
        raise ValueError(f"jackknife needs >= 2 independent units of moments, got shape {u.shape}")
    total = u.sum(axis=0)
    full = fn(total)
    loo = [fn(total - row) for row in u]
    n = len(u)
    out = {}
    for key, value in full.items():
        vals = np.array([x[key] for x in loo])
        out[key] = (float(value), float(np.sqrt((n - 1) / n * np.sum((vals - vals.mean()) ** 2))))
    return out


def calibrated_curve(rho: np.ndarray, j: np.ndarray, rho0: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Regression calibration of a conditional j(rho) = rho <v | rho> (kinwave.analysis.flux) for
    Gaussian counting noise: <v | rho> is the velocity at the expected long-wave density
    rho0 + lam (rho - rho0), so the point moves to (rho_hat, rho_hat <v | rho>)."""
    if not 0 < lam <= 1:
        raise ValueError(f"lam (the reliability 1 - noise/variance) must be in (0, 1], got {lam}")
    rho = np.asarray(rho, dtype=np.float64)
    rho_hat = rho0 + lam * (rho - rho0)
    return rho_hat, rho_hat * np.asarray(j, dtype=np.float64) / rho


def collapse_chi2(points: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], degree: int) -> tuple[float, int]:
    """chi2/dof of one polynomial j(rho) of ``degree`` through every (rho, j, j_err) set of ``points``
    (the curves of several rho0): about 1 if they are one curve within their errors."""
    rho = np.concatenate([p[0] for p in points])
    j = np.concatenate([p[1] for p in points])
    err = np.concatenate([p[2] for p in points])
    dof = len(rho) - (degree + 1)
    if dof < 1:
        raise ValueError(f"collapse needs more than {degree + 1} points, got {len(rho)}")
    x = (rho - rho.mean()) / rho.std()
    design = np.vander(x, degree + 1) / err[:, None]
    coef, *_ = np.linalg.lstsq(design, j / err, rcond=None)
    return float(np.sum((design @ coef - j / err) ** 2) / dof), int(dof)


def background_slope(rho0s: Sequence[float], flux: Sequence[float], flux_err: Sequence[float],
                     at: float) -> tuple[float, float]:
    """dJ/drho0 at ``at`` of the flux of homogeneous states J(rho0) = rho0 vbar(rho0) (no counting
    noise: rho0 is exact): derivative of the quadratic through the three rho0 nearest ``at``, with
    its error propagated from the J errors (independent runs)."""
    r = np.asarray(rho0s, dtype=np.float64)
    if len(r) < 3:
        raise ValueError(f"background_slope needs >= 3 densities rho0, got {len(r)}")
    near = np.sort(np.argsort(np.abs(r - at), kind="stable")[:3])
    x = r[near] - at
    # derivative at x = 0 of the Lagrange quadratic: weight of point i = -(sum of the other two x)
    # / prod(x_i - other x)
    w = np.array([-(x.sum() - x[i]) / np.prod(x[i] - np.delete(x, i)) for i in range(3)])
    f, e = np.asarray(flux, dtype=np.float64)[near], np.asarray(flux_err, dtype=np.float64)[near]
    return float(w @ f), float(np.sqrt(np.sum((w * e) ** 2)))
