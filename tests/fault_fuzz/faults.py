"""The faults: random SIGKILLs of real runs (some damaging the newest checkpoint), a second run on
a live output folder, mistyped reruns, kills of bin_fields and of ``dvc repro``, Ctrl-C, a full
disk; each resumed and compared bit for bit with an uninterrupted run."""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tests.md_run_helpers import (ROOT, SMALL, assert_same_run, checkpoints, env, fill_disk, small_tmpfs,
                                  wait_for_checkpoints)


@dataclass
class Fault:
    kind: str
    detail: str
    survived: bool
    note: str = ""


def run_md(root: Path, out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    root.mkdir(parents=True, exist_ok=True)
    return subprocess.run([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, *args, f"out_dir={out}"],
                          cwd=root, env=env(), capture_output=True, text=True, timeout=900)


def _start_md(root: Path, out: Path, *args: str) -> subprocess.Popen[bytes]:
    root.mkdir(parents=True, exist_ok=True)
    return subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, *args, f"out_dir={out}"],
                            cwd=root, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def _kill(proc: subprocess.Popen[bytes]) -> bool:
    """SIGKILL the process group; whether it was still running."""
    alive = proc.poll() is None
    if alive:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    return alive


def _same(ref: Path, out: Path) -> tuple[bool, str]:
    try:
        assert_same_run(ref, out)
    except (AssertionError, OSError, KeyError) as exc:
        return False, f"differs: {str(exc).splitlines()[0][:120]}"
    return True, "bit for bit"


def _digest(files: list[Path]) -> dict[str, str]:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in files if p.is_file()}


