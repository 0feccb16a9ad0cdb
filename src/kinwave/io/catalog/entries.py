"""The registered files: scanning every index (with the run records joined), finding one entry by
id or path, whether its file is intact, and serving its data after checking its hash."""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from kinwave.io.catalog.errors import CatalogError, CatalogWarning
from kinwave.io.catalog.index import INDEX_SUFFIX, flat_entry, indexes, parse_index, relative, root_of
from kinwave.io.catalog.records import run_records
from kinwave.io.catalog.terms import compare, flatten, parse_term, value_of
from kinwave.io.provenance import sha256_of


@dataclass(frozen=True)
class Status:
    """The state of a registered file: ``ok``, ``missing`` or ``changed``."""

    entry_id: str
    path: str
    state: str


@dataclass
class Scan:
    """What a scan of the catalogue found: entries (one per registered file), runs, damaged files."""

    entries: list[dict[str, Any]] = field(default_factory=list)
    runs: list[dict[str, Any]] = field(default_factory=list)
    damaged: list[tuple[str, str]] = field(default_factory=list)   # (file, why)


def scan(root: str | os.PathLike[str] | None = None) -> Scan:
    """Every index under ``root``'s ``data/`` and ``paper_figures/``; damaged files are listed in
    :attr:`Scan.damaged` (and warned about), never raised."""
    root_p = root_of(root)
    result = Scan()
    records = run_records(root_p)
    for index in indexes(root_p):
        try:
            obj = parse_index(index)
        except CatalogError as exc:
            result.damaged.append((relative(index, root_p), str(exc)))
            continue
        for run in obj["runs"]:
            entries = [flat_entry(root_p, index, obj["stage"], run, out) for out in run["outputs"]]
            for e in entries:
                if (e["path"], e["sha256"]) in records:
                    e["run"] = records[(e["path"], e["sha256"])]
            result.entries += entries
            result.runs.append({"stage": obj["stage"], "folder": relative(index.parent, root_p),
                                "index": index, **run, "entries": entries})
    for name, why in result.damaged:
        warnings.warn(f"skipped damaged catalogue file {name}: {why}", CatalogWarning, stacklevel=2)
    return result


def list_entries(root: str | os.PathLike[str] | None = None, stage: str | None = None,
                 where: dict[str, Any] | None = None, terms: Iterable[str] = ()) -> list[dict[str, Any]]:
    """All registered files under ``root``, optionally of one stage, with config values equal to
    ``where`` (dotted keys, ``{"rho0": 22.5}``; numbers compare as numbers) and meeting ``terms``
    (conditions as :func:`kinwave.io.catalog.search` takes them, on the config)."""
    conditions = [(k, "=", value_of(str(v))) for k, v in (where or {}).items()] + [parse_term(t) for t in terms]
    out = []
    for e in scan(root).entries:
        if stage is not None and e["stage"] != stage:
            continue
        flat = flatten(e.get("config", {}))
        if all(k in flat and compare(flat[k], op, v) for k, op, v in conditions):
            out.append(e)
    return out


def entry_for(path: str | os.PathLike[str], root: str | os.PathLike[str] | None = None, *,
              strict: bool = False) -> dict[str, Any] | None:
    """The entry registered for the file at ``path`` (as it was registered), or None. A damaged
    index of its folder is skipped with a warning, or, if ``strict`` and no intact one lists the
    file, raises CatalogError naming it (the file may be listed in what cannot be read)."""
    root_p = root_of(root)
    rel = relative(Path(path) if Path(path).is_absolute() else root_p / path, root_p)
    damaged = []
    for index in sorted(Path(root_p / rel).parent.glob("*" + INDEX_SUFFIX)):
        try:
            obj = parse_index(index)
        except CatalogError as exc:
            damaged.append((index, exc))
            continue
        for run in obj["runs"]:
            for out in run["outputs"]:
                if out["file"] == Path(rel).name:
                    return flat_entry(root_p, index, obj["stage"], run, out)
    if damaged and strict:
        raise CatalogError("; ".join(f"catalogue index {index} is damaged ({exc})" for index, exc in damaged))
    for index, exc in damaged:
        warnings.warn(f"skipped damaged catalogue file {index}: {exc}", CatalogWarning, stacklevel=2)
    return None


def copies(entry_id: str, root: str | os.PathLike[str] | None = None) -> list[dict[str, Any]]:
    """Every registered copy of the entry whose id starts with ``entry_id`` (a unique prefix is
    enough): copies of one output in several folders share an id, each with its own path."""
    root_p = root_of(root)
    hits = [e for e in scan(root_p).entries if e["id"].startswith(entry_id)]
    if not hits:
        raise CatalogError(f"no catalogue entry with id {entry_id!r} under {root_p.resolve()}")
    ids = sorted({e["id"] for e in hits})
    if len(ids) > 1:
        raise CatalogError(f"id prefix {entry_id!r} is ambiguous: {ids}")
    return hits


def find(entry_id: str, root: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """The entry whose id starts with ``entry_id``: of its :func:`copies`, the first one whose
    file is intact (else the first)."""
    root_p = root_of(root)
    hits = copies(entry_id, root_p)
    return next((e for e in hits if status(e, root_p).state == "ok"), hits[0])


def status(entry: dict[str, Any], root: str | os.PathLike[str] | None = None) -> Status:
    """Whether a registered file is present and unchanged."""
    p = root_of(root) / entry["path"]
    if not p.is_file():
        return Status(entry["id"], entry["path"], "missing")
    if sha256_of(p) != entry["sha256"]:
        return Status(entry["id"], entry["path"], "changed")
    return Status(entry["id"], entry["path"], "ok")


def _checked(entry: dict[str, Any], root: Path) -> Path:
    st = status(entry, root)
    if st.state == "missing":
        raise CatalogError(f"catalogue entry {entry['id']}: file {entry['path']} is missing")
    if st.state == "changed":
        raise CatalogError(
            f"catalogue entry {entry['id']}: file {entry['path']} has changed since it was "
            f"registered (sha256 no longer {entry['sha256'][:12]}...); rerun its stage "
            f"'{entry['stage']}' (dvc repro) to regenerate it"
        )
    return root / entry["path"]


def open(entry_id: str, root: str | os.PathLike[str] | None = None) -> Any:  # noqa: A001 - the catalogue's verb
    """The data of a catalogue entry, after checking its file and hash.

    HDF5 gives a read-only ``h5py.File``, CSV/Parquet a ``pandas.DataFrame``, JSON the decoded
    object, anything else the bytes.
    """
    root_p = root_of(root)
    entry = find(entry_id, root_p)
    p = _checked(entry, root_p)
    fmt = entry["schema"].get("format")
    if fmt == "hdf5":
        import h5py

        return h5py.File(p, "r")
    if fmt in ("csv", "parquet"):
        import pandas as pd

        return pd.read_csv(p) if fmt == "csv" else pd.read_parquet(p)
    if fmt == "json":
        return json.loads(p.read_text())
    return p.read_bytes()
