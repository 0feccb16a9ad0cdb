"""j(rho): batch-means errors against the AR(1) closed form, grouping by count, Eq. (7) fit."""

import numpy as np
import pytest
from scipy.signal import lfilter

from kinwave.analysis import flux
from kinwave.analysis.fields import Fields


def _ar1(phi, n, rng, size=None):
    eps = rng.standard_normal((size, n) if size else n)
    return lfilter([1.0], [1.0, -phi], eps, axis=-1)


def test_batch_means_error_matches_ar1_closed_form():
    # AR(1) x_t = phi x_{t-1} + e_t, var(e) = 1: var(x) = 1/(1-phi^2), and for n >> 1/(1-phi)
    # var(mean) = var(x)/n * (1+phi)/(1-phi) = 1/(n (1-phi)^2).
    phi, n, n_blocks, m = 0.9, 100_000, 20, 60
    rng = np.random.default_rng(42)
    xs = _ar1(phi, n, rng, size=m)
    ses = np.array([flux.batch_means_ratio(x, np.ones(n), n_blocks)[1] for x in xs])
    closed = 1.0 / (np.sqrt(n) * (1 - phi))
    # mean of SE^2 over m series: relative statistical error sqrt(2/(B-1)/m) = 4.2 %; blocks of
    # 5000 >> correlation time 10 leave a bias of O(tau/block) = 0.4 %. 4 sigma -> 17 %.
    assert np.mean(ses**2) / closed**2 == pytest.approx(1.0, abs=0.17)
    # and the naive (uncorrelated) error would be sqrt(19)x smaller: the test can tell them apart
    naive = np.std(xs[0]) / np.sqrt(n)
    assert closed / naive > 4


def test_block_edges_cover_the_record_in_near_equal_blocks():
    for n in range(1, 120):
        for b in range(1, n + 1):
            e = flux.block_edges(n, b)
            sizes = np.diff(e)
            assert e[0] == 0 and e[-1] == n and len(e) == b + 1
            assert sizes.min() >= 1 and sizes.max() - sizes.min() <= 1, (n, b)
    np.testing.assert_array_equal(flux.block_edges(10, 4), [0, 2, 5, 8, 10])
    for b in (0, 11):
        with pytest.raises(ValueError, match="n_blocks must be in 1..10"):
            flux.block_edges(10, b)


def test_ratio_estimator_with_missing_samples():
    rng = np.random.default_rng(3)
    n = 40_000
    numbers = rng.integers(0, 3, n)
    sums = numbers * 2.0 + np.sqrt(numbers) * rng.standard_normal(n)  # mean 2, unit variance each
    r, se = flux.batch_means_ratio(sums, numbers, 200)
    total = numbers.sum()
    # independent unit-variance observations: se = 1/sqrt(total); the batch-means SE has a relative
    # scatter of 1/sqrt(2 (B - 1)) = 5 % with B = 200 blocks (of 200 times: independent, so short
    # blocks suffice), so allow 15 % (3 sigma). tests/test_error_bars.py checks it over many records.
    assert r == pytest.approx(2.0, abs=4 / np.sqrt(total))
    assert se == pytest.approx(1 / np.sqrt(total), rel=0.15)


def _synthetic_fields(rng, n_t=4000, n_reg=15, j0=-4000.0, R=30.0):
    counts = rng.integers(5, 26, size=(n_t, n_reg))
    rho = counts.astype(float)
    v_true = j0 / R * (1 - rho / R)  # so that j = rho v = J0 (rho/R)(1 - rho/R)
    vel = v_true + 20.0 * rng.standard_normal(counts.shape)
    return Fields(np.arange(n_t) * 5e-3, counts, vel, 15.0, 1.0)


def test_flux_density_groups_by_count_and_fit_recovers_parabola():
    rng = np.random.default_rng(7)
    f = _synthetic_fields(rng)
    curve = flux.flux_density(f, n_blocks=20)
    np.testing.assert_array_equal(curve.rho, np.arange(5, 26))
    assert curve.n.sum() == f.counts.size
    truth = -4000.0 * (curve.rho / 30) * (1 - curve.rho / 30)
    pulls = (curve.j - truth) / curve.j_err
    # pulls are ~N(0,1) when the error bars are right: for 21 points |mean| < 4/sqrt(21), std in [0.5, 1.6]
    assert abs(pulls.mean()) < 4 / np.sqrt(len(pulls)) and 0.5 < pulls.std() < 1.6
    fit = flux.fit_parabola(curve, min_samples=10)
    assert fit.J0 == pytest.approx(-4000.0, abs=5 * fit.J0_err)
    assert fit.R == pytest.approx(30.0, abs=5 * fit.R_err)
    assert fit.extremum_rho == pytest.approx(15.0, abs=5 * fit.extremum_rho_err)
    assert fit.J0 < 0  # downward flow: j and J0 negative
    slope, err = fit.slope(10.0)
    assert slope == pytest.approx(-4000 / 30 * (1 - 20 / 30), abs=5 * err)
    s_loc, e_loc = flux.local_slope(curve, 10.0, half_width=3.0, min_samples=10)
    assert s_loc == pytest.approx(-4000 / 30 * (1 - 20 / 30), abs=5 * e_loc)
    r_ext, e_ext = flux.curve_extremum(curve, half_width=4.0, min_samples=10)
    assert r_ext == pytest.approx(15.0, abs=5 * e_ext) and e_ext < 1.0


def test_fit_errors_have_unit_pulls_over_realisations():
    # Monte Carlo check of the propagated error of R: exact parabola + Gaussian noise of known sigma
    rng = np.random.default_rng(11)
    rho = np.arange(3.0, 28.0)
    truth = -4000 * (rho / 30) * (1 - rho / 30)
    sig = np.full_like(rho, 30.0)
    pulls = []
    for _ in range(300):
        c = flux.FluxCurve(rho, truth + sig * rng.standard_normal(len(rho)), sig, np.full(len(rho), 100),
                           rho, rho, 2)
        fit = flux.fit_parabola(c, min_samples=1)
        pulls.append((fit.R - 30.0) / (fit.R_err / fit.error_scale))
    # std of 300 unit pulls is 1 +/- 0.04; the linearised error is good to a few % here: allow 0.15
    assert np.std(pulls) == pytest.approx(1.0, abs=0.15)


def test_empty_regions_do_not_enter_the_curve():
    counts = np.array([[0, 2, 1], [0, 2, 1], [1, 0, 2], [1, 0, 2]])
    vel = np.where(counts > 0, -1.0, np.nan)
    curve = flux.flux_density(Fields(np.arange(4.0), counts, vel, 3.0, 1.0), n_blocks=2)
    np.testing.assert_array_equal(curve.rho, [1.0, 2.0])
    np.testing.assert_array_equal(curve.n, [4, 4])
    np.testing.assert_allclose(curve.j, [-1.0, -2.0])


def test_error_undefined_when_observations_fill_one_block():
    numbers = np.zeros(100)
    numbers[3] = 1
    r, se = flux.batch_means_ratio(numbers * 5.0, numbers, 10)
    assert r == 5.0 and np.isnan(se)


def test_fit_needs_three_points():
    c = flux.FluxCurve(np.array([1.0, 2.0]), np.array([-1.0, -2.0]), np.ones(2), np.array([5, 5]),
                       np.ones(2), np.ones(2), 2)
    with pytest.raises(ValueError, match="min_samples"):
        flux.fit_parabola(c, min_samples=1)
