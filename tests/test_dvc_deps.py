"""dvc.yaml cannot serve stale outputs: every stage depends on everything it runs.

For each stage, the kinwave modules its stage script loads (transitively, read statically with
ast; tests/kinwave_imports.py) and the config files Hydra composes for it must be covered by its
declared deps; its params must exist; stages read in data-flow order; byte code never enters a
folder hash. Each check is also run on a deliberately broken copy, to show it can fail.
"""

from __future__ import annotations

import copy
import subprocess
from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf
from dvc_pipeline import ROOT, load_stages, missing_params, order_problems, runs, uncovered, unread_data

STAGES = load_stages()


@pytest.mark.parametrize("name", list(STAGES))
def test_deps_cover_every_module_and_config_the_stage_runs(name):
    assert uncovered(STAGES[name]) == [], f"stage {name}: add these (or their folder) to its deps"


@pytest.mark.parametrize("name", list(STAGES))
def test_deps_cover_the_data_each_stage_reads(name):
    """Every output of another stage that a stage is told to read (its command's key=value, its
    configs' paths) is among its deps: otherwise DVC serves it stale when that data changes."""
    assert unread_data(name, STAGES) == [], f"stage {name}: add these to its deps"


@pytest.mark.parametrize("name", list(STAGES))
def test_declared_params_exist(name):
    assert missing_params(STAGES[name]) == []


def _params_files() -> list[str]:
    return sorted({file for s in STAGES.values() for e in s.get("params", []) if isinstance(e, dict) for file in e})


