"""Hydra sweeps through the project's launcher configs (conf/hydra/launcher/).

A small REAL sweep of the interfaces stage (a reduced scene) runs through the
submitit launcher's local executor (`local_jobs`, the same machinery a Slurm sweep uses) and through
joblib (`cores`), in a copy of `stages/` and `conf/` under tmp_path: every job writes its own
output directory, each output is registered in the catalogue with the job's own parameters, and
the catalogue can be queried across the sweep and exports it to one table (CSV, Parquet). The same sweep goes through the Slurm launcher
(`slurm`) as one job array, with stand-ins for sbatch/srun/sacct (tests/fake_slurm.py) that run the
array here; its batch script carries the project's resource requests, partition and account from
the environment.
"""

from __future__ import annotations

import itertools
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import fake_slurm
import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

from kinwave.io import catalog
from kinwave.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[1]
STAGE = "interfaces"
GRID = {"n0": [40, 80], "seed": [0, 1]}
# A reduced scene (a config beside the stage's own, in the tmp copy only): few interfaces and few
# runs of each ensemble, so one job takes about a second; the sweep checks the plumbing (one
# directory and one catalogue entry per output per job), not the physics.
REDUCED = """\
defaults:
  - interfaces
  - _self_
workers: 1
fig3: {n0: 40}
contrast: {runs_paper: 2, runs_many: 3, n_linear: 5, n_log: 5}
slope: {runs: 3}
count: {n0: 40, seeds: 5}
march: {n0: 40, steps: [30], repeats: 1}
"""


