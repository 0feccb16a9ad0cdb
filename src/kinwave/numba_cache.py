"""Where numba keeps its compiled kernels: imported by every module that compiles one, before it
defines a kernel (before or after ``import numba``: a numba imported first is told the folder too).

numba keys a cached kernel on its own file's time stamp only, so an edit to a jitted callee in
another module (inlined into the cached kernel) would be missed. The folder is therefore named by a
hash of every source file of the package: any edit starts a fresh cache. It is a speed-up only, never
relied on for correctness.

The folder is ``<repository>/.numba_cache/<hash>`` when kinwave runs from a source checkout (the
editable install of ``make install``), else ``$XDG_CACHE_HOME/kinwave/numba/<hash>`` (by default
``~/.cache/kinwave/numba/<hash>``), never inside the installed package. ``NUMBA_CACHE_DIR``, when
already set, wins. Old folders are removed by :func:`prune`, which the stage wrapper calls.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent


def sources_hash() -> str:
    """16 hex digits of the SHA-256 of every ``.py`` file of the package (paths and bytes)."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(PACKAGE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """The folder that holds one cache folder per sources hash."""
    checkout = PACKAGE.parents[1]
    if (checkout / "pyproject.toml").is_file() and PACKAGE.parent.name == "src":
        return checkout / ".numba_cache"
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "kinwave" / "numba"


def cache_dir() -> str:
    """The cache folder of the current sources."""
    return str(cache_root() / sources_hash())


def prune(current: str, keep: int = 8) -> None:
    """Delete all but the ``keep`` most recently used cache folders beside ``current`` (each edit of
    the sources leaves one behind, ~2-4 MB); a process still using a deleted one only recompiles."""
    root = Path(current).parent
    if not root.is_dir():
        return
    folders = sorted((p for p in root.iterdir() if p.is_dir() and str(p) != current),
                     key=lambda p: p.stat().st_mtime, reverse=True)
    for old in folders[keep - 1:]:
        shutil.rmtree(old, ignore_errors=True)


os.environ.setdefault("NUMBA_CACHE_DIR", cache_dir())
if "numba" in sys.modules:  # numba came first and has read the environment already: tell its config
    sys.modules["numba"].core.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
