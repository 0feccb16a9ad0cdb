"""The data catalogue: every output a stage writes is registered in an index, and can be queried.

One index per stage and output folder, ``<folder>/<stage>.catalog.json``. Why not one file for the
whole repository: DVC gives every output to exactly one stage and deletes it before rerunning that
stage, and a sweep stage (``md_sweep``) runs as many Hydra jobs in as many folders; an index per
(stage, folder) is an output of the one DVC stage that writes the folder, so rerunning a stage
never touches another stage's entries, and two Hydra jobs in two folders never share a file. An
index holds the stage's runs in that folder::

    {"catalog": 1, "stage": "interfaces",
     "runs": [{"config": ..., "seed": ..., "inputs": {key: sha256}, "kinwave_version": ...,
               "environment": {"python": ..., "numpy": ..., ...},
               "outputs": [{"id", "file", "sha256", "schema"}, ...]}]}

It holds only what config, seed, code and data determine (:func:`kinwave.io.provenance.record`), and
file names relative to its own folder, so the same run in two folders or two clones writes the same
bytes. Time, host, commit and wall time are in the untracked run records (``.kinwave/runs/``,
written by the stage wrapper), which :func:`scan` reads back and joins to the entries they made.

Queries: :func:`search` gives a ``pandas.DataFrame``, one row per run, of its parameters and of the
result values read from its JSON and CSV outputs; :func:`open` serves a registered file after
checking its hash; :func:`status` says whether a file is ``ok``, ``missing`` or ``changed``. An
index that cannot be read is named, skipped and reported as damaged; the rest keeps answering.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import math
import os
import re
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from kinwave.io import provenance, safe_write
from kinwave.io.provenance import sha256_of

__all__ = [
    "INDEX_SUFFIX",
    "CatalogError",
    "CatalogWarning",
    "Scan",
    "Status",
    "entry_for",
    "find",
    "find_root",
    "list_entries",
    "open",
    "parse_term",
    "register",
    "register_run",
    "scan",
    "schema_of",
    "search",
    "sha256_of",
    "status",
]

INDEX_SUFFIX = ".catalog.json"
FORMAT = 1
SCAN_DIRS = ("data", "paper_figures")
RUN_RECORDS = Path(".kinwave") / "runs"
_LOCKS = Path(".kinwave") / "locks"


class CatalogError(RuntimeError):
    """A catalogue entry that cannot be served as registered, or a query that cannot be answered."""


class CatalogWarning(UserWarning):
    """A catalogue file was skipped (it is named in the message)."""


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


def find_root(start: str | os.PathLike[str] | None = None) -> Path:
    """The repository root: ``start`` (default: the current directory) or the nearest parent
    holding ``dvc.yaml``. Raises :class:`CatalogError` when there is none."""
    here = Path(start if start is not None else os.getcwd()).resolve()
    for folder in (here, *here.parents):
        if (folder / "dvc.yaml").is_file():
            return folder
    raise CatalogError(f"no dvc.yaml in {here} or any folder above it: run inside the kinwave repository "
                       f"or pass --root REPOSITORY")


def _root(root: str | os.PathLike[str] | None) -> Path:
    return find_root() if root is None else Path(root)


# --- what is registered ------------------------------------------------------------------------

def schema_of(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Datasets (HDF5), columns (CSV/Parquet), keys (JSON) with shapes, dtypes and units."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".h5", ".hdf5", ".h5md"):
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
            "rows": len(frame),
            "columns": {str(c): str(t) for c, t in frame.dtypes.items()},
        }
    if suffix == ".json":
        try:
            obj = json.loads(p.read_text())
        except ValueError as exc:
            raise CatalogError(f"cannot register {p}: not valid JSON ({exc})") from exc
        keys = sorted(obj) if isinstance(obj, dict) else []
        return {"format": "json", "keys": keys}
    return {"format": suffix.lstrip(".") or "binary", "bytes": p.stat().st_size}


def _entry_id(stage: str, name: str, digest: str) -> str:
    """12 hex digits naming a file's content as a stage's output: the same in any folder."""
    return hashlib.sha256(f"{stage}\0{name}\0{digest}".encode()).hexdigest()[:12]


@contextlib.contextmanager
def _index_lock(index: Path, root: Path) -> Iterator[None]:
    """Serialise read-modify-write of one index (kept under ``.kinwave/locks``, not in the folder,
    which DVC may track)."""
    key = hashlib.sha256(str(index.resolve()).encode()).hexdigest()[:16]
    lock = root / _LOCKS / f"index-{key}.lock"
    lock.parent.mkdir(parents=True, exist_ok=True)
    with lock.open("a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        yield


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
        with _index_lock(index, root_p):
            runs = _merge(_read_runs(index, stage), rec, outputs)
            safe_write.write_json(index, {"catalog": FORMAT, "stage": stage, "runs": runs})
        run = next(r for r in runs if _same_run(r, rec))
        entries += [_flat(root_p, index, stage, run, out) for out in outputs]
    return entries


def _read_runs(index: Path, stage: str) -> list[dict[str, Any]]:
    """The runs of an existing index; a damaged one is replaced (it could not be served anyway)."""
    if not index.is_file():
        return []
    try:
        return _parse_index(index, stage)["runs"]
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


# --- reading the catalogue ---------------------------------------------------------------------

def _parse_index(index: Path, stage: str | None = None) -> dict[str, Any]:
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


def _rel(path: Path, root: Path) -> str:
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return str(path.resolve())


def _flat(root: Path, index: Path, stage: str, run: dict[str, Any], out: dict[str, Any]) -> dict[str, Any]:
    """One registered file as an entry: its own fields, its run's provenance, paths from ``root``."""
    entry = {"id": out["id"], "path": _rel(index.parent / out["file"], root), "stage": stage,
             "sha256": out["sha256"], "schema": out.get("schema", {})}
    entry.update({k: v for k, v in run.items() if k != "outputs"})
    entry["index"] = _rel(index, root)
    return entry