def _interpolations(node, path=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _interpolations(v, f"{path}.{k}" if path else str(k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _interpolations(v, f"{path}[{i}]")
    elif isinstance(node, str) and "${" in node:
        yield f"{path} = {node}"


@pytest.mark.parametrize("file", _params_files())
def test_params_files_hold_plain_values_that_dvc_exp_run_can_set(file):
    # `dvc exp run -S 'file:key=value'` loads the file alone, resolves every interpolation in it
    # and writes the resolved values back: one it cannot resolve (`${hydra:...}`, a key of another
    # file) makes it fail; one it can is replaced by its value, so the link is lost
    data = yaml.safe_load((ROOT / file).read_text())
    assert list(_interpolations(data)) == []


def test_stages_are_listed_in_data_flow_order():
    assert order_problems(STAGES) == []


def test_no_merge_markers_in_dvc_yaml():
    assert not [line for line in (ROOT / "dvc.yaml").read_text().splitlines()
                if line.lstrip().startswith(("# >>>", "# <<<"))]


@pytest.mark.parametrize("stage, grid", [("md_sweep", "md_sweep_grid"), ("wave_velocity", "wave_velocity_grid")])
def test_sweep_grid_is_read_from_conf_sweep(stage, grid):
    """The two sweep stages are Hydra multiruns over the grid of conf/sweep.yaml, read from it (not
    restated) through hydra.sweeper.params, on the cores launcher."""
    from hydra import compose, initialize_config_dir

    import kinwave.pipeline.stage_wrapper  # noqa: F401  (registers the kw_csv resolver)

    sweep = yaml.safe_load((ROOT / "conf" / "sweep.yaml").read_text())
    assert set(sweep) >= {"rho0", "seeds"}
    argv = STAGES[stage]["cmd"].split()
    assert argv[argv.index("--config-name") + 1] == grid and "-m" in argv and "matrix" not in STAGES[stage]
    assert "conf/sweep.yaml" in STAGES[stage]["deps"] and f"conf/{grid}.yaml" in STAGES[stage]["deps"]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name=grid, return_hydra_config=True)
    params = OmegaConf.to_container(cfg.hydra.sweeper.params, resolve=True)
    assert params == {"rho0": ",".join(str(r) for r in sweep["rho0"]), "seed": ",".join(str(k) for k in sweep["seeds"])}
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher")


# --- the checks fail where they should -------------------------------------------------------

def test_a_stage_missing_the_md_folder_is_caught():
    # wave_velocity runs the MD in-process through kinwave.md.scene: without the md folder its
    # velocities would be served stale after an edit of the scene (the bug this test guards)
    broken = copy.deepcopy(STAGES["wave_velocity"])
    broken["deps"] = [d for d in broken["deps"] if d != "src/kinwave/md"]
    missing = uncovered(broken)
    assert "src/kinwave/md/scene.py" in missing and "src/kinwave/md/engine.py" in missing


def test_a_stage_missing_a_composed_config_is_caught():
    # wave_velocity composes md_sweep (and through it md_run) as its `md` node
    broken = copy.deepcopy(STAGES["wave_velocity"])
    broken["deps"] = [d for d in broken["deps"] if d != "conf/md_run.yaml"]
    assert uncovered(broken) == ["conf/md_run.yaml"]


def test_a_stage_missing_a_data_input_is_caught():
    # flux_density reads the binned fields of stage bin_fields (fields_file=... in its command)
    broken = copy.deepcopy(STAGES)
    broken["flux_density"]["deps"] = [d for d in broken["flux_density"]["deps"] if d != "data/bin_fields/fields.h5"]
    assert unread_data("flux_density", broken) == ["data/bin_fields/fields.h5"]
    # a path given on the command line only (here md_paper's trajectory, which no config names)
    broken = copy.deepcopy(STAGES)
    broken["flux_density"]["cmd"] += " extra_input=data/md/paper/trajectory.h5"
    assert unread_data("flux_density", broken) == ["data/md/paper/trajectory.h5"]


def test_a_transitive_import_is_followed(tmp_path):
    # a stage script -> kinwave.a (a module named in `from kinwave import a`) -> kinwave.b
    pkg = tmp_path / "src" / "kinwave"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from . import b\n")
    (pkg / "b.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import kinwave.c\n")
    (pkg / "c.py").write_text("")
    (tmp_path / "stage.py").write_text("from kinwave import a\n")
    stage = {"cmd": "python stage.py", "deps": ["stage.py", "src/kinwave/a.py"]}
    # b is reached through a's function-level relative import; c only under TYPE_CHECKING
    assert uncovered(stage, tmp_path) == ["src/kinwave/__init__.py", "src/kinwave/b.py"]
    assert pkg / "c.py" not in runs(stage, tmp_path)


def test_a_missing_param_and_a_misordered_stage_are_caught():
    broken = copy.deepcopy(STAGES)
    broken["interfaces"]["params"] = [{"conf/interfaces.yaml": ["n0", "no_such_key"]}]
    assert missing_params(broken["interfaces"]) == ["conf/interfaces.yaml:no_such_key"]
    reordered = {"report": broken["report"], **{k: v for k, v in broken.items() if k != "report"}}
    assert any(p.startswith("report reads") for p in order_problems(reordered))


def test_dvc_ignores_byte_code_in_folder_deps(tmp_path):
    # a fresh clone's first import writes __pycache__ into src/kinwave/md: DVC must not hash it
    paths = ["src/kinwave/md/__pycache__/engine.cpython-311.pyc", "src/kinwave/io/stray.pyc"]
    proc = subprocess.run(["dvc", "check-ignore", *paths], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.split() == paths, proc.stdout + proc.stderr
    kept = subprocess.run(["dvc", "check-ignore", "src/kinwave/md/engine.py"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert kept.returncode == 1, kept.stdout  # 1: not ignored


def test_stage_scripts_are_all_in_the_pipeline():
    # a stage script that no dvc.yaml stage runs is never checked here (nor rerun by DVC)
    scripts = {p.name for p in (ROOT / "stages").glob("*.py")}
    used = {Path(str(s["cmd"]).split()[1]).name for s in STAGES.values()}
    assert scripts <= used, sorted(scripts - used)
