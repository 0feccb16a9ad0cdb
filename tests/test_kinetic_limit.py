"""kinwave.analysis.kinetic_limit on synthetic fields with a known j(rho) and known counting noise.

The synthetic tube: a long-wave density rho_s(y - U t) = rho0 + the sum of modes 1-3 (wavelengths L,
L/2, L/3, amplitude delta each, seeded phases: nearly Gaussian) travelling rigidly at the kinetic
speed U = J'(rho0) of Eq. (7), J(rho) = J0 (rho/R)(1 - rho/R); at every sample the
N = rho0 W L discs are drawn independently from rho_s (counting noise of binomial variance) and
move at V(rho_s(y)) = J(rho_s)/rho_s plus a velocity noise. Regions of 1.5 cm in a tube of width
0.8 cm (neither 1: a unit error in the region length or area cannot cancel).
"""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.analysis import fields, kinetic_limit as kl

J0, R = -1700.0, 35.0          # Eq. (7) with the magnitudes of our Fig. 2 fit (cm^-1 s^-1, cm^-2)
RHO0, DELTA = 10.0, 2.3        # background and amplitude of each mode (cm^-2): signal variance 8
L, W, N_REGIONS = 30.0, 0.8, 20  # regions of 1.5 cm x 0.8 cm hold 12 discs: counting variance ~ 8 too
SIGMA_V = 10.0                 # cm/s, velocity noise of a disc


def jprime(rho: float) -> float:
    return J0 / R * (1 - 2 * rho / R)


def synthetic(seed: int, n_t: int = 1500, dt: float = 5e-3) -> kl.RegionFields:
    rng = np.random.default_rng(seed)
    n = int(round(RHO0 * W * L))
    u = jprime(RHO0)
    phases = rng.uniform(0, 2 * np.pi, 3)

    def rho_s(y: np.ndarray, t: float) -> np.ndarray:
        return RHO0 + DELTA * sum(np.sin(2 * np.pi * m * (y - u * t) / L + p) for m, p in zip((1, 2, 3), phases))

    counts, vsums = [], []
    for t in np.arange(n_t) * dt:
        y = np.empty(0)
        while len(y) < n:  # rejection sampling from rho_s(y - U t)
            cand = rng.uniform(0, L, 2 * n)
            y = np.concatenate([y, cand[rng.uniform(0, RHO0 + 3 * DELTA, len(cand)) < rho_s(cand, t)]])
        y = y[:n]
        dens = rho_s(y, t)
        v = J0 / R * (1 - dens / R) + rng.normal(0, SIGMA_V, n)
        idx = fields.region_index(y, L, 2 * N_REGIONS)
        counts.append(np.bincount(idx, minlength=2 * N_REGIONS))
        vsums.append(np.bincount(idx, weights=v, minlength=2 * N_REGIONS))
    return kl.RegionFields(np.array(counts), np.array(vsums), L / N_REGIONS, W, L)


@pytest.fixture(scope="module")
def measured() -> dict[str, tuple[float, float]]:
    units = []
    for seed in range(12):
        f = synthetic(seed)
        for block in np.array_split(np.arange(f.half_counts.shape[0]), 5):
            sub = kl.RegionFields(f.half_counts[block], f.half_vsum[block], f.region_length, W, L)
            units.append(kl.moments(sub, lag=1, modes=[1, 2]))
    return kl.jackknife(np.array(units), lambda m: kl.estimates(m, n_modes=2, region_length=L / N_REGIONS,
                                                                length=L))


def test_noise_variance_is_the_binomial_one(measured):
    # independent placement: the split-half noise, its gradient term removed, must equal the
    # binomial variance of the region count; tolerance 3 jackknife errors (~0.3 % each). Without the
    # gradient removal it is 2.3 % too high here, beyond that tolerance.
    noise, err = measured["noise_var"]
    expected = kl.binomial_variance(RHO0, L / N_REGIONS, L, W)
    assert abs(noise - expected) < 3 * err
    assert measured["gradient_share"][0] > 0.01
    # and a region length or width 5 % off shifts it by 5 %, far beyond 3 errors
    assert abs(noise - kl.binomial_variance(RHO0, 1.05 * L / N_REGIONS, L, W)) > 3 * err