def _indexes(root: Path) -> Iterator[Path]:
    for d in SCAN_DIRS:
        base = root / d
        if base.is_dir():
            yield from sorted(base.rglob("*" + INDEX_SUFFIX))


def _run_records(root: Path) -> dict[tuple[str, str], dict[str, Any]]:
    """``(path, sha256) -> run record`` from the untracked records of the stage wrapper. A record
    that cannot be read (e.g. one of an older format) is skipped with a warning: it only ever adds
    the time, host and commit of a run, so it never makes an entry damaged."""
    found: dict[tuple[str, str], dict[str, Any]] = {}
    base = root / RUN_RECORDS
    if not base.is_dir():
        return found
    for path in sorted(base.rglob("*.json")):
        try:
            rec = json.loads(path.read_text())
            if isinstance(rec, dict) and rec.get("multirun"):
                continue  # a whole sweep's wall time (kinwave.pipeline.multirun_record): its jobs have their own
            outputs = rec["outputs"]
            pairs = [(str(o["path"]), str(o["sha256"])) for o in outputs]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            warnings.warn(f"skipped run record {_rel(path, root)}: not readable ({type(exc).__name__}: {exc})",
                          CatalogWarning, stacklevel=3)
            continue
        facts = {k: v for k, v in rec.items() if k != "outputs"}
        for pair in pairs:
            if pair not in found or facts.get("finished", "") >= found[pair].get("finished", ""):
                found[pair] = facts
    return found


def scan(root: str | os.PathLike[str] | None = None) -> Scan:
    """Every index under ``root``'s ``data/`` and ``paper_figures/``; damaged files are listed in
    :attr:`Scan.damaged` (and warned about), never raised."""
    root_p = _root(root)
    result = Scan()
    records = _run_records(root_p)
    for index in _indexes(root_p):
        try:
            obj = _parse_index(index)
        except CatalogError as exc:
            result.damaged.append((_rel(index, root_p), str(exc)))
            continue
        for run in obj["runs"]:
            entries = [_flat(root_p, index, obj["stage"], run, out) for out in run["outputs"]]
            for e in entries:
                if (e["path"], e["sha256"]) in records:
                    e["run"] = records[(e["path"], e["sha256"])]
            result.entries += entries
            result.runs.append({"stage": obj["stage"], "folder": _rel(index.parent, root_p),
                                "index": index, **run, "entries": entries})
    for name, why in result.damaged:
        warnings.warn(f"skipped damaged catalogue file {name}: {why}", CatalogWarning, stacklevel=2)
    return result


def list_entries(root: str | os.PathLike[str] | None = None, stage: str | None = None,
                 where: dict[str, Any] | None = None, terms: Iterable[str] = ()) -> list[dict[str, Any]]:
    """All registered files under ``root``, optionally of one stage, with config values equal to
    ``where`` (dotted keys, ``{"rho0": 22.5}``; numbers compare as numbers) and meeting ``terms``
    (conditions as :func:`search` takes them, on the config)."""
    conditions = [(k, "=", _value(str(v))) for k, v in (where or {}).items()] + [parse_term(t) for t in terms]
    out = []
    for e in scan(root).entries:
        if stage is not None and e["stage"] != stage:
            continue
        flat = _flatten(e.get("config", {}))
        if all(k in flat and _compare(flat[k], op, v) for k, op, v in conditions):
            out.append(e)
    return out


