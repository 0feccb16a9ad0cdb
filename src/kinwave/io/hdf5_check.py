"""Whether an HDF5 file is whole, checked before anything relies on it.

``check_hdf5`` opens a file and reads every dataset in it, so that a truncated, empty or
structurally corrupted file fails here, with its name and the dataset that cannot be read, rather
than later, deep inside h5py, in whatever stage happens to read it.

What this can and cannot see: HDF5 has no checksums on contiguous raw data (only on chunks written
with ``fletcher32=True``), so flipped bytes inside a float array read back as other floats and
pass. Such a change is caught by the catalogue instead, which stores every registered file's
SHA-256 and refuses to serve a file whose hash changed (``kinwave.io.catalog.status``).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import h5py
import numpy as np

# Read contiguous datasets in blocks of about this many bytes, so that checking a large file does
# not need memory for its largest dataset at once.
_BLOCK_BYTES = 1 << 24

_TRUNCATED = re.compile(r"truncated file: eof = (\d+).*stored_eof = (\d+)")


class HDF5FileError(ValueError):
    """An HDF5 file that cannot be read whole; the message names the file (and dataset)."""


def check_hdf5(path: str | os.PathLike[str]) -> dict[str, tuple[int, ...] | None]:
    """Open ``path`` and read every dataset; return ``{dataset name: shape}``.

    A dataset with an empty (null) dataspace has shape None.

    Raises :class:`HDF5FileError` naming the file when it is missing, empty, not HDF5, truncated,
    or has a dataset whose data cannot be read (e.g. a corrupted compressed chunk).
    """
    p = Path(path)
    if not p.is_file():
        raise HDF5FileError(f"{p}: no such file")
    size = p.stat().st_size
    if size == 0:
        raise HDF5FileError(f"{p}: empty file (0 bytes), not an HDF5 file; rerun the stage that writes it")
    try:
        fh = h5py.File(p, "r")
    except OSError as exc:
        raise HDF5FileError(f"{p}: not a readable HDF5 file: {_reason(exc, size)}; "
                            f"rerun the stage that writes it") from exc
    shapes: dict[str, tuple[int, ...] | None] = {}
    with fh:
        names: list[str] = []
        try:
            fh.visit(names.append)
        except (OSError, KeyError, RuntimeError) as exc:
            raise HDF5FileError(f"{p}: the HDF5 group structure cannot be read: {exc}") from exc
        for name in names:
            try:
                obj = fh[name]
                if isinstance(obj, h5py.Dataset):
                    _read_all(obj)
                    shapes[name] = obj.shape
            except (OSError, KeyError, RuntimeError, ValueError) as exc:
                raise HDF5FileError(f"{p}: dataset '{name}' cannot be read: {exc}") from exc
    return shapes


def _reason(exc: OSError, size: int) -> str:
    """h5py's message, made specific where it can be (h5py's own messages name no file)."""
    msg = str(exc)
    m = _TRUNCATED.search(msg)
    if m:
        return f"truncated: {m.group(1)} of {m.group(2)} bytes present"
    if "file signature not found" in msg:
        return f"no HDF5 signature in its {size} bytes"
    return msg


def _read_all(ds: h5py.Dataset) -> None:
    """Read every element of a dataset (chunk by chunk, or in row blocks when contiguous)."""
    if ds.shape is None or ds.size == 0:
        return
    if ds.ndim == 0:
        ds[()]
        return
    if ds.chunks is not None:
        for sel in ds.iter_chunks():
            ds[sel]
        return
    row_bytes = max(1, int(np.prod(ds.shape[1:], dtype=np.int64)) * ds.dtype.itemsize)
    step = max(1, _BLOCK_BYTES // row_bytes)
    for start in range(0, ds.shape[0], step):
        ds[start:start + step]
