"""The analytic early-time contrast (docs/interfaces.md) against quadrature and Monte Carlo."""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.interfaces import theory as th
from kinwave.interfaces.ensemble import ensemble, fitted_initial_slope

W = 0.25
DENS = (0.3, 0.8)


def test_slope_constant_k_by_direct_quadrature():
    # K = E[(gamma - alpha)^+ (|alpha - gamma| - |alpha - beta| - |beta - gamma| + 2/3)] over the
    # cube [-1, 1]^3, by the midpoint rule on 240^3 cells; the integrand has kinks, so the error is
    # O(h^2) ~ 1e-5 (the 120^3 and 240^3 grids differ by 4e-6): tolerance 5e-5.
    g = (np.arange(240) + 0.5) / 120.0 - 1.0
    a, b, c = np.meshgrid(g, g, g, indexing="ij", sparse=True)
    integrand = np.maximum(c - a, 0.0) * (np.abs(a - c) - np.abs(a - b) - np.abs(b - c) + 2.0 / 3.0)
    assert float(integrand.mean()) == pytest.approx(th.SLOPE_K, abs=5e-5)


@pytest.mark.parametrize("n0", [4, 5])
def test_exact_slope_at_small_n0_by_direct_quadrature(n0):
    """Guards the finite-N0 term of the slope, (4 N0 + 2)/45: at N0 = 4 it is 18/45 against 17/45
    for (4 N0 + 1), a 6 % difference that N0 = 2000 cannot show.

    Derivation, independent of the module: region b between a (left) and c (right) shrinks at
    (J0/R^2)(c - a) when c > a; its length has density (N0 - 1)/L at 0, so N0 regions collapse at
    t = 0 at the total rate (N0 (N0 - 1)/L)(J0/R^2) E[(c - a)^+ ...], and a collapse changes the
    mean jump M = S/N0 (S the sum of the N0 jumps of the ring) to (S + g)/(N0 - 1). Hence
    dE[M]/dt = (J0/(R^2 L)) E[(c - a)^+ (N0 g + S)], g = |a - c| - |a - b| - |b - c|, densities iid
    uniform (W^2 in units of W = 1). S of the ring d-a-b-c-(e-)d: N0 = 4 has one more disc d, N0 = 5 two.
    Midpoint rule on a grid of [-1, 1]^n0 (24^4, 16^5 points); the integrand has kinks, error
    O(h^2): measured 0.29 % (N0 = 4; 0.42 % on 20^4) and 0.71 % (N0 = 5; 1.25 % on 12^5) above the
    formula, so 1.5 % tolerance (the two formulas differ by 5.9 % and 4.8 %).
    """
    n = {4: 24, 5: 16}[n0]
    g1 = (np.arange(n) + 0.5) * (2.0 / n) - 1.0
    axes = np.meshgrid(*([g1] * n0), indexing="ij", sparse=True)
    a, b, c, rest = axes[0], axes[1], axes[2], axes[3:]
    ring = [a, b, c, *rest]
    s = sum(np.abs(ring[k] - ring[(k + 1) % n0]) for k in range(n0))
    gain = np.abs(a - c) - np.abs(a - b) - np.abs(b - c)
    slope = float((np.maximum(c - a, 0.0) * (n0 * gain + s)).mean())
    assert slope == pytest.approx(th.contrast_slope(n0, 1.0), rel=0.015)


def test_first_generation_curve_starts_with_the_large_n0_slope():
    # M_1'(0) = ((N0 - 1)/L)(J0/R^2) W^2 K: the first-generation count has the exact slope up to
    # the O(1) finite-N0 terms; a forward difference at h = 1e-9 has error ~ h M'' ~ 1e-7 relative
    n0, h = 10_000, 1e-9
    m = th.contrast_first_generation(np.array([0.0, h]), n0, W)
    assert m[0] == pytest.approx(2 * W / 3, rel=1e-12)
    assert (m[1] - m[0]) / h == pytest.approx((n0 - 1) * W * W * th.SLOPE_K, rel=1e-5)
    # ... and long after every original region had its chance it is back at 2W/3 (E[g 1{c>a}] = -W/3)
    assert th.contrast_first_generation(np.array([1e3]), n0, W)[0] == pytest.approx(2 * W / 3, rel=1e-6)


@pytest.mark.parametrize("n0", [2, 3, 20])
def test_initial_contrast_mean_and_sd_against_monte_carlo(n0):
    runs = 4000
    m0 = ensemble(n0, *DENS, [0.0], runs, np.random.SeedSequence(11)).contrast[:, 0]
    mean, sd = th.contrast_initial(W, n0), th.contrast_initial_std(W, n0)
    # 4 standard errors of the mean; the sample sd's standard error is ~ sd sqrt((kurtosis - 1)/(4 runs)),
    # and M(0)'s kurtosis is 2.4, 2.1, 3.0 for n0 = 2, 3, 20 (4e5 draws): with (kurtosis - 1) <= 2.5,
    # 4 * sd * sqrt(2.5/(4 runs))
    assert abs(m0.mean() - mean) < 4 * sd / np.sqrt(runs)
    assert abs(m0.std(ddof=1) - sd) < 4 * sd * np.sqrt(2.5 / (4 * runs))


def test_initial_contrast_single_region_is_zero():
    assert th.contrast_initial(W, 1) == 0.0 == th.contrast_initial_std(W, 1)
    assert ensemble(1, *DENS, [0.0, 1.0], 3, np.random.SeedSequence(0)).contrast.max() == 0.0


@pytest.mark.parametrize("n0", [2000, 20000])
def test_initial_slope_against_monte_carlo(n0):
    # per-run fits of s t + q t^2 over t <= 0.3 t_c; runs chosen for a ~1.5% standard error;
    # the fit's own bias (cubic terms, ~(0.3)^2 of the curvature) is below that: 4 s.e.
    t_c = 1.0 / (n0 * W)
    runs = 400 if n0 == 2000 else 60
    ens = ensemble(n0, *DENS, np.array([0.0, 0.025, 0.05, 0.1, 0.2, 0.3]) * t_c, runs,
                   np.random.SeedSequence(n0))
    slope, sem = fitted_initial_slope(ens)
    assert abs(slope - th.contrast_slope(n0, W)) < 4 * sem
    assert sem < 0.03 * slope  # the test has the power to see a 12% error


def test_first_generation_curve_is_exact_to_first_order():
    # M(t) - M_1(t) = O(t^2) (second-generation collapses need two adjacent short regions): a per-run
    # fit of c t + q t^2 to the difference must give c = 0 within 4 s.e., while q is clearly > 0
    n0 = 5000
    t = np.array([0.0, 0.025, 0.05, 0.1, 0.2, 0.3, 0.5]) / (n0 * W)
    ens = ensemble(n0, *DENS, t, 300, np.random.SeedSequence(5))
    resid = ens.contrast - ens.contrast[:, :1] - (th.contrast_first_generation(t, n0, W) - 2 * W / 3)
    coef = np.linalg.lstsq(np.vstack([t[1:], t[1:] ** 2]).T, resid[:, 1:].T, rcond=None)[0]
    c, q = coef.mean(axis=1), coef.std(axis=1, ddof=1) / np.sqrt(coef.shape[1])
    assert abs(c[0]) < 4 * q[0]
    assert c[1] > 4 * q[1]


def test_slope_formula_needs_four_regions():
    with pytest.raises(ValueError, match="n0 >= 4"):
        th.contrast_slope(3, W)