def entry_for(path: str | os.PathLike[str], root: str | os.PathLike[str] | None = None, *,
              strict: bool = False) -> dict[str, Any] | None:
    """The entry registered for the file at ``path`` (as it was registered), or None. A damaged
    index of its folder is skipped with a warning, or, if ``strict`` and no intact one lists the
    file, raises CatalogError naming it (the file may be listed in what cannot be read)."""
    root_p = _root(root)
    rel = _rel(Path(path) if Path(path).is_absolute() else root_p / path, root_p)
    damaged = []
    for index in sorted(Path(root_p / rel).parent.glob("*" + INDEX_SUFFIX)):
        try:
            obj = _parse_index(index)
        except CatalogError as exc:
            damaged.append((index, exc))
            continue
        for run in obj["runs"]:
            for out in run["outputs"]:
                if out["file"] == Path(rel).name:
                    return _flat(root_p, index, obj["stage"], run, out)
    if damaged and strict:
        raise CatalogError("; ".join(f"catalogue index {index} is damaged ({exc})" for index, exc in damaged))
    for index, exc in damaged:
        warnings.warn(f"skipped damaged catalogue file {index}: {exc}", CatalogWarning, stacklevel=2)
    return None


def copies(entry_id: str, root: str | os.PathLike[str] | None = None) -> list[dict[str, Any]]:
    """Every registered copy of the entry whose id starts with ``entry_id`` (a unique prefix is
    enough): copies of one output in several folders share an id, each with its own path."""
    root_p = _root(root)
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
    root_p = _root(root)
    hits = copies(entry_id, root_p)
    return next((e for e in hits if status(e, root_p).state == "ok"), hits[0])


def status(entry: dict[str, Any], root: str | os.PathLike[str] | None = None) -> Status:
    """Whether a registered file is present and unchanged."""
    p = _root(root) / entry["path"]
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
    root_p = _root(root)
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


# --- questions across runs ---------------------------------------------------------------------

_TERM = re.compile(r"^\s*([^\s<>=!]+)\s*(<=|>=|==|!=|=|<|>|\s+in\s+)\s*(.*?)\s*$")
OPERATORS = ("=", "==", "!=", "<", "<=", ">", ">=", "in")


