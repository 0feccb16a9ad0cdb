"""The instrument of the kinetic-limit estimators, rho(t + tau), is taken exactly ``lag`` frames later.

Guards an instrument one frame early or late: a closed form (a density alternating from frame to
frame, whose lagged covariance changes sign with the parity of the lag) and the lagged sums
against a direct sum over the frames of a seeded random record.
"""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.analysis import kinetic_limit as kl

N_T, N_REG, LENGTH, WIDTH = 40, 5, 10.0, 1.0        # regions of 2 cm x 1 cm


def _fields(half_counts: np.ndarray, half_v: np.ndarray) -> kl.RegionFields:
    return kl.from_half_binned(half_counts, half_v, length=LENGTH, width=WIDTH)


@pytest.mark.parametrize("lag", [1, 2, 3])
def test_alternating_density_gives_the_lag_parity(lag: int) -> None:
    # every region holds 3 or 1 discs (in its lower half), alternately: rho - rho_bar = +-1/2 cm^-2
    # flips each frame, so Cov(rho(t), rho(t + lag)) / Var(rho) = (-1)^lag exactly
    counts = np.zeros((N_T, 2 * N_REG), dtype=np.int64)
    counts[:, 0::2] = np.where(np.arange(N_T) % 2 == 0, 3, 1)[:, None]
    vel = np.where(counts > 0, -20.0, np.nan)
    est = kl.estimates(kl.moments(_fields(counts, vel), lag=lag, modes=[1]), n_modes=1,
                       region_length=LENGTH / N_REG, length=LENGTH)
    assert est["iv_correlation"] == pytest.approx((-1.0) ** lag, rel=1e-12)


@pytest.mark.parametrize("lag", [1, 4])
def test_lagged_sums_are_the_direct_sums(lag: int) -> None:
    rng = np.random.default_rng(2)
    counts = rng.integers(0, 4, (N_T, 2 * N_REG))
    vel = np.where(counts > 0, rng.normal(-30.0, 10.0, counts.shape), np.nan)
    f = _fields(counts, vel)
    m = dict(zip(kl.MOMENTS, kl.moments(f, lag=lag, modes=[1])))
    rho, j = f.density, f.flux
    assert m["n_lag"] == (N_T - lag) * N_REG
    assert m["j_rho_lag"] == pytest.approx(sum(float(j[t] @ rho[t + lag]) for t in range(N_T - lag)), rel=1e-12)
    assert m["rho_rho_lag"] == pytest.approx(sum(float(rho[t] @ rho[t + lag]) for t in range(N_T - lag)), rel=1e-12)
