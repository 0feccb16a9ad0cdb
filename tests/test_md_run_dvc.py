"""`dvc repro` of an MD stage killed mid-run resumes from its checkpoint when run again.

DVC deletes a stage's declared outputs before it runs the stage; the run's checkpoints live under
``.kinwave/checkpoints`` (not an output), so a `dvc repro` killed during md_paper (as a `make paper`
stopped by Ctrl-C or a kill) does not start that run again from t = 0. The throwaway DVC project
declares the real md_paper stage's outputs, on the small tube of the other fault tests."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from md_run_helpers import ROOT, SMALL, assert_same_run, checkpoints, env, run

DVC = Path(sys.executable).with_name("dvc")
OUTS = ["trajectory.h5", "final_state.npz", "md_run.catalog.json"]


def _project(tmp: Path) -> Path:
    repo = tmp / "project"
    repo.mkdir()
    outs = "\n".join(f"      - data/md/paper/{name}" for name in OUTS)
    (repo / "dvc.yaml").write_text(
        "stages:\n  md_paper:\n"
        f"    cmd: {sys.executable} {ROOT / 'stages' / 'md_run.py'} out_dir=data/md/paper {' '.join(SMALL)}\n"
        f"    outs:\n{outs}\n")
    subprocess.run([str(DVC), "init", "--no-scm", "-q"], cwd=repo, env=env(), check=True)
    return repo


@pytest.mark.skipif(not DVC.exists(), reason="dvc is not installed beside this python")
def test_dvc_repro_killed_during_the_md_stage_resumes(tmp_path: Path) -> None:
    ref = tmp_path / "ref"
    assert run(ref, ref / "out").returncode == 0
    repo = _project(tmp_path)
    out = repo / "data" / "md" / "paper"
    repro = [str(DVC), "repro", "-s", "md_paper"]
    proc = subprocess.Popen(repro, cwd=repo, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + 180
    while len(checkpoints(repo, out)) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert proc.poll() is None, "dvc repro ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)  # dvc and the stage it runs, as a kill of make would
    proc.wait()
    assert checkpoints(repo, out)

    res = subprocess.run(repro, cwd=repo, env=env(), capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "resuming from" in res.stdout + res.stderr
    assert_same_run(ref / "out", out)
    assert not checkpoints(repo, out)
    shutil.rmtree(repo / ".dvc" / "cache", ignore_errors=True)
