"""The untracked folder ``.kinwave/``: its locks (a second holder of an output folder is refused at
once, naming the first; a second writer of a catalogue index waits) and its run records (written and
read back as the same record; a file that is not one is named and skipped)."""

from __future__ import annotations

import json
import os
import threading

import pytest

from kinwave.io import kinwave_dir
from kinwave.io.kinwave_dir import OutputLockedError, RunRecord


def test_a_second_holder_of_an_output_folder_is_refused_naming_the_first(tmp_path):
    folder = tmp_path / "out"
    with kinwave_dir.folder_lock(folder, tmp_path):
        with pytest.raises(OutputLockedError, match=rf"output folder {folder} is being written by pid {os.getpid()} "):
            with kinwave_dir.folder_lock(folder, tmp_path):
                pass
        with kinwave_dir.folder_lock(tmp_path / "other", tmp_path):   # another folder: its own lock
            pass
    with kinwave_dir.folder_lock(folder, tmp_path):                    # released: free again
        pass
    assert not folder.exists()                                        # nothing added to the folder itself
    assert [p.parent for p in (tmp_path / ".kinwave" / "locks").iterdir()] == [tmp_path / ".kinwave" / "locks"] * 2


def test_a_second_writer_of_an_index_waits_for_the_first(tmp_path):
    index = tmp_path / "data" / "s.catalog.json"
    held, release, second_in = threading.Event(), threading.Event(), threading.Event()

    def first() -> None:
        with kinwave_dir.index_lock(index, tmp_path):
            held.set()
            release.wait(10)

    def second() -> None:
        with kinwave_dir.index_lock(index, tmp_path):
            second_in.set()

    a = threading.Thread(target=first)
    a.start()
    assert held.wait(10)
    b = threading.Thread(target=second)
    b.start()
    assert not second_in.wait(0.3)      # blocked while the first holds the lock, however long we look
    release.set()
    assert second_in.wait(10)           # and let in once it is released
    a.join(10)
    b.join(10)


def test_a_run_record_reads_back_as_written(tmp_path):
    rec = RunRecord(stage="s", argv=["seed=1"], wall_s=1.23456, started="2026-01-01T00:00:00+00:00",
                    facts={"finished": "2026-01-01T00:00:02+00:00", "host": "h", "git": {"commit": "c"}},
                    measured={"speed": float("nan")},
                    outputs=[{"path": "data/s/b.json", "sha256": "1" * 64, "id": "i"},
                             {"path": "data/s/a.json", "sha256": "2" * 64, "id": "j"}])
    latest = kinwave_dir.write(rec, tmp_path)
    assert latest == tmp_path / ".kinwave" / "runs" / "s.json"
    by_set = kinwave_dir.output_set_record_path("s", tmp_path, ["data/s/a.json", "data/s/b.json"])
    assert by_set.read_text() == latest.read_text()
    back = kinwave_dir.read(latest)
    assert back.wall_s == 1.235 and back.measured == {"speed": None}   # rounded, NaN as null
    assert back.facts == rec.facts and back.outputs == rec.outputs and back.argv == ["seed=1"]
    assert "outputs" not in back.shown() and back.shown()["host"] == "h"
    multi = kinwave_dir.write(RunRecord(stage="s", argv=["-m", "seed=1,2"], wall_s=9.0, multirun=True), tmp_path)
    assert multi.parent == tmp_path / ".kinwave" / "runs" / "s" and multi.name.startswith("multirun-")
    assert kinwave_dir.read(multi).multirun and "outputs" not in json.loads(multi.read_text())


def test_a_file_that_is_no_run_record_is_named_and_skipped(tmp_path):
    kinwave_dir.write(RunRecord(stage="s", argv=[], wall_s=1.0), tmp_path)
    runs = tmp_path / ".kinwave" / "runs"
    (runs / "old.json").write_text(json.dumps({"stage": "s", "argv": [], "wall_s": 1, "outputs": ["data/s/r.json"]}))
    (runs / "cut.json").write_text('{"stage": ')
    skipped: list[str] = []
    found = kinwave_dir.read_all(runs, lambda path, exc: skipped.append(f"{path.name}: {exc}"))
    assert [p.name for p, _ in found][-1] == "s.json" and len(found) == 2 and len(skipped) == 2   # as latest, as output set
    assert skipped[0].startswith("cut.json: JSONDecodeError") and skipped[1].startswith("old.json: 'outputs'")
    assert kinwave_dir.read_all(tmp_path / "nowhere", skipped.append) == []   # no records yet: none
