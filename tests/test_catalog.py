"""The catalogue: one index per stage and folder, deterministic entries, queries that return
parameters and results, damaged files named and skipped, verify that finds the repository."""

import json
import subprocess

import h5py
import numpy as np
import pandas as pd
import pytest

from kinwave.io import catalog, provenance, safe_write
from kinwave.cli import main as cli_main


@pytest.fixture()
def root(tmp_path):
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")
    (tmp_path / "data" / "s").mkdir(parents=True)
    return tmp_path


def _h5(root, folder="s"):
    path = root / "data" / folder / "x.h5"
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as fh:
        d = fh.create_dataset("rho", data=np.arange(6.0).reshape(2, 3))
        d.attrs["unit"] = "cm^-2"
    return path


def _sweep(root):
    """Four runs of a stage 'sw' (n0 x seed), each a JSON of results and a CSV table of two rows."""
    for n0 in (500, 2000):
        for seed in (0, 1):
            folder = root / "data" / "runs" / f"n0={n0},seed={seed}"
            folder.mkdir(parents=True)
            res = safe_write.write_json(folder / "res.json", {"slope": n0 / 1000 + seed, "fit": {"chi2": 1.5},
                                                              "seed": 99})
            tab = safe_write.write_text(folder / "tab.csv", f"rho,U\n10,{n0}\n20,{-n0}\n")
            conf = {"n0": n0, "seed": seed, "integrator": "verlet", "out_dir": str(folder)}
            catalog.register_run([res, tab], stage="sw", config=conf, seed=seed, root=root)


def test_register_records_schema_and_provenance_but_nothing_that_varies(root):
    path = _h5(root)
    entry = catalog.register(path, stage="s", config={"rho0": 22.5, "n": 3, "out_dir": "data/s",
                                                     "nested": {"figures_dir": "x", "k": 1}}, seed=4, root=root)
    assert entry["path"] == "data/s/x.h5" and entry["index"] == "data/s/s.catalog.json"
    assert entry["schema"]["datasets"]["rho"] == {"shape": [2, 3], "dtype": "float64", "unit": "cm^-2"}
    assert entry["seed"] == 4 and entry["config"] == {"rho0": 22.5, "n": 3, "nested": {"k": 1}}
    assert set(entry["environment"]) == {"python", *provenance.TOOLS}
    assert entry["environment"]["numpy"] == np.__version__
    text = (root / entry["index"]).read_text()
    for varying in ("created", "commit", "host", "finished"):
        assert varying not in text
    with catalog.open(entry["id"][:6], root) as fh:
        np.testing.assert_array_equal(fh["rho"][()], np.arange(6.0).reshape(2, 3))


def test_an_input_file_named_by_the_config_is_stored_relative_with_its_hash(root):
    source = _h5(root, "in")
    out = safe_write.write_json(root / "data" / "s" / "r.json", {"v": 1})
    entry = catalog.register(out, stage="s", config={"fields_file": str(source), "glob": "data/*/x"}, root=root)
    assert entry["config"] == {"fields_file": "data/in/x.h5", "glob": "data/*/x"}
    assert entry["inputs"] == {"fields_file": catalog.sha256_of(source)}


def test_one_index_per_stage_and_folder_and_a_rerun_replaces_its_entry(root):
    a = safe_write.write_json(root / "data" / "s" / "a.json", {"v": 1})
    b = safe_write.write_json(root / "data" / "s" / "b.json", {"v": 2})
    catalog.register_run([a, b], stage="s", config={"k": 1}, root=root)
    catalog.register(b, stage="t", config={"k": 1}, root=root)
    assert sorted(p.name for p in (root / "data" / "s").glob("*.catalog.json")) == ["s.catalog.json", "t.catalog.json"]
    safe_write.write_json(a, {"v": 3})
    catalog.register(a, stage="s", config={"k": 2}, root=root)   # a new run wrote a.json again
    index = json.loads((root / "data" / "s" / "s.catalog.json").read_text())
    assert [(r["config"]["k"], [o["file"] for o in r["outputs"]]) for r in index["runs"]] == [(1, ["b.json"]),
                                                                                             (2, ["a.json"])]
    assert all(catalog.status(e, root).state == "ok" for e in catalog.list_entries(root))