def test_estimators_recover_the_known_slope_where_the_conditional_mean_does_not(measured):
    true = jprime(RHO0)
    eiv, eiv_err = measured["slope_eiv"]
    iv, iv_err = measured["slope_iv"]
    ols, ols_err = measured["slope_ols"]
    vbar, _ = measured["v_mean"]
    lam, _ = measured["lambda_noise"]
    assert abs(eiv - true) < 3 * eiv_err, (eiv, eiv_err, true)
    assert abs(iv - true) < 3 * iv_err, (iv, iv_err, true)
    # regression dilution: OLS is biased by many errors, by the predicted amount vbar + lam (J' - vbar)
    assert abs(ols - true) > 10 * ols_err
    assert abs(ols - (vbar + lam * (true - vbar))) < 3 * ols_err + 0.02 * abs(true - vbar)
    # a deliberate 5 % error in the kinetic speed is detected by the unbiased estimator
    assert abs(eiv - 1.05 * true) > 2 * eiv_err or abs(iv - 1.05 * true) > 2 * iv_err


def test_conditional_flux_curve_is_diluted_and_calibration_undoes_it(measured):
    f = synthetic(7, n_t=2000)
    rho, j = f.density.ravel(), f.flux.ravel()
    keep = np.abs(rho - RHO0) <= 2.5 * rho.std()  # the whole distribution: linear calibration is a
    levels = np.unique(rho[keep])                   # statement about the regression, not local slopes
    n = np.array([(rho == r).sum() for r in levels])
    cond = np.array([j[rho == r].mean() for r in levels])
    slope_cond = np.polyfit(levels, cond, 1, w=np.sqrt(n))[0]
    lam, _ = measured["lambda_noise"]
    rho_hat, j_hat = kl.calibrated_curve(levels, cond, RHO0, lam)
    slope_cal = np.polyfit(rho_hat, j_hat, 1, w=np.sqrt(n))[0]
    true = jprime(RHO0)
    # the conditional curve is ~35 % too steep towards vbar; calibrated it recovers J' to the 10 %
    # that a linear calibration of non-Gaussian (Poisson, 3-mode) noise and signal allows (2.5 % here)
    assert abs(slope_cond - true) > 0.25 * abs(true)
    assert abs(slope_cal - true) < 0.1 * abs(true)


def test_fourier_ratio_is_the_phase_speed_for_a_rigid_conserved_pattern():
    # continuity: a pattern moving rigidly at U with j = rho U carried has Re<j rho*>/|rho|^2 = U exactly
    rng = np.random.default_rng(3)
    u, n_t, n = 37.0, 50, 2 * N_REGIONS
    base = rng.poisson(12, size=n).astype(float)
    counts = np.array([np.roll(base, t) for t in range(n_t)])
    f = kl.RegionFields(counts, counts * u, L / N_REGIONS, W, L)
    est = kl.estimates(kl.moments(f, lag=1, modes=[1, 3]), n_modes=2, region_length=L / N_REGIONS, length=L)
    assert est["mode_ratio_0"] == pytest.approx(u, rel=1e-12)
    assert est["mode_ratio_1"] == pytest.approx(u, rel=1e-12)


