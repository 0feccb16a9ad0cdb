"""Error bars are the scatter they claim: over many seeded realisations of a reduced scene, the
variance of an estimate equals the mean of its squared reported error.

Guards each error estimate of the measurement path: the local slope's and the measured extremum's
(local quadratic fits), the parabola vertex's (Eq. (7) fit), the batch-means error of a ratio
(kinwave.analysis.flux) and the standard error of independent estimates (kinwave.analysis.waves).
Each ratio var(estimate) / mean(error^2) is 1 for a right error bar; its own scatter over the
realisations is ~4-5 % here, so the bounds are 4 of those wide. The fits scale their covariance by
chi2/dof when it exceeds 1, which inflates the mean squared error by E[max(1, chi2/dof)] (1.05-1.1
for these degrees of freedom): the fits' ratios measured 0.85-0.99 (seeds 11-13), so 0.75-1.1.
"""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.analysis import flux, waves

J0, R = -1700.0, 35.0     # Eq. (7) with the magnitudes of our Fig. 2 fit
REPS = 800


def _eq7(rho: np.ndarray) -> np.ndarray:
    return J0 * (rho / R) * (1 - rho / R)


def _noisy(rng: np.random.Generator, rho: np.ndarray, err: float) -> flux.FluxCurve:
    j = _eq7(rho) + rng.normal(0.0, err, rho.shape)
    e = np.full(rho.shape, err)
    return flux.FluxCurve(rho=rho, j=j, j_err=e, n=np.full(rho.shape, 1000), v=j / rho, v_err=e / rho, n_blocks=10)


def _ratio(pairs: list[tuple[float, float]]) -> float:
    est, err = np.array(pairs).T
    return float(est.var(ddof=1) / np.mean(err**2))


def test_fit_error_bars_match_their_scatter():
    rng = np.random.default_rng(11)
    rho = np.arange(2.0, 33.0, 0.25)
    slope, extremum, vertex = [], [], []
    for _ in range(REPS):
        c = _noisy(rng, rho, 3.0)
        slope.append(flux.local_slope(c, 10.0, half_width=3.0, min_samples=10))
        extremum.append(flux.curve_extremum(c, half_width=4.0, min_samples=10))
        fit = flux.fit_parabola(c, min_samples=10)
        vertex.append((fit.extremum_rho, fit.extremum_rho_err))
    for name, pairs in (("local_slope", slope), ("curve_extremum", extremum), ("parabola vertex", vertex)):
        assert 0.75 < _ratio(pairs) < 1.1, (name, _ratio(pairs))


def test_batch_means_error_matches_its_scatter():
    # a record of 300 times with 0-3 observations each, iid: 3 blocks give a variance estimate
    # with 2 degrees of freedom, unbiased only with its n - 1
    rng = np.random.default_rng(5)
    pairs = []
    for _ in range(4 * REPS):
        numbers = rng.integers(0, 4, 300)
        sums = rng.normal(-40.0 * numbers, 10.0 * np.sqrt(numbers))   # the sum of k draws N(-40, 10^2)
        pairs.append(flux.batch_means_ratio(sums, numbers, 3))
    assert 0.85 < _ratio(pairs) < 1.15, _ratio(pairs)


def test_standard_error_of_independent_estimates_matches_its_scatter():
    rng = np.random.default_rng(9)
    pairs = [tuple(float(x) for x in waves.mean_and_error(rng.normal(5.0, 2.0, 3))) for _ in range(4 * REPS)]
    assert 0.85 < _ratio(pairs) < 1.15, _ratio(pairs)