def test_the_same_run_in_two_folders_writes_the_same_index_bytes(root):
    for folder in ("one", "two"):
        out = safe_write.write_json(root / "data" / folder / "r.json", {"v": 1})
        catalog.register(out, stage="s", config={"k": 1, "out_dir": f"data/{folder}"}, seed=0, root=root)
    one, two = (root / "data" / f / "s.catalog.json" for f in ("one", "two"))
    assert one.read_bytes() == two.read_bytes()
    entries = catalog.list_entries(root)
    assert len(entries) == 2 and entries[0]["id"] == entries[1]["id"]   # same content, same id
    assert catalog.open(entries[0]["id"], root) == {"v": 1}


def test_search_gives_a_row_per_file_with_every_comparison(root):
    _sweep(root)
    frame = catalog.search("n0>1000", stage="sw", root=root, columns=["n0", "seed", "slope", "path", "format"])
    assert isinstance(frame, pd.DataFrame)
    # a row per registered file (res.json, tab.csv), each with its run's parameters and results
    assert sorted(zip(frame["seed"], frame["path"], frame["format"], frame["slope"])) == [
        (0, "data/runs/n0=2000,seed=0/res.json", "json", 2.0), (0, "data/runs/n0=2000,seed=0/tab.csv", "csv", 2.0),
        (1, "data/runs/n0=2000,seed=1/res.json", "json", 3.0), (1, "data/runs/n0=2000,seed=1/tab.csv", "csv", 3.0)]
    counts = {term: len(catalog.search(term, stage="sw", root=root)) for term in
              ("n0=500", "n0==500", "n0!=500", "n0<2000", "n0<=2000", "n0>=2000", "seed in 0,1", "seed in [1]",
               "slope>2.5", "fit.chi2=1.5", "integrator=verlet", "format=csv", "status=ok")}
    assert counts == {"n0=500": 4, "n0==500": 4, "n0!=500": 4, "n0<2000": 4, "n0<=2000": 8, "n0>=2000": 4,
                      "seed in 0,1": 8, "seed in [1]": 4, "slope>2.5": 2, "fit.chi2=1.5": 8,
                      "integrator=verlet": 8, "format=csv": 4, "status=ok": 8}
    full = catalog.search(stage="sw", root=root, all_columns=True)
    assert "out_dir" not in full.columns and set(full["status"]) == {"ok"}
    assert set(full["res.seed"]) == {99}   # a result named like a config key gets its file's stem
    assert len(set(full["path"])) == len(full) == 8 and "U" not in full.columns   # a 2-row CSV is a table, not values


def test_search_shows_by_default_what_a_user_reads_first(root):
    _sweep(root)
    # stage, the parameters that differ between the matching runs, the file with its format, the id
    assert list(catalog.search(stage="sw", root=root).columns) == ["stage", "seed", "n0", "path", "format", "id",
                                                                   "status"]
    # a key asked about is shown though it no longer differs; one constant in every run (integrator) is not
    assert list(catalog.search("n0=500", stage="sw", root=root).columns) == ["stage", "n0", "seed", "path", "format",
                                                                             "id", "status"]
    assert list(catalog.search("n0=500", "seed=0", format="json", root=root).columns) == [
        "stage", "n0", "seed", "path", "format", "id", "status"]
    other = safe_write.write_json(root / "data" / "s" / "o.json", {"v": 1})
    catalog.register(other, stage="other", config={"n0": 1, "k": 7}, seed=0, root=root)
    # differing is judged within a stage: the one run of 'other' adds no column of its own
    assert list(catalog.search(root=root).columns) == ["stage", "seed", "n0", "path", "format", "id", "status"]


def test_search_names_what_it_cannot_answer(root):
    _sweep(root)
    with pytest.raises(catalog.CatalogError, match=r"no run of stage = sw has a key 'nn0' \(did you mean 'n0'\?\); "
                                                   r"keys: fit.chi2, folder, format, id, integrator, n0, path"):
        catalog.search("nn0>1000", stage="sw", root=root)
    with pytest.raises(catalog.CatalogError, match="no column 'slop' in the result \\(did you mean 'slope'"):
        catalog.search(stage="sw", root=root, columns=["slop"])
    with pytest.raises(catalog.CatalogError, match="> needs a number"):
        catalog.search("n0>big", root=root)
    with pytest.raises(catalog.CatalogError, match="cannot read the condition"):
        catalog.search("n0", root=root)
    with pytest.raises(catalog.CatalogError, match=r"^no such stage 'nosuch' \(stages: sw\)$"):
        catalog.search("n0>1", stage="nosuch", root=root)
    with pytest.raises(catalog.CatalogError, match=r"^no such stage 'nosuch' \(stages: sw\)$"):
        catalog.search("stage in sw,nosuch", root=root)
    with pytest.raises(catalog.CatalogError, match="pass columns or all_columns, not both"):
        catalog.search(root=root, columns=["n0"], all_columns=True)
    assert catalog.search("n0>5000", stage="sw", root=root).empty   # a known key no run meets: no row, no error


