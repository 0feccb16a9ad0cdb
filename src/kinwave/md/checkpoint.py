"""Checkpoints: the full double-precision state with its integrator history, written atomically.

A run resumed from a checkpoint continues exactly as the run never stopped (the force sums do
not depend on when the neighbour list was built, see :mod:`kinwave.md.forces`), so its end state is
the same bit for bit.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from kinwave.io.safe_write import atomic_path
from kinwave.md.state import State


def save(path: str | os.PathLike[str], state: State, meta: dict[str, Any]) -> Path:
    """Write ``state`` and a JSON-able ``meta`` dict (e.g. frames written, config fingerprint)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, positions=state.positions, velocities=state.velocities,
                     time=np.float64(state.time), step=np.int64(state.step), history=state.history,
                     history_of=np.array([state.history_of[0]]),
                     history_dt=np.float64(state.history_of[1]),
                     meta=np.array([json.dumps(meta, sort_keys=True)]))
    return Path(path)


def load(path: str | os.PathLike[str]) -> tuple[State, dict[str, Any]]:
    """The state and meta dict written by :func:`save`."""
    with np.load(path) as z:
        state = State(z["positions"].copy(), z["velocities"].copy(), float(z["time"]), int(z["step"]),
                      z["history"].copy(), (str(z["history_of"][0]), float(z["history_dt"])))
        meta = json.loads(str(z["meta"][0]))
    return state, meta
