"""A throwaway git + DVC repository for tests of DVC's bookkeeping (remote, queue, experiments).

Its two stages are tiny Python commands: ``field`` (parameter ``sweep.rho0`` passed on the command
line, as the project's Hydra stages get theirs, and ``sweep.hold``, seconds it sleeps) and ``flux``
(reads field's output). Each appends a line to the log ``$KW_RUN_LOG`` outside the repository
every time it actually runs; that log is how tests tell "recomputed" from "fetched" or "skipped".

:func:`make_hydra_repo` builds instead the project's own shape of a stage: a Hydra app whose config
``conf/toy.yaml`` composes ``conf/base/hydra.yaml`` through a ``defaults:`` list (the Hydra
interpolations live there, the stage config holds plain values), declared in dvc.yaml with its
``params:`` and a ``metrics:`` file.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

VENV_BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parents[1]

# The stage script: reads its parameters from the command line (as the project's Hydra stages do:
# `rho0=${sweep.rho0}` in dvc.yaml), writes a dataset into `out`, and logs that it ran, with the
# pid of the DVC queue worker that ran it (if any).
RUN_SCRIPT = '''\
import json, os, pathlib, sys, time

def worker_pid():
    """The pid of the nearest ancestor process that is a DVC queue worker, or 0."""
    pid = os.getppid()
    while pid > 1:
        cmdline = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\\0", b" ")
        if b"queue-worker" in cmdline:
            return pid
        stat = pathlib.Path(f"/proc/{pid}/stat").read_text()
        pid = int(stat.rsplit(")", 1)[1].split()[1])
    return 0

args = dict(a.split("=", 1) for a in sys.argv[1:])
rho0 = float(args["rho0"])
time.sleep(float(args.get("hold", "0")))  # long enough that a second worker takes the next job
out = pathlib.Path(args.get("out", "data")); out.mkdir(parents=True, exist_ok=True)
(out / "field.json").write_text(json.dumps({"rho0": rho0, "values": [rho0 * k for k in range(50)]}))
with open(os.environ["KW_RUN_LOG"], "a") as fh:
    fh.write(json.dumps({"stage": "field", "rho0": rho0, "worker": worker_pid()}) + "\\n")
'''

# A second stage that depends on the first one's output, so that "every dataset" is more than one.
FLUX_SCRIPT = '''\
import json, os, pathlib
field = json.loads(pathlib.Path("data/field.json").read_text())
pathlib.Path("data/flux.json").write_text(json.dumps({"sum": sum(field["values"])}))
with open(os.environ["KW_RUN_LOG"], "a") as fh:
    fh.write(json.dumps({"stage": "flux"}) + "\\n")
'''

DVC_YAML = """\
stages:
  field:
    cmd: python run.py rho0=${sweep.rho0} hold=${sweep.hold}
    deps: [run.py]
    params: [sweep.rho0, sweep.hold]
    outs: [data/field.json]
  flux:
    cmd: python flux.py
    deps: [flux.py, data/field.json]
    outs: [data/flux.json]
"""


def repo_env(tmp_path: Path) -> dict[str, str]:
    """An environment with this venv's python and dvc first on PATH and a private git identity;
    stage commands log their runs to ``tmp_path/runs.log``."""
    gitconfig = tmp_path / "gitconfig"
    gitconfig.write_text("[user]\n\tname = kinwave test\n\temail = test@kinwave.invalid\n"
                         "[init]\n\tdefaultBranch = main\n")
    e = dict(os.environ)
    e.update(
        PATH=f"{VENV_BIN}{os.pathsep}{e.get('PATH', '')}",
        GIT_CONFIG_GLOBAL=str(gitconfig),
        GIT_CONFIG_NOSYSTEM="1",
        GIT_AUTHOR_NAME="kinwave test", GIT_AUTHOR_EMAIL="test@kinwave.invalid",
        GIT_COMMITTER_NAME="kinwave test", GIT_COMMITTER_EMAIL="test@kinwave.invalid",
        DVC_NO_ANALYTICS="1",
        KW_RUN_LOG=str(tmp_path / "runs.log"),
    )
    return e


def sh(args: list[str], cwd: Path, env: dict[str, str], timeout: float = 120) -> str:
    """Run a command; on failure show its output (a failing DVC call says why)."""
    proc = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(args)} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def runs(env: dict[str, str]) -> list[dict]:
    log = Path(env["KW_RUN_LOG"])
    return [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []


# The project's sweep layout (dvc.yaml's md_sweep): one matrix stage, one output directory per rho0.
MATRIX_YAML = """\
stages:
  md_sweep:
    matrix:
      rho0: {grid}
    cmd: python run.py rho0=${{item.rho0}} hold={hold} out=data/md/rho0=${{item.rho0}}
    deps: [run.py]
    outs:
      - data/md/rho0=${{item.rho0}}
