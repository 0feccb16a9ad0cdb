"""Write-then-rename, so that no half-written output is ever taken for a complete one."""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only if the block succeeds.

    On any exception the temporary file is removed and ``path`` is left as it was.
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".{final.name}.tmp-{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            tmp.unlink()


def check_writable(folder: str | os.PathLike[str]) -> None:
    """PermissionError (an OSError) naming ``folder`` unless a file can be created in it, or, where it
    does not exist yet, in the nearest existing folder that would hold it: asked before a long
    computation, so that a read-only output folder stops a run at its start, not at its end."""
    target = Path(folder)
    holder = target
    while not holder.exists() and holder != holder.parent:
        holder = holder.parent
    probe = holder / f".kinwave-write-probe-{os.getpid()}"
    try:
        probe.touch()
        probe.unlink()
    except OSError as exc:
        where = "" if holder == target else f" (its nearest existing path {holder})"
        raise PermissionError(f"output folder {target}{where} is not writable: {exc.strerror}") from None


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Atomically write ``text`` to ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    """Atomically write ``obj`` as indented JSON (NaN is written as null)."""
    return write_text(path, json.dumps(nan_to_none(obj), indent=2, sort_keys=False) + "\n")


# What matplotlib would write that changes from run to run: the date in PDF and SVG metadata, and
# SVG's element ids (random unless salted). Without them the same figure gives the same bytes.
_FIGURE_METADATA = {"png": {}, "pdf": {"CreationDate": None}, "svg": {"Date": None}}


def save_figure(fig: Any, path: str | os.PathLike[str], dpi: int = 100) -> Path:
    """Atomically save a matplotlib figure at ``dpi``, as PNG, PDF or SVG by the suffix of
    ``path``, with no date or random id in it (same figure, same bytes), then close it."""
    import matplotlib
    import matplotlib.pyplot as plt

    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in _FIGURE_METADATA:
        raise ValueError(f"figure path {path}: suffix must be one of "
                         f"{', '.join('.' + k for k in _FIGURE_METADATA)}, got {Path(path).suffix!r}")
    with atomic_path(path) as tmp, matplotlib.rc_context({"svg.hashsalt": "kinwave"}):
        fig.savefig(tmp, dpi=dpi, format=fmt, metadata=_FIGURE_METADATA[fmt])
    plt.close(fig)
    return Path(path)


def nan_to_none(obj: Any) -> Any:
    if isinstance(obj, float) and obj != obj:  # NaN
        return None
    if isinstance(obj, dict):
        return {k: nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [nan_to_none(v) for v in obj]
    if hasattr(obj, "tolist") and hasattr(obj, "dtype"):  # numpy scalar or array
        return nan_to_none(obj.tolist())
    return obj
