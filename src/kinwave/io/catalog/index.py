"""The index files: one per stage and output folder, ``<folder>/<stage>.catalog.json``, written
when a stage registers its finished outputs and read back, checked, by everything that queries.

An index holds the stage's runs in that folder::

    {"catalog": 1, "stage": "interfaces",
     "runs": [{"config": ..., "seed": ..., "inputs": {key: sha256}, "kinwave_version": ...,
               "environment": {"python": ..., "numpy": ..., ...},
               "outputs": [{"id", "file", "sha256", "schema"}, ...]}]}

It holds only what config, seed, code and data determine (:func:`kinwave.io.provenance.record`),
and file names relative to its own folder, so the same run in two folders or two clones writes the
same bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from kinwave.io import kinwave_dir, provenance, safe_write
from kinwave.io.catalog.errors import CatalogError, CatalogWarning
from kinwave.io.catalog.schema import schema_of
from kinwave.io.provenance import sha256_of

INDEX_SUFFIX = ".catalog.json"
FORMAT = 1
SCAN_DIRS = ("data", "paper_figures")
PYTHON_ROOT_ADVICE = "pass root=REPOSITORY"


def find_root(start: str | os.PathLike[str] | None = None, *, advice: str = PYTHON_ROOT_ADVICE) -> Path:
    """The repository root: ``start`` (default: the current directory) or the nearest parent
    holding ``dvc.yaml``. Raises :class:`CatalogError` when there is none; its message ends with
    ``advice``, how the caller names another root (the Python API's ``root=``, the command's
    ``--root``)."""
    here = Path(start if start is not None else os.getcwd()).resolve()
    for folder in (here, *here.parents):
        if (folder / "dvc.yaml").is_file():
            return folder
    raise CatalogError(f"no dvc.yaml in {here} or any folder above it: run inside the kinwave repository "
                       f"or {advice}")


def root_of(root: str | os.PathLike[str] | None) -> Path:
    """``root`` as given, or the repository around the current directory."""
    return find_root() if root is None else Path(root)


def _entry_id(stage: str, name: str, digest: str) -> str:
    """12 hex digits naming a file's content as a stage's output: the same in any folder."""
    return hashlib.sha256(f"{stage}\0{name}\0{digest}".encode()).hexdigest()[:12]


def register(path: str | os.PathLike[str], *, stage: str, config: dict[str, Any], seed: int | None = None,
             root: str | os.PathLike[str] = ".") -> dict[str, Any]:
    """Register one finished output (see :func:`register_run`); returns its entry."""
    return register_run([path], stage=stage, config=config, seed=seed, root=root)[0]


def register_run(paths: Iterable[str | os.PathLike[str]], *, stage: str, config: dict[str, Any],
                 seed: int | None = None, root: str | os.PathLike[str] = ".") -> list[dict[str, Any]]:
    """Register the finished outputs of one run in the index of each folder they are in.

    An earlier entry for the same file is replaced; a run with the same provenance in the same
    folder gains the new outputs. Every file is checked (HDF5 read whole, JSON parsed) before any
    index is written; a file that fails raises :class:`CatalogError` and nothing is registered.
    """
    root_p = Path(root)
    rec = provenance.record(config, seed, stage, root_p)
    by_folder: dict[Path, list[dict[str, Any]]] = {}
    for raw in paths:
        p = Path(raw)
        if not p.is_file():
            raise CatalogError(f"cannot register {p}: no such file")
        digest = sha256_of(p)
        out = {"id": _entry_id(stage, p.name, digest), "file": p.name, "sha256": digest, "schema": schema_of(p)}
        by_folder.setdefault(p.parent, []).append(out)
    entries = []
    for folder, outputs in by_folder.items():
        index = folder / f"{stage}{INDEX_SUFFIX}"
        with kinwave_dir.index_lock(index, root_p):
            runs = _merge(_read_runs(index, stage), rec, outputs)
            safe_write.write_json(index, {"catalog": FORMAT, "stage": stage, "runs": runs})
        run = next(r for r in runs if _same_run(r, rec))
        entries += [flat_entry(root_p, index, stage, run, out) for out in outputs]
    return entries


def _read_runs(index: Path, stage: str) -> list[dict[str, Any]]:
    """The runs of an existing index; a damaged one is replaced (it could not be served anyway)."""
    if not index.is_file():
        return []
    try:
        return parse_index(index, stage)["runs"]
    except CatalogError as exc:
        warnings.warn(f"replacing damaged catalogue file {index}: {exc}", CatalogWarning, stacklevel=3)
        return []


def _same_run(run: dict[str, Any], rec: dict[str, Any]) -> bool:
    return all(run.get(k) == _plain(v) for k, v in rec.items() if k != "stage")


def _plain(obj: Any) -> Any:
    """``obj`` as it reads back from JSON (tuples become lists, NaN null)."""
    return json.loads(json.dumps(safe_write.nan_to_none(obj)))


def _merge(runs: list[dict[str, Any]], rec: dict[str, Any], outputs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    names = {o["file"] for o in outputs}
    kept = []
    for run in runs:
        run = {**run, "outputs": [o for o in run["outputs"] if o["file"] not in names]}
        if run["outputs"]:
            kept.append(run)
    for run in kept:
        if _same_run(run, rec):
            run["outputs"] = sorted(run["outputs"] + outputs, key=lambda o: o["file"])
            return kept
    new = {k: _plain(v) for k, v in rec.items() if k != "stage"}
    return [*kept, {**new, "outputs": sorted(outputs, key=lambda o: o["file"])}]


def parse_index(index: Path, stage: str | None = None) -> dict[str, Any]:
    """An index file, checked; :class:`CatalogError` says what is wrong with it."""
    try:
        obj = json.loads(index.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise CatalogError(f"not readable JSON ({exc})") from None
    if not (isinstance(obj, dict) and obj.get("catalog") == FORMAT and isinstance(obj.get("stage"), str)
            and isinstance(obj.get("runs"), list)):
        raise CatalogError(f"not a catalogue index (format {FORMAT}: keys catalog, stage, runs)")
    if stage is not None and obj["stage"] != stage:
        raise CatalogError(f"index of stage {obj['stage']!r}, expected {stage!r}")
    for i, run in enumerate(obj["runs"]):
        if not (isinstance(run, dict) and isinstance(run.get("config"), dict)
                and isinstance(run.get("outputs"), list)):
            raise CatalogError(f"run {i} has no config or outputs")
        for out in run["outputs"]:
            if not (isinstance(out, dict) and all(isinstance(out.get(k), str) for k in ("id", "file", "sha256"))
                    and "/" not in out["file"] and out["file"] not in (".", "..")):
                raise CatalogError(f"run {i} has an output without id, file (a name in its folder) and sha256")
    return obj


def relative(path: Path, root: Path) -> str:
    """``path`` from ``root`` (POSIX), or absolute if it is not under ``root``."""
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return str(path.resolve())


def flat_entry(root: Path, index: Path, stage: str, run: dict[str, Any], out: dict[str, Any]) -> dict[str, Any]:
    """One registered file as an entry: its own fields, its run's provenance, paths from ``root``."""
    entry = {"id": out["id"], "path": relative(index.parent / out["file"], root), "stage": stage,
             "sha256": out["sha256"], "schema": out.get("schema", {})}
    entry.update({k: v for k, v in run.items() if k != "outputs"})
    entry["index"] = relative(index, root)
    return entry


def indexes(root: Path) -> Iterator[Path]:
    """Every index file under ``root``'s ``data/`` and ``paper_figures/``, in a fixed order."""
    for d in SCAN_DIRS:
        base = root / d
        if base.is_dir():
            yield from sorted(base.rglob("*" + INDEX_SUFFIX))
