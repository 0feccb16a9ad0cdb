"""The dynamical state of the MD tube and a sampled trajectory of it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class State:
    """Positions and velocities (N, 2) in cm and cm/s, time in s, step count.

    ``history`` is what the integrator carries from step to step so that a run continued from this
    state is bit for bit the run never stopped: for ``verlet`` the (1, N, 2) accelerations of the
    last step; for ``gear5`` the (4, N, 2) scaled derivatives dt^k/k! d^k r/dt^k, k = 2..5.
    ``history_of`` names the integrator and time step it belongs to (empty: no history yet).
    """

    positions: np.ndarray
    velocities: np.ndarray
    time: float = 0.0
    step: int = 0
    history: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))
    history_of: tuple[str, float] = ("", 0.0)

    @property
    def n_particles(self) -> int:
        return int(self.positions.shape[0])

    def copy(self, history: bool = True) -> State:
        """A copy; with ``history=False`` one of positions, velocities, time and step only (a
        sample of a run: what a trajectory frame holds)."""
        carried = (self.history.copy(), self.history_of) if history else ()
        return State(self.positions.copy(), self.velocities.copy(), self.time, self.step, *carried)


@dataclass
class Trajectory:
    """Samples of a run: times (T,), steps (T,), positions and velocities (T, N, 2), final state."""

    times: np.ndarray
    steps: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    final: State
