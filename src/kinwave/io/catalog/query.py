"""Questions across runs: :func:`search` gives one row per registered file, as intake-esm's
datastores have, with its run's parameters and result values, filtered by conditions
(:mod:`kinwave.io.catalog.terms`), and by default only the columns a user reads first."""

from __future__ import annotations

import difflib
import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from kinwave.io.catalog.entries import scan, status
from kinwave.io.catalog.errors import CatalogError
from kinwave.io.catalog.index import root_of
from kinwave.io.catalog.records import record_columns
from kinwave.io.catalog.terms import compare, flatten, parse_term, scalar

# Each row's own columns (the file), first in the table; the default columns end with these.
FILE_COLUMNS = ("path", "format", "id", "status")
# A group of more keys than this under one first dotted segment is named as ``segment.*`` in errors.
KEYS_SHOWN_PER_GROUP = 10


@dataclass
class Matches:
    """The files that meet the conditions, with every column (``frame``), the names of the columns
    that are parameters (config keys and ``seed``) and the keys of the conditions."""

    frame: Any
    parameters: set[str] = field(default_factory=set)
    asked: list[str] = field(default_factory=list)
    known: set[str] = field(default_factory=set)

    def columns(self, columns: Iterable[str] | None = None, all_columns: bool = False) -> list[str]:
        """``columns`` if given (each checked), every column if ``all_columns``, else the default:
        ``stage``, the keys of the conditions, the parameters whose values differ between the
        matching runs of one stage, then ``path``, ``format``, ``id`` and ``status``."""
        if columns is not None and all_columns:
            raise CatalogError("pass columns or all_columns, not both")
        if all_columns:
            return list(self.frame.columns)
        if columns is not None:
            chosen = list(columns)
            missing = [c for c in chosen if c not in self.known]
            if missing:
                raise CatalogError(f"no column {', '.join(map(repr, missing))} in the result"
                                   f"{_close(missing[0], self.known)}; columns: {key_list(self.known)}")
            return chosen
        differ = _differing(self.frame, [c for c in self.frame.columns if c in self.parameters])
        wanted = ["stage", *(k for k in self.asked if k not in FILE_COLUMNS), *differ, *FILE_COLUMNS]
        return [c for c in dict.fromkeys(wanted) if c in self.frame.columns]


def search(*terms: str, root: str | os.PathLike[str] | None = None, columns: Iterable[str] | None = None,
           all_columns: bool = False, **equal: Any) -> Any:
    """Registered files meeting every condition, as a ``pandas.DataFrame`` with one row per file.

    ``terms`` are conditions ``KEY OP VALUE`` with OP ``= == != < <= > >= in``
    (``search("n0>1000", "seed in 0,1", stage="interfaces")``); keyword arguments are equalities.
    Keys are ``stage``, ``path``, ``format``, ``id``, ``status`` (``ok``, ``missing``, ``changed``),
    ``folder``, ``sha256``, ``seed``, the config (dotted keys: ``n0``, ``count.seeds``), the result
    values of the run's JSON and one-row CSV outputs (``slope``, ``m0``; a name already taken gets
    the file's stem: ``interfaces.seed``), and, where its run record is present, ``run.finished``,
    ``run.wall_s``, ``run.host``, ``run.commit`` and ``run.<key>`` of the stage's measured values.

    Columns: by default those of :meth:`Matches.columns`; ``columns=[...]`` names them,
    ``all_columns=True`` gives every one. An unknown stage, key or column raises
    :class:`CatalogError` naming it and the known ones.
    """
    found = matches(*terms, root=root, **equal)
    chosen = found.columns(columns, all_columns)
    return found.frame[chosen].reset_index(drop=True)


def matches(*terms: str, root: str | os.PathLike[str] | None = None, **equal: Any) -> Matches:
    """The files meeting the conditions of :func:`search`, with every column."""
    import pandas as pd

    conditions = [parse_term(t) for t in terms] + [(k, "=", v) for k, v in equal.items()]
    root_p = root_of(root)
    found = scan(root_p)
    stage_terms = [c for c in conditions if c[0] == "stage"]
    _check_stages(stage_terms, sorted({r["stage"] for r in found.runs}))
    runs = [r for r in found.runs if all(compare(r["stage"], op, v) for _, op, v in stage_terms)]
    rows, parameters, states = _rows(runs, root_p)
    frame = pd.DataFrame(rows, columns=None if rows else ["stage", *FILE_COLUMNS, "folder", "sha256", "seed"])
    known = set(map(str, frame.columns))
    for key, _, _ in conditions:
        if key not in known:
            where = f" of {' and '.join(f'stage {op} {v}' for _, op, v in stage_terms)}" if stage_terms else ""
            raise CatalogError(f"no run{where} has a key {key!r}{_close(key, known)}; keys: {key_list(known)}")
    frame = _keep(frame, [c for c in conditions if c[0] not in ("stage", "status")])
    # hash only the files still in the table (the JSON and CSV read for results already are)
    frame = frame.assign(status=[states.get((p, h)) or status({"id": i, "path": p, "sha256": h}, root_p).state
                                 for p, h, i in zip(frame["path"], frame["sha256"], frame["id"])])
    frame = _keep(frame, [c for c in conditions if c[0] == "status"])
    asked = [k for k, _, _ in conditions if k != "stage"]
    return Matches(frame.reset_index(drop=True), parameters, asked, known)


