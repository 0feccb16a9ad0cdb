"""The data catalogue: every output a stage writes is registered here.

Each output ``X`` gets a sidecar ``X.catalog.json`` written beside it (so a DVC stage owns the
catalogue entries of its own outputs, and no two stages write one shared file). An entry holds

    id, path, stage, config (resolved), seed, git commit, sha256 of the content,
    schema (datasets / columns, shapes, dtypes, units), created, kinwave version.

``list_entries`` scans ``data/`` and ``paper_figures/`` for sidecars; ``open`` returns the data
after checking that the file exists and still has the registered hash. A missing file or a
changed hash raises :class:`CatalogError`, never silently serves the data.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kinwave.io import provenance, safe_write

SIDECAR_SUFFIX = ".catalog.json"
SCAN_DIRS = ("data", "paper_figures")


class CatalogError(RuntimeError):
    """A catalogue entry that cannot be served as registered."""


@dataclass(frozen=True)
class Status:
    """The state of a registered file: ``ok``, ``missing`` or ``changed``."""

    entry_id: str
    path: str
    state: str


def sha256_of(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def schema_of(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Datasets (HDF5), columns (CSV/Parquet), keys (JSON) with shapes, dtypes and units."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".h5", ".hdf5"):
        import h5py

        from kinwave.io.hdf5_check import HDF5FileError, check_hdf5

        try:
            check_hdf5(p)  # reads every dataset: a truncated or corrupted file fails here, named
        except HDF5FileError as exc:
            raise CatalogError(str(exc)) from exc
        datasets: dict[str, Any] = {}
        with h5py.File(p, "r") as fh:
            def visit(name: str, obj: Any) -> None:
                if isinstance(obj, h5py.Dataset):
                    unit = obj.attrs.get("unit", obj.attrs.get("units", ""))
                    datasets[name] = {
                        "shape": list(obj.shape),
                        "dtype": str(obj.dtype),
                        "unit": unit.decode() if isinstance(unit, bytes) else str(unit),
                    }
            fh.visititems(visit)
        return {"format": "hdf5", "datasets": datasets}
    if suffix in (".csv", ".parquet"):
        import pandas as pd

        frame = pd.read_csv(p) if suffix == ".csv" else pd.read_parquet(p)
        return {
            "format": suffix[1:],
            "rows": int(len(frame)),
            "columns": {c: str(t) for c, t in frame.dtypes.items()},
        }
    if suffix == ".json":
        obj = json.loads(p.read_text())
        keys = sorted(obj) if isinstance(obj, dict) else []
        return {"format": "json", "keys": keys}
    return {"format": suffix.lstrip(".") or "binary", "bytes": p.stat().st_size}


def _relative(path: Path, root: Path) -> str:
    try:
        return str(path.resolve().relative_to(root.resolve()))
    except ValueError:
        return str(path.resolve())


def register(
    path: str | os.PathLike[str],
    *,
    stage: str,
    config: dict[str, Any],
    seed: int | None = None,
    root: str | os.PathLike[str] = ".",
) -> dict[str, Any]:
    """Register a finished output; writes ``path + '.catalog.json'`` atomically and returns it."""
    p = Path(path)
    if not p.is_file():
        raise CatalogError(f"cannot register {p}: no such file")
    root_p = Path(root)
    digest = sha256_of(p)
    rel = _relative(p, root_p)
    entry = {
        "id": hashlib.sha256(f"{rel}\0{digest}".encode()).hexdigest()[:12],
        "path": rel,
        "sha256": digest,
        "schema": schema_of(p),
        **provenance.record(config, seed, stage, root_p),
    }
    safe_write.write_json(p.with_name(p.name + SIDECAR_SUFFIX), entry)
    return entry


def _sidecars(root: Path) -> Iterable[Path]:
    for d in SCAN_DIRS:
        base = root / d
        if base.is_dir():
            yield from sorted(base.rglob("*" + SIDECAR_SUFFIX))


def list_entries(root: str | os.PathLike[str] = ".", stage: str | None = None,
                 where: dict[str, str] | None = None) -> list[dict[str, Any]]:
    """All catalogue entries under ``root``, optionally filtered by stage and config values.

    ``where`` maps dotted config keys to values compared as strings (``{"rho0": "22.5"}``).
    """
    out = []
    for side in _sidecars(Path(root)):
        entry = json.loads(side.read_text())
        if stage is not None and entry.get("stage") != stage:
            continue
        if where and not all(_matches(entry.get("config", {}), k, v) for k, v in where.items()):
            continue
        out.append(entry)
    return out


def _matches(config: dict[str, Any], dotted: str, wanted: str) -> bool:
    """Whether the config value at ``dotted`` equals ``wanted`` (numerically when both are numbers)."""
    node: Any = config
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    if isinstance(node, (int, float)) and not isinstance(node, bool):
        try:
            return float(node) == float(wanted)
        except ValueError:
            return False
    return str(node) == wanted


def find(entry_id: str, root: str | os.PathLike[str] = ".") -> dict[str, Any]:
    """The entry whose id starts with ``entry_id`` (a unique prefix is enough)."""
    hits = [e for e in list_entries(root) if e["id"].startswith(entry_id)]
    if not hits:
        raise CatalogError(f"no catalogue entry with id {entry_id!r} under {Path(root).resolve()}")
    if len(hits) > 1:
        raise CatalogError(f"id prefix {entry_id!r} is ambiguous: {[e['id'] for e in hits]}")
    return hits[0]


def status(entry: dict[str, Any], root: str | os.PathLike[str] = ".") -> Status:
    """Whether a registered file is present and unchanged."""
    p = Path(root) / entry["path"]
    if not p.is_file():
        return Status(entry["id"], entry["path"], "missing")
    if sha256_of(p) != entry["sha256"]:
        return Status(entry["id"], entry["path"], "changed")
    return Status(entry["id"], entry["path"], "ok")


def open(entry_id: str, root: str | os.PathLike[str] = ".") -> Any:  # noqa: A001 - the catalogue's verb
    """The data of a catalogue entry, after checking its file and hash.

    HDF5 gives a read-only ``h5py.File``, CSV/Parquet a ``pandas.DataFrame``, JSON the decoded
    object, anything else the bytes.
    """
    entry = find(entry_id, root)
    st = status(entry, root)
    if st.state == "missing":
        raise CatalogError(f"catalogue entry {entry['id']}: file {entry['path']} is missing")
    if st.state == "changed":
        raise CatalogError(
            f"catalogue entry {entry['id']}: file {entry['path']} has changed since it was "
            f"registered (sha256 no longer {entry['sha256'][:12]}...); rerun its stage "
            f"'{entry['stage']}' (dvc repro) to regenerate it"
        )
    p = Path(root) / entry["path"]
    fmt = entry["schema"].get("format")
    if fmt == "hdf5":
        import h5py

        return h5py.File(p, "r")
    if fmt == "csv":
        import pandas as pd

        return pd.read_csv(p)
    if fmt == "parquet":
        import pandas as pd

        return pd.read_parquet(p)
    if fmt == "json":
        return json.loads(p.read_text())
    return p.read_bytes()
