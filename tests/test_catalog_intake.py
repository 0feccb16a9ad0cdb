"""The catalogue exported as an intake 2 catalogue, opened with intake itself: find the
rho0 = 22.5, seed 1 trajectory by its metadata and read its positions, as a user would."""

import shutil

import h5py
import numpy as np
import pandas as pd
import pytest

from kinwave.io import catalog, safe_write
from kinwave.cli import main as cli_main

intake = pytest.importorskip("intake", minversion="2")

POSITIONS = "particles/tube/position/value"


@pytest.fixture()
def root(tmp_path):
    """Three MD runs (rho0, seed), each a small H5MD-like trajectory and a JSON of results."""
    repo = tmp_path / "repo"
    (repo / "data").mkdir(parents=True)
    (repo / "dvc.yaml").write_text("stages: {}\n")
    rng = np.random.default_rng(7)
    for rho0, seed in ((22.5, 0), (22.5, 1), (10.0, 1)):
        folder = repo / "data" / "md" / f"rho0={rho0}" / f"seed={seed}"
        folder.mkdir(parents=True)
        with h5py.File(folder / "trajectory.h5", "w") as fh:
            fh.create_dataset(POSITIONS, data=rng.random((3, 4, 2))).attrs["unit"] = "cm"
        res = safe_write.write_json(folder / "res.json", {"U": rho0 + seed})
        catalog.register_run([folder / "trajectory.h5", res], stage="md_run",
                             config={"rho0": rho0, "dt": 5e-5}, seed=seed, root=repo)
    table = safe_write.write_text(repo / "data" / "t.csv", "rho,U\n10,1\n20,2\n")
    catalog.register(table, stage="table", config={}, root=repo)
    return repo


def _find(cat, **want):
    """The names of the entries whose metadata hold ``want``: what a user writes with intake alone."""
    return [name for name in cat if want.items() <= cat.get_entity(name).metadata.items()]


def test_intake_finds_the_trajectory_and_reads_its_positions(root, tmp_path):
    assert cli_main(["catalog", "--root", str(root), "export", str(root / "catalog.yaml")]) == 0
    cat = intake.from_yaml_file(str(root / "catalog.yaml"))
    [name] = _find(cat, stage="md_run", rho0=22.5, seed=1, format="hdf5")
    assert name == "data/md/rho0=22.5/seed=1/trajectory.h5"
    with cat[name].read() as fh, h5py.File(root / name, "r") as direct:
        np.testing.assert_array_equal(fh[POSITIONS][()], direct[POSITIONS][()])
        assert fh[POSITIONS].attrs["unit"] == "cm"
    meta = cat.get_entity(name).metadata
    assert meta["sha256"] == catalog.sha256_of(root / name) and meta["id"] == catalog.entry_for(root / name, root)["id"]
    # the other formats through intake's own readers: JSON decoded, CSV as a DataFrame
    [res] = _find(cat, rho0=22.5, seed=1, format="json")
    assert cat[res].read() == {"U": 23.5}
    [table] = _find(cat, stage="table")
    pd.testing.assert_frame_equal(cat[table].read(), pd.read_csv(root / "data" / "t.csv"))
    # paths are relative to the catalogue: the repository moved whole still opens
    moved = shutil.copytree(root, tmp_path / "elsewhere")
    shutil.rmtree(root)
    cat = intake.from_yaml_file(str(moved / "catalog.yaml"))
    with cat[name].read() as fh:
        assert fh[POSITIONS].shape == (3, 4, 2)


def test_the_intake_export_holds_the_search_columns_and_is_the_same_bytes_each_time(root, tmp_path):
    out = tmp_path / "outside" / "cat.yaml"   # outside the repository: paths climb out of its folder
    out.parent.mkdir()
    assert catalog.export(out, "rho0=22.5", root=root) == 4
    first = out.read_bytes()
    assert catalog.export(out, "rho0=22.5", root=root) == 4 and out.read_bytes() == first
    cat = intake.from_yaml_file(str(out))
    assert sorted(cat) == sorted(catalog.search("rho0=22.5", root=root)["path"])
    meta = cat.get_entity("data/md/rho0=22.5/seed=0/res.json").metadata
    # the default columns (dt is the same in every run, so only --all-columns exports it)
    assert set(meta) == {"stage", "rho0", "seed", "path", "format", "id", "status", "sha256"}
    assert cat["data/md/rho0=22.5/seed=0/res.json"].read() == {"U": 22.5}
    assert catalog.export(out, "rho0=22.5", root=root, all_columns=True) == 4
    meta = intake.from_yaml_file(str(out)).get_entity("data/md/rho0=22.5/seed=0/res.json").metadata
    assert meta["dt"] == 5e-5 and meta["U"] == 22.5


def test_an_export_without_intake_says_what_it_needs_and_writes_nothing(root, monkeypatch, capsys):
    import builtins

    real_import = builtins.__import__

    def no_intake(name, *args, **kwargs):
        if name.split(".")[0] == "intake":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_intake)
    assert cli_main(["catalog", "--root", str(root), "export", str(root / "c.yaml")]) == 2
    assert "an intake catalogue needs intake>=2" in capsys.readouterr().err
    assert not (root / "c.yaml").exists()
