"""Bagnold closure, uniform solution Eq. (6) and kinetic wave speed Eq. (7) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinwave.continuum.closure import (
    HEXAGONAL_PACKING,
    Closure,
    bagnold_closure,
    bagnold_prefactor_estimate,
    central_derivative,
    is_bagnold_2d,
    kinetic_wave_speed,
    linear_concentration,
    parabola_closure,
    uniform_flux,
    uniform_velocity,
)
from kinwave.continuum.stability import TubeModel, kinetic_speed_zero
from kinwave.continuum.wave_speed import zero_and_slope

G, W = 981.0, 1.0
RHO_B = 1.0 / (np.pi * 0.1**2)


def bagnold_flux_closed_form(p, a, p_max):
    """j = -rho_B sqrt(gW/A) p (sqrt(p_max) - sqrt(p)) for f_xy = A lambda^2, lambda = 1/(sqrt(p_max/p) - 1)."""
    return -RHO_B * np.sqrt(G * W / a) * p * (np.sqrt(p_max) - np.sqrt(p))


def test_linear_concentration_closed_form_and_range():
    assert linear_concentration(0.25, 1.0) == pytest.approx(1.0)  # sqrt(4) - 1 = 1
    assert linear_concentration(0.21, 0.84) == pytest.approx(1.0)
    assert HEXAGONAL_PACKING == pytest.approx(0.9069, abs=5e-5)
    for bad in (0.0, -0.1, 0.84, 0.9):
        with pytest.raises(ValueError, match="packing fraction p"):
            linear_concentration(bad, 0.84)
    with pytest.raises(ValueError, match="p_max"):
        linear_concentration(0.3, 1.2)


@settings(max_examples=60, deadline=None)
@given(a=st.floats(0.005, 0.2), p_max=st.floats(0.8, 0.9069), frac=st.floats(0.02, 0.98))
def test_uniform_flux_matches_closed_form(a, p_max, frac):
    cl = bagnold_closure(a, p_max, 0.32)
    p = frac * p_max
    # pure floating-point identity: relative round-off ~ 1e-15 times the condition number near p_max
    assert uniform_flux(p, cl, G, W, RHO_B) == pytest.approx(bagnold_flux_closed_form(p, a, p_max), rel=1e-10)
    assert uniform_velocity(p, cl, G, W) < 0.0  # Eq. (6): downward flow


@settings(max_examples=60, deadline=None)
@given(a=st.floats(0.005, 0.2), p_max=st.floats(0.8, 0.9069), frac=st.floats(0.05, 0.95), power=st.floats(1.0, 4.0))
def test_eq7_equals_numerical_slope_of_uniform_flux(a, p_max, frac, power):
    """Eq. (7) = dj/drho of j = rho_B p v0(p), to the central difference's truncation error."""
    cl = bagnold_closure(a, p_max, 0.32, lambda_power=power)
    p = frac * p_max
    u = float(kinetic_wave_speed(p, cl, G, W))

    def slope(h):
        return float((uniform_flux(p + h, cl, G, W, RHO_B) - uniform_flux(p - h, cl, G, W, RHO_B)) / (2 * h * RHO_B))

    h = 1e-3 * min(p, p_max - p)
    s1, s2 = slope(h), slope(h / 2)
    trunc = abs(s1 - s2) * 4.0 / 3.0  # Richardson estimate of the O(h^2) error of slope(h)
    roundoff = 1e-13 * abs(float(uniform_flux(p, cl, G, W, RHO_B))) / (h * RHO_B)
    assert abs(u - s1) <= 2.0 * trunc + 10.0 * roundoff


def test_eq7_sign_convention_and_zero_at_four_ninths_p_max():
    """U < 0 (waves go down faster than nothing) at low density, > 0 at high; U = 0 at p = 4 p_max / 9."""
    p_max = 0.84
    cl = bagnold_closure(0.03, p_max, 0.32)
    assert kinetic_wave_speed(0.2, cl, G, W) < 0.0 < kinetic_wave_speed(0.6, cl, G, W)
    assert kinetic_wave_speed(4 * p_max / 9, cl, G, W) == pytest.approx(0.0, abs=1e-12)
    model = TubeModel(cl, G, W, 0.2)
    assert kinetic_speed_zero(model, 0.01, 0.83) == pytest.approx(4 * p_max / 9, abs=1e-11)


def test_any_callable_closure_without_derivatives():
    """A closure given only as callables (derivatives by central differences) gives Eq. (7) = dj/drho."""
    def f_xy(p):
        return 0.05 * p**2 * np.exp(3.0 * p)

    cl = Closure(f_xy=f_xy, f_xx=lambda p: f_xy(p) / 0.32, p_max=1.0)
    p = np.linspace(0.05, 0.9, 9)
    exact_df = 0.05 * (2 * p + 3 * p**2) * np.exp(3 * p)
    # 4th-order difference with h = 1e-3 min(p, 1-p): truncation ~ h^4 f^(5) ~ 1e-12 relative, round-off ~ 1e-13 / 1e-3
    assert cl.dfxy(p) == pytest.approx(exact_df, rel=1e-9)
    # Eq. (7) for this f: U = (v/2)(3 - p f'/f) = (v/2)(1 - 3 p)
    v = uniform_velocity(p, cl, G, W)
    assert kinetic_wave_speed(p, cl, G, W) == pytest.approx(0.5 * v * (1.0 - 3.0 * p), rel=1e-9)


