"""Molecular dynamics of discs in a vertical tube: Lee & Leibig (1994), Eqs. (1a)-(1b).

Coordinates: x across the tube (walls at x = 0 and x = W), y along it (periodic on [0, L)), gravity
along -y; CGS units. See docs/md.md.

The names below are imported on first use (PEP 562): importing a light submodule such as
``kinwave.md.params`` or ``kinwave.md.h5md`` does not load the engine, numba or its kernels.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# each public name and the submodule that defines it
_HOME = {"BlowUpError": "engine", "run": "engine", "steps_for": "engine", "steps_per": "engine",
         "initial_state": "init", "n_particles": "init",
         "Grains": "params", "Tube": "params", "max_density": "params",
         "State": "state", "Trajectory": "state"}

__all__ = sorted(_HOME)

if TYPE_CHECKING:
    from kinwave.md.engine import BlowUpError, run, steps_for, steps_per
    from kinwave.md.init import initial_state, n_particles
    from kinwave.md.params import Grains, Tube, max_density
    from kinwave.md.state import State, Trajectory


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))
