"""A real run killed after a checkpoint resumes and ends bit for bit as an uninterrupted one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kinwave.io import catalog
from kinwave.md import checkpoint
from md_run_helpers import assert_same_run, checkpoints, kill_after_checkpoints, run, start


def test_killed_run_resumes_bit_for_bit(tmp_path: Path) -> None:
    ref, killed = tmp_path / "ref", tmp_path / "killed"
    assert run(tmp_path, ref / "out").returncode == 0
    kill_after_checkpoints(start(killed, killed / "out"), killed, killed / "out", extra_s=0.02)
    saved = checkpoints(killed, killed / "out")
    state_at_kill, _ = checkpoint.load(saved[-1])
    assert 0 < state_at_kill.step < 600_000, "the run finished before it could be killed"
    assert not (killed / "out" / "trajectory.h5").exists()  # nothing is an output before the end

    res = run(killed, killed / "out")
    assert res.returncode == 0, res.stderr
    assert "resuming from" in res.stdout + res.stderr  # it did resume, not start again
    assert not checkpoints(killed, killed / "out")
    assert_same_run(ref / "out", killed / "out")
    assert catalog.entry_for(killed / "out" / "trajectory.h5", killed / "out") is not None


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_run_continued_from_a_saved_state_is_bit_for_bit(tmp_path: Path, integrator: str) -> None:
    from kinwave import md

    tube, grains = md.Tube(length=3.0), md.Grains()
    s0 = md.initial_state(tube, grains, 25.0, velocity_scale=20.0, rng=np.random.default_rng(5))
    whole = md.run(s0, tube, grains, dt=5e-5, n_steps=3000, integrator=integrator, sample_every=500)
    half = md.run(s0, tube, grains, dt=5e-5, n_steps=1700, integrator=integrator, sample_every=500)
    checkpoint.save(tmp_path / "c.npz", half.final, {})
    resumed, _ = checkpoint.load(tmp_path / "c.npz")
    rest = md.run(resumed, tube, grains, dt=5e-5, n_steps=1300, integrator=integrator,
                  sample_every=500, include_start=False)
    assert rest.final.step == whole.final.step == 3000 and rest.final.time == whole.final.time
    np.testing.assert_array_equal(rest.final.positions, whole.final.positions)
    np.testing.assert_array_equal(rest.final.velocities, whole.final.velocities)
    np.testing.assert_array_equal(rest.final.history, whole.final.history)
    np.testing.assert_array_equal(np.concatenate([half.positions, rest.positions]), whole.positions)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_samples_carry_no_history_and_checkpoints_resume_bit_for_bit(integrator: str) -> None:
    # on_sample: time, step, positions, velocities only; on_checkpoint: the full state, strictly
    # inside the run, at steps that need not be samples (700 is not a multiple of 500)
    from kinwave import md

    tube, grains = md.Tube(length=3.0), md.Grains()
    s0 = md.initial_state(tube, grains, 25.0, velocity_scale=20.0, rng=np.random.default_rng(5))
    samples: list[md.State] = []
    saved: list[md.State] = []
    whole = md.run(s0, tube, grains, dt=5e-5, n_steps=2800, integrator=integrator, sample_every=500,
                   on_sample=samples.append, on_checkpoint=saved.append, checkpoint_every=700)
    plain = md.run(s0, tube, grains, dt=5e-5, n_steps=2800, integrator=integrator, sample_every=500)
    assert [s.step for s in samples] == list(whole.steps) == list(range(0, 2801, 500))
    assert all(s.history.size == 0 and s.history_of == ("", 0.0) for s in samples)
    np.testing.assert_array_equal(np.stack([s.positions for s in samples]), plain.positions)
    np.testing.assert_array_equal(whole.velocities, plain.velocities)
    np.testing.assert_array_equal(whole.final.history, plain.final.history)
    assert [s.step for s in saved] == [700, 1400, 2100]  # not the end (2800): that is .final
    assert saved[1].history_of == (integrator, 5e-5) and saved[1].history.shape[1:] == (s0.n_particles, 2)
    rest = md.run(saved[1], tube, grains, dt=5e-5, n_steps=1400, integrator=integrator, sample_every=500,
                  include_start=False)
    np.testing.assert_array_equal(rest.final.positions, whole.final.positions)
    np.testing.assert_array_equal(rest.final.history, whole.final.history)
    np.testing.assert_array_equal(rest.positions, whole.positions[3:])