def _check_stages(stage_terms: list[tuple[str, str, Any]], known: list[str]) -> None:
    for _, op, want in stage_terms:
        for name in (want if op == "in" else [want]) if op in ("=", "!=", "in") else []:
            if str(name) not in known:
                raise CatalogError(f"no such stage {str(name)!r} (stages: {', '.join(known) or 'none'})")


def _rows(runs: list[dict[str, Any]], root: Path) -> tuple[list[dict[str, Any]], set[str], dict]:
    """One row per file of ``runs``; the parameter columns; the states of the files already hashed."""
    rows: list[dict[str, Any]] = []
    parameters = {"seed"}
    states: dict[tuple[str, str], str] = {}
    for run in runs:
        config = flatten(run["config"])
        parameters.update(config)
        values, read = _results(run, root, taken={"stage", *FILE_COLUMNS, "folder", "sha256", "seed", *config})
        states.update(read)
        for e in run["entries"]:
            row = {"stage": run["stage"], "path": e["path"], "format": e.get("schema", {}).get("format"),
                   "id": e["id"], "status": None, "folder": run["folder"], "sha256": e["sha256"],
                   "seed": run.get("seed")}
            for k, v in {**config, **values, **record_columns(e.get("run"))}.items():
                row.setdefault(k, v)
            rows.append(row)
    return rows, parameters, states


def _results(run: dict[str, Any], root: Path, taken: set[str]) -> tuple[dict[str, Any], dict]:
    """``(values, states)``: the scalars of a run's JSON outputs and one-row CSVs, and the state of
    each of those files. A multi-row CSV is a table, not values: open it. A value whose name is
    ``taken`` (by the config) or already read is named ``<file stem>.<key>``. A file that is
    missing or changed is not read."""
    values: dict[str, Any] = {}
    states: dict[tuple[str, str], str] = {}
    for e in run["entries"]:
        schema = e.get("schema", {})
        if not (schema.get("format") == "json" or (schema.get("format") == "csv" and schema.get("rows") == 1)):
            continue
        state = states[(e["path"], e["sha256"])] = status(e, root).state
        if state != "ok":
            continue
        p = root / e["path"]
        if schema["format"] == "json":
            found = flatten(json.loads(p.read_text()))
        else:
            import pandas as pd

            found = {k: scalar(v) for k, v in pd.read_csv(p).iloc[0].to_dict().items()}
        stem = Path(e["path"]).stem
        for k, v in found.items():
            values[f"{stem}.{k}" if k in values or k in taken else k] = v
    return values, states


def _keep(frame: Any, conditions: list[tuple[str, str, Any]]) -> Any:
    for key, op, want in conditions:
        frame = frame[[compare(scalar(v), op, want) for v in frame[key]]] if len(frame) else frame
    return frame


def _differing(frame: Any, columns: list[str]) -> list[str]:
    """Those of ``columns`` that take more than one value among the rows of one stage."""
    if frame.empty or not columns:
        return []
    counts = frame.groupby("stage")[columns].nunique(dropna=False).max()
    return [c for c in columns if counts[c] > 1]


def _close(key: str, known: set[str]) -> str:
    near = difflib.get_close_matches(key, sorted(known), n=3)
    return f" (did you mean {', '.join(map(repr, near))}?)" if near else ""


def key_list(keys: Iterable[str]) -> str:
    """Keys for an error message, sorted; a large group under one first segment as ``paper.* (93 keys)``."""
    keys = sorted(keys)
    groups: dict[str, list[str]] = {}
    for k in keys:
        if "." in k:
            groups.setdefault(k.split(".", 1)[0], []).append(k)
    big = {g for g, members in groups.items() if len(members) > KEYS_SHOWN_PER_GROUP}
    shown = [k for k in keys if k.split(".", 1)[0] not in big or "." not in k]
    shown += [f"{g}.* ({len(groups[g])} keys)" for g in sorted(big)]
    return ", ".join(shown) or "none"
