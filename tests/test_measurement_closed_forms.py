"""The measurement path's single points of failure, each by a closed form and by a reduced scene.

Guards, one test pair each: region velocities weighted by their counts (the centre-of-mass
velocity), the density of a count (count / area, not count x area), the count weight of the
half-region velocities (kinwave.analysis.kinetic_limit.from_half_binned), the parabola's vertex
(R/2 of Eq. (7)), the measured curve's extremum and local slope (local quadratic fits), and the
sample interval of binned fields.

The reduced scene: N discs in a tube W x L at seeded random positions and velocities, binned by
kinwave.analysis.fields. Whatever the positions, every disc is counted in one region and each
region's mean velocity times its count is the sum of its discs' velocities, so sums over regions
are exact (to rounding) functions of the discs: the total count is N, the count-weighted velocity
the discs' mean velocity, the sample-weighted mean of j(rho) the mean flux N <v> / (W L).
"""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.analysis import fields, flux
from kinwave.analysis import kinetic_limit as kl

W, L, N_REGIONS, N_DISCS, N_T, DT = 0.8, 6.0, 4, 30, 200, 5e-3   # regions of 1.5 x 0.8 = 1.2 cm^2


@pytest.fixture(scope="module")
def scene():
    rng = np.random.default_rng(7)
    pos = np.stack([rng.uniform(0, W, (N_T, N_DISCS)), rng.uniform(0, L, (N_T, N_DISCS))], axis=-1)
    vel = rng.normal(-40.0, 15.0, (N_T, N_DISCS, 2))
    times = np.arange(N_T) * DT
    return times, pos, vel


def _binned(scene, n_regions: int = N_REGIONS) -> fields.Fields:
    times, pos, vel = scene
    return fields.from_trajectory(times, pos, vel, length=L, width=W, n_regions=n_regions, sample_interval=DT)


# --- the centre-of-mass velocity: count-weighted region velocities ---------------------------------

def test_centre_of_mass_velocity_closed_form():
    # regions of 3 discs at 1 cm/s and 1 disc at 5 cm/s, one empty: (3 + 5) / 4 = 2, not (1 + 5) / 2
    f = fields.Fields(np.array([0.0, 1.0]), np.array([[3, 1, 0]] * 2), np.array([[1.0, 5.0, np.nan]] * 2), 3.0, 1.0)
    np.testing.assert_allclose(f.centre_of_mass_velocity(), [2.0, 2.0], rtol=1e-15)


def test_centre_of_mass_velocity_is_the_discs_mean_velocity(scene):
    np.testing.assert_allclose(_binned(scene).centre_of_mass_velocity(), scene[2][:, :, 1].mean(axis=1), rtol=1e-12)


# --- the density of a count: count / region area ---------------------------------------------------

def test_flux_curve_densities_are_counts_over_the_area_closed_form():
    # regions of (3/3 cm) x 0.5 cm = 0.5 cm^2: 1 disc is 2 cm^-2, 2 discs 4 cm^-2; j = rho v
    f = fields.Fields(np.arange(4.0), np.array([[1, 2, 1]] * 4), np.array([[3.0, -1.0, 3.0]] * 4), 3.0, 0.5)
    curve = flux.flux_density(f, n_blocks=2)
    np.testing.assert_allclose(curve.rho, [2.0, 4.0], rtol=1e-15)
    np.testing.assert_allclose(curve.j, [6.0, -4.0], rtol=1e-15)


def test_flux_curve_averages_to_the_mean_density_and_flux(scene):
    curve = flux.flux_density(_binned(scene), n_blocks=4)
    frac = curve.n / curve.n.sum()               # share of (time, region) samples at each density
    empty = (_binned(scene).counts == 0).mean()  # empty regions have rho = j = 0 and are not in the curve
    assert (frac * curve.rho).sum() * (1 - empty) == pytest.approx(N_DISCS / (W * L), rel=1e-12)
    mean_v = scene[2][:, :, 1].mean()
    assert (frac * curve.j).sum() * (1 - empty) == pytest.approx(N_DISCS * mean_v / (W * L), rel=1e-12)


# --- the half-region velocities of the kinetic-limit fields: weighted by their counts ---------------

def test_from_half_binned_weights_velocities_by_counts_closed_form():
    # half regions of 2 discs at 3 cm/s, 0 (NaN), 1 disc at 6 cm/s, ...; regions of 2 x 1 cm
    counts = np.array([[2, 0, 1, 1, 0, 4]])
    vel = np.array([[3.0, np.nan, 6.0, -2.0, np.nan, 0.5]])
    rf = kl.from_half_binned(counts, vel, length=6.0, width=1.0)
    assert rf.region_length == 2.0
    np.testing.assert_allclose(rf.flux, [[6.0 / 2, 4.0 / 2, 2.0 / 2]], rtol=1e-15)
    np.testing.assert_allclose(rf.density, [[1.0, 1.0, 2.0]], rtol=1e-15)


