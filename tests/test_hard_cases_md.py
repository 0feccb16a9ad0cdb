"""Hard cases of the MD engine and of the analysis chain: each test asserts what the engine or the
analysis must do there."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from kinwave import md
from kinwave.analysis import fields, flux, steady, waves
from kinwave.io import provenance
from kinwave.md import State, h5md

ROOT = Path(__file__).resolve().parents[1]
TUBE, GRAINS = md.Tube(), md.Grains()
A = GRAINS.radius
NO_GRAVITY = dataclasses.replace(TUBE, gravity=0.0)


def _finite(s: State) -> bool:
    return bool(np.isfinite(s.positions).all() and np.isfinite(s.velocities).all())


def _run(pos, vel, *, tube=NO_GRAVITY, dt=5e-5, n_steps=200, **kw):
    """Run a hand-made state; every sample is checked to be finite as it is taken."""
    seen: list[bool] = []
    traj = md.run(State(np.array(pos, float), np.array(vel, float)), tube, GRAINS, dt=dt, n_steps=n_steps,
                  sample_every=1, on_sample=lambda s: seen.append(_finite(s)), **kw)
    return traj, seen


@pytest.fixture(scope="module")
def flowing() -> State:
    """The paper scene (rho0 = 25, W = 1, L = 15, N = 375), seed 0, flowed 0.5 s at dt = 5e-5: the
    centre-of-mass velocity has passed its overshoot and is near its steady level (md_run.yaml)."""
    s0 = md.initial_state(TUBE, GRAINS, 25.0, velocity_scale=5.0, rng=np.random.default_rng(0), jitter=0.2)
    end = md.run(s0, TUBE, GRAINS, dt=5e-5, n_steps=10000, sample_every=10000, keep=False).final
    return State(end.positions.copy(), end.velocities.copy())


# ------------------------------------------------------------------ dt at and beyond the limit
# The stability limits measured by stage md_speed_vs_error on this scene (paper_figures/
# md_speed_vs_error.json, "stability", from the 1 s steady state): verlet survives 2 s at dt = 3.5e-4
# and blows up at 4e-4 (step 33); gear5 survives 2 s at 1e-4 and blows up at 1.25e-4 (step 71).
@pytest.mark.parametrize(("integrator", "dt"), [("verlet", 4e-4), ("verlet", 1e-3), ("verlet", 1.0),
                                                ("gear5", 1.25e-4), ("gear5", 1e-3)])
def test_dt_at_and_beyond_the_limit_is_a_clean_blow_up(flowing: State, integrator: str, dt: float) -> None:
    seen: list[bool] = []
    with pytest.raises(md.BlowUpError, match=rf"step \d+ .*(overlaps|non-finite|may close in).*time step dt = {dt:g} s"):
        md.run(flowing, TUBE, GRAINS, dt=dt, n_steps=2000, integrator=integrator, sample_every=1,
               on_sample=lambda s: seen.append(_finite(s)))
    assert seen and all(seen)  # every state handed out before the error is finite


def test_stage_beyond_the_limit_keeps_finite_checkpoints_and_writes_nothing(tmp_path: Path) -> None:
    from kinwave.io import kinwave_dir
    from kinwave.md import checkpoint

    env = dict(os.environ)
    out = tmp_path / "out"
    cmd = [sys.executable, str(ROOT / "stages" / "md_run.py"), "dt=5e-4", "sample_interval=5e-3",
           "duration=3.0", "progress=false", "checkpoint_interval=5e-3", f"out_dir={out}"]
    res = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True)  # stops at step ~17
    assert res.returncode == 2 and "BlowUpError" in res.stderr and "Traceback" not in res.stderr
    assert not (out / "trajectory.h5").exists() and not (out / "final_state.npz").exists()
    saved = sorted((tmp_path / kinwave_dir.CHECKPOINTS).rglob("segment-*.npz"))
    assert saved  # the frames up to the last checkpoint before the blow-up are kept
    for seg in saved:
        frames = checkpoint.load_frames(seg)
        assert np.isfinite(frames["frame_positions"]).all() and np.isfinite(frames["frame_velocities"]).all()
    with pytest.raises(h5md.IncompleteTrajectoryError):  # and a half-written trajectory is refused
        fields.from_h5md(_incomplete_trajectory(tmp_path / "part.h5"), n_regions=15, sample_interval=5e-3)


def _incomplete_trajectory(path: Path) -> Path:
    w = h5md.Writer.create(path, n_particles=1, box=(1.0, 3.0), parameters={})
    w.append(md.State(np.array([[0.5, 1.0]]), np.zeros((1, 2))))
    w.close(complete=False)
    return path


# ------------------------------------------------------------------ densest packing
def test_densest_packing_that_fits_runs() -> None:
    rho_max = md.max_density(TUBE, GRAINS)  # 387 / 15: staggered rows of 5 and 4 (params.max_density)
    s = md.initial_state(TUBE, GRAINS, rho_max, velocity_scale=5.0, rng=np.random.default_rng(0))
    assert s.n_particles == 387
    traj = md.run(s, TUBE, GRAINS, dt=5e-5, n_steps=2000, sample_every=500)
    assert np.isfinite(traj.positions).all()
    assert traj.final.velocities[:, 1].mean() < 0  # it flows down


def test_one_disc_more_than_the_densest_packing_fails_naming_the_maximum() -> None:
    with pytest.raises(ValueError, match=r"rho0 = 25\.8667 exceeds .*rho_max = 25\.8 cm\^-2"):
        md.initial_state(TUBE, GRAINS, 388 / 15, velocity_scale=5.0, rng=np.random.default_rng(0))


# ------------------------------------------------------------------ no steady state at tiny rho0
# Paper (text before Fig. 2): "except when rho_o is very small, where a steady state is not reached".
# Measured with this engine (seed 0, 8 s): rho0 = 0.2, 1, 2 (3, 15, 30 discs) reach a terminal
# centre-of-mass velocity (-130, -90, -83 cm/s) within ~1 s, because disc-disc collisions keep
# re-creating the sideways velocity on which the walls' friction acts; a lone disc, or two that
# stop colliding, fall freely. The detector runs with the shared criterion (conf/analysis/steady.yaml).
STEADY = {"min_remaining": 5.0, "step": 0.25, "probe": 0.5, "last_fraction": 0.5, "n_batches": 5, "z_max": 3.0}


def _tiny_run(rho0: float, seed: int) -> fields.Fields:
    s = md.initial_state(TUBE, GRAINS, rho0, velocity_scale=5.0, rng=np.random.default_rng(seed))
    traj = md.run(s, TUBE, GRAINS, dt=5e-5, n_steps=160000, sample_every=100)  # 8 s, real MD
    return fields.from_trajectory(traj.times, traj.positions, traj.velocities, length=TUBE.length,
                                  width=TUBE.width, n_regions=15, sample_interval=5e-3)


def test_lone_disc_falls_freely_and_the_detector_says_no_steady_state() -> None:
    f = _tiny_run(1 / 15, seed=0)  # rho0 = 1/15: N = 1, released at rest (zero net momentum), off the walls
    np.testing.assert_allclose(f.centre_of_mass_velocity(), -TUBE.gravity * f.times, rtol=1e-9, atol=1e-9)
    with pytest.raises(steady.SteadyStateNotReached, match=r"never reached.*centre-of-mass"):
        steady.steady_part(f, **STEADY)


def test_two_discs_that_stop_colliding_fall_freely_and_the_detector_says_so() -> None:
    f = _tiny_run(2 / 15, seed=0)  # N = 2: after ~3 s they no longer touch anything
    v = f.centre_of_mass_velocity()
    late = f.times >= 4.0
    # free fall over the last 4 s: dV/dt = -g (fitted slope to 1e-6 relative)
    assert np.polyfit(f.times[late], v[late], 1)[0] == pytest.approx(-TUBE.gravity, rel=1e-6)
    with pytest.raises(steady.SteadyStateNotReached):
        steady.steady_part(f, **STEADY)


# ------------------------------------------------------------------ exactly touching / overlapping
def test_two_discs_created_exactly_touching_feel_no_force() -> None:
    # centres 2a apart: the contact law acts for overlap > 0 only, so at rest without gravity they
    # stay exactly where they are
    pos = [[0.5, 5.0], [0.5, 5.0 + 2 * A]]
    traj, seen = _run(pos, [[0, 0], [0, 0]], n_steps=1000)
    np.testing.assert_array_equal(traj.final.positions, pos)
    np.testing.assert_array_equal(traj.final.velocities, 0.0)
    assert all(seen)


def test_two_discs_touching_and_approaching_bounce_apart() -> None:
    traj, seen = _run([[0.5, 5.0], [0.5, 5.0 + 2 * A]], [[0, 10.0], [0, -10.0]], n_steps=200)
    vy = traj.final.velocities[:, 1]
    assert vy[0] < 0 < vy[1] and all(seen)  # 200 steps = 10 ms >> the ~1.6 ms contact at 20 cm/s


def test_two_discs_created_exactly_overlapping_give_a_clean_error() -> None:
    # the same centre: an overlap of 2a, far past the guard's 0.9 a; the stated behaviour is a clean
    # error naming the discs, not a crash in the force kernel and not NaNs
    with pytest.raises((md.BlowUpError, ValueError), match=r"disc 0.*disc 1|disc 1.*disc 0"):
        _run([[0.5, 5.0], [0.5, 5.0]], [[0, 0], [0, 0]], n_steps=10)


def test_two_discs_created_overlapping_beyond_the_guard_give_a_clean_error() -> None:
    seen: list[bool] = []
    with pytest.raises(md.BlowUpError, match=r"step 0 .*disc 0 overlaps disc 1 by 0\.1\d* cm, more than the limit 0\.09 cm"):
        md.run(State(np.array([[0.5, 5.0], [0.5, 5.0 + 0.9 * A]]), np.zeros((2, 2))), NO_GRAVITY, GRAINS,
               dt=5e-5, n_steps=10, sample_every=1, on_sample=lambda s: seen.append(_finite(s)))
    assert all(seen)


# ------------------------------------------------------------------ wall and periodic seam
def test_disc_exactly_touching_a_wall_feels_no_force() -> None:
    for x in (A, TUBE.width - A):
        traj, seen = _run([[x, 5.0]], [[0, 0]], n_steps=500)
        np.testing.assert_array_equal(traj.final.positions, [[x, 5.0]])
        assert all(seen)


def test_disc_centred_on_a_wall_is_a_clean_error_naming_the_wall() -> None:
    with pytest.raises(md.BlowUpError, match=r"disc 0 overlaps the left wall"):
        _run([[0.0, 5.0]], [[0, 0]], n_steps=10)
    with pytest.raises(md.BlowUpError, match=r"disc 0 overlaps the right wall"):
        _run([[TUBE.width, 5.0]], [[0, 0]], n_steps=10)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_pair_across_the_periodic_seam_moves_as_the_same_pair_mid_tube(integrator: str) -> None:
    # one disc exactly at y = 0, one 1.5a below it across the seam (overlap 0.5a), against the
    # same pair at y = 7.5: translation invariance along the periodic tube, to round-off of
    # the minimum image (|y| ~ 15 cm: eps * 15 ~ 3e-15 cm)
    vel = [[0.0, 3.0], [1.0, -2.0]]
    seam, _ = _run([[0.5, 0.0], [0.5, TUBE.length - 1.5 * A]], vel, n_steps=100, integrator=integrator)
    mid, _ = _run([[0.5, 7.5], [0.5, 7.5 - 1.5 * A]], vel, n_steps=100, integrator=integrator)
    shift = seam.positions[:, :, 1] + 7.5 - mid.positions[:, :, 1]
    shift -= TUBE.length * np.round(shift / TUBE.length)
    np.testing.assert_allclose(shift, 0.0, atol=1e-11)
    np.testing.assert_allclose(seam.positions[:, :, 0], mid.positions[:, :, 0], atol=1e-12)
    np.testing.assert_allclose(seam.velocities, mid.velocities, rtol=1e-9, atol=1e-9)
    assert np.all((seam.positions[:, :, 1] >= 0) & (seam.positions[:, :, 1] < TUBE.length))


def test_disc_given_at_y_equal_to_L_is_wrapped_to_the_seam() -> None:
    traj, _ = _run([[0.5, TUBE.length]], [[0, 0]], n_steps=1)
    assert traj.final.positions[0, 1] == 0.0


# ------------------------------------------------------------------ very high impact speed
@pytest.mark.parametrize("wall", [False, True], ids=["disc-disc", "disc-wall"])
def test_very_high_impact_speed_fires_the_overlap_guard(wall: bool) -> None:
    # 1000 cm/s of approach: the Hertz overlap would reach ~1.9 a (0.52 a at 200 cm/s, growing as
    # v^{4/5}: md_run.yaml), far beyond the guard's 0.9 a
    if wall:
        pos, vel, other = [[A + 0.01, 5.0]], [[-1000.0, 0.0]], "the left wall"
    else:
        pos, vel, other = [[0.5, 5.0], [0.5, 5.0 + 2 * A + 0.01]], [[0, 500.0], [0, -500.0]], "disc [01]"
    seen: list[bool] = []
    with pytest.raises(md.BlowUpError, match=rf"disc [01] overlaps {other} by 0\.\d+ cm, more than the limit 0\.09 cm"):
        md.run(State(np.array(pos), np.array(vel)), NO_GRAVITY, GRAINS, dt=5e-5, n_steps=400,
               sample_every=1, on_sample=lambda s: seen.append(_finite(s)))
    assert seen and all(seen)


def test_moderate_impact_speed_does_not_fire_the_guard() -> None:
    # 100 cm/s of approach: overlap ~0.3 a (md_run.yaml), below the guard
    traj, seen = _run([[0.5, 5.0], [0.5, 5.0 + 2 * A + 0.01]], [[0, 50.0], [0, -50.0]], n_steps=400)
    assert all(seen) and traj.final.velocities[0, 1] < 0 < traj.final.velocities[1, 1]


# ------------------------------------------------------------------ an empty region, every analysis stage
def test_empty_region_in_binning_from_an_h5md_file(tmp_path: Path) -> None:
    # 30 discs that never enter region 7 (y in [7, 8)): fields give density 0 and velocity NaN
    # there at every frame, through the file written and read as the stages do
    rng = np.random.default_rng(1)
    n = 30
    y0 = rng.uniform(0, 6.9, n)
    path = tmp_path / "t.h5"
    w = h5md.Writer.create(path, n_particles=n, box=(TUBE.width, TUBE.length), parameters={"rho0": 2.0, "dt": 5e-3})
    for k in range(50):
        pos = np.column_stack([rng.uniform(A, TUBE.width - A, n), y0 + 0.001 * k])
        w.append(State(pos, np.column_stack([np.zeros(n), rng.normal(-10, 1, n)]), time=k * 5e-3, step=k))
    w.close(complete=True)
    f = fields.from_h5md(path, n_regions=15, sample_interval=5e-3)
    assert np.all(f.counts[:, 7] == 0) and np.all(f.density[:, 7] == 0)
    assert np.all(np.isnan(f.velocity[:, 7]))
    assert np.all(np.isfinite(f.centre_of_mass_velocity()))
    back = fields.load(fields.save(tmp_path / "fields.h5", f, provenance.record({}, None, "test", ROOT)))
    assert np.all(np.isnan(back.velocity[:, 7]))


def _travelling_fields_with_a_hole(speed: float, seed: int = 0, hole: bool = True) -> fields.Fields:
    """Counts of a density wave moving at ``speed`` over 15 regions of 1 cm, every 5 ms for 20 s,
    except region 7, which is always empty (velocity NaN there) when ``hole``."""
    rng = np.random.default_rng(seed)
    t = np.arange(4000) * 5e-3
    k = np.arange(15)
    wave = 25 + 8 * np.cos(2 * np.pi * (k[None, :] + 0.5 - speed * t[:, None]) / 15)
    counts = rng.poisson(wave)
    if hole:
        counts[:, 7] = 0
    vel = np.where(counts > 0, -13.0 + rng.normal(0, 1, counts.shape) - 0.5 * (counts - 25), np.nan)
    return fields.Fields(t, counts, vel, 15.0, 1.0, {"dt": 5e-5})


def _speed(f: fields.Fields) -> tuple[float, float, waves.BlockMeasurement]:
    meas = waves.measure_blocks(f.density, 5e-3, 15.0, n_blocks=5, max_lag=0.4, min_correlation=0.1,
                                modes=[1, 2], mode_max_lag=0.1)
    u, u_err = waves.mean_and_error(meas.U)
    return float(u), float(u_err), meas


def test_empty_region_in_steady_flux_and_waves() -> None:
    f = _travelling_fields_with_a_hole(speed=20.0)
    state, part = steady.steady_part(f, **STEADY)
    assert state.time == 0.0  # stationary by construction
    curve = flux.flux_density(part, n_blocks=20)
    # the empty region adds no density-0 point and no NaN to the curve
    assert curve.rho.min() > 0 and np.all(np.isfinite(curve.j))
    assert curve.n.sum() == int((part.counts > 0).sum())
    u, u_err, meas = _speed(part)
    assert np.all(np.isfinite(meas.U)) and np.all(np.isfinite(meas.mode_U))
    # control, the same wave without the hole: tracking recovers 20 cm/s to its sub-region
    # interpolation bias (measured 19.95-19.99, block errors 0.013-0.028, seeds 0-5): allowed 1.5 %,
    # so a 5 % error in U fails here
    u0, u0_err, _ = _speed(_travelling_fields_with_a_hole(speed=20.0, hole=False))
    assert abs(u0 - 20.0) < 0.3 and u0_err < 0.05
    # the hole is a fixed fluctuation that does not travel: its weight, 1 of 15 regions, shifts the
    # peak by a few per cent (measured +0.38..+0.49 cm/s = 2 %, seeds 0-7); allowed: 0 to 4 %
    assert 0 < u - u0 < 0.04 * 20.0
