"""stages/md_run.py under faults: a finished run is replaced only by a finished run, a second run on
a live output folder stops at once, a kill (even one that left a damaged file) resumes from the last
good checkpoint, and a full disk is a clean error that loses nothing. Each resumed run ends bit for
bit as the uninterrupted one."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
from md_run_helpers import (
    assert_same_run,
    checkpoints,
    fill_disk,
    small_tmpfs,
    kill_after_checkpoints,
    run,
    start,
    wait_for_checkpoints,
)

from kinwave.io import catalog


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("reference")
    res = run(root, root / "out")
    assert res.returncode == 0, res.stderr
    return root / "out"


def _registered_ok(root: Path, path: Path) -> bool:
    entry = catalog.entry_for(path, root)
    return entry is not None and catalog.status(entry, root).state == "ok"


def test_a_bad_rerun_keeps_the_finished_run(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert run(tmp_path, out, "duration=0.5").returncode == 0
    files = [out / "trajectory.h5", out / "final_state.npz"]
    before = {p: catalog.sha256_of(p) for p in files}
    res = run(tmp_path, out, "duration=0.5", "integrator=rk4")
    assert res.returncode != 0
    assert "'integrator' = 'rk4'" in res.stderr and "verlet, gear5" in res.stderr
    assert "Traceback" not in res.stderr
    assert {p: catalog.sha256_of(p) for p in files} == before
    assert all(_registered_ok(tmp_path, p) for p in files)


def test_a_second_run_on_a_live_out_dir_stops_at_once_and_harms_nothing(tmp_path: Path, reference: Path) -> None:
    out = tmp_path / "out"
    first = start(tmp_path, out)
    deadline = time.monotonic() + 120
    while not checkpoints(tmp_path, out) and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert first.poll() is None, "the first run ended before the second one started"
    os.killpg(first.pid, signal.SIGSTOP)  # the first run holds its lock, however slow the second starts
    try:
        second = run(tmp_path, out)
    finally:
        os.killpg(first.pid, signal.SIGCONT)
    assert second.returncode != 0 and "is being written by" in second.stderr
    assert "Traceback" not in second.stderr
    assert first.wait(timeout=300) == 0
    assert_same_run(reference, out)


def test_a_kill_that_damaged_a_file_resumes_from_the_last_good_checkpoint(tmp_path: Path, reference: Path) -> None:
    out = tmp_path / "out"
    kill_after_checkpoints(start(tmp_path, out), tmp_path, out, n=2, extra_s=0.02)
    # What a kill inside a write leaves behind: the newest file holding frames cut short, and a
    # half-written temporary file.
    holding = checkpoints(tmp_path, out) + ([out / "trajectory.h5"] if (out / "trajectory.h5").exists() else [])
    newest = max(holding, key=lambda p: p.stat().st_mtime_ns)
    os.truncate(newest, newest.stat().st_size // 2)
    (newest.parent / f".{newest.name}.tmp-1").write_bytes(b"PK\x03\x04 half")
    res = run(tmp_path, out)
    assert res.returncode == 0, res.stderr
    assert "resuming from" in res.stdout + res.stderr
    assert_same_run(reference, out)
    assert not checkpoints(tmp_path, out)  # a finished run leaves no checkpoint behind


@pytest.fixture
def small_disk(tmp_path: Path):
    """A 24 MB tmpfs (root only; the run needs 12 MB), unmounted afterwards."""
    with small_tmpfs(tmp_path / "disk", "24m") as mnt:
        if mnt is None:
            pytest.skip("mounting a small tmpfs needs root and the right to mount")
        yield mnt


def test_a_full_disk_is_a_clean_error_and_loses_nothing(small_disk: Path, tmp_path: Path, reference: Path) -> None:
    root, log = small_disk / "project", tmp_path / "run.log"
    out = root / "out"
    proc = start(root, out, log=log)
    wait_for_checkpoints(proc, root, out)
    filler = fill_disk(small_disk)
    rc = proc.wait(timeout=300)
    text = log.read_text()
    assert rc != 0 and rc not in (-11, 139), text  # a clean exit, not a segfault
    assert "No space left on device" in text and "Traceback" not in text, text
    assert checkpoints(root, out)                   # what was done is kept
    filler.unlink()
    res = run(root, out)
    assert res.returncode == 0, res.stderr
    assert "resuming from" in res.stdout + res.stderr
    assert_same_run(reference, out)

    # a rerun into the full disk (started from another folder: Hydra's own logs need space too)
    # is refused before it writes anything; the finished run stays
    filler = fill_disk(small_disk)
    res = run(tmp_path / "elsewhere", out, "seed=4")
    assert res.returncode != 0 and "Traceback" not in res.stderr
    assert "of disk" in res.stderr or "No space left on device" in res.stderr, res.stderr
    filler.unlink()
    assert_same_run(reference, out)