"""


def commit_new_repo(path: Path, env: dict[str, str]) -> Path:
    """Make ``path`` a git + DVC repository holding everything in it, committed."""
    sh(["git", "init", "-q"], path, env)
    sh(["dvc", "init", "-q"], path, env)
    sh(["git", "add", "-A"], path, env)
    sh(["git", "commit", "-qm", "pipeline"], path, env)
    return path


def make_repo(path: Path, env: dict[str, str], *, rho0: float = 10.0, hold: float = 0.0,
              grid: list[float] | None = None) -> Path:
    """The field -> flux pipeline with parameters in params.yaml or, given ``grid``, the matrix
    stage ``md_sweep`` over it; committed to git, nothing run yet."""
    path.mkdir()
    (path / "run.py").write_text(RUN_SCRIPT)
    if grid is None:
        (path / "flux.py").write_text(FLUX_SCRIPT)
        (path / "params.yaml").write_text(f"sweep:\n  rho0: {rho0}\n  hold: {hold}\n")
        (path / "dvc.yaml").write_text(DVC_YAML)
    else:
        (path / "dvc.yaml").write_text(MATRIX_YAML.format(grid=grid, hold=hold))
    return commit_new_repo(path, env)


# A Hydra stage as the project writes them: config from conf/, outputs to out_dir, a metrics file.
HYDRA_STAGE = """\
import json, os, pathlib
import hydra

@hydra.main(config_path="conf", config_name="toy", version_base="1.3")
def main(cfg):
    out = pathlib.Path(cfg.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps({"contrast": cfg.n0 * cfg.scale.factor}))
    with open(os.environ["KW_RUN_LOG"], "a") as fh:
        fh.write(json.dumps({"stage": "toy", "n0": cfg.n0}) + "\\n")

main()
"""

HYDRA_BASE = """\
# @package _global_
hydra:
  output_subdir: null
  run:
    dir: .hydra_runs/${now:%Y%m%d-%H%M%S-%f}
out_dir: data/runs/${hydra:job.name}/${hydra:job.override_dirname}
"""

HYDRA_CONFIG = """\
defaults:
  - base/hydra
  - _self_
n0: 100        # interfaces
scale:
  factor: 0.5
"""

HYDRA_DVC_YAML = """\
stages:
  toy:
    cmd: python toy.py out_dir=results
    deps: [toy.py, conf/toy.yaml, conf/base]
    params:
      - conf/toy.yaml: [n0, scale]
    metrics:
      - results/metrics.json:
          cache: false
"""


def make_hydra_repo(path: Path, env: dict[str, str]) -> Path:
    """The one-stage Hydra pipeline above, committed to git, nothing run yet."""
    (path / "conf" / "base").mkdir(parents=True)
    (path / "toy.py").write_text(HYDRA_STAGE)
    (path / "conf" / "base" / "hydra.yaml").write_text(HYDRA_BASE)
    (path / "conf" / "toy.yaml").write_text(HYDRA_CONFIG)
    (path / "dvc.yaml").write_text(HYDRA_DVC_YAML)
    (path / ".gitignore").write_text(".hydra_runs/\n")
    return commit_new_repo(path, env)


def project_copy(dest: Path, env: dict[str, str]) -> Path:
    """The pipeline's tracked files a stage of tracked inputs needs, committed in a new git + DVC repo
    (the stages import kinwave from this checkout's editable install, not from the copy's src/)."""
    dest.mkdir()
    for name in ("dvc.yaml", "dvc.lock", ".dvcignore"):
        shutil.copy2(ROOT / name, dest / name)
    for name in ("conf", "stages", "src", "paper_figures"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    (dest / ".gitignore").write_text(".hydra_runs/\n.kinwave/\ndata/\n")
    return commit_new_repo(dest, env)