def random_kill(work: Path, ref: Path, rng: np.random.Generator, k: int, damage: bool,
                extra: tuple[str, ...] = (), most_checkpoints: int = 12) -> Fault:
    """Kill a run (``extra`` overrides on the small scene, as the reference ``ref``) once a random
    number (0 .. ``most_checkpoints``) of checkpoints exist, plus 0-0.3 s; with ``damage`` cut its
    newest checkpoint in half; resume it and compare with ``ref``."""
    root = work / f"kill{k}"
    out = root / "out"
    wanted, lag = int(rng.integers(0, most_checkpoints + 1)), float(rng.uniform(0.0, 0.3))
    proc = _start_md(root, out, *extra)
    deadline = time.monotonic() + 300
    while len(checkpoints(root, out)) < wanted and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    time.sleep(lag)
    alive = _kill(proc)
    note = f"killed {lag:.2f} s after checkpoint {wanted}" + ("" if alive else " (had already finished)")
    if damage and checkpoints(root, out):
        newest = max(checkpoints(root, out), key=lambda p: p.stat().st_mtime_ns)
        os.truncate(newest, newest.stat().st_size // 2)
        note += f", {newest.name} cut in half"
    res = run_md(root, out, *extra)
    ok, how = _same(ref, out) if res.returncode == 0 else (False, res.stderr.strip().splitlines()[-1][:120])
    shutil.rmtree(root, ignore_errors=True)
    return Fault("SIGKILL of md_run, resumed" + (" after damage" if damage else ""), note, ok, how)


def concurrent(work: Path, ref: Path) -> Fault:
    root = work / "concurrent"
    out = root / "out"
    first = _start_md(root, out)
    deadline = time.monotonic() + 120
    while not checkpoints(root, out) and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    os.killpg(first.pid, signal.SIGSTOP)  # the first run holds its lock, however slow the second starts
    try:
        second = run_md(root, out)
    finally:
        os.killpg(first.pid, signal.SIGCONT)
    rc = first.wait(timeout=900)
    refused = second.returncode == 2 and "is being written by" in second.stderr
    ok, how = _same(ref, out) if rc == 0 else (False, f"first run exit {rc}")
    return Fault("second md_run on a live out_dir", "same config, same out_dir", refused and ok,
                 f"second refused: {refused}; first: {how}")


def mistyped_reruns(work: Path, ref: Path) -> list[Fault]:
    root = work / "rerun"
    out = root / "out"
    shutil.copytree(ref, out)
    files = [out / n for n in ("trajectory.h5", "final_state.npz", "md_run.catalog.json")]
    before = _digest(files)
    faults = []
    for bad in (["integrator=rk4"], ["duration=-1"], ["seed=abc"], ["dt=3e-5"], ["tube.length=1e7"]):
        res = run_md(root, out, *bad)
        kept = _digest(files) == before
        faults.append(Fault("mistyped rerun over a finished run", " ".join(bad), res.returncode != 0 and kept,
                            f"exit {res.returncode}, finished files {'unchanged' if kept else 'CHANGED'}"))
    return faults


def kill_bin_fields(work: Path, ref: Path, rng: np.random.Generator, n: int) -> list[Fault]:
    root = work / "bf"
    root.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, str(ROOT / "stages" / "bin_fields.py"), f"trajectory={ref / 'trajectory.h5'}",
           "fields.n_regions=3", "fig1.t_end=1.0", "scene.length=3.0", "scene.rho0=20", f"out_dir={root / 'out'}"]
    first = subprocess.run(cmd, cwd=root, env=env(), capture_output=True, text=True, timeout=600)
    if first.returncode != 0:
        return [Fault("SIGKILL of bin_fields", "first run", False, first.stderr.strip()[-200:])]
    outs = sorted(p for p in (root / "out").iterdir() if not p.name.startswith("."))
    before = _digest(outs)
    faults = []
    for _ in range(n):
        wait = float(rng.uniform(0.2, 3.0))
        proc = subprocess.Popen(cmd, cwd=root, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        time.sleep(wait)
        alive = _kill(proc)
        after = _digest(outs)
        # killed: every output as it was; finished: every output whole and registered again
        whole = after == before or (not alive and set(after) == set(before))
        faults.append(Fault("SIGKILL of bin_fields", f"killed {wait:.2f} s after start"
                            + ("" if alive else " (had finished)"), whole,
                            "outputs unchanged" if after == before else "outputs rewritten whole"))
        before = after
    return faults


def dvc_repro_kill(work: Path, ref: Path) -> Fault:
    dvc = Path(sys.executable).with_name("dvc")
    if not dvc.exists():
        return Fault("kill of dvc repro", "dvc not installed", False, "not run")
    repo = work / "dvc_project"
    repo.mkdir(parents=True, exist_ok=True)
    names = ["trajectory.h5", "final_state.npz", "md_run.catalog.json"]
    outs = "\n".join(f"      - data/md/paper/{n}" for n in names)
    (repo / "dvc.yaml").write_text(f"stages:\n  md_paper:\n    cmd: {sys.executable} {ROOT / 'stages' / 'md_run.py'} "
                                   f"out_dir=data/md/paper {' '.join(SMALL)}\n    outs:\n{outs}\n")
    subprocess.run([str(dvc), "init", "--no-scm", "-q"], cwd=repo, env=env(), check=True)
    out = repo / "data" / "md" / "paper"
    proc = subprocess.Popen([str(dvc), "repro", "-s", "md_paper"], cwd=repo, env=env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 180
    while len(checkpoints(repo, out)) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    _kill(proc)
    res = subprocess.run([str(dvc), "repro", "-s", "md_paper"], cwd=repo, env=env(), capture_output=True,
                         text=True, timeout=900)
    resumed = "resuming from" in res.stdout + res.stderr
    ok, how = _same(ref, out) if res.returncode == 0 else (False, (res.stdout + res.stderr)[-200:])
    return Fault("kill of dvc repro -s md_paper", "killed after 2 checkpoints", ok and resumed,
                 f"resumed: {resumed}; {how}")


def ctrl_c(work: Path, ref: Path, rng: np.random.Generator) -> Fault:
    """SIGINT (Ctrl-C) after a random number (1-3, of the run's 15) of checkpoints: one line, exit
    130, naming the command that resumes; that command, run, must end bit for bit where the
    reference ends."""
    root = work / "ctrl_c"
    out = root / "out"
    wanted = int(rng.integers(1, 4))
    root.mkdir(parents=True, exist_ok=True)
    # as at a terminal: a process started in the background (`&`) inherits SIGINT ignored
    proc = subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, f"out_dir={out}"], cwd=root,
                            env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_for_checkpoints(proc, root, out, wanted)
    if proc.poll() is not None:
        return Fault("Ctrl-C of md_run", f"after checkpoint {wanted}", False, "the run ended before the signal")
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=300)[1]
    lines = [line for line in err.splitlines() if line.strip() and not line.endswith(": started")]
    one = len(lines) == 1 and "interrupted (Ctrl-C)" in lines[0] and "is kept" in lines[0] and "Traceback" not in err
    command = lines[0].split("to resume, rerun: ", 1)[-1] if one else ""
    if proc.returncode != 130 or not one or not command.startswith("python "):
        return Fault("Ctrl-C of md_run", f"after checkpoint {wanted}", False, f"exit {proc.returncode}: {err[-200:]}")
    res = subprocess.run([sys.executable, *command.split()[1:]], cwd=root, env=env(), capture_output=True,
                         text=True, timeout=900)
    ok, how = _same(ref, out) if res.returncode == 0 else (False, res.stderr[-200:])
    shutil.rmtree(root, ignore_errors=True)
    return Fault("Ctrl-C of md_run, resumed by the command it names", f"after checkpoint {wanted}", ok,
                 f"one line, exit 130; {how}")


