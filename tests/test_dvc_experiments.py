"""The README's worked experiment, reduced: an experiment on one stage (``interfaces``, a tiny ensemble
set with ``dvc exp run -S``) shows its effect on that stage's own metrics in ``dvc exp show`` and
``dvc metrics diff`` at once (no downstream stage has to run), its parameters as numbers, and
``dvc exp apply`` brings it into the workspace; on a scratch copy of the project with the real ``dvc``.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from dvc_repo import project_copy, repo_env, sh

from kinwave.pipeline import stage_metrics

METRICS = stage_metrics.path("paper_figures", "interfaces").as_posix()

# Every ensemble of the stage cut to a few runs of a few interfaces (seconds, not a minute); the
# experiments differ in Fig. 4's N0 only.
TINY = ["fig3.n0=20", "contrast.runs_paper=2", "contrast.runs_many=2", "contrast.n_linear=5", "contrast.n_log=5",
        "slope.runs=2", "count.seeds=2", "march.n0=20", "march.steps=[30,100]", "march.repeats=1", "workers=1"]


def _exp_run(repo: Path, env: dict[str, str], name: str, n0: int) -> None:
    sets = [a for s in TINY + [f"n0={n0}"] for a in ("-S", f"conf/interfaces.yaml:{s}")]
    sh(["dvc", "exp", "run", "-s", "interfaces", "-n", name, *sets], repo, env, timeout=300)


def _experiments(repo: Path, env: dict[str, str]) -> dict[str, dict]:
    """Each experiment's name -> its ``data`` (params, metrics) of ``dvc exp show --json``."""
    shown = json.loads(sh(["dvc", "exp", "show", "--json"], repo, env))
    return {e["name"]: e["data"] for base in shown for run in base.get("experiments") or []
            for e in run["revs"] if e.get("name")}


@pytest.mark.slow  # two runs of the stage under DVC: ~30 s of CPU
def test_an_experiment_on_interfaces_changes_its_own_metrics(tmp_path):
    env = repo_env(tmp_path)
    repo = project_copy(tmp_path / "repo", env)
    _exp_run(repo, env, "few", 40)
    _exp_run(repo, env, "more", 80)

    exps = _experiments(repo, env)
    few, more = exps["few"], exps["more"]
    assert few["params"]["conf/interfaces.yaml"]["data"]["n0"] == 40   # a number, not a reference
    assert more["params"]["conf/interfaces.yaml"]["data"]["n0"] == 80
    m_few, m_more = few["metrics"][METRICS]["data"], more["metrics"][METRICS]["data"]
    assert set(m_few) == set(m_more) == {p.replace("/", ".") for p in stage_metrics.HEADLINES["interfaces"]}
    assert m_few["slope"] != m_more["slope"]  # the initial slope grows with N0: (4 N0 + 2)/45

    diff = json.loads(sh(["dvc", "metrics", "diff", "few", "more", "--json"], repo, env))
    assert diff[METRICS]["slope"]["old"] == m_few["slope"] and diff[METRICS]["slope"]["new"] == m_more["slope"]

    # `dvc exp apply` checks out every stage's outputs after the experiment's files; in a clone that
    # lacks the other stages' data (no remote, no shared cache, no `make paper` yet) it applies the
    # experiment and then exits 255 naming their data, never the experiment's own
    proc = subprocess.run(["dvc", "exp", "apply", "few"], cwd=repo, env=env, capture_output=True, text=True)
    assert proc.returncode == 255 and "Checkout failed" in proc.stderr and "data/md/sweep" in proc.stderr
    assert "data/interfaces" not in proc.stderr
    assert json.loads((repo / METRICS).read_text()) == m_few

    # the README's sequence for such a clone: the experiment's files from git, its stage's data from
    # the cache, every step exit 0
    sh(["dvc", "exp", "branch", "more", "exp-more"], repo, env)
    sh(["git", "checkout", "exp-more", "--", "."], repo, env)
    sh(["dvc", "checkout", "interfaces"], repo, env)
    assert json.loads((repo / METRICS).read_text()) == m_more
    assert "n0: 80" in (repo / "conf" / "interfaces.yaml").read_text()
