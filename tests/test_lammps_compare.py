"""Statistics of the kinwave-vs-LAMMPS cross-check (kinwave.studies.lammps_comparison) on synthetic records."""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.analysis.fields import Fields
from kinwave.analysis.flux import FluxCurve, flux_density
from kinwave.studies.lammps_comparison import curve_agreement, mean_velocity, pool, z_score


def _record(rng: np.random.Generator, n_t: int, v_mean: float) -> Fields:
    """15 regions, counts ~ Poisson(25), region velocity = v_mean + white noise (cm/s)."""
    counts = rng.poisson(25, (n_t, 15))
    vel = np.where(counts > 0, v_mean + rng.normal(0.0, 3.0, (n_t, 15)), np.nan)
    return Fields(np.arange(n_t) * 5e-3, counts, vel, 15.0, 1.0)


def test_pool_lays_records_end_to_end_and_keeps_every_sample() -> None:
    rng = np.random.default_rng(0)
    a, b = _record(rng, 40, -14.0), _record(rng, 40, -14.0)
    pooled = pool([a, b])
    assert pooled.counts.shape == (80, 15)
    np.testing.assert_array_equal(pooled.counts[40:], b.counts)
    assert np.all(np.diff(pooled.times) > 0)


def test_pool_refuses_unequal_records() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="equally long"):
        pool([_record(rng, 40, -14.0), _record(rng, 41, -14.0)])


def test_mean_velocity_is_the_particle_average_with_a_sane_error() -> None:
    rng = np.random.default_rng(1)
    f = _record(rng, 2000, -14.0)
    v, err = mean_velocity(f, n_blocks=20)
    expected = np.nansum(f.velocity * f.counts) / f.counts.sum()
    assert v == pytest.approx(expected, rel=1e-12)
    # white noise of 3 cm/s per region-sample, weighted by counts: error ~ 3 / sqrt(2000 * 15);
    # batch means with 20 blocks estimate it to ~16 % (1/sqrt(2*19)), so within a factor 1.6
    assert 3.0 / np.sqrt(2000 * 15) / 1.6 < err < 3.0 / np.sqrt(2000 * 15) * 1.6


def _curve(j: list[float], err: list[float], n: int = 1000) -> FluxCurve:
    rho = np.arange(20.0, 20.0 + len(j))
    return FluxCurve(rho=rho, j=np.array(j), j_err=np.array(err), n=np.full(len(j), n),
                     v=np.array(j) / rho, v_err=np.array(err) / rho, n_blocks=10)


def test_identical_curves_agree_and_a_3_sigma_shift_is_seen() -> None:
    base = _curve([-300.0, -310.0, -320.0], [3.0, 4.0, 5.0])
    same = curve_agreement(base, base, min_samples=10)
    assert same.chi2 == 0.0 and same.dof == 3 and same.p_value == pytest.approx(1.0)
    # shift every point by 3 combined sigma: chi^2 = 3 * 9 = 27 on 3 dof
    shifted = _curve([-300.0 + 3 * 3.0 * np.sqrt(2), -310.0 + 3 * 4.0 * np.sqrt(2), -320.0 + 3 * 5.0 * np.sqrt(2)],
                     [3.0, 4.0, 5.0])
    agree = curve_agreement(base, shifted, min_samples=10)
    assert agree.chi2 == pytest.approx(27.0)
    assert agree.p_value < 1e-4


def test_sparsely_sampled_densities_are_left_out() -> None:
    a = _curve([-300.0, -310.0], [3.0, 4.0])
    b = FluxCurve(rho=a.rho, j=a.j + 100.0, j_err=a.j_err, n=np.array([1000, 5]), v=a.v, v_err=a.v_err,
                  n_blocks=10)
    agree = curve_agreement(a, b, min_samples=10)
    assert agree.dof == 1 and agree.rho.tolist() == [20.0]


def test_two_samples_of_one_process_agree_within_their_errors() -> None:
    """Two independent synthetic runs of the same process: chi^2 consistent with its dof."""
    rng = np.random.default_rng(2)
    a = flux_density(_record(rng, 4000, -14.0), n_blocks=20)
    b = flux_density(_record(rng, 4000, -14.0), n_blocks=20)
    agree = curve_agreement(a, b, min_samples=500)
    assert agree.dof >= 10
    assert agree.p_value > 1e-3  # fails by chance once in 1000 seeds; the seed is fixed
    assert abs(z_score(-14.0, 0.1, -14.3, 0.1)) == pytest.approx(0.3 / np.hypot(0.1, 0.1))
