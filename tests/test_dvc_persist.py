"""A stage that fails under DVC leaves every committed output in place, byte for byte.

``dvc repro`` and ``dvc exp run`` delete a stage's outputs before its command starts, unless they
are ``persist: true``; the outputs git tracks (``cache: false``) cannot come back from DVC's cache,
so dvc.yaml declares each of them ``persist: true`` and the stage wrapper replaces them only by its
rename after a success. Checked here three ways: on dvc.yaml as written, on a folder that DVC keeps
in place (:meth:`Outputs.folder`), and with the real ``dvc`` on a scratch copy of the project
running the real ``report`` stage (it reads only tracked files and takes about a second) with a
failing ``agreement_sigma`` (conf/verdict.yaml), then a valid new one, then the committed one again.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path

import pytest
import yaml
from dvc_repo import project_copy, repo_env, sh
from omegaconf import OmegaConf

from kinwave.pipeline import stage_wrapper

ROOT = Path(__file__).resolve().parents[1]
REPORT_FILES = ["REPORT.md", "REPORT.html", "REPORT.json", "report.catalog.json"]


def _outs(stage: dict) -> list[tuple[str, dict]]:
    entries = (stage.get("outs") or []) + (stage.get("metrics") or []) + (stage.get("plots") or [])
    return [(e, {}) if isinstance(e, str) else next(iter(e.items())) for e in entries]


def test_every_output_git_tracks_is_persisted_and_no_cached_one():
    stages = yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]
    outs = [(name, path, flags or {}) for name, s in stages.items() for path, flags in _outs(s)]
    assert any(flags.get("cache") is False for _, _, flags in outs)
    wrong = [f"{name}: {path}" for name, path, flags in outs
             if (flags.get("cache") is False) != bool(flags.get("persist"))]
    assert wrong == [], "cache: false and persist: true go together (see dvc.yaml's header)"


def test_a_kept_folder_holds_only_what_the_last_run_wrote(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "plots"
    folder.mkdir()
    (folder / "md_pareto_rk4.csv").write_text("stale\n")  # of a config that had a third integrator
    (folder / "notes.txt").write_text("stale\n")

    def fn(cfg, out):
        out.folder(folder)
        out.text(folder / "a.csv", "x\n1\n")

    stage_wrapper.run_stage("toy", fn, OmegaConf.create({"seed": 0}))
    assert sorted(p.name for p in folder.iterdir()) == ["a.csv", "toy.catalog.json"]
    index = json.loads((folder / "toy.catalog.json").read_text())
    assert [o["file"] for run in index["runs"] for o in run["outputs"]] == ["a.csv"]


def _digests(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _fails(args: list[str], cwd: Path, env: dict[str, str]) -> str:
    proc = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0, f"{' '.join(args)} succeeded:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout + proc.stderr


def _lock_outs(repo: Path, stage: str) -> dict[str, str]:
    lock = yaml.safe_load((repo / "dvc.lock").read_text())["stages"][stage]
    return {o["path"]: o["md5"] for o in lock["outs"]}


@pytest.mark.slow
def test_failing_stage_under_dvc_repro_and_exp_run_keeps_every_committed_file(tmp_path):
    env = repo_env(tmp_path)
    repo = project_copy(tmp_path / "repo", env)
    figures = repo / "paper_figures"
    committed, committed_lock = _digests(figures), _lock_outs(repo, "report")
    assert all(name in committed for name in REPORT_FILES)
    conf = repo / "conf" / "verdict.yaml"
    text = conf.read_text()
    assert "\nagreement_sigma: 2.0\n" in text

    conf.write_text(text.replace("\nagreement_sigma: 2.0\n", "\nagreement_sigma: -1.0\n"))
    said = _fails(["dvc", "repro", "-s", "report"], repo, env)
    assert "agreement_sigma" in said
    assert _digests(figures) == committed

    conf.write_text(text)
    _fails(["dvc", "exp", "run", "-s", "report", "-S", "conf/verdict.yaml:agreement_sigma=-1.0"], repo, env)
    assert _digests(figures) == committed

    # a valid change replaces the outputs, and the lock follows them
    conf.write_text(text.replace("\nagreement_sigma: 2.0\n", "\nagreement_sigma: 2.5\n"))
    sh(["dvc", "repro", "-s", "report"], repo, env)
    changed = _digests(figures)
    assert changed["REPORT.md"] != committed["REPORT.md"]
    assert {k: v for k, v in changed.items() if k not in REPORT_FILES} == \
        {k: v for k, v in committed.items() if k not in REPORT_FILES}
    md5 = hashlib.md5((figures / "REPORT.md").read_bytes()).hexdigest()
    assert _lock_outs(repo, "report")["paper_figures/REPORT.md"] == md5
    assert "up to date" in sh(["dvc", "status", "report"], repo, env)

    # and the committed value gives back the committed bytes and the committed hashes in the lock
    # (its dependency hashes are those of this checkout's code, which may be newer than the lock)
    conf.write_text(text)
    sh(["dvc", "repro", "-s", "report"], repo, env)
    assert _digests(figures) == committed
    assert _lock_outs(repo, "report") == committed_lock
    assert "up to date" in sh(["dvc", "status", "report"], repo, env)
    assert sh(["git", "status", "--porcelain", "--", "paper_figures", "conf"], repo, env) == ""
