"""bin_fields refuses a trajectory it cannot trust, naming the file (and the frame and disc): a
changed file (catalogue hash), a damaged or unfinished one, a non-finite position or velocity (a NaN
velocity would pass for an empty region), missing frames, 0 or 1 frames; and a figure window the
run does not cover. The stage then writes nothing."""

from __future__ import annotations

import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

from kinwave import md
from kinwave.analysis import field_inputs, fields
from kinwave.io import catalog
from kinwave.io.hdf5_check import HDF5FileError
from kinwave.md import h5md
from md_run_helpers import ROOT, env

N, FRAMES, SPACING = 4, 40, 5e-3


def _trajectory(path: Path, *, times: np.ndarray | None = None, register: bool = True,
                edit=None, complete: bool = True) -> Path:
    """A hand-made trajectory of N discs (frames every 5 ms), optionally edited before registering."""
    rng = np.random.default_rng(1)
    times = np.arange(FRAMES) * SPACING if times is None else times
    pos = np.stack([np.full((len(times), N), 0.5), rng.uniform(0, 3, (len(times), N))], axis=2)
    vel = rng.normal(0, 10, (len(times), N, 2))
    if edit is not None:
        edit(pos, vel)
    w = h5md.Writer.create(path, n_particles=N, box=(1.0, 3.0), parameters={"dt": 5e-5})
    for k, t in enumerate(times):
        w.append(md.State(pos[k], vel[k], time=float(t), step=100 * k))
    w.close(complete=complete)
    if register:
        catalog.register(path, stage="md_run", config={}, seed=0, root=path.parent)
    return path


def _bin(path: Path) -> fields.Fields:
    return fields.from_h5md(path, n_regions=3, sample_interval=SPACING, require_catalogued=True)


def test_a_sound_trajectory_bins(tmp_path: Path) -> None:
    f = _bin(_trajectory(tmp_path / "t.h5"))
    assert f.counts.shape == (FRAMES, 3) and (f.counts.sum(axis=1) == N).all()


def test_a_changed_file_is_refused(tmp_path: Path) -> None:
    path = _trajectory(tmp_path / "t.h5")
    with h5py.File(path, "r+") as fh:
        fh["particles/tube/velocity/value"][3, 1, 1] = 123.0
    with pytest.raises(field_inputs.TrajectoryError, match=r"t\.h5 has changed since it was registered"):
        _bin(path)


def test_an_unregistered_file_is_refused_by_the_stage_path(tmp_path: Path) -> None:
    path = _trajectory(tmp_path / "t.h5", register=False)
    with pytest.raises(field_inputs.TrajectoryError, match=r"t\.h5 has no catalogue entry \(no index \*\.catalog\.json in "):
        _bin(path)


def test_a_truncated_file_is_named(tmp_path: Path) -> None:
    path = _trajectory(tmp_path / "t.h5", register=False)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(HDF5FileError, match=r"t\.h5: not a readable HDF5 file: truncated"):
        fields.from_h5md(path, n_regions=3, sample_interval=SPACING)


def test_an_unfinished_run_is_refused(tmp_path: Path) -> None:
    with pytest.raises(h5md.IncompleteTrajectoryError, match="marked incomplete"):
        _bin(_trajectory(tmp_path / "t.h5", complete=False))


@pytest.mark.parametrize(("what", "index"), [("velocity", 1), ("position", 0)])
def test_a_non_finite_value_is_named_by_frame_and_disc(tmp_path: Path, what: str, index: int) -> None:
    def poison(pos: np.ndarray, vel: np.ndarray) -> None:
        (vel if what == "velocity" else pos)[7, 2, index] = np.nan

    path = _trajectory(tmp_path / "t.h5", edit=poison)
    with pytest.raises(field_inputs.TrajectoryError,
                       match=rf"t\.h5: frame 7 \(t = 0\.035 s\), disc 2 has a non-finite {what}"):
        _bin(path)


def test_missing_frames_are_named(tmp_path: Path) -> None:
    times = np.arange(FRAMES) * SPACING
    times[20:] += 0.25  # 50 frames missing after frame 19
    with pytest.raises(field_inputs.TrajectoryError,
                       match=r"frames 19 and 20 are 0\.255 s apart .* the others 0\.005 s: frames are missing"):
        _bin(_trajectory(tmp_path / "t.h5", times=times))


@pytest.mark.parametrize("n", [0, 1])
def test_zero_or_one_frame_is_refused(tmp_path: Path, n: int) -> None:
    with pytest.raises(field_inputs.TrajectoryError, match=rf"holds {n} frames?: fields need at least 2"):
        _bin(_trajectory(tmp_path / "t.h5", times=np.arange(n) * SPACING))


def test_a_window_past_the_record_is_refused(tmp_path: Path) -> None:
    times = np.arange(FRAMES) * SPACING
    with pytest.raises(ValueError, match=r"'fig1\.t_end' = 3\.0: past the end of"):
        field_inputs.check_window("t.h5", times, 0.0, 3.0)
    with pytest.raises(ValueError, match=r"the window holds no sample"):
        field_inputs.check_window("t.h5", times, 1.0, 2.0)


def test_the_stage_refuses_a_nan_velocity_and_writes_nothing(tmp_path: Path) -> None:
    def poison(pos: np.ndarray, vel: np.ndarray) -> None:
        vel[7, 2, 1] = np.nan

    path = _trajectory(tmp_path / "t.h5", edit=poison)
    out = tmp_path / "out"
    res = subprocess.run([str(Path(__import__("sys").executable)), str(ROOT / "stages" / "bin_fields.py"),
                          f"trajectory={path}", "fields.n_regions=3", "fig1.t_end=0.1", f"out_dir={out}"],
                         cwd=tmp_path, env=env(), capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, res.stderr
    assert "frame 7 (t = 0.035 s), disc 2 has a non-finite velocity" in res.stderr
    assert "Traceback" not in res.stderr
    assert not out.exists() or not any(out.iterdir())
