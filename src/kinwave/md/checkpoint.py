"""Checkpoints: the full double-precision state with its integrator history, written atomically,
optionally with a block of trajectory frames (the frames a run took since its previous checkpoint).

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

FRAME_KEYS = ("frame_steps", "frame_times", "frame_positions", "frame_velocities")


def save(path: str | os.PathLike[str], state: State, meta: dict[str, Any],
         frames: dict[str, np.ndarray] | None = None) -> Path:
    """Write ``state``, a JSON-able ``meta`` dict (e.g. frames written, config fingerprint) and
    the arrays ``frames`` (keys :data:`FRAME_KEYS`), all or nothing."""
    extra = {} if frames is None else {k: frames[k] for k in FRAME_KEYS}
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, positions=state.positions, velocities=state.velocities,
                     time=np.float64(state.time), step=np.int64(state.step), history=state.history,
                     history_of=np.array([state.history_of[0]]),
                     history_dt=np.float64(state.history_of[1]),
                     meta=np.array([json.dumps(meta, sort_keys=True)]), **extra)
    return Path(path)


def load(path: str | os.PathLike[str]) -> tuple[State, dict[str, Any]]:
    """The state and meta dict written by :func:`save`."""
    with np.load(path) as z:
        state = State(z["positions"].copy(), z["velocities"].copy(), float(z["time"]), int(z["step"]),
                      z["history"].copy(), (str(z["history_of"][0]), float(z["history_dt"])))
        meta = json.loads(str(z["meta"][0]))
    return state, meta


def load_frames(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """The frames saved with a checkpoint (empty arrays if it holds none)."""
    with np.load(path) as z:
        if FRAME_KEYS[0] not in z.files:
            return {"frame_steps": np.zeros(0, np.int64), "frame_times": np.zeros(0),
                    "frame_positions": np.zeros((0, len(z["positions"]), 2), np.float32),
                    "frame_velocities": np.zeros((0, len(z["positions"]), 2), np.float32)}
        return {k: z[k] for k in FRAME_KEYS}
