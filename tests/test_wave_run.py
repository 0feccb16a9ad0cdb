"""kinwave.analysis.wave_run on a short in-process run of the sweep's scene (N = 150 at rho0 = 10)."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave.analysis import wave_run
from kinwave.md.scene import Scene

# 1.6 s of record: the steady criterion and the blocks shrunk to fit it (as tests/test_wave_sensitivity.py)
REDUCED = ["md.duration=1.6", "steady.min_remaining=0.8", "steady.probe=0.1", "steady.step=0.1",
           "waves.n_blocks=2", "waves.max_lag=0.1", "max_lag_check=[0.05,0.1]", "rho0=10.0", "seed=1"]


@pytest.fixture(scope="module")
def run():
    cfg = stage_config("wave_velocity", REDUCED)
    f = wave_run.run_fields(None, Scene.from_config(cfg.md), rho0=cfg.md.rho0, seed=cfg.md.seed,
                            integrator=cfg.md.integrator, **cfg.fields)
    return cfg, f


def test_fields_of_the_in_process_run_are_the_scenes(run):
    cfg, f = run
    assert f.n_regions == cfg.paper.fields.n_regions.value and f.sample_interval == pytest.approx(5e-3)
    assert f.counts.sum(axis=1).tolist() == [150] * len(f.times)  # N = rho0 W L, conserved


def test_measure_gives_what_the_table_pools(run):
    cfg, f = run
    res = wave_run.measure(f, rho0=cfg.rho0, seed=cfg.seed, steady_cfg=OmegaConf.to_container(cfg.steady),
                           waves_cfg=OmegaConf.to_container(cfg.waves), max_lag_check=[0.05, 0.1],
                           flux_n_blocks=cfg.flux_n_blocks)
    assert (res["rho0"], res["seed"]) == (10.0, 1)
    assert len(res["U_blocks"]) == 2 and np.isfinite(res["U"]) and set(res["U_by_max_lag"]) == {"0.05", "0.1"}
    assert 0.0 <= res["steady_state_time"] <= f.times[-1] - cfg.steady.min_remaining
    # the run's own j(rho) covers every particle-region sample of its steady part
    kept = f.window(res["steady_state_time"])
    assert sum(res["flux"]["n"]) == kept.counts.size