def test_collapse_and_background_slope():
    r = np.linspace(8, 26, 30)
    j = J0 * (r / R) * (1 - r / R)
    err = np.full_like(r, 5.0)
    noise = np.random.default_rng(0).normal(0, 5.0, (2, 30))
    chi2, dof = kl.collapse_chi2([(r, j + noise[0], err), (r, j + noise[1], err)], degree=3)
    assert dof == 56 and 0.5 < chi2 < 1.6  # chi2/dof of 56 dof: 1 +- 0.19 (2.5 sigma band)
    chi2_off, _ = kl.collapse_chi2([(r, j + noise[0], err), (r, 1.05 * j + noise[1], err)], degree=3)
    # a 5 % offset leaves each curve 2.5 % = 2-3.5 errors off the common fit: chi2/dof ~ 4-8, far
    # outside the collapsed curves' 2.5-sigma band (< 1.6)
    assert chi2_off > 3
    rho0s = [10.0, 15.0, 18.75, 22.5, 25.0]
    flux_bg = [J0 * (x / R) * (1 - x / R) for x in rho0s]
    for x in rho0s:
        assert kl.background_slope(rho0s, flux_bg, [1.0] * 5, x)[0] == pytest.approx(jprime(x), rel=1e-9)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="half_counts"):
        kl.RegionFields(np.zeros((5, 7)), np.zeros((5, 7)), 1.0, 1.0, 15.0)
    f = kl.RegionFields(np.ones((5, 20)), np.ones((5, 20)), 1.5, 1.0, 15.0)
    with pytest.raises(ValueError, match="lag"):
        kl.moments(f, lag=5, modes=[1])
    with pytest.raises(ValueError, match="modes"):
        kl.moments(f, lag=1, modes=[5])
    with pytest.raises(ValueError, match="lam"):
        kl.calibrated_curve(np.ones(3), np.ones(3), 1.0, 0.0)
    with pytest.raises(ValueError, match="region_length"):
        kl.binomial_variance(10.0, 20.0, 15.0, 1.0)


def test_same_run_slope_is_a_power_weighted_mean_of_mode_phase_speeds_without_any_j_of_rho():
    """Two modes travelling at different speeds (a dispersive pattern), j built by continuity alone
    (j_m = U_m rho_m: no function j(rho) exists). The regression slope is exactly the power-weighted
    mean of the mode speeds, each mode's ratio is its speed, and the moments-based OLS slope of
    kinwave.analysis.kinetic_limit.estimates is the same number."""
    n_half, length, width = 40, 20.0, 1.0   # 20 regions of 1 cm, as half regions of 0.5 cm
    y = (np.arange(n_half) + 0.5) * length / n_half
    t = np.arange(800) * 5e-3
    speeds, amps, modes = (-20.0, 35.0), (3.0, 1.5), (1, 3)
    rho0, vbar = 12.0, -40.0
    dens = rho0 + sum(a * np.cos(2 * np.pi * m * (y[None, :] - u * t[:, None]) / length)
                      for a, m, u in zip(amps, modes, speeds))
    flux = rho0 * vbar + sum(u * a * np.cos(2 * np.pi * m * (y[None, :] - u * t[:, None]) / length)
                             for a, m, u in zip(amps, modes, speeds))
    area = width * length / n_half
    f = kl.RegionFields(dens * area, flux * area, 2 * length / n_half, width, length)
    dec = kl.mode_decomposition(f)
    # mode m's power: its amplitude squared, times cos^2(q_m Delta/4) from averaging the two half regions
    power = np.array([(a * np.cos(2 * np.pi * m / length * (length / n_half) / 2)) ** 2 for a, m in zip(amps, modes)])
    expected = float(np.sum(power * np.array(speeds)) / power.sum())
    assert dec["slope"] == pytest.approx(expected, rel=1e-6)
    assert dec["slope_from_modes"] == pytest.approx(dec["slope"], rel=1e-12)
    ratio = dict(zip(dec["modes"].tolist(), dec["ratio"].tolist()))
    assert ratio[1] == pytest.approx(speeds[0], rel=1e-6) and ratio[3] == pytest.approx(speeds[1], rel=1e-6)
    est = kl.estimates(kl.moments(f, lag=1, modes=[1]), n_modes=1, region_length=f.region_length, length=length)
    assert est["slope_ols"] == pytest.approx(dec["slope"], rel=1e-9)


def test_mode_decomposition_refuses_a_changing_count():
    f = kl.RegionFields(np.array([[1.0] * 6, [2.0] * 6]), np.zeros((2, 6)), 1.0, 1.0, 3.0)
    with pytest.raises(ValueError, match="fixed N"):
        kl.mode_decomposition(f)
