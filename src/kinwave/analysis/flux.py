"""The flux-density relation j(rho) and its parabolic fit (Lee & Leibig 1994, Fig. 2 and Eq. (7)).

Text before Fig. 2: "The flux j(rho) for a given density rho is then taken to be rho <v(rho)>, where
<> is a time average over all regions which had a particular density rho." With integer counts per
region the density takes the discrete values count / region_area, so samples are grouped by count.

Errors: region samples at successive times are correlated, so the standard error of <v | count> is
estimated by **batch means**: the steady-state record is cut into ``n_blocks`` contiguous blocks of
equal duration (each much longer than the correlation time); <v|c> is a ratio estimator
sum(v)/number over samples with count c, and its variance from the block totals (S_b, N_b) is
``Var = 1/(B(B-1)) sum_b ((S_b - r N_b) / mean(N))^2`` (standard ratio-estimator batch means;
for a plain time series with one sample per time it reduces to the usual batch-means formula).

Fit: Eq. (7) j = J0 (rho/R)(1 - rho/R) = a rho + b rho^2 with a = J0/R, b = -J0/R^2, which is
linear in (a, b), so a weighted linear least-squares fit gives an exact covariance; J0 = -a^2/b,
R = -a/b, the extremum of j at rho* = R/2, errors by linear propagation. Here y points up and the
flow is downward, so j < 0 and J0 < 0: the extremum is a minimum.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from kinwave.analysis.fields import Fields


@dataclass(frozen=True)
class FluxCurve:
    """j(rho) per density value: ``rho``, ``j``, ``j_err`` (cm^-1 s^-1), ``n`` samples, ``v``, ``v_err``."""

    rho: np.ndarray
    j: np.ndarray
    j_err: np.ndarray
    n: np.ndarray
    v: np.ndarray
    v_err: np.ndarray
    n_blocks: int

    def as_dict(self) -> dict[str, list]:
        """The curve as it is stored in JSON: ``rho``, ``j``, ``j_err``, ``n`` (v follows as j / rho)."""
        return {"rho": self.rho.tolist(), "j": self.j.tolist(), "j_err": self.j_err.tolist(),
                "n": self.n.tolist()}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> FluxCurve:
        """The curve of :meth:`as_dict` (an error stored as null is NaN; v = j / rho; ``n_blocks``
        is not stored: 0)."""
        rho, j = np.asarray(d["rho"], float), np.asarray(d["j"], float)
        err = np.array([np.nan if e is None else e for e in d["j_err"]], float)
        return cls(rho, j, err, np.asarray(d["n"], int), j / rho, err / rho, 0)


def block_edges(n_samples: int, n_blocks: int) -> np.ndarray:
    """The ``n_blocks + 1`` edges of the batch-means blocks of a record of ``n_samples``: edge k at
    k n_samples / n_blocks rounded, i.e. contiguous blocks covering the whole record whose lengths
    differ by at most one sample."""
    if n_blocks < 1 or n_blocks > n_samples:
        raise ValueError(f"n_blocks must be in 1..{n_samples}, got {n_blocks}")
    return np.linspace(0, n_samples, n_blocks + 1).round().astype(int)


def batch_means_ratio(sums: np.ndarray, numbers: np.ndarray, n_blocks: int) -> tuple[float, float]:
    """Ratio estimator sum(sums)/sum(numbers) of a time-ordered record and its batch-means error.

    ``sums[t]``, ``numbers[t]``: the sum and number of observations at each time t (numbers may be
    0). The record is cut into ``n_blocks`` contiguous blocks of (nearly) equal length
    (:func:`block_edges`). The error is NaN when all observations fall in one block.
    """
    if n_blocks < 2:
        raise ValueError(f"n_blocks must be >= 2, got {n_blocks}")
    s = np.asarray(sums, dtype=np.float64)
    m = np.asarray(numbers, dtype=np.float64)
    if len(s) < n_blocks:
        raise ValueError(f"n_blocks={n_blocks} exceeds the record length {len(s)}")
    total = m.sum()
    if total == 0:
        return float("nan"), float("nan")
    r = s.sum() / total
    starts = block_edges(len(s), n_blocks)[:-1]
    sb = np.add.reduceat(s, starts)
    nb = np.add.reduceat(m, starts)
    if np.count_nonzero(nb) < 2:  # observations in a single block: no estimate of their scatter
        return float(r), float("nan")
    resid = (sb - r * nb) / nb.mean()
    var = np.sum(resid**2) / (n_blocks * (n_blocks - 1))
    return float(r), float(np.sqrt(var))


def flux_density(fields: Fields, *, n_blocks: int) -> FluxCurve:
    """j(rho) = rho <v | rho> over every (time, region) sample of ``fields`` (already steady)."""
    counts = fields.counts
    vel = np.where(counts > 0, fields.velocity, 0.0)
    rows = []
    for c in np.unique(counts[counts > 0]):
        mask = counts == c
        numbers = mask.sum(axis=1)
        sums = np.where(mask, vel, 0.0).sum(axis=1)
        v, v_err = batch_means_ratio(sums, numbers, n_blocks)
        rows.append((c / fields.region_area, v, v_err, int(numbers.sum())))
    rho, v, v_err, n = (np.array(x) for x in zip(*rows)) if rows else (np.empty(0),) * 4
    return FluxCurve(rho=rho.astype(float), j=rho * v, j_err=rho * v_err, n=n.astype(int),
                     v=v, v_err=v_err, n_blocks=n_blocks)


@dataclass(frozen=True)
class ParabolaFit:
    """Eq. (7) fit. ``cov_ab`` is the covariance of (a, b) in j = a rho + b rho^2 (scaled, see below)."""

    a: float
    b: float
    cov_ab: np.ndarray
    chi2_dof: float
    dof: int
    error_scale: float = field(default=1.0)

    @property
    def J0(self) -> float:
        return -self.a**2 / self.b

    @property
    def R(self) -> float:
        return -self.a / self.b

    def _err(self, grad: np.ndarray) -> float:
        return float(np.sqrt(grad @ self.cov_ab @ grad))

    @property
    def J0_err(self) -> float:
        return self._err(np.array([-2 * self.a / self.b, self.a**2 / self.b**2]))

    @property
    def R_err(self) -> float:
        return self._err(np.array([-1 / self.b, self.a / self.b**2]))

    @property
    def extremum_rho(self) -> float:
        return self.R / 2

    @property
    def extremum_rho_err(self) -> float:
        return self.R_err / 2

    def j(self, rho: np.ndarray) -> np.ndarray:
        return self.a * rho + self.b * rho**2

    def slope(self, rho: float) -> tuple[float, float]:
        """dj/drho = a + 2 b rho at ``rho`` and its error (Eq. (3) applied to the fit)."""
        return self.a + 2 * self.b * rho, self._err(np.array([1.0, 2.0 * rho]))

    def as_dict(self) -> dict[str, float]:
        return {"J0": self.J0, "J0_err": self.J0_err, "R": self.R, "R_err": self.R_err,
                "chi2_dof": self.chi2_dof, "dof": self.dof, "error_scale": self.error_scale,
                "extremum_rho": self.extremum_rho, "extremum_rho_err": self.extremum_rho_err}


def _usable(curve: FluxCurve, min_samples: int) -> np.ndarray:
    return (curve.n >= min_samples) & np.isfinite(curve.j_err) & (curve.j_err > 0)


def fit_parabola(curve: FluxCurve, *, min_samples: int) -> ParabolaFit:
    """Weighted least-squares fit of Eq. (7) to the points with at least ``min_samples`` samples.

    When chi2/dof > 1 the covariance is scaled by chi2/dof (the points scatter more than their
    errors say, or the parabola is not the true shape); ``error_scale`` records sqrt of that factor.
    """
    use = _usable(curve, min_samples)
    if use.sum() < 3:
        raise ValueError(f"fit_parabola needs >= 3 points with n >= min_samples={min_samples}, got {use.sum()}")
    rho, j, w = curve.rho[use], curve.j[use], 1.0 / curve.j_err[use]
    design = np.column_stack([rho, rho**2]) * w[:, None]
    coef, *_ = np.linalg.lstsq(design, j * w, rcond=None)
    cov = np.linalg.inv(design.T @ design)
    dof = int(use.sum() - 2)
    chi2 = float(np.sum(((design @ coef) - j * w) ** 2))
    chi2_dof = chi2 / dof if dof > 0 else float("nan")
    scale = float(np.sqrt(max(1.0, chi2_dof))) if dof > 0 else 1.0
    return ParabolaFit(float(coef[0]), float(coef[1]), cov * scale**2, chi2_dof, dof, scale)


def _local_quadratic(curve: FluxCurve, rho0: float, half_width: float, min_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Weighted fit j = c0 + c1 (rho - rho0) + c2 (rho - rho0)^2 to the points within ``half_width``;
    coefficients and covariance (scaled by chi2/dof when > 1)."""
    use = _usable(curve, min_samples) & (np.abs(curve.rho - rho0) <= half_width)
    if use.sum() < 4:
        raise ValueError(
            f"local fit at rho0={rho0}: only {use.sum()} points with n >= {min_samples} within "
            f"half_width={half_width}; need >= 4")
    x, j, w = curve.rho[use] - rho0, curve.j[use], 1.0 / curve.j_err[use]
    design = np.column_stack([np.ones_like(x), x, x**2]) * w[:, None]
    coef, *_ = np.linalg.lstsq(design, j * w, rcond=None)
    cov = np.linalg.inv(design.T @ design)
    dof = int(use.sum() - 3)
    chi2_dof = float(np.sum((design @ coef - j * w) ** 2)) / dof if dof > 0 else 1.0
    return coef, cov * max(1.0, chi2_dof)


