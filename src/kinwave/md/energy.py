"""Energies of the disc system of Eqs. (1a)-(1b) and their balance, beside the forces they integrate.

The kinetic energy, the Hertz elastic energy (2/5) k_n delta^{5/2} (the potential of Eq. (1a)'s
first term) and the damping power of the velocity terms of Eqs. (1a)-(1b), evaluated by the
engine's own :func:`kinwave.md.forces.contact` and :func:`kinwave.md.forces.wall_forces` with
k_n = 0; :class:`EnergyRecorder` samples them along a run; :func:`energy_balance` closes the
balance dK + dU_el = W_gravity + W_damping over a sampled interval.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.md.forces import contact, wall_forces
from kinwave.md.params import Grains, Tube
from kinwave.md.state import State


@numba.njit(cache=True)
def energy_terms(x: np.ndarray, v: np.ndarray, width: float, length: float, radius: float,
                 mass: float, k_n: float, gamma_n: float, gamma_s: float) -> tuple[float, float, float]:
    """Kinetic energy, Hertz elastic energy (2/5) k_n delta^{5/2} (the potential of Eq. (1a)'s first
    term) and damping power (erg/s, <= 0) of the velocity terms of Eqs. (1a)-(1b), pairs and walls.

    The damping force of a pair is the engine's :func:`kinwave.md.forces.contact` with k_n = 0, its
    power that force times the relative velocity; a wall is at rest, so its power is force times
    the disc velocity. All pairs are visited (O(N^2): 7e4 pairs in the paper scene, ~0.1 ms).
    """
    n = x.shape[0]
    d = 2.0 * radius
    me = 0.5 * mass
    kin = 0.0
    el = 0.0
    pw = 0.0
    for i in range(n):
        kin += 0.5 * mass * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1])
        for j in range(i + 1, n):
            dvx = v[i, 0] - v[j, 0]
            dvy = v[i, 1] - v[j, 1]
            px, py, delta = contact(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], dvx, dvy, length, d,
                                    0.0, gamma_n, gamma_s, me)
            if delta > 0.0:
                el += 0.4 * k_n * delta**2.5
                pw += px * dvx + py * dvy
        fx, fy, _, _ = wall_forces(x[i, 0], v[i, 0], v[i, 1], radius, width, 0.0, gamma_n, gamma_s, mass)
        pw += fx * v[i, 0] + fy * v[i, 1]
        left = radius - x[i, 0]
        right = radius - (width - x[i, 0])
        if left > 0.0:
            el += 0.4 * k_n * left**2.5
        if right > 0.0:
            el += 0.4 * k_n * right**2.5
    return kin, el, pw


@dataclass
class EnergyRecorder:
    """An ``on_sample`` callback for :func:`kinwave.md.run` recording, at every sample, the time,
    the kinetic and elastic energies, the damping power, and the summed vertical displacement of
    all discs since the first sample (unwrapped across the periodic seam by the minimum image, so
    samples must be closer than L/2 of travel apart)."""

    tube: Tube
    grains: Grains
    times: list[float] = field(default_factory=list)
    kinetic: list[float] = field(default_factory=list)
    elastic: list[float] = field(default_factory=list)
    power: list[float] = field(default_factory=list)
    drop: list[float] = field(default_factory=list)
    _last_y: np.ndarray | None = None

    def __call__(self, s: State) -> None:
        g, t = self.grains, self.tube
        k, e, p = energy_terms(s.positions, s.velocities, t.width, t.length, g.radius, g.mass,
                               g.k_n, g.gamma_n, g.gamma_s)
        y = s.positions[:, 1].copy()
        if self._last_y is None:
            dy = 0.0
        else:
            step = y - self._last_y
            step -= t.length * np.round(step / t.length)
            dy = float(step.sum())
        self._last_y = y
        self.times.append(s.time)
        self.kinetic.append(k)
        self.elastic.append(e)
        self.power.append(p)
        self.drop.append((self.drop[-1] if self.drop else 0.0) + dy)

    def arrays(self, every: int = 1) -> dict[str, np.ndarray]:
        """The records as arrays, every ``every``-th sample (the displacement stays cumulative)."""
        return {k: np.asarray(getattr(self, k))[::every]
                for k in ("times", "kinetic", "elastic", "power", "drop")}


@dataclass(frozen=True)
class EnergyBalance:
    """Terms of the balance over [t_0, t_1] (erg): kinetic and elastic change, gravity's work,
    the (negative) work of the damping forces, and the residual of
    dK + dU_el = W_gravity + W_damping."""

    kinetic_change: float
    elastic_change: float
    gravity_work: float
    damping_work: float

    @property
    def residual(self) -> float:
        return self.kinetic_change + self.elastic_change - self.gravity_work - self.damping_work

    @property
    def relative_error(self) -> float:
        """|residual| / |damping work|: the error of the energy bookkeeping per unit dissipated."""
        return abs(self.residual) / abs(self.damping_work)

    def as_dict(self) -> dict[str, float]:
        return {"kinetic_change_erg": self.kinetic_change, "elastic_change_erg": self.elastic_change,
                "gravity_work_erg": self.gravity_work, "damping_work_erg": self.damping_work,
                "residual_erg": self.residual, "relative_error": self.relative_error}


def energy_balance(rec: dict[str, np.ndarray], mass: float, gravity: float) -> EnergyBalance:
    """The balance from dense samples (``EnergyRecorder.arrays``): the damping work is the
    trapezoid integral of the damping power; gravity's work is -m g (summed displacement).

    The damping force of Eq. (1a) jumps when a contact opens or closes (the velocity term switches
    on at delta = 0 with v.n != 0), so both the quadrature and the integrators commit an O(dt)
    error per contact event: the residual of an exact trajectory sampled at spacing dt is reported
    next to it by the stage (the quadrature floor) so the integrator's share can be read off.
    """
    t = np.asarray(rec["times"])
    if len(t) < 2:
        raise ValueError(f"energy_balance needs >= 2 samples, got {len(t)}")
    p = np.asarray(rec["power"])
    damping = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
    return EnergyBalance(kinetic_change=float(rec["kinetic"][-1] - rec["kinetic"][0]),
                         elastic_change=float(rec["elastic"][-1] - rec["elastic"][0]),
                         gravity_work=-mass * gravity * float(rec["drop"][-1] - rec["drop"][0]),
                         damping_work=damping)
