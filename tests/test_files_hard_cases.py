"""Hard cases of files: truncated or corrupted HDF5, a registered file that changed, a stage killed
half-way. Each gives a clear error naming the file, and no partial output is taken for complete."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinwave.io import catalog
from kinwave.io.hdf5_check import HDF5FileError, check_hdf5
from kinwave.cli import main as cli_main


def write_field(path: Path) -> Path:
    """A small stage-like HDF5 output: a contiguous float array and a compressed chunked one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(7)
    with h5py.File(path, "w") as fh:
        d = fh.create_dataset("rho", data=rng.random((64, 15)))
        d.attrs["unit"] = "cm^-2"
        v = fh.create_dataset("fields/v", data=rng.normal(size=4000), chunks=(500,), compression="gzip")
        v.attrs["unit"] = "cm/s"
    return path


@pytest.fixture()
def h5(tmp_path):
    return write_field(tmp_path / "data" / "md_run" / "field.h5")


def test_whole_file_passes_with_its_shapes(h5):
    assert check_hdf5(h5) == {"rho": (64, 15), "fields/v": (4000,)}


def test_truncated_file_names_the_file_and_the_missing_bytes(h5):
    full = h5.read_bytes()
    h5.write_bytes(full[: len(full) // 2])
    with pytest.raises(HDF5FileError) as info:
        check_hdf5(h5)
    msg = str(info.value)
    assert str(h5) in msg and f"truncated: {len(full) // 2} of {len(full)} bytes present" in msg


@settings(max_examples=25, deadline=None)
@given(st.floats(0.0, 1.0, exclude_max=True))
def test_any_truncation_is_detected(tmp_path_factory, fraction):
    path = write_field(tmp_path_factory.mktemp("t") / "f.h5")
    full = path.read_bytes()
    path.write_bytes(full[: int(fraction * len(full))])
    with pytest.raises(HDF5FileError, match=re.escape(str(path))):
        check_hdf5(path)


@pytest.mark.parametrize("content, reason", [
    (b"", "empty file (0 bytes)"),
    (b"\x89HDF?" + bytes(300), "no HDF5 signature in its 305 bytes"),
])
def test_empty_or_foreign_file(tmp_path, content, reason):
    path = tmp_path / "x.h5"
    path.write_bytes(content)
    with pytest.raises(HDF5FileError, match=re.escape(reason)):
        check_hdf5(path)


def test_corrupted_chunk_names_the_dataset(h5):
    with h5py.File(h5, "r") as fh:
        info = fh["fields/v"].id.get_chunk_info(3)
    raw = bytearray(h5.read_bytes())
    for i in range(info.byte_offset, info.byte_offset + info.size):
        raw[i] ^= 0xFF  # the compressed bytes of chunk 3 become garbage: inflate fails
    h5.write_bytes(bytes(raw))
    with pytest.raises(HDF5FileError, match=re.escape(f"{h5}: dataset 'fields/v' cannot be read")):
        check_hdf5(h5)


def test_registered_file_that_changed_is_refused_even_where_hdf5_cannot_tell(h5, tmp_path):
    entry = catalog.register(h5, stage="md_run", config={"rho0": 22.5}, seed=0, root=tmp_path)
    # flip bytes inside the contiguous float array: HDF5 has no checksum there, the file still reads
    with h5py.File(h5, "r") as fh:
        offset = fh["rho"].id.get_offset()
    raw = bytearray(h5.read_bytes())
    raw[offset + 8 * 100: offset + 8 * 101] = np.float64(1e300).tobytes()
    h5.write_bytes(bytes(raw))
    assert check_hdf5(h5)["rho"] == (64, 15)  # structurally whole ...
    assert catalog.status(entry, tmp_path).state == "changed"  # ... but not what was registered
    with pytest.raises(catalog.CatalogError, match=rf"{entry['id']}: file data/md_run/field.h5 has changed"):
        catalog.open(entry["id"], tmp_path)


def test_registered_file_truncated_later_is_refused(h5, tmp_path, capsys):
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")  # verify looks for the repository root
    entry = catalog.register(h5, stage="md_run", config={}, seed=0, root=tmp_path)
    h5.write_bytes(h5.read_bytes()[:1000])
    with pytest.raises(catalog.CatalogError, match="has changed"):
        catalog.open(entry["id"], tmp_path)
    assert cli_main(["catalog", "--root", str(tmp_path), "verify"]) == 1
    assert "changed  data/md_run/field.h5" in capsys.readouterr().out


# A stage as the project writes them: outputs through atomic_path, registration at the very end.
# It signals when it is half-way through writing its HDF5 output, then waits to be killed.
STAGE = """\
import sys, time, pathlib
import h5py
from kinwave.io import safe_write, catalog
root = pathlib.Path(sys.argv[1]); out = root / "data" / "md_run"
summary = safe_write.write_json(out / "summary.json", {"run": sys.argv[2]})
with safe_write.atomic_path(out / "field.h5") as tmp:
    with h5py.File(tmp, "w") as fh:
        d = fh.create_dataset("rho", shape=(4000, 100), dtype="f8")
        d[:2000] = 1.0
        fh.flush()
        if sys.argv[2] == "killed":
            (root / "halfway").write_text("")
            time.sleep(120)
for p in (summary, out / "field.h5"):
    catalog.register(p, stage="md_run", config={"run": sys.argv[2]}, seed=0, root=root)
"""


def run_stage(root: Path, run: str, *, kill_halfway: bool) -> subprocess.Popen[bytes]:
    script = root / "stage.py"
    script.write_text(STAGE)
    proc = subprocess.Popen([sys.executable, str(script), str(root), run])
    if not kill_halfway:
        assert proc.wait(timeout=60) == 0
        return proc
    deadline = time.monotonic() + 60
    while not (root / "halfway").exists():
        assert proc.poll() is None, "stage exited before reaching the half-way point"
        assert time.monotonic() < deadline, "stage never reached the half-way point"
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    assert proc.wait(timeout=30) == -signal.SIGKILL
    return proc


def test_stage_killed_halfway_leaves_no_final_file_and_nothing_registered(tmp_path):
    proc = run_stage(tmp_path, "killed", kill_halfway=True)
    out = tmp_path / "data" / "md_run"
    assert not (out / "field.h5").exists()
    # the partial bytes stay under a temporary name only (.gitignore: *.tmp-*), never the final one
    assert [p.name for p in out.glob(".field.h5.tmp-*")] == [f".field.h5.tmp-{proc.pid}"]
    # summary.json was finished before the kill, but the run never registered it: not in the catalogue
    assert (out / "summary.json").exists()
    assert catalog.list_entries(tmp_path) == []


def test_rerun_killed_halfway_does_not_pass_for_the_complete_run_before_it(tmp_path, capsys):
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")  # verify looks for the repository root
    run_stage(tmp_path, "complete", kill_halfway=False)
    before = {e["path"]: e for e in catalog.list_entries(tmp_path)}
    assert sorted(before) == ["data/md_run/field.h5", "data/md_run/summary.json"]
    run_stage(tmp_path, "killed", kill_halfway=True)
    # the complete run's HDF5 file is untouched (the half-written one never replaced it) ...
    field = before["data/md_run/field.h5"]
    assert catalog.status(field, tmp_path).state == "ok"
    assert check_hdf5(tmp_path / field["path"]) == {"rho": (4000, 100)}
    # ... and the killed run's summary.json, written before the kill, does not match the
    # registered entry, so the catalogue refuses it instead of serving a mix of two runs
    summary = before["data/md_run/summary.json"]
    assert json.loads((tmp_path / summary["path"]).read_text()) == {"run": "killed"}
    with pytest.raises(catalog.CatalogError, match="summary.json has changed"):
        catalog.open(summary["id"], tmp_path)
    assert cli_main(["catalog", "--root", str(tmp_path), "verify"]) == 1
    assert "summary.json" in capsys.readouterr().out


def test_registering_a_truncated_file_is_refused_naming_it(h5, tmp_path):
    h5.write_bytes(h5.read_bytes()[:1000])
    with pytest.raises(catalog.CatalogError, match=re.escape(f"{h5}: not a readable HDF5 file: truncated")):
        catalog.register(h5, stage="md_run", config={}, seed=0, root=tmp_path)
    assert catalog.entry_for(h5, tmp_path) is None


def test_registering_a_file_with_a_corrupt_chunk_is_refused(h5, tmp_path):
    with h5py.File(h5, "r") as fh:
        info = fh["fields/v"].id.get_chunk_info(0)
    raw = bytearray(h5.read_bytes())
    raw[info.byte_offset: info.byte_offset + info.size] = bytes(info.size)
    h5.write_bytes(bytes(raw))
    try:
        catalog.register(h5, stage="md_run", config={}, seed=0, root=tmp_path)
    except catalog.CatalogError as exc:
        assert "dataset 'fields/v' cannot be read" in str(exc)
    else:
        raise AssertionError("a file with a corrupt chunk was registered")
