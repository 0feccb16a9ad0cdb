"""Reference test of the analysis chain on a reduced REAL MD scene (tests/analysis_reduced.py):
md_run -> bin_fields -> flux_density and wave_velocity, a short run checked against the values of
a long run of the same scene stored with its provenance in tests/reference/analysis_reduced.json
(made by tests/reference/make_analysis_reduced.py)."""

import json
from pathlib import Path

import numpy as np
import pytest
from analysis_reduced import run_chain

REFERENCE = json.loads((Path(__file__).parent / "reference" / "analysis_reduced.json").read_text())
# 4 combined standard errors: the errors are batch-means estimates from 5-10 blocks, themselves
# uncertain by ~25-35 %, so 4 nominal sigma is >= ~3 true sigma (false alarm < 0.3 % per value)
K = 4.0


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("analysis")


@pytest.fixture(scope="module")
def short_run(work):
    return run_chain(work, duration=10.0, seed=0, in_process=True)


@pytest.mark.slow
def test_in_process_md_equals_md_run_trajectory(short_run, work):
    # same config and seed, same numbers: the only difference is the float32 storage of the
    # trajectory (1e-6 cm), which can move a centre lying within 1e-6 cm of a region boundary
    a = json.loads((work / "wv" / "wave.json").read_text())
    b = json.loads((work / "wv_in_process" / "wave.json").read_text())
    assert a["U"] == pytest.approx(b["U"], abs=1e-2 * a["U_err"])
    np.testing.assert_allclose(a["mode_U"], b["mode_U"], atol=1e-2 * max(a["mode_U_err"]))


@pytest.mark.slow
def test_wave_velocity_matches_long_run(short_run):
    ref = REFERENCE["values"]
    assert short_run["U"] == pytest.approx(ref["U"], abs=K * np.hypot(short_run["U_err"], ref["U_err"]))


@pytest.mark.slow
def test_flux_points_match_long_run(short_run):
    ref = REFERENCE["values"]["flux_points"]
    shared = set(ref) & set(short_run["flux_points"])
    assert shared, "the best-sampled densities of the short and the long run do not overlap"
    # densities are counts per region area, 1.5 cm x 1.2 cm (not 1: a count*area slip shows)
    for rho in short_run["flux_points"]:
        assert float(rho) * 1.8 == pytest.approx(round(float(rho) * 1.8), abs=1e-9), rho
    for rho in shared:
        a, b = short_run["flux_points"][rho], ref[rho]
        assert a["j"] < 0  # downward flow
        assert a["j"] == pytest.approx(b["j"], abs=K * np.hypot(a["j_err"], b["j_err"])), rho


@pytest.mark.slow
def test_steady_state_is_reached_early(short_run):
    # the paper: particles "soon reach a steady state"; the long run found it at t_s (grid 0.25 s),
    # the short run must too, within 2 s (its last half is only 5 s, so its z test is noisier)
    assert short_run["steady_state_time"] <= REFERENCE["values"]["steady_state_time"] + 2.0
