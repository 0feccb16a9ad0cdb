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
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave import md
from kinwave.io import catalog
from kinwave.md import collision
from kinwave.md.scene import Scene
from kinwave.studies.wave_sensitivity import as_printed as ws_printed
from kinwave.studies.wave_sensitivity import densest_track, flux_as_printed, study, variant_grains, variant_scene

ROOT = Path(__file__).resolve().parents[1]

# Tiny scene: rho0 = 10 only (N = 150), the two extreme masses, 2 seeds x 1.6 s, steady state
# detection and blocks shrunk to fit the 1.6 s record.
TINY = ["rho0s=[10.0]", "seeds=[0,1]", "md.duration=1.6", "~variants.baseline", "~variants.gear5",
        "~variants.mass_half", "~variants.mass_double", "~variants.gear5_c0_3_16", "~variants.gamma_half",
        "~variants.damping_on_m", "~variants.wall_mass_half", "~variants.wall_mass_double", "~variants.dt_1e-4",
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


def test_a_variant_that_names_nothing_is_the_baseline_scene():
    scene = Scene.from_config(stage_config("wave_sensitivity").md)
    assert variant_scene(scene, {"mass_factor": 1.0, "integrator": "verlet"}) == scene
    half = variant_scene(scene, {"mass_factor": 1.0, "integrator": "verlet", "gamma_factor": 0.5, "dt": 1e-4,
                                 "gear_c0": 3 / 16, "pair_mass": 1.0, "wall_mass": 2.0})
    g = half.grains
    assert (g.gamma_n, g.gamma_s) == (0.5 * scene.grains.gamma_n, 0.5 * scene.grains.gamma_s)
    assert (g.pair_mass, g.wall_mass, g.mass, half.dt, half.gear_c0) == (1.0, 2.0, scene.grains.mass, 1e-4, 3 / 16)


@pytest.mark.parametrize("reading, wall", [({"gamma_factor": 0.5}, False), ({"pair_mass": 1.0}, False),
                                           ({"wall_mass": 0.5}, True), ({"wall_mass": 2.0}, True)],
                         ids=["gamma/2", "damping on m", "wall m/2", "wall 2m"])
def test_each_reading_of_the_damping_reaches_the_force_kernel(reading, wall):
    """The engine's head-on contact under a reading agrees with the damped contact ODE of the same
    reading (tolerance 2 gamma_n dt, as tests/test_md_physics.py: the damping switches on and off
    inside a step) and differs from the paper's reading by more than that: the reading is not lost
    between the config and the kernel. 100 cm/s: the flow's impact speeds."""
    base = md.Grains()
    grains = variant_grains(base, {"mass_factor": 1.0, **reading})
    dt = collision.hertz_contact_time(grains, 100.0, wall) / 1000
    ode = collision.contact_ode(grains, 100.0, wall)
    eng = collision.head_on(grains, 100.0, wall=wall, dt=dt)
    tol = 2 * grains.gamma_n * dt
    assert eng.restitution == pytest.approx(ode.restitution, abs=tol)
    assert abs(ode.restitution - collision.contact_ode(base, 100.0, wall).restitution) > 10 * tol


def test_gear_c0_is_used_by_the_gear_loop():
    """c0 = 3/16 and 3/20 are both consistent correctors: the contact agrees with the ODE either way
    (tolerance as above), yet the two trajectories differ (the coefficient reaches the loop)."""
    grains = md.Grains()
    dt = collision.hertz_contact_time(grains, 100.0) / 1000
    tube = md.Tube(width=4.0, length=4.0, gravity=0.0)
    a = grains.radius
    start = md.State(np.array([[1.9, 2.0], [1.9 + 2 * a, 2.0]]), np.array([[50.0, 0.0], [-50.0, 0.0]]))
    ends = [md.run(start, tube, grains, dt=dt, n_steps=2000, integrator="gear5", gear_c0=c0).final.velocities
            for c0 in (3 / 20, 3 / 16)]
    assert not np.array_equal(ends[0], ends[1])
    ode = collision.contact_ode(grains, 100.0)
    assert ends[1][1, 0] - ends[1][0, 0] == pytest.approx(ode.restitution * 100.0, abs=100.0 * 2 * grains.gamma_n * dt)
    with pytest.raises(ValueError, match="gear_c0"):
        md.run(start, tube, grains, dt=dt, n_steps=1, integrator="gear5", gear_c0=1.5)


@pytest.mark.parametrize("stride, time_factor, velocity_factor", [(1, 1.0, 1.0), (2, 0.5, 1.0), (2, 0.5, 2.0)],
                         ids=["as measured", "time-base slip", "half clock"])
def test_fields_as_printed_double_the_band_speed_and_scale_only_what_the_hypothesis_scales(
        stride, time_factor, velocity_factor):
    """A band at 40 cm/s sampled every 5 ms, printed with every stride-th frame and its time x
    time_factor, moves at 40 / time_factor cm/s per printed second whatever the stride: a time-base
    slip and a half clock both double it; velocities and j scale by velocity_factor alone.
    Tolerance 2 cm/s: the tracker's accuracy on this band (test above)."""
    from kinwave.analysis import fields, waves
    dt, n = 0.005, 15
    rho = _band(800, n, 40.0, dt, np.random.default_rng(1))
    f = fields.Fields(np.arange(800) * dt, rho, np.full_like(rho, -30.0), 15.0, 1.0)
    printed = ws_printed(f, stride=stride, time_factor=time_factor, velocity_factor=velocity_factor, strips=300)
    assert len(printed.times) == 300 and printed.sample_interval == pytest.approx(dt * stride * time_factor)
    u = waves.track_peak(printed.density, printed.sample_interval, printed.region_length, max_lag=0.1,
                         min_correlation=0.1).U
    assert u == pytest.approx(40.0 / time_factor, abs=2.0)
    assert np.all(printed.velocity == -30.0 * velocity_factor)
    curve = flux_as_printed({"rho": [10.0], "j": [-300.0], "j_err": [5.0], "n": [60]}, velocity_factor)
    assert curve == {"rho": [10.0], "j": [-300.0 * velocity_factor], "j_err": [5.0 * velocity_factor], "n": [60]}


def test_a_flux_point_without_an_error_keeps_none_under_a_hypothesis():
    """A j(rho) point with too few samples for an error (null in flux_density.json) is scaled in j
    and keeps no error, instead of stopping the scale_hypotheses stage."""
    from kinwave.studies.wave_sensitivity import flux_as_printed

    curve = {"rho": [12.0, 14.0], "j": [-230.0, -300.0], "j_err": [None, 4.0], "n": [3, 900]}
    printed = flux_as_printed(curve, 2.0)
    assert printed["j"] == [-460.0, -600.0] and printed["j_err"] == [None, 8.0]
    assert printed["rho"] == curve["rho"] and printed["n"] == curve["n"]


@pytest.mark.parametrize("stage, override, said", [
    ("wave_sensitivity", "variants.gamma_half.gamma_factor=0",
     "config key 'variants.gamma_half.gamma_factor' = 0: must be a finite number in (0, inf)"),
    ("scale_hypotheses", "hypotheses.half_clock.stride=0",
     "config key 'hypotheses.half_clock.stride' = 0: must be an integer in [1, inf)"),
    ("scale_hypotheses", "hypotheses.half_clock.time_factor=-0.5",
     "config key 'hypotheses.half_clock.time_factor' = -0.5: must be a finite number in (0, inf)"),
    ("scale_hypotheses", "hypotheses.half_clock.velocity_factor=0",
     "config key 'hypotheses.half_clock.velocity_factor' = 0: must be a finite number in (0, inf)"),
    ("scale_hypotheses", "strips=1", "config key 'strips' = 1: must be an integer in [2, inf)"),
])
def test_the_ranges_of_the_variants_and_hypotheses_are_checked_once_by_the_schema(stage, override, said):
    """The schema is the one check of these keys (the study functions trust what it passed)."""
    from kinwave.io.config_check import ConfigError
    from kinwave.pipeline import stage_wrapper

    with pytest.raises(ConfigError) as exc:
        stage_wrapper.check_config(OmegaConf.to_container(stage_config(stage, [override])), stage)
    assert str(exc.value).startswith(said)


def test_a_bad_variant_stops_the_stage_with_exit_2_before_it_writes(tmp_path):
    # on the tiny scene, so that a check that let it through would cost a tiny run, not the study
    proc = subprocess.run([sys.executable, str(ROOT / "stages" / "wave_sensitivity.py"),
                           *[o for o in TINY if o != "~variants.gamma_half"],
                           "variants.gamma_half.gamma_factor=-1", f"out_dir={tmp_path / 'o'}",
                           f"figures_dir={tmp_path / 'f'}"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 2
    assert "'variants.gamma_half.gamma_factor' = -1" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists() and not (tmp_path / "f").exists()
