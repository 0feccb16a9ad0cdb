"""The untracked folder ``.kinwave/`` of a project: its layout, its one lock helper, its run records.

Everything that varies from run to run, or that only one machine needs, lives there, never in an
output (neither git nor DVC tracks it)::

    .kinwave/runs/<stage>.json                   the last run of a stage (a RunRecord)
    .kinwave/runs/<stage>/<key>.json             the last run of each output set (one per sweep job)
    .kinwave/runs/<stage>/multirun-<key>.json    a whole Hydra multirun (a sweep's wall time)
    .kinwave/locks/<key>.lock                    the lock of an output folder a stage writes
    .kinwave/locks/index-<key>.lock              the lock of a catalogue index being rewritten
    .kinwave/checkpoints/<key>/...               the checkpoints of a long MD run (kinwave.md.resumable)
    .kinwave/stage_times.json, stage_times.md    each DVC stage's last wall time (scripts/stage_times.py)

A ``<key>`` is 16 hex digits of the SHA-256 of what it names (:func:`key`), so that a path of any
length names a file. A run record is written by the stage wrapper (kinwave.pipeline) and read by
the catalogue and scripts/stage_times.py, all through :class:`RunRecord` and :func:`read`.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from kinwave.io import safe_write

DIR = Path(".kinwave")
RUNS = DIR / "runs"
LOCKS = DIR / "locks"
CHECKPOINTS = DIR / "checkpoints"
STAGE_TIMES_JSON = DIR / "stage_times.json"
STAGE_TIMES_MD = DIR / "stage_times.md"


def key(text: str | os.PathLike[str]) -> str:
    """16 hex digits naming ``text`` (a path, a command line) as a file name of any length's."""
    return hashlib.sha256(str(text).encode()).hexdigest()[:16]


# --- layout -----------------------------------------------------------------------------------

def run_record_path(stage: str, root: Path) -> Path:
    """The record of a stage's last run: ``.kinwave/runs/<stage>.json``."""
    return root / RUNS / f"{stage}.json"


def output_set_record_path(stage: str, root: Path, paths: list[str]) -> Path:
    """The record of the last run of ``stage`` that wrote the outputs ``paths`` (any order)."""
    return root / RUNS / stage / f"{key(chr(0).join(sorted(paths)))}.json"


def multirun_record_path(stage: str, root: Path, argv: list[str]) -> Path:
    """The record of the last multirun of ``stage`` made with the arguments ``argv``."""
    return root / RUNS / stage / f"multirun-{key(chr(0).join(argv))}.json"


def checkpoints_dir(root: str | os.PathLike[str], out_dir: str | os.PathLike[str]) -> Path:
    """The folder of the checkpoints of the runs into ``out_dir``:
    ``.kinwave/checkpoints/<key of out_dir's absolute path>``."""
    return Path(root) / CHECKPOINTS / key(Path(out_dir).resolve())


# --- locks ------------------------------------------------------------------------------------

class OutputLockedError(RuntimeError):
    """Another run holds the lock on an output folder."""


