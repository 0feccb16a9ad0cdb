"""Calibration of f_xy against a flux-density curve: recovery of known parameters from seeded synthetic data."""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.continuum.calibration import (
    bagnold_shape,
    calibrate,
    fit_bagnold_linear,
    fit_prefactor,
    fit_prefactor_and_p_max,
    model_flux,
    p_max_demanded,
)
from kinwave.continuum.closure import bagnold_closure, uniform_flux

G, W = 981.0, 1.0
RHO_B = 1.0 / (np.pi * 0.1**2)
COMMON = dict(rho_B=RHO_B, g=G, W=W)


def synthetic(rng, a=0.03, p_max=0.88, lambda_power=2.0, dim_exponent=0.5, rel_err=0.02):
    rho = np.arange(1.0, 27.0, 0.5)
    j = uniform_flux(rho / RHO_B, bagnold_closure(a, p_max, 0.32, lambda_power, dim_exponent), G, W, RHO_B)
    err = np.full(rho.size, rel_err * np.abs(j).max())
    return rho, j + err * rng.standard_normal(rho.size), err


def test_model_flux_is_uniform_flux_of_eq6():
    rho = np.linspace(1.0, 25.0, 7)
    cl = bagnold_closure(0.03, 0.88, 0.32)
    assert model_flux(rho, 0.03, 0.88, bagnold_shape(), RHO_B, G, W) == pytest.approx(
        uniform_flux(rho / RHO_B, cl, G, W, RHO_B), rel=1e-12)


def test_free_fit_recovers_parameters_and_agrees_with_linear_closed_form():
    rho, j, err = synthetic(np.random.default_rng(3))
    fit = fit_prefactor_and_p_max(rho, j, err, p_max_start=0.84, shape=bagnold_shape(), p_max_upper=0.9069, **COMMON)
    # 4 sigma: a single seeded realisation; the pull test below checks the error bars themselves
    assert abs(fit.prefactor - 0.03) < 4 * fit.prefactor_err
    assert abs(fit.p_max - 0.88) < 4 * fit.p_max_err
    lin_a, lin_pm = fit_bagnold_linear(rho, j, err, **COMMON)
    # same least-squares problem solved two ways; optimizer tolerance 1e-13
    assert (lin_a, lin_pm) == pytest.approx((fit.prefactor, fit.p_max), rel=1e-7)
    assert fit.dof == rho.size - 2 and fit.residuals.shape == rho.shape


def test_fit_error_bars_are_calibrated_pulls():
    """Over 200 seeded realisations the pulls (estimate - truth)/error have mean 0 and std 1."""
    rng = np.random.default_rng(11)
    pulls_a, pulls_pm, chi2 = [], [], []
    for _ in range(200):
        rho, j, err = synthetic(rng)
        fit = fit_prefactor_and_p_max(rho, j, err, p_max_start=0.84, shape=bagnold_shape(), p_max_upper=0.9069, **COMMON)
        pulls_a.append((fit.prefactor - 0.03) / fit.prefactor_err)
        pulls_pm.append((fit.p_max - 0.88) / fit.p_max_err)
        chi2.append(fit.chi2_dof)
    for pulls in (np.array(pulls_a), np.array(pulls_pm)):
        # statistical tolerances for n = 200: mean +- 4/sqrt(200) = 0.28, std +- 4/sqrt(400) = 0.2 (4 sigma)
        assert abs(pulls.mean()) < 0.28
        assert abs(pulls.std() - 1.0) < 0.2
    assert abs(np.mean(chi2) - 1.0) < 4 * np.sqrt(2.0 / 50) / np.sqrt(200)  # chi2/dof of 50 dof, mean of 200


def test_fixed_p_max_fit_closed_form_and_exclusions():
    rho, j, err = synthetic(np.random.default_rng(5))
    fit = fit_prefactor(rho, j, err, p_max=0.80, shape=bagnold_shape(), **COMMON)
    inside = rho / RHO_B < 0.80
    assert fit.n_excluded == int(np.count_nonzero(~inside)) > 0
    h = model_flux(rho[inside], 1.0, 0.80, bagnold_shape(), RHO_B, G, W)
    w = 1 / err[inside] ** 2
    beta = np.sum(w * h * j[inside]) / np.sum(w * h * h)
    assert fit.prefactor == pytest.approx(beta**-2, rel=1e-12)
    # wrong p_max: the fixed fit is visibly bad, freeing p_max is demanded
    free = fit_prefactor_and_p_max(rho[inside], j[inside], err[inside], p_max_start=0.80, shape=bagnold_shape(),
                                   p_max_upper=0.9069, **COMMON)
    assert p_max_demanded(fit, free, 3.84)
    right = fit_prefactor(rho[inside], j[inside], err[inside], p_max=0.88, shape=bagnold_shape(), **COMMON)
    free_r = fit_prefactor_and_p_max(rho[inside], j[inside], err[inside], p_max_start=0.88, shape=bagnold_shape(),
                                     p_max_upper=0.9069, **COMMON)
    assert right.chi2 >= free_r.chi2 - 1e-6  # the 2-parameter fit is never worse


