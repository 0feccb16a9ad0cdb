"""The numba cache folder: keyed on the package's sources, old folders pruned."""

from __future__ import annotations

import os
from pathlib import Path

import kinwave


def test_cache_folder_is_named_by_the_sources() -> None:
    path = Path(kinwave._numba_cache_dir())
    assert path.parent.name == ".numba_cache" and len(path.name) == 16
    assert kinwave._numba_cache_dir() == str(path)  # the same sources, the same folder


def test_all_but_the_most_recent_folders_are_pruned(tmp_path: Path) -> None:
    root = tmp_path / ".numba_cache"
    for age in range(12):  # folder 0 the newest
        d = root / f"{age:016d}"
        d.mkdir(parents=True)
        (d / "index.nbi").write_text("x")
        os.utime(d, (1e9 - age, 1e9 - age))
    current = root / "current"
    kinwave._prune_numba_caches(str(current), keep=4)
    assert sorted(p.name for p in root.iterdir()) == [f"{age:016d}" for age in range(3)]
    kinwave._prune_numba_caches(str(tmp_path / "nowhere" / "x"))  # no cache root yet: nothing to do
