"""The numba cache folder: keyed on the package's sources, outside the installed package, old folders pruned."""

from __future__ import annotations

import os
from pathlib import Path

from kinwave import numba_cache


def test_cache_folder_is_named_by_the_sources() -> None:
    path = Path(numba_cache.cache_dir())
    assert path.parent.name == ".numba_cache" and len(path.name) == 16
    assert numba_cache.cache_dir() == str(path)  # the same sources, the same folder
    assert not path.is_relative_to(numba_cache.PACKAGE)  # never inside the package (a site-packages install)


def test_all_but_the_most_recent_folders_are_pruned(tmp_path: Path) -> None:
    root = tmp_path / ".numba_cache"
    for age in range(12):  # folder 0 the newest
        d = root / f"{age:016d}"
        d.mkdir(parents=True)
        (d / "index.nbi").write_text("x")
        os.utime(d, (1e9 - age, 1e9 - age))
    current = root / "current"
    numba_cache.prune(str(current), keep=4)
    assert sorted(p.name for p in root.iterdir()) == [f"{age:016d}" for age in range(3)]
    numba_cache.prune(str(tmp_path / "nowhere" / "x"))  # no cache root yet: nothing to do


def test_importing_kinwave_does_no_work() -> None:
    import subprocess
    import sys
    code = ("import os, sys; os.environ.pop('NUMBA_CACHE_DIR', None); import kinwave; "
            "print('NUMBA_CACHE_DIR' in os.environ, 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_kernels_are_cached_in_the_project_folder_whatever_the_import_order() -> None:
    import subprocess
    import sys
    code = ("import os; os.environ.pop('NUMBA_CACHE_DIR', None); import numba; "
            "from kinwave.interfaces import kernel; from kinwave.md import forces; "
            "print(kernel.run_events._cache._cache_path); print(forces.pair_force._cache._cache_path)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    folder = numba_cache.cache_dir()
    assert [line.startswith(folder) for line in out.split()] == [True, True], (out, folder)
