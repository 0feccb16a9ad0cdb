"""scripts/stage_times.py reads each DVC stage's time from the stage wrapper's run records.

On a throwaway repository (tests/dvc_repo.py) with two stages: ``wrapped``, a Hydra stage under
kinwave.pipeline.stage_wrapper that sleeps ``hold`` seconds, and ``plain``, a script that does not
run under the wrapper (so it leaves no record).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from dvc_repo import repo_env, sh

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "stage_times.py"
sys.path.insert(0, str(ROOT / "scripts"))
import stage_times  # noqa: E402

WRAPPED = '''\
import time
from pathlib import Path
from kinwave.pipeline.stage_wrapper import stage

@stage("wrapped")
def main(cfg, out):
    time.sleep(cfg.hold)
    out.json(Path(cfg.out_dir) / "result.json", {"hold": cfg.hold})

if __name__ == "__main__":
    main()
'''

CONFIG = "hold: 0.3\nout_dir: results\nhydra:\n  output_subdir: null\n  run:\n    dir: .hydra_runs\n"

DVC_YAML = """\
stages:
  wrapped:
    cmd: python stages/wrapped.py out_dir=results
    deps: [stages/wrapped.py, conf/wrapped.yaml]
    outs: [results]
  plain:
    cmd: python plain.py
    deps: [plain.py]
    outs: [plain.txt]
"""


@pytest.fixture()
def repo(tmp_path):
    env = repo_env(tmp_path)
    repo = tmp_path / "repo"
    (repo / "stages").mkdir(parents=True)
    (repo / "conf").mkdir()
    (repo / "stages" / "wrapped.py").write_text(WRAPPED)
    (repo / "conf" / "wrapped.yaml").write_text(CONFIG)
    (repo / "plain.py").write_text("open('plain.txt', 'w').write('x')\n")
    (repo / "dvc.yaml").write_text(DVC_YAML)
    (repo / ".gitignore").write_text(".kinwave/\n.hydra_runs/\n")
    for cmd in (["git", "init", "-q"], ["dvc", "init", "-q"], ["git", "add", "-A"], ["git", "commit", "-qm", "p"]):
        sh(cmd, repo, env)
    return repo, env


def times(repo: Path, env: dict[str, str]) -> tuple[dict, str]:
    sh([sys.executable, str(SCRIPT), "--root", str(repo)], repo, env)
    return (json.loads((repo / ".kinwave" / "stage_times.json").read_text()),
            (repo / ".kinwave" / "stage_times.md").read_text())


def test_times_come_from_the_wrapper_records_and_stay_untracked(repo):
    repo, env = repo
    sh(["dvc", "repro", "-q"], repo, env)
    first, table = times(repo, env)
    # wrapped sleeps 0.3 s: its recorded wall time cannot be less (a check of the match, not of speed)
    assert set(first) == {"wrapped", "total_s"} and first["wrapped"] >= 0.3
    assert first["total_s"] == first["wrapped"]
    assert "| plain | (no record) |" in table and "| wrapped | " in table
    # the project's .gitignore keeps the times out of git (and no stage declares them: not in DVC)
    ignored = sh(["git", "check-ignore", ".kinwave/stage_times.json", ".kinwave/runs/wrapped.json"], ROOT, env)
    assert ignored.split() == [".kinwave/stage_times.json", ".kinwave/runs/wrapped.json"]

    # nothing changed: DVC skips both, the stage keeps the time of its last run
    assert "didn't change" in sh(["dvc", "repro"], repo, env)
    assert times(repo, env)[0] == first

    # a run by hand with other arguments is not taken for the DVC stage's run (the wrapper keeps
    # one record per stage name, so the hand run replaces it and the stage has no time until its
    # next DVC run; with one record per run it would keep its own)
    sh([sys.executable, "stages/wrapped.py", "hold=0.0", "out_dir=elsewhere"], repo, env)
    third, table = times(repo, env)
    assert "wrapped" not in third or third["wrapped"] == first["wrapped"]


def test_a_damaged_record_is_skipped_and_named(tmp_path, capsys):
    (tmp_path / "bad.json").write_text("{not json")
    (tmp_path / "ok.json").write_text(json.dumps({"stage": "s", "argv": ["a=1"], "wall_s": 1.5}))
    records = stage_times.load_records(tmp_path)
    assert [r["wall_s"] for r in records] == [1.5]
    assert "bad.json" in capsys.readouterr().err


def test_matrix_items_are_told_apart_by_their_arguments():
    lock = """\
schema: '2.0'
stages:
  md_sweep@10.0-0:
    cmd: python stages/md_run.py --config-name md_sweep rho0=10.0 seed=0 "out_dir='data/md/rho0=10.0/seed=0'"
  md_sweep@10.0-1:
    cmd: python stages/md_run.py --config-name md_sweep rho0=10.0 seed=1 "out_dir='data/md/rho0=10.0/seed=1'"
  report:
    cmd: python -m kinwave.report out_dir=data/report
"""
    commands = stage_times.stage_commands(lock)
    assert commands["md_sweep@10.0-1"] == ["--config-name", "md_sweep", "rho0=10.0", "seed=1",
                                           "out_dir='data/md/rho0=10.0/seed=1'"]
    assert commands["report"] == ["out_dir=data/report"]
    records = [{"argv": commands["md_sweep@10.0-1"], "wall_s": 2.0, "started": "2026-01-01T00:00:00"},
               {"argv": commands["md_sweep@10.0-1"], "wall_s": 3.0, "started": "2026-01-02T00:00:00"}]
    matched = stage_times.match(commands, records)
    assert matched["md_sweep@10.0-0"] is None and matched["md_sweep@10.0-1"]["wall_s"] == 3.0  # the latest
    assert stage_times.summary(matched) == {"md_sweep@10.0-1": 3.0, "total_s": 3.0}
    assert stage_times.ordered(list(matched), ["md_sweep", "report"]) == list(matched)


def test_a_multirun_stage_takes_the_time_of_the_whole_sweep(tmp_path):
    """A sweep stage (one Hydra multirun) is timed by the record of the multirun, not by its jobs'
    records, whose times overlap on a parallel launcher."""
    from kinwave.pipeline import multirun_record

    lock = "schema: '2.0'\nstages:\n  md_sweep:\n    cmd: python stages/md_run.py --config-name md_sweep_grid -m\n"
    commands = stage_times.stage_commands(lock)
    path = multirun_record.write("md_run", commands["md_sweep"], started="2026-01-01T00:00:00", wall_s=41.0,
                                 root=tmp_path)
    assert path.parent == tmp_path / ".kinwave" / "runs" / "md_run" and path.name.startswith("multirun-")
    # jobs of the sweep, started later: one with its own arguments, one (a joblib worker) with the parent's
    for name, argv in (("job1", ["rho0=10.0", "seed=0"]), ("job2", commands["md_sweep"])):
        (path.parent / f"{name}.json").write_text(json.dumps({"stage": "md_run", "argv": argv, "wall_s": 30.0,
                                                              "started": "2026-01-01T00:00:01"}))
    matched = stage_times.match(commands, stage_times.load_records(tmp_path / ".kinwave" / "runs"))
    assert matched["md_sweep"]["multirun"] is True and stage_times.summary(matched) == {"md_sweep": 41.0, "total_s": 41.0}
