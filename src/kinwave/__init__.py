"""kinwave: a reproducible replication of J. Lee & M. Leibig, "Density waves in granular
flow: a kinetic wave approach", J. Phys. I France 4, 507 (1994).

Units are CGS throughout, as in the paper.
"""

import hashlib as _hashlib
import os as _os
from pathlib import Path as _Path


def _numba_cache_dir() -> str:
    """numba's on-disk cache, inside the project's ignored paths, in a folder named by a hash of
    every source file of the package.

    numba keys a cached kernel on its own file's time stamp only, so an edit to a jitted callee in
    another module (inlined into the cached kernel) would be missed; keying the folder on all the
    sources makes any edit start a fresh cache. It is a speed-up only, never relied on for
    correctness.
    """
    package = _Path(__file__).resolve().parent
    digest = _hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return str(package.parents[1] / ".numba_cache" / digest.hexdigest()[:16])


def _prune_numba_caches(current: str, keep: int = 8) -> None:
    """Delete all but the ``keep`` most recently used cache folders beside ``current`` (each edit of
    the sources leaves one behind, ~2-4 MB); a process still using a deleted one only recompiles."""
    import shutil

    root = _Path(current).parent
    if not root.is_dir():
        return
    folders = sorted((p for p in root.iterdir() if p.is_dir() and str(p) != current),
                     key=lambda p: p.stat().st_mtime, reverse=True)
    for old in folders[keep - 1:]:
        shutil.rmtree(old, ignore_errors=True)


if "NUMBA_CACHE_DIR" not in _os.environ:
    _os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
    _prune_numba_caches(_os.environ["NUMBA_CACHE_DIR"])

__version__ = "0.1.0"
