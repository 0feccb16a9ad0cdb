"""Running stages/md_run.py in a subprocess from a throwaway project root, as the fault tests do.

The stage runs with ``cwd`` = the given root (so its lock files, run records and checkpoints go
under ``root/.kinwave``, never into the repository) and this repository's sources first on
``PYTHONPATH``.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# A small tube (N = 60), 30 s simulated = 6e5 steps (~3 s of CPU: long enough for a second run to
# start while it runs), a checkpoint every 2 s.
SMALL = ["rho0=20", "tube.length=3.0", "duration=30.0", "checkpoint_interval=2.0", "progress=false", "seed=3"]


def env() -> dict[str, str]:
    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), e.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return e


def cmd(out: Path, *args: str, base: list[str] = SMALL, stage: str = "md_run") -> list[str]:
    return [sys.executable, str(ROOT / "stages" / f"{stage}.py"), *base, *args, f"out_dir={out}"]


def run(root: Path, out: Path, *args: str, base: list[str] = SMALL) -> subprocess.CompletedProcess[str]:
    root.mkdir(parents=True, exist_ok=True)
    return subprocess.run(cmd(out, *args, base=base), cwd=root, env=env(), capture_output=True, text=True,
                          timeout=600)


def start(root: Path, out: Path, *args: str, base: list[str] = SMALL,
          log: Path | None = None) -> subprocess.Popen[bytes]:
    """The stage started in a session of its own (so that its process group can be killed);
    its output goes to ``log`` if given."""
    root.mkdir(parents=True, exist_ok=True)
    sink = open(log, "wb") if log is not None else subprocess.DEVNULL  # noqa: SIM115 - the child owns it
    try:
        return subprocess.Popen(cmd(out, *args, base=base), cwd=root, env=env(), stdout=sink,
                                stderr=subprocess.STDOUT, start_new_session=True)
    finally:
        if log is not None:
            sink.close()


def checkpoints(root: Path, out: Path) -> list[Path]:
    """Every file a resumed run would start from: the checkpoints of the run (under the root's
    ``.kinwave/checkpoints``) or, as older versions kept it, ``out/checkpoint.npz``."""
    found = sorted((root / ".kinwave" / "checkpoints").rglob("segment-*.npz"))
    return found + ([out / "checkpoint.npz"] if (out / "checkpoint.npz").is_file() else [])


def wait_for_checkpoints(proc: subprocess.Popen[bytes], root: Path, out: Path, n: int = 1) -> None:
    """Return once the run has ``n`` checkpoints, has ended, or 120 s have passed."""
    deadline = time.monotonic() + 120
    while len(checkpoints(root, out)) < n and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)


def kill_after_checkpoints(proc: subprocess.Popen[bytes], root: Path, out: Path, n: int = 1,
                           extra_s: float = 0.0) -> None:
    """SIGKILL the run's whole process group once ``n`` checkpoints exist (plus ``extra_s`` s)."""
    wait_for_checkpoints(proc, root, out, n)
    time.sleep(extra_s)
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def final_arrays(out: Path) -> dict[str, np.ndarray]:
    """The end state and every frame of a finished run in ``out``."""
    import h5py

    with np.load(out / "final_state.npz") as z:
        arrays = {f"final/{k}": z[k].copy() for k in ("positions", "velocities", "history", "step", "time")}
    with h5py.File(out / "trajectory.h5") as fh:
        assert fh.attrs["complete"]
        for name in ("position", "velocity"):
            for ds in ("value", "step", "time"):
                key = f"particles/tube/{name}/{ds}"
                arrays[key] = fh[key][...]
    return arrays


def assert_same_run(a: Path, b: Path) -> None:
    """The two finished runs hold the same numbers, bit for bit."""
    fa, fb = final_arrays(a), final_arrays(b)
    assert fa.keys() == fb.keys()
    for key in fa:
        np.testing.assert_array_equal(fa[key], fb[key], err_msg=key)


@contextmanager
def small_tmpfs(folder: Path, size: str) -> Iterator[Path | None]:
    """A tmpfs of ``size`` (``"24m"``) mounted on ``folder`` (made if need be), unmounted
    afterwards; None where none can be mounted (not root, no ``mount``, not allowed)."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        yield None
        return
    folder.mkdir(parents=True, exist_ok=True)
    if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)]).returncode != 0:
        yield None
        return
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=False)


def fill_disk(folder: Path) -> Path:
    """Write a file into ``folder`` until its file system is full; the file's path."""
    filler = folder / "filler"
    with open(filler, "wb", buffering=0) as fh:  # unbuffered: nothing left to flush on close
        try:
            while True:
                fh.write(b"\0" * (1 << 16))
        except OSError:
            pass
    return filler