def test_analytic_and_numerical_derivative_of_bagnold_agree():
    cl = bagnold_closure(0.03, 0.84, 0.32)
    p = np.linspace(0.02, 0.83, 30)
    # the 4th-order difference is accurate to ~1e-9 relative except where lambda varies fast (p -> p_max)
    assert central_derivative(cl.f_xy, p, cl.p_max) == pytest.approx(cl.dfxy(p), rel=1e-7)


def test_limits_p_to_zero_and_p_to_p_max():
    """p -> 0: v0 -> -sqrt(gW p_max / A), U -> v0; p -> p_max: v0 -> 0, j -> 0, U -> rho-slope sqrt(gW/A) sqrt(p_max)/2."""
    a, p_max = 0.03, 0.84
    cl = bagnold_closure(a, p_max, 0.32)
    v_inf = np.sqrt(G * W * p_max / a)
    for p in (1e-8, 1e-10):
        # v0 = -sqrt(gW/A) (sqrt(p_max) - sqrt(p)): relative deviation sqrt(p / p_max) <= 1.1e-4
        assert uniform_velocity(p, cl, G, W) == pytest.approx(-v_inf, rel=2e-4)
        assert np.isfinite(kinetic_wave_speed(p, cl, G, W))
    p = p_max * (1.0 - 1e-10)
    assert uniform_velocity(p, cl, G, W) == pytest.approx(0.0, abs=1e-6 * v_inf)
    # U = -sqrt(gW/A)(sqrt(p_max) - 1.5 sqrt(p)) -> +sqrt(gW/A) sqrt(p_max)/2; round-off of lambda^2 ~ 1e-6 relative here
    assert kinetic_wave_speed(p, cl, G, W) == pytest.approx(0.5 * v_inf, rel=1e-5)
    for bad in (0.0, p_max, 1.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="p0 must lie"):
            kinetic_wave_speed(bad, cl, G, W)


def test_flux_without_extremum_in_range_reports_none():
    """f_xy ~ lambda^7: p f'/f = 3.5 s/(s-1) > 3 everywhere, so U > 0 on (0, p_max): j has no extremum."""
    cl = bagnold_closure(0.03, 0.84, 0.32, lambda_power=7.0)
    p = np.linspace(0.001, 0.83, 200)
    assert np.all(kinetic_wave_speed(p, cl, G, W) > 0.0)
    assert kinetic_speed_zero(TubeModel(cl, G, W, 0.2), 0.001, 0.83) is None
    assert zero_and_slope(cl, rho_B=RHO_B, g=G, W=W, p_lo=0.001) == {"rho_zero": None, "p_zero": None, "dU_drho": None}


def test_bad_closure_parameters():
    with pytest.raises(ValueError, match="prefactor"):
        bagnold_closure(-1.0, 0.84, 0.32)
    with pytest.raises(ValueError, match="tan_alpha"):
        bagnold_closure(0.03, 0.84, 0.0)
    with pytest.raises(ValueError, match="p_max"):
        bagnold_closure(0.03, 1.5, 0.32)


def test_closure_from_flux_curve_reproduces_the_curve_and_its_slope():
    """Inverting Eq. (6) for a parabolic j(rho) = J0 (rho/R)(1 - rho/R): Eq. (6) gives j back, Eq. (7) dj/drho."""
    from kinwave.continuum.closure import closure_from_flux_curve

    j0, r = -1600.0, 33.0

    def flux(rho):
        return j0 * rho / r * (1.0 - rho / r)

    cl = parabola_closure(j0, r, RHO_B, G, W, tan_alpha=0.32)
    assert cl.p_max == 1.0  # R / rho_B = 1.04 > 1: capped at p = 1
    assert parabola_closure(j0, 20.0, RHO_B, G, W, 0.32).p_max == pytest.approx(20.0 / RHO_B, rel=1e-15)
    assert cl.f_xx(np.array([0.3])) == pytest.approx(cl.f_xy(np.array([0.3])) / 0.32, rel=1e-15)
    rho = np.linspace(2.0, 30.0, 8)
    assert uniform_flux(rho / RHO_B, cl, G, W, RHO_B) == pytest.approx(flux(rho), rel=1e-12)
    # derivatives by 4th-order central differences of f_xy: relative error ~ 1e-9
    assert kinetic_wave_speed(rho / RHO_B, cl, G, W) == pytest.approx(j0 / r * (1.0 - 2.0 * rho / r), rel=1e-7)
    with pytest.raises(ValueError, match="flux curve must be < 0"):
        closure_from_flux_curve(lambda x: -flux(x), RHO_B, G, W, 1.0, 0.32).f_xy(np.array([0.3]))
    with pytest.raises(ValueError, match="R must be > 0"):
        parabola_closure(j0, 0.0, RHO_B, G, W, 0.32)


def test_bagnold_prefactor_estimate_and_form():
    """A = n_walls a_i sin(alpha_i): 2 x 0.042 x sin(atan 0.32) = 0.0256 (a_i sin(alpha_i) = 0.0128, Bagnold 1954)."""
    sin_alpha = 0.32 / np.sqrt(1 + 0.32**2)
    assert bagnold_prefactor_estimate(2, 0.042, 0.32) == pytest.approx(2 * 0.042 * sin_alpha, rel=1e-15)
    assert bagnold_prefactor_estimate(1, 0.042, 0.32) == pytest.approx(0.0128, abs=1e-4)
    assert is_bagnold_2d(2.0, 0.5)
    assert not is_bagnold_2d(2.0, 1 / 3) and not is_bagnold_2d(1.5, 0.5)
