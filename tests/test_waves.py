"""Wave speed recovered from synthetic travelling density waves of known speed."""

import numpy as np
import pytest

from kinwave.analysis import waves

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