def test_other_closure_form_can_be_fitted():
    rho, j, err = synthetic(np.random.default_rng(7), a=0.01, p_max=0.86, dim_exponent=1 / 3)
    fit = fit_prefactor_and_p_max(rho, j, err, p_max_start=0.84, shape=bagnold_shape(2.0, 1 / 3), p_max_upper=0.9069,
                                  **COMMON)
    assert abs(fit.prefactor - 0.01) < 4 * fit.prefactor_err
    assert abs(fit.p_max - 0.86) < 4 * fit.p_max_err


def test_bad_fit_inputs():
    rho, j, err = synthetic(np.random.default_rng(1))
    with pytest.raises(ValueError, match="wrong sign"):
        fit_prefactor(rho, -j, err, p_max=0.88, shape=bagnold_shape(), **COMMON)
    with pytest.raises(ValueError, match="usable flux points"):
        fit_prefactor(rho[:1], j[:1], err[:1], p_max=0.88, shape=bagnold_shape(), **COMMON)
    with pytest.raises(ValueError, match="p_max_upper"):
        fit_prefactor_and_p_max(rho * 2, j, err, p_max_start=0.84, shape=bagnold_shape(), p_max_upper=0.9069, **COMMON)
    with pytest.raises(ValueError, match="equal length"):
        fit_prefactor(rho, j[:-1], err, p_max=0.88, shape=bagnold_shape(), **COMMON)


CALIBRATION = dict(p_max_upper=0.9069, delta_chi2=3.84, lambda_power=2.0, dim_exponent=0.5, **COMMON)


def test_calibration_frees_p_max_when_the_fixed_fit_excludes_points_and_drops_those_beyond_hexagonal_packing():
    rho, j, err = synthetic(np.random.default_rng(3))
    # one point beyond the hexagonal packing (p = 0.95): left out of every fit
    rho, j, err = np.append(rho, 0.95 * RHO_B), np.append(j, j[-1]), np.append(err, err[-1])
    cal = calibrate(rho, j, err, p_max=0.80, **CALIBRATION)
    assert cal.n_beyond_hexagonal == 1 and cal.p_top == pytest.approx(rho[-2] / RHO_B, rel=1e-15)
    below = rho / RHO_B < 0.9069
    fixed = fit_prefactor(rho[below], j[below], err[below], p_max=0.80, shape=bagnold_shape(), **COMMON)
    assert cal.fixed.prefactor == fixed.prefactor and cal.fixed.n_excluded == fixed.n_excluded > 0
    assert cal.free.n_used == int(np.count_nonzero(below))
    assert cal.free_common.n_used == cal.fixed.n_used  # the likelihood-ratio test uses the fixed fit's points
    assert cal.demanded and cal.best is cal.free  # data above the fixed p_max
    assert cal.linear_check == pytest.approx((cal.free.prefactor, cal.free.p_max), rel=1e-7)
    summary = cal.summary()
    assert summary["used_for_predictions"] == "p_max_free" and summary["p_max_demanded"]
    assert summary["delta_chi2_common_points"] == cal.fixed.chi2 - cal.free_common.chi2
    assert summary["n_points_beyond_hexagonal_packing"] == 1
    assert not summary["p_max_free_at_lower_bound"] and not summary["p_max_free_at_upper_bound"]


@pytest.mark.parametrize("p_max, demanded", [(0.84, True), (0.88, False)])
def test_calibration_frees_p_max_only_when_chi2_drops_enough(p_max, demanded):
    """Truth p_max = 0.88: fixing 0.84 is rejected by the likelihood-ratio test, fixing the truth is not."""
    rho, j, err = synthetic(np.random.default_rng(3))
    cal = calibrate(rho, j, err, p_max=p_max, **CALIBRATION)
    assert cal.fixed.n_excluded == 0
    assert (cal.fixed.chi2 - cal.free_common.chi2 > 3.84) is demanded is cal.demanded
    assert cal.best is (cal.free if demanded else cal.fixed)
    assert cal.summary()["used_for_predictions"] == ("p_max_free" if demanded else "p_max_fixed")
def test_calibration_of_other_forms_has_no_linear_closed_form_check():
    rho, j, err = synthetic(np.random.default_rng(7), a=0.01, p_max=0.86, dim_exponent=1 / 3)
    cal = calibrate(rho, j, err, p_max=0.86, **{**CALIBRATION, "dim_exponent": 1 / 3})
    assert cal.linear_check == (None, None)
    assert cal.summary()["linear_closed_form_check"] == {"prefactor": None, "p_max": None}
    assert abs(cal.free.p_max - 0.86) < 4 * cal.free.p_max_err