def copy_project(dest: Path) -> Path:
    for name in ("stages", "conf"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
    (dest / "conf" / f"{STAGE}_reduced.yaml").write_text(REDUCED)
    (dest / "dvc.yaml").write_text("stages: {}\n")  # marks the repository root for `kinwave catalog`
    return dest


def run_sweep(root: Path, launcher: str, *extra: str, grid: dict[str, list[int]] = GRID,
              **env_vars: str) -> subprocess.CompletedProcess[str]:
    args = [f"{k}={','.join(map(str, v))}" for k, v in grid.items()]
    env = dict(os.environ, MPLBACKEND="Agg", **env_vars)
    proc = subprocess.run(
        [sys.executable, f"stages/{STAGE}.py", "--config-name", f"{STAGE}_reduced", "-m",
         f"hydra/launcher={launcher}", *args, *extra],
        cwd=root, env=env, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def jobs(grid: dict[str, list[int]] = GRID) -> list[dict[str, int]]:
    keys = list(grid)
    return [dict(zip(keys, combo)) for combo in itertools.product(*grid.values())]


def check_one_registered_output_per_job(root: Path, grid: dict[str, list[int]] = GRID) -> None:
    for job in jobs(grid):
        job_dir = root / "data" / "runs" / STAGE / ",".join(f"{k}={v}" for k, v in job.items())
        outputs = [p for p in job_dir.rglob("*") if p.is_file() and not p.name.endswith(catalog.INDEX_SUFFIX)]
        assert outputs, f"job {job} wrote nothing in {job_dir}"
        for out in outputs:
            entry = catalog.entry_for(out, root)
            assert entry is not None, f"{out} has no catalogue entry"
            assert entry["stage"] == STAGE
            assert entry["sha256"] == catalog.sha256_of(out)
            assert {k: entry["config"][k] for k in job} == job
            assert entry["seed"] == job["seed"]
            assert not any(p.name.startswith(f".{out.name}.tmp") for p in out.parent.iterdir())
    # the catalogue answers across the sweep
    for job in jobs(grid):
        where = {k: str(v) for k, v in job.items()}
        hits = catalog.list_entries(root, stage=STAGE, where=where)
        assert hits and all(e["config"]["n0"] == job["n0"] for e in hits)
    per_job = len(catalog.list_entries(root, stage=STAGE)) // len(jobs(grid))
    n0 = grid["n0"][0]
    assert len(catalog.list_entries(root, stage=STAGE, where={"n0": str(n0)})) == len(grid["seed"]) * per_job


def test_submitit_local_sweep_runs_each_job_as_its_own_submitit_job(tmp_path):
    root = copy_project(tmp_path)
    run_sweep(root, "local_jobs")
    check_one_registered_output_per_job(root)
    # the whole sweep exports to one table, a row per registered file with its job's parameters
    entries = catalog.list_entries(root, stage=STAGE)
    for name in ("sweep.csv", "sweep.parquet", "sweep.json"):
        assert cli_main(["catalog", "--root", str(root), "export", str(tmp_path / name), f"stage={STAGE}"]) == 0
    frames = [pd.read_csv(tmp_path / "sweep.csv"), pd.read_parquet(tmp_path / "sweep.parquet"),
              pd.read_json(tmp_path / "sweep.json")]
    for frame in frames:
        assert sorted(frame["id"]) == sorted(e["id"] for e in entries)
        assert sorted(set(zip(frame["n0"], frame["seed"]))) == sorted((j["n0"], j["seed"]) for j in jobs())
    # each Hydra job went through submitit: a job folder with its pickled result, one per job
    results = sorted((root / ".hydra_runs" / STAGE).glob("multirun-*/.submitit/*/*_result.pkl"))
    assert len(results) == len(jobs())
    assert len({p.parent.name for p in results}) == len(jobs())


def test_joblib_sweep_on_the_cores_of_this_machine(tmp_path):
    root = copy_project(tmp_path)
    grid = {"n0": [40, 80], "seed": [0]}  # two jobs, both at once on the two cores
    run_sweep(root, "cores", "hydra.launcher.n_jobs=2", grid=grid)
    check_one_registered_output_per_job(root, grid)


def test_slurm_sweep_as_one_job_array_through_stand_in_slurm_tools(tmp_path):
    root = copy_project(tmp_path / "repo")
    bin_dir = fake_slurm.install(tmp_path / "slurm_bin")
    run_sweep(root, "slurm", PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
              KINWAVE_SLURM_PARTITION="short", KINWAVE_SLURM_ACCOUNT="granular")
    check_one_registered_output_per_job(root)
    # one sbatch call: a job array of the four Hydra jobs, with the project's resource requests
    (script,) = (bin_dir / "submitted").iterdir()
    directives = set(re.findall(r"^#SBATCH (--\S+)$", script.read_text(), re.M))
    # (submitit caps the array's parallelism, array_parallelism: 64, at the number of jobs)
    assert {"--array=0-3%4", "--partition=short", "--account=granular", "--cpus-per-task=1",
            "--mem=2GB", "--time=120", "--nodes=1", "--ntasks-per-node=1"} <= directives, directives


@pytest.mark.parametrize("partition", ["short", None])
def test_slurm_launcher_config_takes_partition_from_the_environment(monkeypatch, partition):
    if partition is None:
        monkeypatch.delenv("KINWAVE_SLURM_PARTITION", raising=False)
    else:
        monkeypatch.setenv("KINWAVE_SLURM_PARTITION", partition)
    monkeypatch.setenv("KINWAVE_SLURM_ACCOUNT", "granular")
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="base/hydra", overrides=["hydra/launcher=slurm"], return_hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("SlurmLauncher")
    assert launcher.partition == partition and launcher.account == "granular"
    assert launcher.cpus_per_task == 1 and launcher.mem_gb >= 1 and launcher.timeout_min >= 60


def _idle_slurm_node() -> str | None:
    """Why a real Slurm cluster cannot be used here, or None when one has an idle node."""
    if shutil.which("sbatch") is None or shutil.which("sinfo") is None:
        return "no Slurm client tools (sbatch, sinfo): run scripts/slurm_localhost.sh as root"
    proc = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
    if proc.returncode != 0 or "idle" not in proc.stdout.split():
        return f"no idle Slurm node (sinfo: {proc.stdout.strip() or proc.stderr.strip()}): run scripts/slurm_localhost.sh as root"
    return None


@pytest.mark.skipif(_idle_slurm_node() is not None, reason=str(_idle_slurm_node()))
def test_slurm_sweep_on_a_real_single_node_cluster(tmp_path):
    """The same sweep through the real sbatch/srun of a Slurm cluster on this machine
    (scripts/slurm_localhost.sh; .ci/run starts it): submitit submits one job array, slurmd runs
    the four jobs, and their outputs come back registered with each job's parameters."""
    root = copy_project(tmp_path)
    run_sweep(root, "slurm", "hydra.launcher.mem_gb=1", "hydra.launcher.timeout_min=10")
    check_one_registered_output_per_job(root)
    logs = sorted((root / ".hydra_runs" / STAGE).glob("multirun-*/.submitit/*/*_log.out"))
    assert len(logs) == len(jobs()), logs
    job_ids = {p.name.split("_")[0] for p in logs}
    assert len(job_ids) == 1, f"expected one job array, got {job_ids}"  # array tasks share the job id
