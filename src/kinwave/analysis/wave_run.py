"""One (rho0, seed) run of the wave-velocity sweep (paper, paragraph after Eq. (3)): its region
fields, from a stored trajectory or an in-process MD run, and what stage wave_velocity_table pools
from it: the wave velocity U by blocks of the steady record, the Fourier modes' phase speeds, U for
several track lengths (the method's systematics) and the run's own j(rho)."""

from __future__ import annotations

from typing import Any

import numpy as np

from kinwave.analysis import fields, flux, steady, waves
from kinwave.md.scene import Scene


def run_fields(trajectory: str | None, scene: Scene, *, rho0: float, seed: int, integrator: str,
               n_regions: int, sample_interval: float) -> fields.Fields:
    """The fields of the run (rho0, seed): binned from the H5MD ``trajectory`` (checked to be that
    run), or, with ``trajectory=None``, from a run of ``scene`` made here."""
    if trajectory is None:
        return fields.from_md_run(scene, rho0, seed, integrator=integrator, n_regions=n_regions,
                                  sample_interval=sample_interval)
    f = fields.from_h5md(trajectory, n_regions=n_regions, sample_interval=sample_interval)
    for key, want in (("rho0", rho0), ("seed", seed)):
        if not np.isclose(float(f.parameters[key]), float(want)):
            raise ValueError(f"trajectory {trajectory} has {key}={f.parameters[key]}, but the job says {key}={want}")
    return f


def measure(f: fields.Fields, *, rho0: float, seed: int, steady_cfg: dict[str, Any], waves_cfg: dict[str, Any],
            max_lag_check: list[float], flux_n_blocks: int) -> dict[str, Any]:
    """The run's steady part (``steady_cfg``: kinwave.analysis.steady.steady_part), U and the modes'
    phase speeds per block (``waves_cfg``: kinwave.analysis.waves.measure_blocks), U over the whole
    steady record for each track length of ``max_lag_check`` (s), and its j(rho) with
    ``flux_n_blocks`` batch means."""
    state, kept = steady.steady_part(f, **steady_cfg)
    result = waves.measure_blocks(kept.density, kept.sample_interval, kept.length, **waves_cfg).as_dict()
    result["U_by_max_lag"] = {str(lag): waves.track_peak(kept.density, kept.sample_interval, kept.region_length,
                                                         max_lag=lag, min_correlation=waves_cfg["min_correlation"]).U
                              for lag in max_lag_check}
    result.update(rho0=rho0, seed=seed, steady_state_time=state.time, steady_state=state.as_dict(),
                  flux=flux.flux_density(kept, n_blocks=flux_n_blocks).as_dict(), record_end=float(f.times[-1]))
    return result
