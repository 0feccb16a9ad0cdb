"""(c) The paper's observables of a steady run (mean velocity, j(rho) of Fig. 2) and how the
settings' replicas are counted and compared density by density."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinwave.analysis import fields as kfields
from kinwave.analysis import flux as kflux
from kinwave.md.params import Tube


@dataclass(frozen=True)
class Observables:
    """Steady mean velocity (cm/s) with its batch-means error and the flux-density curve."""

    mean_velocity: float
    mean_velocity_err: float
    curve: kflux.FluxCurve
    duration: float

    def as_dict(self) -> dict[str, object]:
        return {"mean_velocity": self.mean_velocity, "mean_velocity_err": self.mean_velocity_err,
                "duration_s": self.duration, "flux_density": self.curve.as_dict()}


def observables(times: np.ndarray, positions: np.ndarray, velocities: np.ndarray, tube: Tube, *,
                n_regions: int, n_blocks: int) -> Observables:
    """The paper's observables of a steady record (frames (T, N, 2)): the centre-of-mass velocity
    averaged over the record, and j(rho) of the 15 regions (paper, text before Fig. 2), both with
    batch-means errors over ``n_blocks`` blocks."""
    f = kfields.bin_fields(times, positions, velocities, length=tube.length, width=tube.width,
                           n_regions=n_regions)
    vcm = f.centre_of_mass_velocity()
    v, v_err = kflux.batch_means_ratio(vcm, np.ones(len(vcm)), n_blocks)
    return Observables(v, v_err, kflux.flux_density(f, n_blocks=n_blocks),
                       float(times[-1] - times[0]))


def replicas(dt: float, replica_dt: float) -> int:
    """The number of independent runs of a setting at step ``dt``: dt / ``replica_dt`` rounded,
    at least 1, so every setting takes about the same number of steps (the CPU time of a step
    barely depends on dt) and the settings at large dt, which carry the lever arm of the bias fit,
    get the longest effective duration."""
    if not (dt > 0 and replica_dt > 0):
        raise ValueError(f"replicas needs dt > 0 and replica_dt > 0, got {dt}, {replica_dt}")
    return max(1, int(round(dt / replica_dt)))


def common_densities(runs: list[list[kflux.FluxCurve]], min_samples: int) -> np.ndarray:
    """Densities compared across settings: present with a finite error in every run of every
    setting (``runs``: one list of replica curves per setting), and with at least ``min_samples``
    samples per run, on average over its replicas, in every setting."""
    sets = []
    for curves in runs:
        present = set.intersection(*[set(c.rho[np.isfinite(c.j_err) & (c.j_err > 0)].tolist()) for c in curves])
        sets.append({r for r in present if np.mean([at_density(c, r)[2] for c in curves]) >= min_samples})
    return np.array(sorted(set.intersection(*sets))) if sets else np.empty(0)


def at_density(curve: kflux.FluxCurve, rho: float) -> tuple[float, float, int]:
    """j, its error and the number of samples at density ``rho`` of a curve."""
    k = int(np.nonzero(np.isclose(curve.rho, rho))[0][0])
    return float(curve.j[k]), float(curve.j_err[k]), int(curve.n[k])