def disk_full(work: Path, ref: Path) -> Fault:
    """The disk of the whole run (a 24 MB tmpfs) fills while it checkpoints."""
    with small_tmpfs(work / "small_disk", "24m") as mnt:
        if mnt is None:
            return Fault("disk full", "needs root to mount a tmpfs", False, "not run")
        root = mnt / "project"
        out = root / "out"
        root.mkdir()
        log = work / "disk_full.log"
        with open(log, "wb") as sink:
            proc = subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, f"out_dir={out}"],
                                    cwd=root, env=env(), stdout=sink, stderr=subprocess.STDOUT)
        wait_for_checkpoints(proc, root, out)
        filler = fill_disk(mnt)
        rc = proc.wait(timeout=900)
        text = log.read_text()
        clean = rc == 2 and "No space left on device" in text and "Traceback" not in text
        filler.unlink()
        res = run_md(root, out)
        ok, how = _same(ref, out) if res.returncode == 0 else (False, res.stderr[-200:])
        return Fault("disk full during md_run (24 MB tmpfs)", f"exit {rc}", clean and ok,
                     f"clean error: {clean}; resumed: {how}")


def disk_full_trajectory(work: Path, ref: Path) -> Fault:
    """The disk of out_dir (a small tmpfs, as root) fills while the run goes, its checkpoints on
    another disk: the run finishes, then cannot write its trajectory. One line, exit 2, no crash;
    once there is room, the rerun writes it from the checkpoints, bit for bit."""
    with small_tmpfs(work / "small_out_disk", "24m") as mnt:
        if mnt is None:
            return Fault("disk full writing the trajectory", "needs root to mount a tmpfs", False, "not run")
        root, out = work / "full_traj", mnt / "out"
        root.mkdir(parents=True, exist_ok=True)
        proc = subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, f"out_dir={out}"],
                                cwd=root, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        wait_for_checkpoints(proc, root, out)
        filler = fill_disk(mnt)
        err = proc.communicate(timeout=900)[1]
        said = [line for line in err.splitlines() if line.strip() and not line.endswith(": started")]
        clean = proc.returncode == 2 and len(said) == 1 and "No space left on device writing the trajectory" in said[0]
        filler.unlink()
        again = run_md(root, out)
        ok, how = _same(ref, out) if again.returncode == 0 else (False, again.stderr[-200:])
        return Fault("disk full writing the trajectory (24 MB tmpfs)", f"exit {proc.returncode}", clean and ok,
                     f"one clean line: {clean}; rerun: {how}")


def faults(work: Path, n_kills: int, rng: np.random.Generator, *, bin_field_kills: int = 5,
           slow: bool = True) -> list[Fault]:
    ref = work / "reference" / "out"
    res = run_md(work / "reference", ref)
    if res.returncode != 0:
        raise RuntimeError(f"the reference run failed: {res.stderr[-500:]}")
    found = [random_kill(work, ref, rng, k, damage=(k % 3 == 2)) for k in range(n_kills)]
    found.append(concurrent(work, ref))
    found += mistyped_reruns(work, ref)
    found += kill_bin_fields(work, ref, rng, bin_field_kills)
    found.append(ctrl_c(work, ref, rng))
    if slow:
        found.append(dvc_repro_kill(work, ref))
        found.append(disk_full(work, ref))
        found.append(disk_full_trajectory(work, ref))
    return found