def local_slope(curve: FluxCurve, rho0: float, *, half_width: float, min_samples: int) -> tuple[float, float]:
    """dj/drho at ``rho0`` from the measured curve: weighted quadratic fit of the points within
    ``half_width`` of ``rho0`` (centred at rho0, so the slope is the linear coefficient)."""
    coef, cov = _local_quadratic(curve, rho0, half_width, min_samples)
    return float(coef[1]), float(np.sqrt(cov[1, 1]))


def curve_extremum(curve: FluxCurve, *, half_width: float, min_samples: int) -> tuple[float, float]:
    """Density of the minimum of the measured j(rho) (no parabola assumed): vertex of a local
    quadratic around the lowest well-sampled point, rho* = rho_min - c1 / (2 c2), with its error."""
    use = _usable(curve, min_samples)
    if not use.any():
        raise ValueError(f"curve_extremum: no point with n >= {min_samples}")
    rho_min = float(curve.rho[use][np.argmin(curve.j[use])])
    coef, cov = _local_quadratic(curve, rho_min, half_width, min_samples)
    if not coef[2] > 0:
        raise ValueError(f"curve_extremum: the local quadratic around rho = {rho_min} is not convex")
    grad = np.array([0.0, -1 / (2 * coef[2]), coef[1] / (2 * coef[2] ** 2)])
    return rho_min - float(coef[1] / (2 * coef[2])), float(np.sqrt(grad @ cov @ grad))