def test_from_half_binned_flux_sums_the_discs_velocities(scene):
    half = _binned(scene, 2 * N_REGIONS)
    rf = kl.from_half_binned(half.counts, half.velocity, length=L, width=W)
    np.testing.assert_allclose(rf.flux.sum(axis=1) * rf.area, scene[2][:, :, 1].sum(axis=1), rtol=1e-12)
    assert np.all(rf.counts.sum(axis=1) == N_DISCS)


# --- the parabola's vertex, the curve's extremum and its local slope --------------------------------

J0, R = -1700.0, 35.0          # Eq. (7), j = J0 (rho/R)(1 - rho/R): the magnitudes of our Fig. 2 fit


def _curve(rho: np.ndarray, j: np.ndarray, err: float | np.ndarray = 1.0) -> flux.FluxCurve:
    n = np.full(rho.shape, 1000)
    e = np.broadcast_to(np.asarray(err, dtype=float), rho.shape).copy()
    return flux.FluxCurve(rho=rho, j=j, j_err=e, n=n, v=j / rho, v_err=e / rho, n_blocks=10)


def _eq7(rho: np.ndarray) -> np.ndarray:
    return J0 * (rho / R) * (1 - rho / R)


def test_vertex_slope_and_extremum_of_an_exact_parabola():
    # every fit is exact on Eq. (7) itself: vertex R/2, slope J0/R (1 - 2 rho0/R)
    rho = np.arange(2.0, 33.0)
    c = _curve(rho, _eq7(rho))
    fit = flux.fit_parabola(c, min_samples=10)
    assert fit.extremum_rho == pytest.approx(R / 2, rel=1e-10)
    assert flux.curve_extremum(c, half_width=6.0, min_samples=10)[0] == pytest.approx(R / 2, rel=1e-10)
    for rho0 in (10.0, 22.5):
        assert flux.local_slope(c, rho0, half_width=3.0, min_samples=10)[0] == pytest.approx(
            J0 / R * (1 - 2 * rho0 / R), rel=1e-10)


def test_vertex_slope_and_extremum_of_a_noisy_quartic_within_their_errors():
    # a reduced scene of its own: j = Eq. (7) + a quartic term, with seeded Gaussian noise of the
    # stated errors; the true extremum and slope from the closed form of that curve. 4 of their
    # own errors, plus the fit's truncation where stated (a 5 % error of any of them is > 10 errors).
    rng = np.random.default_rng(3)
    rho = np.arange(2.0, 33.0, 0.5)
    quartic = 1e-3 * (rho - R / 2) ** 4

    def true_j(r):
        return _eq7(r) + 1e-3 * (r - R / 2) ** 4

    err = 0.5
    c = _curve(rho, true_j(rho) + rng.normal(0, err, rho.shape), err)
    assert quartic.max() > 40  # the quartic bends the curve far beyond the noise: a parabola fit is not exact
    # extremum of true_j: j' = J0/R (1 - 2 rho/R) + 4e-3 (rho - R/2)^3 = 0 at rho = R/2 (both terms vanish)
    rho_x, rho_x_err = flux.curve_extremum(c, half_width=4.0, min_samples=10)
    assert abs(rho_x - R / 2) < 4 * rho_x_err and rho_x_err < 0.01 * R / 2
    for rho0 in (10.0, 22.5):
        s, s_err = flux.local_slope(c, rho0, half_width=3.0, min_samples=10)
        exact = J0 / R * (1 - 2 * rho0 / R) + 4e-3 * (rho0 - R / 2) ** 3
        # the quadratic's truncation error: j''' h^2 / 6 with h = 3 and j''' = 24e-3 (rho0 - R/2): <= 0.3
        assert abs(s - exact) < 4 * s_err + 0.3 and s_err < 0.01 * abs(exact)
    fit = flux.fit_parabola(_curve(rho, _eq7(rho) + rng.normal(0, err, rho.shape), err), min_samples=10)
    assert abs(fit.extremum_rho - R / 2) < 4 * fit.extremum_rho_err and fit.extremum_rho_err < 0.01 * R / 2


# --- the sample interval of binned fields ------------------------------------------------------------

def test_sample_interval_is_the_spacing_of_the_samples(scene):
    assert _binned(scene).sample_interval == pytest.approx(DT, rel=1e-12)
    times, pos, vel = scene
    coarse = fields.from_trajectory(times, pos, vel, length=L, width=W, n_regions=N_REGIONS, sample_interval=4 * DT)
    assert coarse.sample_interval == pytest.approx(4 * DT, rel=1e-12) and len(coarse.times) == N_T // 4
