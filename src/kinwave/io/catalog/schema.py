"""What a registered file holds: datasets (HDF5), columns (CSV/Parquet), keys (JSON), with shapes,
dtypes and units, as the catalogue index stores it beside the file's hash."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from kinwave.io.catalog.errors import CatalogError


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
