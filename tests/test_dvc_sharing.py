"""DVC beyond one work tree: a directory remote, and the experiment queue with several workers.

Each test builds a throwaway git + DVC repository in ``tmp_path`` whose stages are tiny Python
commands (what matters here is DVC's bookkeeping, not the physics), and runs the real ``dvc`` of
the project's environment on it:

* ``dvc push`` to a local-directory remote, ``git clone``, ``dvc pull``: the clone gets every
  dataset byte for byte, ``dvc status`` is clean and ``dvc repro`` recomputes nothing;
* ``dvc exp run --queue`` of each item of a matrix stage over a rho0 grid (the layout of the
  project's ``md_sweep``), run by ``dvc exp run --run-all -j 2``: every experiment succeeds, on two
  queue workers, and the workspace's ``dvc repro`` then restores every item from DVC's run cache
  without recomputing any;
* ``dvc exp run -S 'conf/toy.yaml:n0=2000'`` on a Hydra stage laid out as the project's (a config
  with a ``defaults:`` list, ``params:`` in dvc.yaml, a metrics file): the experiment's parameter
  and metric read back from ``dvc exp show --json``, and ``dvc params diff`` / ``dvc metrics diff``
  against the baseline.
"""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import pytest
from dvc_repo import make_hydra_repo, make_repo, repo_env, runs, sh


@pytest.fixture()
def env(tmp_path):
    return repo_env(tmp_path)


def test_second_clone_pulls_every_dataset_without_recomputing(tmp_path, env):
    a = make_repo(tmp_path / "a", env)
    sh(["dvc", "repro", "-q"], a, env)
    assert [r["stage"] for r in runs(env)] == ["field", "flux"]
    remote = tmp_path / "remote"
    sh(["dvc", "remote", "add", "-d", "store", str(remote)], a, env)
    sh(["git", "add", "-A"], a, env)
    sh(["git", "commit", "-qm", "results"], a, env)
    sh(["dvc", "push", "--run-cache"], a, env)  # as docs/sweeps.md says

    b = tmp_path / "b"
    sh(["git", "clone", "-q", str(a), str(b)], tmp_path, env)
    assert not (b / "data" / "field.json").exists()  # the data are not in git
    sh(["dvc", "pull", "--run-cache"], b, env)
    for name in ("data/field.json", "data/flux.json"):
        assert (b / name).read_bytes() == (a / name).read_bytes(), name
    assert json.loads(sh(["dvc", "status", "--json"], b, env)) == {}
    assert "didn't change, skipping" in sh(["dvc", "repro"], b, env)
    # neither the pull nor the repro in the clone ran a stage: only the original two runs are logged
    assert [r["stage"] for r in runs(env)] == ["field", "flux"]
    # and a changed parameter in the clone does rerun (the check above could not pass vacuously)
    (b / "params.yaml").write_text("sweep:\n  rho0: 12.5\n  hold: 0.0\n")
    sh(["dvc", "repro", "-q"], b, env)
    assert [r["stage"] for r in runs(env)] == ["field", "flux", "field", "flux"]


def _wait_for_idle_queue(repo: Path, env: dict[str, str], timeout: float = 30.0) -> str:
    """Ask the queue workers to stop, wait until none is left (they are this test's children);
    return the last ``dvc queue status``."""
    sh(["dvc", "queue", "stop"], repo, env)
    deadline = time.monotonic() + timeout
    while "0 active, 0 idle" not in (status := sh(["dvc", "queue", "status"], repo, env)):
        assert time.monotonic() < deadline, "DVC queue workers did not stop"
        time.sleep(0.5)
    return status


