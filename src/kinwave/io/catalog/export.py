"""The search table written for other tools: a table (CSV, Parquet, JSON records), or an intake 2
catalogue (YAML) that ``intake.from_yaml_file`` opens, one entry per file.

Intake 2 ships HDF5 readers only for layouts H5MD is not: ``pandas.read_hdf`` and dask's
``read_hdf`` read PyTables tables, and its xarray reader wants netCDF dimensions (and xarray with
h5netcdf, which kinwave does not use). A trajectory is groups of ``value``/``step``/``time``
datasets with units as attributes, which ``h5py.File`` opens as it is; so an HDF5 entry is an intake
pipeline that turns the catalogue-relative URL into a local path and calls ``h5py.File(path, "r")``.
CSV and Parquet use intake's pandas readers, JSON its text reader then ``json.loads``, anything else
its byte reader. Each entry is named by the file's path, carries the row's columns as metadata and
the file's SHA-256, and points at the file relative to the catalogue (``{CATALOG_DIR}``), so the
catalogue keeps working when the repository moves with it.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from kinwave.io import safe_write
from kinwave.io.catalog.errors import CatalogError
from kinwave.io.catalog.index import root_of
from kinwave.io.catalog.query import matches
from kinwave.io.catalog.terms import scalar

TABLE_FORMATS = (".csv", ".parquet", ".json")
INTAKE_FORMATS = (".yaml", ".yml")


def export(path: str | os.PathLike[str], *terms: str, root: str | os.PathLike[str] | None = None,
           columns: Iterable[str] | None = None, all_columns: bool = False, **equal: Any) -> int:
    """Write the files meeting the conditions (as :func:`kinwave.io.catalog.search` takes them,
    with the same choice of columns) to ``path``, by its suffix: ``.csv``, ``.parquet``, ``.json``
    (a table) or ``.yaml`` (an intake 2 catalogue). Returns the number of files written."""
    suffix = Path(path).suffix.lower()
    if suffix not in TABLE_FORMATS + INTAKE_FORMATS:
        raise CatalogError(f"export file {path}: suffix must be one of {', '.join(TABLE_FORMATS + INTAKE_FORMATS)}")
    if suffix in INTAKE_FORMATS:
        _intake()  # before anything is computed
    root_p = root_of(root)
    found = matches(*terms, root=root_p, **equal)
    chosen = found.columns(columns, all_columns)
    if suffix in TABLE_FORMATS:
        _write_table(found.frame[chosen], Path(path))
    else:
        _write_intake(found.frame, chosen, Path(path), root_p)
    return len(found.frame)


def _write_table(frame: Any, path: Path) -> None:
    with safe_write.atomic_path(path) as tmp:
        if path.suffix.lower() == ".csv":
            frame.to_csv(tmp, index=False)
        elif path.suffix.lower() == ".parquet":
            _one_type_per_column(frame).to_parquet(tmp, index=False)
        else:
            tmp.write_text(frame.to_json(orient="records", indent=2) + "\n")


def _one_type_per_column(frame: Any) -> Any:
    """Parquet stores one type per column: a column whose values mix types (a result that is a
    number in one stage and text in another) is written as text, missing values kept missing."""
    import pandas as pd

    out = frame.copy()
    for col in out.columns:
        missing = pd.isna(out[col]).tolist()
        kinds = {type(v) for v, gone in zip(out[col], missing) if not gone}
        if len(kinds) > 1:
            out[col] = [None if gone else str(v) for v, gone in zip(out[col], missing)]
    return out


def _intake() -> Any:
    try:
        import intake.readers
    except ImportError:
        raise CatalogError("an intake catalogue needs intake>=2 (pip install 'intake>=2'; "
                           "it is in kinwave's test extra)") from None
    return intake.readers


def _reader(fmt: str | None, url: str) -> Any:
    """An intake reader of the file at ``url`` by its registered format."""
    import json

    import fsspec.core
    import h5py

    ir = _intake()
    if fmt == "hdf5":
        local = ir.convert.GenericFunc(func=fsspec.core.strip_protocol, args=[url], output_instance="builtins:str")
        return local.apply(h5py.File, mode="r", output_instance="h5py:File")
    if fmt == "csv":
        return ir.readers.PandasCSV(ir.datatypes.CSV(url=url))
    if fmt == "parquet":
        return ir.readers.PandasParquet(ir.datatypes.Parquet(url=url))
    if fmt == "json":
        return ir.readers.FileTextReader(ir.datatypes.JSONFile(url=url)).apply(json.loads,
                                                                                output_instance="builtins:dict")
    return ir.readers.FileByteReader(ir.datatypes.FileData(url=url))


def _write_intake(frame: Any, chosen: list[str], path: Path, root: Path) -> None:
    from intake.readers.entry import Catalog

    cat = Catalog(metadata={"description": "kinwave's data catalogue: one entry per registered file, "
                                           "named by its path; metadata as `kinwave catalog search` "
                                           "shows it, and the file's sha256"})
    folder = path.resolve().parent
    for row in frame.to_dict("records"):
        meta = {c: scalar(row[c]) for c in chosen if scalar(row[c]) is not None}
        rel = Path(os.path.relpath((root / row["path"]).resolve(), folder)).as_posix()
        reader = _reader(row["format"], "{CATALOG_DIR}/" + rel)
        reader.metadata.update({**meta, "sha256": row["sha256"]})
        cat.aliases[row["path"]] = cat.add_entry(reader)
    with safe_write.atomic_path(path) as tmp:
        cat.to_yaml_file(str(tmp))
