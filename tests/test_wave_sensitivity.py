"""The wave_sensitivity stage on a tiny scene, and the densest-region tracker on synthetic patterns."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stage_config import stage_config

from kinwave.io import catalog
from kinwave.md.scene import Scene
from kinwave.studies.wave_sensitivity import densest_track, study

ROOT = Path(__file__).resolve().parents[1]

# Tiny scene: rho0 = 10 only (N = 150), the two extreme masses, 2 seeds x 1.6 s, steady state
# detection and blocks shrunk to fit the 1.6 s record.
TINY = ["rho0s=[10.0]", "seeds=[0,1]", "md.duration=1.6", "~variants.baseline", "~variants.gear5",
        "~variants.mass_half", "~variants.mass_double",
        "steady.min_remaining=0.8", "steady.probe=0.1", "steady.step=0.1", "waves.n_blocks=2",
        "waves.max_lag=0.1", "transient_windows=[[0.0,0.5],[0.5,1.0]]", "slope.min_samples=10"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("wave_sensitivity")
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(ROOT / "stages" / "wave_sensitivity.py"), *TINY,
                           f"out_dir={out}", f"figures_dir={out}"],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out, json.loads((out / "wave_sensitivity.json").read_text())


def test_outputs_and_structure(tiny):
    out, res = tiny
    for name in ("wave_sensitivity.json", "wave_sensitivity.md", "wave_sensitivity.png"):
        assert (out / name).is_file() and catalog.entry_for(out / name, out) is not None
    assert set(res["variants"]) == {"mass_quarter", "mass_quadruple"}
    for name, points in res["variants"].items():
        assert set(points) == {"10.0"}
        p = points["10.0"]
        for key in ("U", "U_err", "U_densest", "U_densest_err", "v_mean", "v_mean_err", "slope", "slope_err",
                    "kinetic_z"):
            assert np.isfinite(p[key]), (name, key)
        assert len(p["transient"]) == 2 and len(p["run_kinetic_z"]) == 2
        assert len(res["runs"][name]["10.0"]) == 2
        # the point's verdict number is its rule: U against dj/drho in the combined error
        assert p["kinetic_z"] == pytest.approx((p["U"] - p["slope"]) / np.hypot(p["U_err"], p["slope_err"]), rel=1e-12)
        assert p["U_err"] > 0 and p["slope_err"] > 0 and p["v_mean"] < 0   # the flow runs down the tube
    table = (out / "wave_sensitivity.md").read_text()
    assert "| mass_quadruple | 10.0 |" in table and "-41 ± 2" in table
    for name, points in res["variants"].items():   # the table prints the points' own numbers
        p = points["10.0"]
        assert (f"| {name} | 10.0 | {p['U']:.1f} ± {p['U_err']:.1f} | {p['U_densest']:.1f} ± {p['U_densest_err']:.1f} "
                f"| {p['v_mean']:.1f} ± {p['v_mean_err']:.1f} | {p['slope']:.1f} ± {p['slope_err']:.1f} "
                f"| {p['kinetic_z']:.1f} |") in table, name


def test_heavier_discs_flow_slower(tiny):
    """m enters only through k_n/m: heavier discs have longer contacts, during which the damping
    gamma m_e dissipates more, so the flow is slower. In the full study (16 s x 2 seeds,
    paper_figures/wave_sensitivity.md) v_mean(rho0 = 10) is -73.2 +- 0.5 (m/4) vs -46.0 +- 0.4 (4m)
    cm/s, 27 cm/s apart; this tiny run gives -74.0 +- 0.9 vs -47.5 +- 1.6 (batch means over 0.8 s),
    i.e. 14 combined errors apart. Requiring more than 5 combined errors can only fail if the mass
    dependence were absent, reversed, or less than ~1/3 of what the full study measures."""
    _, res = tiny
    light, heavy = res["variants"]["mass_quarter"]["10.0"], res["variants"]["mass_quadruple"]["10.0"]
    diff = heavy["v_mean"] - light["v_mean"]  # both negative (downward): heavy is less negative
    assert diff > 5 * np.hypot(light["v_mean_err"], heavy["v_mean_err"]), (light, heavy)


def _band(n_t: int, n_regions: int, speed: float, dt: float, rng: np.random.Generator) -> np.ndarray:
    """A Gaussian band of density moving at ``speed`` regions/s around a periodic tube, plus noise."""
    k = np.arange(n_regions)
    centre = (speed * dt * np.arange(n_t))[:, None]
    dist = (k[None, :] - centre + n_regions / 2) % n_regions - n_regions / 2
    return 10 + 8 * np.exp(-0.5 * (dist / 1.5) ** 2) + 0.3 * rng.standard_normal((n_t, n_regions))


@settings(max_examples=25, deadline=None)
@given(speed=st.floats(-150.0, 150.0), seed=st.integers(0, 2**31))
def test_densest_track_recovers_a_moving_band(speed, seed):
    """A band moving at |U| <= 150 cm/s (0.75 regions per sample, below max_step) is followed over the
    whole record: recovered to 2 cm/s (noise of 0.3 on a peak of 8 moves the sub-region maximum by
    ~0.05 region per sample, random, averaged by the fit over 400 samples to << 1 cm/s; 2 cm/s allows
    for the parabola's bias on a Gaussian, periodic in the band position and averaged out)."""
    d = _band(400, 15, speed, 5e-3, np.random.default_rng(seed))
    track = densest_track(d, 5e-3, 1.0, smooth=3, max_step=1.5, min_duration=0.05)
    assert track.U == pytest.approx(speed, abs=2.0)
    assert track.coverage > 0.95


def test_densest_track_rejects_bad_parameters():
    d = _band(100, 15, 50.0, 5e-3, np.random.default_rng(0))
    with pytest.raises(ValueError, match="smooth"):
        densest_track(d, 5e-3, 1.0, smooth=2, max_step=1.5, min_duration=0.05)
    with pytest.raises(ValueError, match="max_step"):
        densest_track(d, 5e-3, 1.0, smooth=3, max_step=8.0, min_duration=0.05)
    with pytest.raises(ValueError, match="min_duration"):
        densest_track(d, 5e-3, 1.0, smooth=3, max_step=1.5, min_duration=0.001)


def test_study_refuses_a_density_the_paper_gives_no_velocity_for():
    cfg = stage_config("wave_sensitivity", ["rho0s=[10.0,12.0]"])
    with pytest.raises(ValueError, match=r"no U at rho0 = \['12.0'\]"):
        study(Scene.from_config(cfg.md), cfg, cfg.paper.waves.wave_velocity.value)