def test_a_large_group_of_keys_is_named_by_its_prefix_in_errors(root):
    out = safe_write.write_json(root / "data" / "s" / "r.json", {"v": 1})
    paper = {f"q{i:02d}": {"quote": "...", "where": "..."} for i in range(6)}   # 12 keys under paper.
    catalog.register(out, stage="s", config={"paper": paper, "rho0": 22.5}, root=root)
    with pytest.raises(catalog.CatalogError, match=r"keys: folder, format, id, path, rho0, seed, sha256, stage, "
                                                   r"status, v, paper\.\* \(12 keys\)$"):
        catalog.search("rho=1", root=root)


def test_outside_the_repository_the_error_says_how_each_caller_names_a_root(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(catalog.CatalogError, match="pass root=REPOSITORY$") as err:
        catalog.search("rho0=22.5")
    assert "--root" not in str(err.value)
    assert cli_main(["catalog", "search", "rho0=22.5"]) == 2
    assert capsys.readouterr().err.strip().endswith("pass --root REPOSITORY")


def test_search_does_not_serve_values_of_a_changed_file(root):
    _sweep(root)
    res = root / "data" / "runs" / "n0=500,seed=0" / "res.json"
    res.write_text(json.dumps({"slope": 1e9}))
    frame = catalog.search("n0=500", "seed=0", root=root, all_columns=True)
    assert dict(zip(frame["format"], frame["status"])) == {"json": "changed", "csv": "ok"}
    assert not (frame["slope"] == 1e9).any()
    assert catalog.search("status=changed", root=root)["path"].tolist() == ["data/runs/n0=500,seed=0/res.json"]


def test_a_damaged_index_is_named_skipped_and_reported_by_verify(root, capsys):
    _sweep(root)
    good = catalog.list_entries(root)[0]
    bad = root / "data" / "runs" / "n0=500,seed=1" / "sw.catalog.json"
    bad.write_text('{"catalog": 1, "stage": "sw", "runs": [')          # cut off mid-write
    with pytest.warns(catalog.CatalogWarning, match=f"skipped damaged catalogue file {bad.relative_to(root)}"):
        assert len(catalog.search(stage="sw", root=root)) == 3 * 2
    with pytest.warns(catalog.CatalogWarning):
        assert catalog.open(good["id"], root) == json.loads((root / good["path"]).read_text())
    for action in (["list"], ["search", "stage=sw"], ["show", good["id"]], ["export", str(root / "t.csv")]):
        assert cli_main(["catalog", "--root", str(root), *action]) == 0
        assert f"skipped damaged catalogue file {bad.relative_to(root)}" in capsys.readouterr().err
    assert cli_main(["catalog", "--root", str(root), "verify"]) == 1
    out = capsys.readouterr().out
    assert f"damaged  {bad.relative_to(root)}: not readable JSON" in out
    bad.write_text('{"stage": "sw"}')                                   # valid JSON, not an index
    assert cli_main(["catalog", "--root", str(root), "verify"]) == 1
    assert "not a catalogue index" in capsys.readouterr().out


def test_verify_finds_the_repository_root_or_refuses(root, tmp_path_factory, monkeypatch, capsys):
    path = _h5(root)
    catalog.register(path, stage="s", config={}, root=root)
    monkeypatch.chdir(root / "data" / "s")                              # inside the repository
    assert cli_main(["catalog", "verify"]) == 0
    assert f"1 entries checked under {root}" in capsys.readouterr().err
    path.write_bytes(b"garbage")
    assert cli_main(["catalog", "verify"]) == 1
    assert "changed  data/s/x.h5" in capsys.readouterr().out
    outside = tmp_path_factory.mktemp("elsewhere")
    monkeypatch.chdir(outside)
    assert cli_main(["catalog", "verify"]) == 2
    assert f"no dvc.yaml in {outside} or any folder above it" in capsys.readouterr().err


def test_cli_search_prints_the_asked_columns(root, capsys):
    _sweep(root)
    assert cli_main(["catalog", "--root", str(root), "search", "stage=sw", "n0>1000", "seed=1",
                     "--columns", "n0,seed,slope,format"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["n0", "seed", "slope", "format"]
    assert sorted(ln.split() for ln in lines[1:]) == [["2000", "1", "3.0", "csv"], ["2000", "1", "3.0", "json"]]
    assert cli_main(["catalog", "--root", str(root), "search", "stage=sw", "seed=1"]) == 0
    assert capsys.readouterr().out.splitlines()[0].split() == ["stage", "seed", "n0", "path", "format", "id", "status"]
    assert cli_main(["catalog", "--root", str(root), "search", "stage=sw", "--all-columns"]) == 0
    assert {"integrator", "slope", "fit.chi2", "sha256"} <= set(capsys.readouterr().out.splitlines()[0].split())
    assert cli_main(["catalog", "--root", str(root), "search", "stage=nosuch"]) == 2
    assert capsys.readouterr().err == "kinwave: no such stage 'nosuch' (stages: sw)\n"


def test_export_by_extension(root, capsys):
    _sweep(root)
    other = safe_write.write_json(root / "data" / "s" / "o.json", {"slope": "not measured"})
    catalog.register(other, stage="other", config={"n0": 1}, seed=0, root=root)   # slope: text, not a number
    for name in ("t.csv", "t.parquet", "t.json"):
        assert cli_main(["catalog", "--root", str(root), "export", str(root / name), "seed=0", "--all-columns"]) == 0
    frames = [pd.read_csv(root / "t.csv"), pd.read_parquet(root / "t.parquet"),
              pd.DataFrame(json.loads((root / "t.json").read_text()))]
    for frame in frames:   # a row per file: res.json and tab.csv of two runs, o.json
        assert sorted(frame["n0"]) == [1, 500, 500, 2000, 2000] and set(frame["seed"]) == {0}
        assert sorted(map(str, frame["slope"])) == ["0.5", "0.5", "2.0", "2.0", "not measured"]
    assert catalog.export(root / "d.csv", "seed=0", root=root) == 5   # the default columns, as search shows them
    assert list(pd.read_csv(root / "d.csv").columns) == list(catalog.search("seed=0", root=root).columns)
    assert cli_main(["catalog", "--root", str(root), "export", str(root / "t.xlsx")]) == 2
    assert "suffix must be one of .csv, .parquet, .json, .yaml, .yml" in capsys.readouterr().err
    assert not (root / "t.xlsx").exists()


def test_show_joins_the_untracked_run_record(root, capsys):
    from kinwave.pipeline import stage_wrapper

    out = safe_write.write_json(root / "data" / "s" / "r.json", {"v": 1})
    entries = catalog.register_run([out], stage="s", config={}, root=root)
    stage_wrapper.write_run_record("s", root, entries, started="2026-01-01T00:00:00+00:00", wall_s=1.25,
                                   measured={"march": {"seconds": 0.5}})
    assert cli_main(["catalog", "--root", str(root), "show", entries[0]["id"]]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["status"] == "ok" and shown["run"]["wall_s"] == 1.25 and "commit" in shown["run"]["git"]
    frame = catalog.search(root=root, all_columns=True)
    assert frame["run.wall_s"].tolist() == [1.25] and frame["run.march.seconds"].tolist() == [0.5]
    # a run record of an older format (outputs as bare paths) is skipped, never a damaged entry
    (root / ".kinwave" / "runs" / "old.json").write_text(json.dumps({"stage": "s", "outputs": ["data/s/r.json"]}))
    assert cli_main(["catalog", "--root", str(root), "verify"]) == 0
    assert "skipped run record .kinwave/runs/old.json" in capsys.readouterr().err
    # the record of a whole multirun (its wall time only) is no job's and is passed over in silence
    from kinwave.pipeline import multirun_record

    multirun_record.write("s", ["-m"], started="2026-01-01T00:00:00+00:00", wall_s=9.0, root=root)
    (root / ".kinwave" / "runs" / "old.json").unlink()
    assert cli_main(["catalog", "--root", str(root), "verify"]) == 0
    assert "skipped" not in capsys.readouterr().err
    assert catalog.search(root=root, all_columns=True)["run.wall_s"].tolist() == [1.25]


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
    with pytest.raises(RuntimeError), safe_write.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert json.loads(target.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_provenance_counts_sources_not_pipeline_outputs_as_uncommitted(tmp_path):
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
