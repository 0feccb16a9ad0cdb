"""Wave speed recovered from synthetic travelling density waves of known speed."""

import numpy as np
import pytest

from kinwave.analysis import fields, flux, kinetic_limit, waves

L, N_REG, DT = 15.0, 15, 5e-3


def _travelling(speed, n_t=2000, modes=((1, 5.0), (2, 2.0)), noise=0.0, seed=0):
    """Region-averaged density of rho0 + sum A_m cos(q_m (y - U t)); bins average the cosine exactly."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_t)[:, None] * DT
    edges = np.arange(N_REG + 1) * (L / N_REG)
    rho = np.full((n_t, N_REG), 20.0)
    for m, amp in modes:
        q = 2 * np.pi * m / L
        # bin average of cos(q(y - Ut)) over [y0, y1] = (sin(q(y1-Ut)) - sin(q(y0-Ut))) / (q dy)
        rho += amp * (np.sin(q * (edges[1:] - speed * t)) - np.sin(q * (edges[:-1] - speed * t))) / (q * L / N_REG)
    return rho + noise * rng.standard_normal(rho.shape)


@pytest.mark.parametrize("speed", [-41.0, 5.0, 12.0, 113.0])
def test_cross_correlation_tracking_recovers_speed(speed):
    tr = waves.track_peak(_travelling(speed), DT, L / N_REG, max_lag=0.2, min_correlation=0.2)
    # sub-bin parabolic interpolation bias is < ~0.1 region and periodic in the displacement; over
    # a 0.2 s track that is < 0.1 cm / 0.2 s ~ 0.5 cm/s plus ~1 %
    assert tr.U == pytest.approx(speed, abs=0.5 + 0.01 * abs(speed))


def test_tracking_through_the_periodic_seam_and_with_noise():
    # 113 cm/s over 0.3 s is 34 cm: the pattern crosses the 15 cm seam twice
    tr = waves.track_peak(_travelling(113.0, noise=1.0), DT, L / N_REG, max_lag=0.3, min_correlation=0.2)
    assert tr.displacement[-1] > 2 * L
    assert tr.U == pytest.approx(113.0, rel=0.03)


def test_mode_speeds_non_dispersive_and_dispersive():
    rho = _travelling(-41.0, modes=((1, 5.0), (2, 2.0), (3, 1.0)))
    u = waves.mode_speeds(rho, DT, L, [1, 2, 3], max_lag=0.1)
    np.testing.assert_allclose(u, -41.0, rtol=1e-6)  # exact: pure phase rotation
    # a dispersive field: mode 2 travels at a different speed, and the method sees it
    rho_disp = _travelling(-41.0, modes=((1, 5.0),)) + _travelling(30.0, modes=((2, 2.0),)) - 20.0
    u2 = waves.mode_speeds(rho_disp, DT, L, [1, 2], max_lag=0.1)
    np.testing.assert_allclose(u2, [-41.0, 30.0], rtol=1e-6)


def test_blocks_give_error_bars():
    rho = _travelling(50.0, noise=2.0)
    us = [waves.track_peak(rho[s], DT, 1.0, max_lag=0.15, min_correlation=0.2).U for s in waves.blocks(len(rho), 4)]
    mean, err = waves.mean_and_error(np.array(us))
    assert mean == pytest.approx(50.0, abs=max(4 * err, 1.0))


def test_bad_input():
    with pytest.raises(ValueError, match="modes"):
        waves.mode_speeds(_travelling(1.0), DT, L, [8], max_lag=0.1)
    with pytest.raises(ValueError, match="Nyquist"):  # 6 regions: mode 3 is real, its phase has no sign
        waves.mode_speeds(_travelling(1.0)[:, :6], DT, 6.0, [3], max_lag=0.1)
    with pytest.raises(ValueError, match="max_lag"):
        waves.track_peak(_travelling(1.0), DT, 1.0, max_lag=1e-3, min_correlation=0.2)
    with pytest.raises(ValueError, match="no fluctuations"):
        waves.track_peak(np.ones((100, 15)), DT, 1.0, max_lag=0.05, min_correlation=0.2)


def _rigid_particles(speed, length=12.0, width=0.8, rho0=20.0, amp=6.0, n_t=2000, dt=DT, seed=0):
    """Trajectory of N = rho0 W L discs carried rigidly at ``speed`` (all v_y = speed): their
    density rho0 + amp cos(2 pi y / L) travels at ``speed`` exactly. Positions (T, N, 2)."""
    rng = np.random.default_rng(seed)
    n = int(round(rho0 * width * length))
    grid = np.linspace(0, length, 4001)
    cdf = grid / length + amp / (rho0 * 2 * np.pi) * np.sin(2 * np.pi * grid / length)
    y0 = np.interp((np.arange(n) + rng.uniform(0, 1, n)) / n, cdf, grid)  # stratified draw from rho
    t = np.arange(n_t) * dt
    pos = np.empty((n_t, n, 2))
    pos[:, :, 0] = rng.uniform(0.1, width - 0.1, n)
    pos[:, :, 1] = np.mod(y0[None, :] + speed * t[:, None], length)
    vel = np.zeros_like(pos)
    vel[:, :, 1] = speed
    return t, pos, vel


@pytest.mark.parametrize("speed", [-23.0, 37.0])
def test_speed_and_flux_through_the_binning_with_regions_and_width_not_1(speed):
    # 8 regions of 1.5 cm in a tube 0.8 cm wide: a region length or area error cannot cancel
    t, pos, vel = _rigid_particles(speed)
    f = fields.from_trajectory(t, pos, vel, length=12.0, width=0.8, n_regions=8, sample_interval=DT)
    assert f.region_area == pytest.approx(1.2)
    meas = waves.measure_blocks(f.density, f.sample_interval, f.length, n_blocks=5, max_lag=0.2,
                                min_correlation=0.2, modes=[1, 2], mode_max_lag=0.1)
    # a rigid pattern: U to the sub-region interpolation bias of the track (< 0.5 cm/s + 1 %); a
    # 5 % error in the region length or U (1.2-1.9 cm/s) fails
    assert meas.U.mean() == pytest.approx(speed, abs=0.5 + 0.01 * abs(speed))
    assert meas.mode_U[:, 0].mean() == pytest.approx(speed, rel=0.01)
    # every disc moves at `speed`: j(rho) = rho * speed at densities count / (1.5 x 0.8)
    curve = flux.flux_density(f, n_blocks=5)
    np.testing.assert_allclose(curve.rho * f.region_area, np.round(curve.rho * f.region_area), atol=1e-9)
    np.testing.assert_allclose(curve.j, curve.rho * speed, rtol=1e-12)
    # continuity: the long-wave flux/density ratio is the mode's phase speed, here exactly U
    half = fields.from_trajectory(t, pos, vel, length=12.0, width=0.8, n_regions=16, sample_interval=DT)
    rf = kinetic_limit.from_half_binned(half.counts, half.velocity, length=12.0, width=0.8)
    np.testing.assert_allclose(rf.density, f.density)
    est = kinetic_limit.estimates(kinetic_limit.moments(rf, lag=2, modes=[1]), n_modes=1,
                                  region_length=1.5, length=12.0)
    assert est["mode_ratio_0"] == pytest.approx(speed, rel=1e-9)
    assert est["v_mean"] == pytest.approx(speed, rel=1e-12)