@contextmanager
def _flock(path: Path, *, wait: bool, busy: Callable[[str], Exception] = RuntimeError) -> Iterator[None]:
    """Hold an exclusive lock on the lock file ``path``, naming this process in it. ``wait``: until
    the holder lets go; else raise ``busy(holder)`` at once, ``holder`` as the holder named itself."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a+") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX if wait else fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            raise busy(holder) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} ({' '.join(sys.argv[:1])})")
        fh.flush()
        yield


@contextmanager
def folder_lock(folder: Path, root: Path) -> Iterator[None]:
    """Hold the lock on the output folder ``folder``, or raise :class:`OutputLockedError` at once,
    naming the holder (the lock file is under ``.kinwave/locks``: nothing is added to the folder
    itself, which DVC may track)."""
    path = root / LOCKS / f"{key(folder.resolve())}.lock"

    def busy(holder: str) -> Exception:
        return OutputLockedError(f"output folder {folder} is being written by {holder}; wait for it to "
                                 f"finish or stop it (lock file {path})")

    with _flock(path, wait=False, busy=busy):
        yield


@contextmanager
def index_lock(index: Path, root: Path) -> Iterator[None]:
    """Hold the lock on the catalogue index ``index``, waiting for its holder: serialises a
    read-modify-write of the index."""
    with _flock(root / LOCKS / f"index-{key(index.resolve())}.lock", wait=True):
        yield


# --- run records ------------------------------------------------------------------------------

class RunRecordError(ValueError):
    """A file under ``.kinwave/runs`` that is not a run record (e.g. one of an older format)."""


@dataclass(frozen=True)
class RunRecord:
    """What varies between runs of a stage, beside the outputs it made, never in them.

    ``facts`` are the time it finished, the host and the commit (kinwave.io.provenance.run_facts);
    ``measured`` the stage's own run-dependent values (timings); ``outputs`` each output's
    ``{"path", "sha256", "id"}`` (paths relative to the project root), by which the catalogue
    joins a record to its entries. A multirun's record (``multirun``) has no outputs: its jobs
    have their own records."""

    stage: str
    argv: list[str]
    wall_s: float | None
    started: str | None = None
    facts: dict[str, Any] = field(default_factory=dict)
    measured: dict[str, Any] = field(default_factory=dict)
    outputs: list[dict[str, str]] = field(default_factory=list)
    multirun: bool = False

    def to_json(self) -> dict[str, Any]:
        wall = None if self.wall_s is None else round(self.wall_s, 3)
        if self.multirun:
            return {"stage": self.stage, "multirun": True, "started": self.started, **self.facts,
                    "wall_s": wall, "argv": self.argv}
        return {"stage": self.stage, "started": self.started, **self.facts, "wall_s": wall, "argv": self.argv,
                "measured": safe_write.nan_to_none(self.measured), "outputs": self.outputs}

    @classmethod
    def from_json(cls, obj: Any) -> RunRecord:
        """The record ``obj`` (parsed JSON) holds; :class:`RunRecordError` naming what is missing."""
        if not isinstance(obj, dict):
            raise RunRecordError("not a JSON object")
        if not isinstance(obj.get("stage"), str) or not isinstance(obj.get("argv"), list) or "wall_s" not in obj:
            raise RunRecordError("not a run record (needs 'stage', 'argv' and 'wall_s')")
        outputs = obj.get("outputs", [])
        if not obj.get("multirun") and not (isinstance(outputs, list) and all(
                isinstance(o, dict) and isinstance(o.get("path"), str) and isinstance(o.get("sha256"), str)
                for o in outputs)):
            raise RunRecordError("'outputs' is not a list of {path, sha256, id}")
        own = {"stage", "multirun", "started", "wall_s", "argv", "measured", "outputs"}
        return cls(stage=obj["stage"], argv=[str(a) for a in obj["argv"]], wall_s=obj["wall_s"],
                   started=obj.get("started"), facts={k: v for k, v in obj.items() if k not in own},
                   measured=obj.get("measured") or {}, outputs=[] if obj.get("multirun") else outputs,
                   multirun=bool(obj.get("multirun")))

    def shown(self) -> dict[str, Any]:
        """Every field but the outputs: what the catalogue shows beside an entry it made."""
        return {k: v for k, v in self.to_json().items() if k != "outputs"}


def write(record: RunRecord, root: Path) -> Path:
    """Write ``record`` where it belongs and return its path: a stage run's both as its stage's
    last run and as the last run of its output set, a multirun's by its arguments."""
    text = json.dumps(record.to_json(), indent=2) + "\n"
    if record.multirun:
        targets = [multirun_record_path(record.stage, root, record.argv)]
    else:
        targets = [output_set_record_path(record.stage, root, [o["path"] for o in record.outputs]),
                   run_record_path(record.stage, root)]
    for path in targets:
        path.parent.mkdir(parents=True, exist_ok=True)
        safe_write.write_text(path, text)
    return targets[-1]


def read(path: Path) -> RunRecord:
    """The run record in ``path``; :class:`RunRecordError` if it cannot be read as one."""
    try:
        obj = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise RunRecordError(f"{type(exc).__name__}: {exc}") from None
    return RunRecord.from_json(obj)


def read_all(folder: Path, skipped: Callable[[Path, RunRecordError], None]) -> list[tuple[Path, RunRecord]]:
    """Every run record under ``folder`` (a project's ``root / RUNS``), in path order, with its
    file; each file that is not one is passed to ``skipped`` with why, and left out."""
    found = []
    for path in sorted(folder.rglob("*.json")) if folder.is_dir() else []:
        try:
            found.append((path, read(path)))
        except RunRecordError as exc:
            skipped(path, exc)
    return found
