"""requirements.lock pins every package `make install` installs, and the venv is what it says."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("lock_env", ROOT / "scripts" / "lock_env.py")
lock_env = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lock_env)  # type: ignore[union-attr]


def test_the_lock_pins_the_whole_dependency_closure_exactly():
    pins = lock_env.read_lock()
    needed = lock_env.closure(lock_env.top_requirements())
    assert set(needed) - set(pins) == set(), "dependencies of kinwave[test] missing from requirements.lock"
    assert "kinwave" not in pins
    text = (ROOT / "requirements.lock").read_text()
    assert all(re.fullmatch(r"[a-z0-9][a-z0-9._-]*==[0-9][^\s;]*", line)
               for line in text.splitlines() if line and not line.startswith("#"))


def test_the_numbers_are_computed_with_the_locked_versions():
    pins = lock_env.read_lock()
    installed = lock_env.closure(lock_env.top_requirements())
    for tool in ("numpy", "numba", "scipy", "h5py", "pandas", "dvc", "mdanalysis", "pyh5md"):
        assert installed[tool] == pins[tool], f"{tool} {installed[tool]} installed, {pins[tool]} locked"


def test_make_install_installs_from_the_lock():
    makefile = (ROOT / "Makefile").read_text()
    assert re.search(r"pip install --quiet -r requirements\.lock -e '\.\[test\]'", makefile)
    assert re.search(r"\.installed: pyproject\.toml requirements\.lock", makefile)
