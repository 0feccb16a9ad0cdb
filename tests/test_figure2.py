"""kinwave.analysis.figure2.measure on a short in-process run of the paper's Fig. 2 scene (rho0 = 25,
N = 375, 1.6 s): the paper's averaging window is its 10^4 steps, and a window past the record is a
clear error. At rho0 = 25 even 1.6 s samples densities on both sides of the flux extremum, which
measure() locates; at rho0 = 15 a record this short may end below it (no convex local quadratic)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave.analysis import figure2, wave_run
from kinwave.analysis.flux_result import FluxDensity
from kinwave.io import safe_write
from kinwave.md.scene import Scene

# the steady criterion, blocks and sample thresholds shrunk to fit a 1.6 s record
FLUX = ["steady.min_remaining=0.8", "steady.probe=0.1", "steady.step=0.1", "flux.n_blocks=4",
        "paper_window.n_blocks=2", "flux.min_samples=10", "extremum.min_samples=10", "extremum.half_width=6.0",
        "blocking_check=[2,4]"]


@pytest.fixture(scope="module")
def run():
    wv = stage_config("wave_velocity", ["md.duration=1.6", "rho0=25.0", "seed=1"])
    return wave_run.run_fields(None, Scene.from_config(wv.md), rho0=25.0, seed=1, integrator=wv.md.integrator,
                               **wv.fields)


def test_the_papers_window_is_its_iterations_after_the_steady_state(run):
    cfg = stage_config("flux_density", [*FLUX, "paper_window.iterations=4000"])
    res = figure2.measure(run, OmegaConf.to_container(cfg), cfg.paper.waves.U_zero_rho)
    w = res.averaging_window["paper_window"]
    assert w["t_end"] - w["t_start"] == pytest.approx(4000 * 5e-5) and w["t_start"] == res.steady_state_time
    assert res.paper_extremum_rho == 15.0 and "ρ_o ≈ 15" in res.paper_extremum_rho_source
    assert set(res.blocking_check["j_err_by_n_blocks"]) == {"2", "4"}
    assert res.fit_long.R > 0


def test_the_result_reads_back_from_its_json_as_written(run, tmp_path):
    """flux_density.json is the result's own format: written and read back it is the same result
    (its curves' errors null where NaN), and a file without one of its keys is refused naming it."""
    cfg = stage_config("flux_density", [*FLUX, "paper_window.iterations=4000"])
    res = figure2.measure(run, OmegaConf.to_container(cfg), cfg.paper.waves.U_zero_rho)
    path = safe_write.write_json(tmp_path / "flux_density.json", res.to_json())
    back = FluxDensity.read(path)
    assert json.loads(path.read_text()) == safe_write.nan_to_none(back.to_json())
    np.testing.assert_array_equal(back.long.j_err, res.long.j_err)  # NaN where too few samples, as measured
    assert back.fit_long == res.fit_long and back.min_samples == cfg.flux.min_samples
    doc = json.loads(path.read_text())
    del doc["long"]["n"], doc["min_samples"]
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="flux_density.json: flux-density result lacks 'min_samples'"):
        FluxDensity.read(path)
    doc["min_samples"] = 50
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="long lacks 'n'"):
        FluxDensity.read(path)


def test_a_paper_window_past_the_record_is_refused(run):
    cfg = stage_config("flux_density", [*FLUX, "paper_window.iterations=40000"])  # 2 s > the 1.6 s record
    with pytest.raises(ValueError, match="paper_window.iterations=40000"):
        figure2.measure(run, OmegaConf.to_container(cfg), cfg.paper.waves.U_zero_rho)
