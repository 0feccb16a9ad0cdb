"""The instrument of the kinetic-limit estimators, rho(t + tau), is taken exactly ``lag`` frames later.

Guards an instrument one frame early or late: a closed form (a density alternating from frame to
frame, whose lagged covariance changes sign with the parity of the lag) and the lagged sums
against a direct sum over the frames of a seeded random record; and, on one short MD run measured
as the kinetic-limit study measures it, that the lag it reports is the lag it used.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave.analysis import kinetic_limit as kl
from kinwave.md.scene import Scene
from kinwave.studies import hydrodynamic_limit as hl

N_T, N_REG, LENGTH, WIDTH = 40, 5, 10.0, 1.0        # regions of 2 cm x 1 cm


def _fields(half_counts: np.ndarray, half_v: np.ndarray) -> kl.RegionFields:
    return kl.from_half_binned(half_counts, half_v, length=LENGTH, width=WIDTH)


@pytest.mark.filterwarnings("ignore:.*scalar divide:RuntimeWarning")  # the mode ratios: a uniform tube has no mode power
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


def test_the_lag_scan_sums_each_lag_directly() -> None:
    """The lag scan (kl.lag_moments, the instrument at 1-32 frames) gives at each lag the direct sums
    over t of j(t) . rho(t + lag) and rho(t) . rho(t + lag), as the moments' own lagged sums do."""
    rng = np.random.default_rng(3)
    counts = rng.integers(0, 4, (N_T, 2 * N_REG))
    vel = np.where(counts > 0, rng.normal(-30.0, 10.0, counts.shape), np.nan)
    f = _fields(counts, vel)
    lags = [1, 2, 5, 9]
    scan = kl.lag_moments(f, lags)
    rho, j = f.density, f.flux
    for row, lag in zip(scan, lags):
        assert row[0] == (N_T - lag) * N_REG
        assert row[1] == pytest.approx(sum(float(j[t] @ rho[t + lag]) for t in range(N_T - lag)), rel=1e-12)
        assert row[2] == pytest.approx(sum(float(rho[t] @ rho[t + lag]) for t in range(N_T - lag)), rel=1e-12)


@pytest.fixture(scope="module")
def one_run():
    """One run of the kinetic-limit study's measurement (L = 15, rho0 = 10, 5 s), as the stage
    calls it, at two region sizes."""
    c = OmegaConf.to_container(stage_config("kinetic_limit", ["md.duration=5.0", "steady.min_remaining=4.0"]),
                               resolve=True)
    measure = {**c["measure"], "integrator": c["md"]["integrator"], "steady_cfg": c["steady"],
               "waves_cfg": {k: c["waves"][k] for k in ("max_lag", "min_correlation", "modes", "mode_max_lag")}}
    scene = Scene.from_config({**c["md"], "tube": {**c["md"]["tube"], "length": 15.0}})
    return hl.measure_run(scene, 10.0, 0, region_sizes=[1.0, 3.0], **measure), c["measure"]


def test_reported_lag_is_the_lag_used_and_the_configured_rule(one_run) -> None:
    """Guards the reported instrument lag: the lag the moments were summed with (recovered from
    their counts, n_lag = (n_t - lag) n_regions), the one reported (iv_lag) and the config's rule
    (the time the mean flow needs to carry the grains across iv_crossings regions, at least one
    sample) are the same."""
    run, measure = one_run
    dt = measure["sample_interval"]
    for size, m in run["by_region_size"].items():
        blocks = [dict(zip(kl.MOMENTS, b)) for b in m["moments"]]
        used = {round(b["n_t"] - b["n_lag"] / (b["n"] / b["n_t"])) for b in blocks}
        assert len(used) == 1, size
        lag = used.pop()
        assert m["iv_lag"] == pytest.approx(lag * dt, rel=1e-12), size
        vbar = sum(b["j"] for b in blocks) / sum(b["rho"] for b in blocks)
        assert lag == max(1, math.ceil(measure["iv_crossings"] * m["region_length"] / abs(vbar) / dt)), size
