"""The catalogue registers outputs with provenance and refuses to serve missing or changed files."""

import json

import h5py
import numpy as np
import pytest

from kinwave.io import catalog, safe_write
from kinwave.pipeline.cli import main as cli_main


@pytest.fixture()
def root(tmp_path):
    (tmp_path / "data" / "s").mkdir(parents=True)
    return tmp_path


def _h5(root):
    path = root / "data" / "s" / "x.h5"
    with h5py.File(path, "w") as fh:
        d = fh.create_dataset("rho", data=np.arange(6.0).reshape(2, 3))
        d.attrs["unit"] = "cm^-2"
    return path


def test_register_records_schema_and_provenance(root):
    path = _h5(root)
    entry = catalog.register(path, stage="s", config={"rho0": 22.5, "n": 3}, seed=4, root=root)
    assert entry["path"] == "data/s/x.h5"
    assert entry["schema"]["datasets"]["rho"] == {"shape": [2, 3], "dtype": "float64", "unit": "cm^-2"}
    assert entry["seed"] == 4 and entry["config"]["rho0"] == 22.5
    assert len(entry["sha256"]) == 64 and "commit" in entry["git"]
    with catalog.open(entry["id"][:6], root) as fh:
        np.testing.assert_array_equal(fh["rho"][()], np.arange(6.0).reshape(2, 3))


def test_where_filter_compares_numbers(root):
    path = _h5(root)
    catalog.register(path, stage="s", config={"rho0": 22.5}, seed=0, root=root)
    assert len(catalog.list_entries(root, stage="s", where={"rho0": "22.50"})) == 1
    assert catalog.list_entries(root, where={"rho0": "10"}) == []
    assert catalog.list_entries(root, stage="other") == []


def test_changed_and_missing_files_are_not_served(root):
    path = _h5(root)
    entry = catalog.register(path, stage="s", config={}, seed=None, root=root)
    with h5py.File(path, "a") as fh:
        fh["rho"][0, 0] = 99.0
    with pytest.raises(catalog.CatalogError, match="has changed"):
        catalog.open(entry["id"], root)
    path.unlink()
    with pytest.raises(catalog.CatalogError, match="missing"):
        catalog.open(entry["id"], root)
    assert catalog.status(entry, root).state == "missing"


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.json"
    safe_write.write_json(target, {"a": 1})
    with pytest.raises(RuntimeError):
        with safe_write.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert json.loads(target.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_cli_list_show_verify_export(root, capsys):
    path = _h5(root)
    entry = catalog.register(path, stage="s", config={"rho0": 1.0}, seed=1, root=root)
    assert cli_main(["catalog", "--root", str(root), "list", "--stage", "s", "--where", "rho0=1"]) == 0
    assert entry["id"] in capsys.readouterr().out
    assert cli_main(["catalog", "--root", str(root), "show", entry["id"]]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "ok"
    assert cli_main(["catalog", "--root", str(root), "export", str(root / "cat.csv")]) == 0
    assert "config.rho0" in (root / "cat.csv").read_text()
    path.write_bytes(b"garbage")
    assert cli_main(["catalog", "--root", str(root), "verify"]) == 1
    assert cli_main(["catalog", "--root", str(root), "show", "zzzz"]) == 2


def test_provenance_counts_sources_not_pipeline_outputs_as_uncommitted(tmp_path):
    import subprocess

    from kinwave.io import provenance

    def git(*args):
        subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True)

    git("init", "-q")
    for name in ("dvc.lock", "paper_figures/fig.json", "src/law.py"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("0")
    git("add", "-A")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "init")
    assert provenance.git_commit(tmp_path)["dirty"] is False
    (tmp_path / "dvc.lock").write_text("1")                # rewritten by dvc repro itself
    (tmp_path / "paper_figures" / "fig.json").write_text("1")
    assert provenance.git_commit(tmp_path)["dirty"] is False
    (tmp_path / "src" / "law.py").write_text("1")          # an edited source
    assert provenance.git_commit(tmp_path)["dirty"] is True
