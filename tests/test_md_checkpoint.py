"""A real run killed after a checkpoint resumes and ends bit for bit as an uninterrupted one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from kinwave.io import catalog
from kinwave.md import checkpoint, h5md

ROOT = Path(__file__).resolve().parents[1]
# A small tube (N = 60) for 10 s simulated = 2e5 steps, a checkpoint every 2 s (4e4 steps, tens of
# ms): long enough to be killed part-way, between two writes of the trajectory file.
ARGS = ["rho0=20", "tube.length=3.0", "duration=10.0", "checkpoint_interval=2.0", "progress=false",
        "seed=3"]


def _stage(out: Path) -> list[str]:
    return [sys.executable, str(ROOT / "stages" / "md_run.py"), *ARGS, f"out_dir={out}"]


def _env() -> dict[str, str]:
    return dict(os.environ)  # NUMBA_CACHE_DIR as kinwave set it (keyed on the package's sources)


def test_killed_run_resumes_bit_for_bit(tmp_path: Path) -> None:
    ref, killed = tmp_path / "ref", tmp_path / "killed"
    subprocess.run(_stage(ref), cwd=ROOT, env=_env(), check=True, capture_output=True)

    proc = subprocess.Popen(_stage(killed), cwd=ROOT, env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ckpt = killed / "checkpoint.npz"
    deadline = time.monotonic() + 120
    while not ckpt.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    time.sleep(0.02)  # let it run on past the checkpoint, so the resume has to cut frames back
    proc.send_signal(signal.SIGKILL)
    assert proc.wait() == -signal.SIGKILL, "the run finished before it could be killed"
    state_at_kill, meta = checkpoint.load(ckpt)
    assert 0 < state_at_kill.step < 200_000
    with pytest.raises(h5md.IncompleteTrajectoryError, match="incomplete"):
        h5md.load(killed / "trajectory.h5")

    res = subprocess.run(_stage(killed), cwd=ROOT, env=_env(), check=True, capture_output=True, text=True)
    assert "resuming from" in res.stdout + res.stderr  # it did resume, not start again
    assert not ckpt.exists()
    a, _ = checkpoint.load(ref / "final_state.npz")
    b, _ = checkpoint.load(killed / "final_state.npz")
    assert a.step == b.step == 200_000 and a.time == b.time
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)
    np.testing.assert_array_equal(a.history, b.history)
    with h5py.File(ref / "trajectory.h5") as fa, h5py.File(killed / "trajectory.h5") as fb:
        assert fa.attrs["complete"] and fb.attrs["complete"]
        for name in ("position", "velocity"):
            for ds in ("value", "step", "time"):
                key = f"particles/tube/{name}/{ds}"
                np.testing.assert_array_equal(fa[key][...], fb[key][...])
        assert fa["particles/tube/position/value"].shape[0] == 2001  # t = 0, 5 ms, ..., 10 s
    assert catalog.entry_for(killed / "trajectory.h5", killed) is not None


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
