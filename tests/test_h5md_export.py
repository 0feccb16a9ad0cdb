"""Our H5MD trajectories as other tools read them: pyh5md opens them as written, MDAnalysis opens
the copy `kinwave export` makes (3-D box per frame, Angstrom, Angstrom ps-1), with the same values."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from kinwave.io import provenance
from kinwave.md.h5md_export import ExportError, export_for_mdanalysis
from kinwave.md import h5md
from kinwave.md.state import State
from kinwave.cli import main as cli_main

mda = pytest.importorskip("MDAnalysis", minversion="2.11")
pyh5md = pytest.importorskip("pyh5md")

W, L, A, N, FRAMES, DT = 1.0, 6.0, 0.1, 5, 4, 5e-3


@pytest.fixture()
def trajectory(tmp_path):
    """A small trajectory written by the MD writer, with known positions and velocities."""
    rng = np.random.default_rng(3)
    pos = np.stack([rng.uniform(A, W - A, (FRAMES, N)), rng.uniform(0, L, (FRAMES, N))], axis=-1)
    vel = rng.normal(0, 100, (FRAMES, N, 2))
    path = tmp_path / "trajectory.h5"
    rec = provenance.record({"rho0": 15.0, "author": "Ada Lovelace"}, 0, "md_run", tmp_path)
    writer = h5md.Writer.create(path, n_particles=N, box=(W, L), parameters={"a": A, "W": W, "L": L},
                                provenance=rec)
    for i in range(FRAMES):
        writer.append(State(pos[i], vel[i], i * DT, i * 100))
    writer.close(complete=True)
    return path, pos.astype(np.float32), vel.astype(np.float32)


def test_the_file_declares_its_author_units_and_opens_in_pyh5md(trajectory):
    path, pos, _ = trajectory
    with pyh5md.File(str(path), "r") as fh:
        assert fh["h5md/author"].attrs["name"] == "Ada Lovelace"        # the configured user
        units = fh["h5md/modules/units"].attrs
        assert list(units["version"]) == [1, 0] and units["system"] == "SI"
        position = pyh5md.element(fh["particles/tube"], "position")
        np.testing.assert_array_equal(position.value[...], pos)
        assert position.value.attrs["unit"] == "cm" and position.time.attrs["unit"] == "s"
        assert "created" not in fh.attrs and "git_commit" not in fh.attrs  # nothing that varies run to run


def test_author_falls_back_to_the_user_running_it(tmp_path, monkeypatch):
    monkeypatch.setenv("USER", "someone")
    assert h5md.author_name({}) == "someone" and h5md.author_name({"author": " A. Person "}) == "A. Person"


# without a topology MDAnalysis cannot guess atom types or masses, and says so
@pytest.mark.filterwarnings("ignore:there is no reference attributes:UserWarning")
def test_mdanalysis_opens_the_export_with_the_same_values(trajectory, tmp_path, capsys):
    path, pos, vel = trajectory
    target = tmp_path / "trajectory.h5md"
    assert cli_main(["export", str(path), str(target)]) == 0
    u = mda.Universe(str(target))
    assert len(u.atoms) == N and len(u.trajectory) == FRAMES
    # one float32 rounding of value x 1e8 (cm -> Angstrom) or x 1e-4 (cm/s -> Angstrom/ps): relative
    # error <= 2^-24 = 6e-8 on top of the float32 source; rtol 1.2e-7 is two such roundings
    for i, ts in enumerate(u.trajectory):
        assert ts.time == pytest.approx(i * DT * 1e12, rel=1e-12)                  # s -> ps (MDAnalysis)
        np.testing.assert_allclose(ts.positions[:, :2], pos[i].astype(np.float64) * 1e8, rtol=1.2e-7)
        np.testing.assert_allclose(ts.positions[:, 2], A * 1e8, rtol=1.2e-7)       # mid-slab, 2a thick
        np.testing.assert_allclose(ts.velocities[:, :2], vel[i].astype(np.float64) * 1e-4, rtol=1.2e-7)
        assert not ts.velocities[:, 2].any()
        np.testing.assert_allclose(ts.dimensions, [W * 1e8, L * 1e8, 2 * A * 1e8, 90, 90, 90], rtol=1.2e-7)
    with h5py.File(target, "r") as fh, h5py.File(path, "r") as src:
        assert fh.attrs["config"] == src.attrs["config"] and fh["parameters"].attrs["a"] == A
        assert list(fh["particles/trajectory/box"].attrs["boundary"]) == ["none", "periodic", "none"]
    with pyh5md.File(str(target), "r") as fh:                                  # still plain H5MD
        assert pyh5md.element(fh["particles/trajectory"], "velocity").value.shape == (FRAMES, N, 3)


def test_export_refuses_what_it_cannot_convert(trajectory, tmp_path):
    path, _, _ = trajectory
    with pytest.raises(ExportError, match=r"name it \*\.h5md"):
        export_for_mdanalysis(path, tmp_path / "x.h5")
    with pytest.raises(ExportError, match="thickness must be a finite number > 0"):
        export_for_mdanalysis(path, tmp_path / "x.h5md", thickness=-1.0)
    with h5py.File(path, "a") as fh:
        fh["particles/tube/position/value"].attrs["unit"] = "furlong"
    with pytest.raises(ExportError, match="length unit 'furlong' is not one of"):
        export_for_mdanalysis(path, tmp_path / "x.h5md")
    assert not (tmp_path / "x.h5md").exists()
