"""kinwave.md.resumable: segments at checkpoints, resume from the last whole one, a finished run
found again is written again without stepping."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kinwave.md import checkpoint, h5md, resumable
from kinwave.md.params import Grains, Tube
from kinwave.md.scene import Scene

SCENE = Scene(tube=Tube(length=3.0), grains=Grains(), dt=5e-5, duration=0.1, frame_interval=5e-3,
              velocity_scale=20.0, jitter=0.2, skin=0.08, max_overlap=0.9)
EVERY = 400  # steps between checkpoints: 4 frames of 100 steps; 2000 steps make 5 segments


def _run(folder: Path) -> "resumable.State":
    return resumable.run(SCENE, 20.0, 3, integrator="verlet", folder=folder, fp="f", checkpoint_every=EVERY,
                         max_step=2.0)


def _frames(folder: Path, path: Path) -> h5md.Trajectory:
    resumable.write_trajectory(path, folder, box=(1.0, 3.0), parameters={}, provenance=None)
    return h5md.load(path)


def test_segments_hold_every_frame_once_and_the_end_state(tmp_path: Path) -> None:
    final = _run(tmp_path / "w")
    segs = resumable.segments(tmp_path / "w")
    assert [p.name for p in segs] == [f"segment-{k:05d}.npz" for k in range(5)]
    end, meta = checkpoint.load(segs[-1])
    assert meta == {"fingerprint": "f", "index": 4} and end.step == final.step == 2000
    traj = _frames(tmp_path / "w", tmp_path / "t.h5")
    np.testing.assert_array_equal(traj.steps, np.arange(0, 2001, 100))


def test_a_damaged_segment_and_those_after_it_are_dropped_and_the_run_ends_the_same(tmp_path: Path) -> None:
    whole = tmp_path / "whole"
    final = _run(whole)
    ref = _frames(whole, tmp_path / "ref.h5")
    broken = tmp_path / "broken"
    broken.mkdir()
    for p in resumable.segments(whole):
        (broken / p.name).write_bytes(p.read_bytes())
    seg2 = broken / "segment-00002.npz"
    seg2.write_bytes(seg2.read_bytes()[:1000])
    (broken / ".segment-00005.npz.tmp-99").write_bytes(b"half")
    state, count = resumable.resume_point(broken, "f")
    assert count == 2 and state.step == 800
    assert [p.name for p in resumable.segments(broken)] == ["segment-00000.npz", "segment-00001.npz"]
    assert not list(broken.glob(".segment-*"))
    again = _run(broken)
    np.testing.assert_array_equal(again.positions, final.positions)
    np.testing.assert_array_equal(again.history, final.history)
    back = _frames(broken, tmp_path / "back.h5")
    np.testing.assert_array_equal(back.positions, ref.positions)
    np.testing.assert_array_equal(back.velocities, ref.velocities)


def test_a_finished_run_found_again_is_not_stepped_again(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    final = _run(tmp_path / "w")
    monkeypatch.setattr(resumable, "run_engine", lambda *a, **k: pytest.fail("stepped again"))
    again = _run(tmp_path / "w")
    np.testing.assert_array_equal(again.positions, final.positions)


def test_segments_of_another_config_are_not_resumed(tmp_path: Path) -> None:
    _run(tmp_path / "w")
    state, count = resumable.resume_point(tmp_path / "w", "another")
    assert state is None and count == 0 and not resumable.segments(tmp_path / "w")
