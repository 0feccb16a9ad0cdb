"""What a user sees when a run is stopped from outside: Ctrl-C, and a disk that fills while the
trajectory is written. Each ends in one line that says what happened and what is kept, never a
traceback or a crash, and the rerun it names resumes."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from md_run_helpers import SMALL, checkpoints, env, fill_disk, small_tmpfs, wait_for_checkpoints

from kinwave.md import h5md

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def small_disk(tmp_path: Path):
    """A 4 MB tmpfs (root only), unmounted afterwards."""
    with small_tmpfs(tmp_path / "disk", "4m") as mnt:
        if mnt is None:
            pytest.skip("mounting a small tmpfs needs root and the right to mount")
        yield mnt


# Writes frames into the small disk once it is full, as a child process: HDF5 alone reports a full
# disk as a RuntimeError, then crashes the interpreter at exit (exit -11) cleaning up the file.
_WRITER = """
import sys, numpy as np
from pathlib import Path
sys.path.insert(0, {tests!r})
from kinwave import md
from kinwave.md import h5md
from md_run_helpers import fill_disk
disk = Path({disk!r})
w = h5md.Writer.create(disk / "t.h5", n_particles=300, box=(1.0, 15.0), parameters={{}}, buffer_frames=100)
fill_disk(disk)
rng = np.random.default_rng(0)
try:
    for k in range(1000):
        w.append(md.State(rng.uniform(0, 1, (300, 2)), rng.normal(0, 10, (300, 2)), time=k * 5e-3, step=k))
except OSError as exc:
    w.abandon()
    print(f"{{type(exc).__name__}} errno {{exc.errno}}: {{exc}}")
"""


def test_a_full_disk_under_the_trajectory_writer_is_an_oserror_and_a_clean_exit(small_disk: Path) -> None:
    res = subprocess.run([sys.executable, "-c", _WRITER.format(tests=str(ROOT / "tests"), disk=str(small_disk))],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]        # not -11
    assert res.stdout.startswith("OSError errno 28: [Errno 28] No space left on device writing "), res.stdout
    assert "Traceback" not in res.stderr and "Exception ignored" not in res.stderr, res.stderr[-2000:]


def test_a_full_disk_while_md_run_writes_its_trajectory_is_one_line_and_resumes(small_disk: Path,
                                                                              tmp_path: Path) -> None:
    # the checkpoints live under the project folder (a large disk), the trajectory goes to the
    # small one, filled once the run has started: the run finishes, then its trajectory cannot be written
    root, out = tmp_path / "project", small_disk / "out"
    root.mkdir()
    cmd = [sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, "duration=4.0", f"out_dir={out}"]
    proc = subprocess.Popen(cmd, cwd=root, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_checkpoints(proc, root, out)
    filler = fill_disk(small_disk)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 2, err
    lines = [line for line in err.splitlines() if line.strip() and not line.endswith(": started")]
    assert len(lines) == 1 and "No space left on device writing the trajectory" in lines[0], err
    assert "checkpoints in" in lines[0] and "are kept" in lines[0]
    assert checkpoints(root, out) and not (out / "trajectory.h5").exists()
    filler.unlink()
    again = subprocess.run(cmd, cwd=root, env=env(), capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert h5md.load(out / "trajectory.h5").positions.shape[0] == 4 * 200 + 1  # 4 s of 5 ms frames


def test_ctrl_c_is_one_line_naming_where_what_is_kept_and_the_command_that_resumes(tmp_path: Path) -> None:
    out = tmp_path / "out"
    cmd = [sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, "duration=10.0", f"out_dir={out}"]
    # as at a terminal: a test run started in the background (`&`) would pass SIGINT on ignored
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_for_checkpoints(proc, tmp_path, out)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    lines = [line for line in err.splitlines() if line.strip() and not line.endswith(": started")]
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith("[kinwave] stage md_run interrupted (Ctrl-C) at t = ") and " s of 10 s simulated; " in line
    assert "the checkpoint at t = " in line and "is kept in" in line
    command = line.split("to resume, rerun: ", 1)[1]
    assert command == "python " + " ".join(cmd[1:])
    resumed = subprocess.run([sys.executable, *command.split()[1:]], cwd=tmp_path, env=env(), capture_output=True,
                             text=True, timeout=600)
    assert resumed.returncode == 0 and "resuming from" in resumed.stdout + resumed.stderr, resumed.stderr
    assert not np.isnan(h5md.load(out / "trajectory.h5").positions).any()
