"""kinwave.md loads its engine on first use: a light submodule imports no numba and hashes no source."""

from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.parametrize("module", ["kinwave.md", "kinwave.md.params", "kinwave.md.state", "kinwave.md.h5md"])
def test_a_light_md_module_loads_no_numba(module: str) -> None:
    # NUMBA_CACHE_DIR is set by kinwave.numba_cache, which hashes every source: absent, nothing was hashed
    code = (f"import os, sys; os.environ.pop('NUMBA_CACHE_DIR', None); import {module}; "
            "print('numba' in sys.modules, 'kinwave.md.engine' in sys.modules, 'NUMBA_CACHE_DIR' in os.environ)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False", "False"]


def test_the_package_names_are_there_on_first_use() -> None:
    import kinwave.md as md
    from kinwave.md import engine, params

    assert md.Grains is params.Grains and md.run is engine.run and "run" in dir(md)
    with pytest.raises(AttributeError, match="has no attribute 'nosuch'"):
        md.nosuch  # noqa: B018
