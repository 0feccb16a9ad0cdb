"""Linearisation, dispersion relation and Whitham's criterion; checked against numerical Jacobians of the
solver's flux, source and full discretised right-hand side."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinwave.continuum.closure import bagnold_closure, kinetic_wave_speed, uniform_velocity
from kinwave.continuum.solver import physical_flux, rhs, source
from kinwave.continuum.stability import (
    TubeModel,
    dispersion_relation,
    dynamic_wave_speeds,
    flux_jacobian,
    small_k_diffusivity,
    source_jacobian_uniform,
    stability_boundaries,
    whitham_stable,
)

G, W, D = 981.0, 1.0, 0.2


def model(a=0.03, p_max=0.88, tan_alpha=0.32):
    return TubeModel(bagnold_closure(a, p_max, tan_alpha), G, W, D)


def uniform_state(m, p0):
    return p0, p0 * float(uniform_velocity(p0, m.closure, G, W))


def num_jac(f, x, rel=1e-6):
    """Central-difference Jacobian of f: R^n -> R^m (truncation ~ (rel x)^2 f''', round-off ~ eps/rel)."""
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        h = rel * max(abs(x[i]), 1e-3)
        up, dn = x.copy(), x.copy()
        up[i] += h
        dn[i] -= h
        cols.append((np.asarray(f(up)) - np.asarray(f(dn))) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize("p0", [0.05, 0.3, 0.47, 0.7, 0.85])
def test_flux_and_source_jacobians_match_numerical(p0):
    m = model()
    p, q = uniform_state(m, p0)
    ja = flux_jacobian(m, p, q)
    jn = num_jac(lambda u: np.array(physical_flux(m, np.array([u[0]]), np.array([u[1]]))).ravel(), [p, q])
    # central differences with rel step 1e-6: error ~ 1e-10 relative to the largest entry
    assert ja == pytest.approx(jn, rel=1e-6, abs=1e-7 * np.abs(ja).max())
    b1, b2 = source_jacobian_uniform(m, p0)
    sn = num_jac(lambda u: source(m, np.array([u[0]]), np.array([u[1]])), [p, q]).ravel()
    assert [b1, b2] == pytest.approx(sn, rel=1e-6)
    # the uniform state of Eq. (6) is a zero of the source (gravity balances wall friction)
    assert abs(source(m, np.array([p]), np.array([q]))[0]) < 1e-12 * G * p


@settings(max_examples=40, deadline=None)
@given(frac=st.floats(0.02, 0.97), a=st.floats(0.005, 0.1), k=st.floats(1e-3, 1e3))
def test_dispersion_roots_sum_rule_and_factorised_form(frac, a, k):
    m = model(a=a)
    p0 = frac * m.closure.p_max
    kin, rel = dispersion_relation(m, p0, np.array([k]))
    b1, b2 = source_jacobian_uniform(m, p0)
    lo, hi = dynamic_wave_speeds(m, p0)
    u = kinetic_wave_speed(p0, m.closure, G, W)
    assert kin.imag >= rel.imag
    assert (kin + rel).imag == pytest.approx(b2, rel=1e-9, abs=1e-9 * abs(b2))
    for w in (kin[0], rel[0]):
        # (w - k lam_lo)(w - k lam_hi) = i b2 (w - k U): the factorised form used in docs/bagnold.md
        lhs, rhs_ = (w - k * lo) * (w - k * hi), 1j * b2 * (w - k * u)
        scale = abs(k * lo * k * hi) + abs(b2 * k * u) + abs(w) ** 2 + abs(b2 * w)
        assert abs(lhs - rhs_) <= 1e-10 * scale


@pytest.mark.parametrize("p0", [0.05, 0.3, 0.5, 0.8])
def test_long_wave_limit_is_eq7_and_short_waves_travel_at_dynamic_speeds(p0):
    m = model()
    u = float(kinetic_wave_speed(p0, m.closure, G, W))
    nu = float(small_k_diffusivity(m, p0))
    k = 1e-4
    kin, rel = dispersion_relation(m, p0, np.array([k]))
    _, b2 = source_jacobian_uniform(m, p0)
    # w = k U - i nu k^2 + O(k^3): the O(k^3) remainder is ~ k^3 |lam|^3 / b2^2 relative to k U
    assert kin.real[0] / k == pytest.approx(u, abs=1e-6 * abs(u) + 1e-6)
    assert kin.imag[0] == pytest.approx(-nu * k**2, rel=1e-3)
    assert rel.imag[0] == pytest.approx(b2, rel=1e-6)
    lo, hi = dynamic_wave_speeds(m, p0)
    kin, rel = dispersion_relation(m, p0, np.array([1e7]))
    # k -> infinity: phase speeds -> the characteristic speeds, corrections O(b2 / k)
    assert sorted([kin.real[0] / 1e7, rel.real[0] / 1e7]) == pytest.approx([lo, hi], rel=1e-6)


@settings(max_examples=40, deadline=None)
@given(frac=st.floats(0.005, 0.99), a=st.floats(0.005, 0.2))
def test_whitham_criterion_decides_sign_of_growth_at_all_k(frac, a):
    """Stable (lam_lo <= U <= lam_hi) <=> Im w <= 0 on both branches for every k (sampled)."""
    m = model(a=a)
    p0 = frac * m.closure.p_max
    k = np.geomspace(1e-2, 1e3, 60)
    kin, _ = dispersion_relation(m, p0, k)
    nu = float(small_k_diffusivity(m, p0))
    if abs(nu) < 1e-9:
        return  # marginal: growth ~ 0 within round-off
    if whitham_stable(m, p0):
        assert np.all(kin.imag <= 1e-12 * np.abs(kin).max())
    else:
        assert np.all(kin.imag > 0.0)


def test_stability_boundaries_are_sign_changes_of_nu():
    m = model()
    bounds = stability_boundaries(m, 0.005, 0.875)
    assert bounds, "this closure has a stable low-density range and an unstable middle band"
    for b in bounds:
        assert abs(float(small_k_diffusivity(m, b))) < 1e-8
        assert whitham_stable(m, b - 1e-4) != whitham_stable(m, b + 1e-4)
    with pytest.raises(ValueError, match="p_lo"):
        stability_boundaries(m, 0.5, 0.1)


def discrete_jacobian(m, p0, n, length):
    """Numerical Jacobian (2n x 2n) of the FV right-hand side at the uniform state (unlimited MUSCL)."""
    p, q = uniform_state(m, p0)
    dx = length / n

    def f(u):
        dp, dq = rhs(m, u[:n], u[n:], dx, "none")
        return np.concatenate([dp, dq])

    return num_jac(f, np.concatenate([np.full(n, p), np.full(n, q)]), rel=1e-7)


def mode_symbol(jac, n, length, mode=1):
    """2x2 Fourier symbol of a block-circulant Jacobian for exp(i k x), k = 2 pi mode / length."""
    x = (np.arange(n) + 0.5) * length / n
    e = np.exp(2j * np.pi * mode * x / length)
    basis = np.zeros((2 * n, 2), dtype=complex)
    basis[:n, 0], basis[n:, 1] = e, e
    return basis.conj().T @ jac @ basis / n


def test_linearisation_against_numerical_jacobian_of_discretised_equations():
    """Eigenvalues of the discrete operator's Jacobian for mode k converge to -i w(k) at second order."""
    m, p0, length = model(), 0.47, 15.0
    k = 2 * np.pi / length
    kin, rel = dispersion_relation(m, p0, np.array([k]))
    exact = np.sort_complex(np.array([-1j * kin[0], -1j * rel[0]]))
    errs = []
    for n in (16, 32, 64):
        jac = discrete_jacobian(m, p0, n, length)
        # translation invariance: the Jacobian is block circulant (shift-commuting) to FD accuracy
        shift = np.roll(np.eye(n), 1, axis=0)
        big = np.kron(np.eye(2), shift)
        assert np.abs(big @ jac - jac @ big).max() < 1e-5 * np.abs(jac).max()
        ev = np.sort_complex(np.linalg.eigvals(mode_symbol(jac, n, length)))
        errs.append(np.abs(ev - exact).max() / np.abs(exact).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # second-order scheme: observed order 2 up to higher-order terms at these coarse grids (k dx <= 0.4)
    assert np.all(orders > 1.7) and np.all(orders < 2.6), (errs, orders)
    assert errs[-1] < 2e-3


@settings(max_examples=30, deadline=None)
@given(a=st.floats(0.005, 0.1), p_max=st.floats(0.8, 0.9069), d=st.floats(0.05, 0.5), tan_alpha=st.floats(0.2, 0.8))
def test_whitham_boundary_of_bagnold_law_is_closed_form(a, p_max, d, tan_alpha):
    """The numerically located boundary equals p_c = 4 D A / (W tan alpha), independent of p_max."""
    from kinwave.continuum.stability import bagnold_critical_packing

    m = TubeModel(bagnold_closure(a, p_max, tan_alpha), G, W, d)
    pc = bagnold_critical_packing(a, tan_alpha, d, W)
    bounds = stability_boundaries(m, 1e-4, 0.999 * p_max)
    if pc < 0.999 * p_max:
        assert bounds == pytest.approx([pc], rel=1e-8)  # Brent xtol 1e-12 on p
        assert whitham_stable(m, 0.5 * pc) and not whitham_stable(m, min(1.5 * pc, 0.99 * p_max))
    else:
        assert bounds == []


@settings(max_examples=30, deadline=None)
@given(j0=st.floats(-3000.0, -500.0), r=st.floats(20.0, 40.0), d=st.floats(0.05, 0.5), tan_alpha=st.floats(0.2, 0.8))
def test_whitham_boundary_of_flux_parabola_closure_is_closed_form(j0, r, d, tan_alpha):
    """The closure reproducing j = J0 (rho/R)(1 - rho/R) is stable iff rho0 <= R^2 sqrt(D g / tan alpha) / |J0|."""
    from kinwave.continuum.closure import parabola_closure
    from kinwave.continuum.stability import parabola_critical_density

    rho_b = 1.0 / (np.pi * 0.1**2)
    m = TubeModel(parabola_closure(j0, r, rho_b, G, W, tan_alpha), G, W, d)
    rho_c = parabola_critical_density(j0, r, d, G, tan_alpha)
    p_hi = 0.99 * m.closure.p_max
    bounds = stability_boundaries(m, 1e-3, p_hi)
    if 1.01e-3 * rho_b < rho_c < 0.98 * p_hi * rho_b:
        # f_xy by central differences of the parabola: the boundary is located to ~1e-7 relative
        assert [b * rho_b for b in bounds] == pytest.approx([rho_c], rel=1e-6)
    elif rho_c > p_hi * rho_b:
        assert bounds == []