def _value(text: str) -> Any:
    """A query value: a number, true/false, null, or the text itself."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("null", "none"):
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_term(term: str) -> tuple[str, str, Any]:
    """``'n0>1000'`` -> ``('n0', '>', 1000)``; ``'seed in 0,1,2'`` -> ``('seed', 'in', [0, 1, 2])``."""
    m = _TERM.match(term)
    if not m or not m.group(3):
        raise CatalogError(f"cannot read the condition {term!r}: write KEY OP VALUE with OP one of "
                           f"{' '.join(OPERATORS)} (e.g. 'n0>1000', 'seed in 0,1,2', stage=interfaces)")
    key, op, text = m.group(1), m.group(2).strip(), m.group(3)
    if op == "in":
        items = text.strip("[]() ").split(",")
        return key, op, [_value(t.strip()) for t in items if t.strip()]
    if op in ("<", "<=", ">", ">=") and not _is_number(_value(text)):
        raise CatalogError(f"condition {term!r}: {op} needs a number, got {text!r}")
    return key, "=" if op == "==" else op, _value(text)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _compare(have: Any, op: str, want: Any) -> bool:
    if op == "in":
        return any(_compare(have, "=", w) for w in want)
    if _is_number(have) and _is_number(want):
        if isinstance(have, float) and math.isnan(have):
            return False
        a, b = float(have), float(want)
        return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]
    if op == "=":
        return have == want or (have is not None and want is not None and str(have) == str(want))
    if op == "!=":
        return not _compare(have, "=", want)
    return False  # an order comparison with a value that is not a number


def _flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    """Scalars of a nested dict under dotted keys (lists and empty dicts are left out)."""
    out: dict[str, Any] = {}
    if isinstance(node, dict):
        for k, v in node.items():
            out.update(_flatten(v, f"{prefix}{k}."))
    elif not isinstance(node, list) and prefix:
        out[prefix[:-1]] = node
    return out


def _results(run: dict[str, Any], root: Path, taken: set[str]) -> tuple[dict[str, Any], list[dict[str, Any]], str]:
    """``(values, table rows, status)`` read from a run's JSON and CSV outputs: the scalars of
    every JSON file and one-row CSV, and the rows of its multi-row CSVs (a column ``table`` names
    the file). A value whose name is ``taken`` (by the config) or already read is named
    ``<file stem>.<key>``. A file that is missing or changed is not read; the status says so."""
    values: dict[str, Any] = {}
    rows: list[dict[str, Any]] = []
    state = "ok"
    for e in run["entries"]:
        fmt = e.get("schema", {}).get("format")
        if fmt not in ("json", "csv"):
            continue
        st = status(e, root).state
        if st != "ok":
            state = st
            continue
        p = root / e["path"]
        stem = Path(e["path"]).stem
        if fmt == "json":
            found = _flatten(json.loads(p.read_text()))
        else:
            import pandas as pd

            frame = pd.read_csv(p)
            if len(frame) != 1:
                rows += [{"table": Path(e["path"]).name, **r} for r in frame.to_dict("records")]
                continue
            found = frame.iloc[0].to_dict()
        for k, v in found.items():
            values[f"{stem}.{k}" if k in values or k in taken else k] = v
    return values, rows, state


def search(*terms: str, root: str | os.PathLike[str] | None = None, columns: Iterable[str] | None = None,
           **equal: Any) -> Any:
    """Runs matching every condition, as a ``pandas.DataFrame``: one row per run (per row of a
    multi-row CSV output), with columns ``stage``, ``folder``, ``seed``, ``status``, ``ids``, the
    config (dotted keys: ``n0``, ``count.seeds``), the result values of its JSON/CSV outputs
    (``slope``, ``m0``; a name the config already uses gets the file's stem: ``interfaces.seed``)
    and, where its run record is present, ``run.finished``, ``run.wall_s``, ``run.host``, ``run.commit``
    and the stage's run-dependent values (``run.<key>``, e.g. timings).

    ``terms`` are conditions ``KEY OP VALUE`` with OP ``= == != < <= > >= in``
    (``search("n0>1000", "seed in 0,1", stage="interfaces")``); keyword arguments are equalities.
    A key no run has, or a column not in the result, raises :class:`CatalogError`.
    """
    import pandas as pd

    conditions = [parse_term(t) for t in terms] + [(k, "=", v) for k, v in equal.items()]
    root_p = _root(root)
    found = scan(root_p)
    stage_terms = [c for c in conditions if c[0] == "stage"]
    rows = []
    for run in found.runs:
        if not all(_compare(run["stage"], op, v) for _, op, v in stage_terms):
            continue
        base: dict[str, Any] = {"stage": run["stage"], "folder": run["folder"], "seed": run.get("seed")}
        base.update(_flatten(run["config"]))
        values, table_rows, state = _results(run, root_p, set(base))
        base.update(values)
        base["status"] = state
        base["ids"] = " ".join(e["id"] for e in run["entries"])
        facts = next((e["run"] for e in run["entries"] if "run" in e), None)
        if facts:
            base.update({"run.finished": facts.get("finished"), "run.wall_s": facts.get("wall_s"),
                         "run.host": facts.get("host"), "run.commit": (facts.get("git") or {}).get("commit")})
            base.update({f"run.{k}": v for k, v in _flatten(facts.get("measured") or {}).items()})
        rows += [{**base, **r} for r in table_rows] if table_rows else [base]
    frame = pd.DataFrame(rows)
    for key, op, want in conditions:
        if key == "stage":
            continue
        if frame.empty:
            break
        if key not in frame.columns:
            raise CatalogError(f"no run{' of ' + _stages(stage_terms) if stage_terms else ''} has a key "
                               f"{key!r}; keys: {', '.join(sorted(map(str, frame.columns))[:60]) or 'none'}")
        keep = [_compare(_scalar(v), op, want) for v in frame[key]]
        frame = frame[keep]
    if columns is not None and not frame.empty:
        columns = list(columns)
        missing = [c for c in columns if c not in frame.columns]
        if missing:
            raise CatalogError(f"no column {', '.join(map(repr, missing))} in the result; columns: "
                               f"{', '.join(sorted(map(str, frame.columns)))}")
        frame = frame[columns]
    return frame.reset_index(drop=True)


def _stages(stage_terms: list[tuple[str, str, Any]]) -> str:
    return " and ".join(f"stage {op} {v}" for _, op, v in stage_terms)


def _scalar(v: Any) -> Any:
    """A DataFrame cell as a plain Python value (numpy scalars, pandas NA as None)."""
    if hasattr(v, "item"):
        v = v.item()
    try:
        import pandas as pd

        if pd.isna(v):
            return None
    except (TypeError, ValueError):
        pass
    return v