def test_queue_runs_the_rho0_matrix_on_two_workers_and_repro_recomputes_nothing(tmp_path, env):
    # The project's recipe (docs/sweeps.md): one queued experiment per item of the matrix stage,
    # run by two workers; the workspace's `dvc repro` then restores every item from DVC's run
    # cache instead of recomputing it. hold: each job sleeps 0.5 s on top of DVC's own seconds
    # of set-up per experiment, so while the first worker is busy the second one takes a job.
    grid = [15.0, 18.7, 22.5]
    a = make_repo(tmp_path / "a", env, grid=grid, hold=0.5)
    for rho0 in grid:
        sh(["dvc", "exp", "run", "--queue", f"md_sweep@{rho0}", "-n", f"rho0-{rho0}"], a, env)
    try:
        sh(["dvc", "exp", "run", "--run-all", "-j", "2"], a, env, timeout=180)
    finally:
        status = _wait_for_idle_queue(a, env)
    for rho0 in grid:
        assert any(line.split()[1:2] == [f"rho0-{rho0}"] and "Success" in line
                   for line in status.splitlines()), status
    queued = runs(env)
    assert sorted(r["rho0"] for r in queued) == grid and all(r["worker"] for r in queued)
    assert len({r["worker"] for r in queued}) == 2, queued  # -j 2: two workers shared the grid

    out = sh(["dvc", "repro"], a, env)
    for rho0 in grid:
        assert f"Stage 'md_sweep@{rho0}' is cached - skipping run" in out, out
        field = json.loads((a / "data" / "md" / f"rho0={rho0}" / "field.json").read_text())
        assert field["rho0"] == rho0
    assert runs(env) == queued  # nothing was recomputed in the workspace
    assert json.loads(sh(["dvc", "status", "--json"], a, env)) == {}


def _experiment(shown: list[dict], name: str) -> dict:
    """The ``data`` of the experiment called ``name`` in ``dvc exp show --json`` output."""
    for commit in shown:
        for exp in commit.get("experiments") or []:
            for rev in exp.get("revs", []):
                if rev.get("name") == name:
                    return rev["data"]
    raise AssertionError(f"no experiment {name!r} in {json.dumps(shown)[:2000]}")


def test_experiment_sets_a_hydra_config_key_and_shows_its_param_and_metric(tmp_path, env):
    a = make_hydra_repo(tmp_path / "a", env)
    sh(["dvc", "repro", "-q"], a, env)
    sh(["git", "add", "-A"], a, env)
    sh(["git", "commit", "-qm", "baseline"], a, env)
    assert json.loads((a / "results" / "metrics.json").read_text()) == {"contrast": 50.0}

    sh(["dvc", "exp", "run", "-S", "conf/toy.yaml:n0=2000", "-n", "n0-2000"], a, env, timeout=180)
    data = _experiment(json.loads(sh(["dvc", "exp", "show", "--json"], a, env)), "n0-2000")
    assert data["params"]["conf/toy.yaml"]["data"] == {"n0": 2000, "scale": {"factor": 0.5}}
    assert data["metrics"]["results/metrics.json"]["data"] == {"contrast": 1000.0}
    assert [r["n0"] for r in runs(env)] == [100, 2000]  # the stage really ran with the new value

    # the experiment's config is still one Hydra composes: its defaults list is kept
    conf = (a / "conf" / "toy.yaml").read_text()
    assert "base/hydra" in conf and "n0: 2000" in conf
    params = json.loads(sh(["dvc", "params", "diff", "HEAD", "--json"], a, env))
    assert (params["conf/toy.yaml"]["n0"]["old"], params["conf/toy.yaml"]["n0"]["new"]) == (100, 2000)
    metrics = json.loads(sh(["dvc", "metrics", "diff", "HEAD", "--json"], a, env))
    contrast = metrics["results/metrics.json"]["contrast"]
    assert (contrast["old"], contrast["new"]) == (50.0, 1000.0)


def test_experiment_cannot_set_a_key_of_a_config_holding_a_hydra_interpolation(tmp_path, env):
    # why the project's stage configs hold plain values and conf/base/hydra.yaml the interpolations:
    # DVC resolves the whole file it edits, and Hydra's resolvers do not exist in DVC's process
    a = make_hydra_repo(tmp_path / "a", env)
    (a / "conf" / "toy.yaml").write_text(
        (a / "conf" / "toy.yaml").read_text() + "out_dir: data/runs/${hydra:job.override_dirname}\n")
    sh(["git", "commit", "-qam", "interpolation in the stage config"], a, env)
    proc = subprocess.run(["dvc", "exp", "run", "-S", "conf/toy.yaml:n0=2000"], cwd=a, env=env,
                          capture_output=True, text=True, timeout=180)
    assert proc.returncode != 0 and "interpolation" in proc.stdout + proc.stderr, proc.stdout + proc.stderr
