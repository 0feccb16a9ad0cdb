"""The H5MD trajectory files: layout, units, precision, the complete flag and the blow-up path."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from kinwave import md
from kinwave.md import h5md

ROOT = Path(__file__).resolve().parents[1]


def _write(path: Path, complete: bool) -> md.Trajectory:
    tube, grains = md.Tube(length=3.0), md.Grains()
    state = md.initial_state(tube, grains, 20.0, velocity_scale=5.0, rng=np.random.default_rng(0))
    w = h5md.Writer.create(path, n_particles=state.n_particles, box=(tube.width, tube.length),
                           parameters={"rho0": 20.0, "dt": 5e-5})
    traj = md.run(state, tube, grains, dt=5e-5, n_steps=1000, sample_every=100, on_sample=w.append)
    w.close(complete=complete)
    return traj


def test_layout_units_and_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "t.h5"
    traj = _write(path, complete=True)
    with h5py.File(path) as fh:
        assert list(fh["h5md"].attrs["version"]) == [1, 1]
        assert fh["h5md/creator"].attrs["name"] == "kinwave"
        box = fh["particles/tube/box"]
        assert box.attrs["dimension"] == 2
        boundary = [b.decode() if isinstance(b, bytes) else b for b in box.attrs["boundary"]]
        assert boundary == ["none", "periodic"]
        np.testing.assert_array_equal(box["edges"][...], [1.0, 3.0])
        for name, unit in (("position", "cm"), ("velocity", "cm s-1")):
            v = fh[f"particles/tube/{name}/value"]
            assert v.dtype == np.float32 and v.attrs["unit"] == unit
            assert v.compression == "gzip" and v.chunks is not None
            assert fh[f"particles/tube/{name}/time"].attrs["unit"] == "s"
            assert fh[f"particles/tube/{name}/step"].dtype == np.int64
        assert fh["parameters"].attrs["rho0"] == 20.0
    back = h5md.load(path)
    np.testing.assert_array_equal(back.steps, np.arange(0, 1001, 100))
    np.testing.assert_array_equal(back.times, traj.times)
    # single precision: relative rounding 2^-24 of values up to 3 cm / ~100 cm/s
    np.testing.assert_allclose(back.positions, traj.positions, rtol=2**-23, atol=0)
    np.testing.assert_allclose(back.velocities, traj.velocities, rtol=2**-23, atol=1e-30)


def test_incomplete_file_is_refused_with_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "t.h5"
    _write(path, complete=False)
    with pytest.raises(h5md.IncompleteTrajectoryError, match="marked incomplete"):
        h5md.load(path)
    assert h5md.load(path, allow_incomplete=True).positions.shape[0] == 11


def test_stage_blow_up_writes_no_output(tmp_path: Path) -> None:
    # a run that blows up ends with a one-line error and leaves no trajectory and no catalogue entry
    env = dict(os.environ)
    cmd = [sys.executable, str(ROOT / "stages" / "md_run.py"), "dt=1e-3", "sample_interval=1e-2",
           "tube.length=3.0", "init.velocity_scale=100", "duration=2.0", "progress=false",
           f"out_dir={tmp_path / 'out'}"]
    res = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True)
    assert res.returncode == 2
    assert "BlowUpError" in res.stderr and "time step dt = 0.001 s is too large" in res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "out" / "trajectory.h5").exists()
    assert not list((tmp_path / "out").glob("*.catalog.json"))  # no catalogue index either


def test_frames_beyond_the_buffer_are_written_in_order(tmp_path: Path) -> None:
    # more frames than the writer holds (it writes when full), stored in single precision as given
    rng = np.random.default_rng(2)
    n, frames = 7, 2 * h5md.BUFFER_FRAMES + 3
    pos, vel = rng.uniform(0, 3, (frames, n, 2)), rng.normal(0, 100, (frames, n, 2))
    w = h5md.Writer.create(tmp_path / "t.h5", n_particles=n, box=(1.0, 3.0), parameters={})
    for k in range(frames):
        w.append(md.State(pos[k], vel[k], time=k * 5e-3, step=10 * k))
        assert w.n_frames == k + 1
    w.close(complete=True)
    back = h5md.load(tmp_path / "t.h5")
    w = h5md.Writer.create(tmp_path / "blocks.h5", n_particles=n, box=(1.0, 3.0), parameters={})
    for k in range(0, frames, 700):  # the same frames added in blocks
        sl = slice(k, k + 700)
        w.extend(10 * np.arange(frames)[sl], np.arange(frames)[sl] * 5e-3, pos[sl].astype(np.float32),
                 vel[sl].astype(np.float32))
    w.close(complete=True)
    blocks = h5md.load(tmp_path / "blocks.h5")
    for name in ("steps", "times", "positions", "velocities"):
        np.testing.assert_array_equal(getattr(blocks, name), getattr(back, name))
    np.testing.assert_array_equal(back.steps, 10 * np.arange(frames))
    np.testing.assert_array_equal(back.times, np.arange(frames) * 5e-3)
    np.testing.assert_array_equal(back.positions, pos.astype(np.float32))
    np.testing.assert_array_equal(back.velocities, vel.astype(np.float32))


def test_reader_gives_shape_box_and_parameters_without_the_frames(tmp_path: Path) -> None:
    path = tmp_path / "t.h5"
    traj = _write(path, complete=True)
    assert h5md.frame_shape(path) == traj.positions.shape[:2] == (11, traj.positions.shape[1])
    np.testing.assert_array_equal(h5md.box_edges(path), [1.0, 3.0])
    assert h5md.parameters(path) == {"rho0": 20.0, "dt": 5e-5}
    with h5py.File(path, "r") as fh:
        names = []
        fh.visit(names.append)
        assert set(h5md.DATASETS) <= set(names) and h5md.is_trajectory(names)
    with h5py.File(path, "a") as fh:
        del fh["parameters"]
    assert h5md.parameters(path) == {}  # a file without /parameters has none, not an error
    assert not h5md.is_trajectory(["time", "count", "velocity"])  # a fields file


def test_only_the_h5md_modules_spell_the_layout() -> None:
    """The trajectory layout is read and written through kinwave.md.h5md (and, for MDAnalysis's
    form of it, kinwave.md.h5md_export): no other module of the package names its groups."""
    src = ROOT / "src" / "kinwave"
    owners = {src / "md" / "h5md.py", src / "md" / "h5md_export.py"}
    path_in_a_string = re.compile(r"""["']/?(particles|h5md|parameters)["'/]|particles/tube""")
    spelled = [str(p.relative_to(src)) for p in sorted(src.rglob("*.py"))
               if p not in owners and path_in_a_string.search(p.read_text())]
    assert spelled == []
