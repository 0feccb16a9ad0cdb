"""Schema of conf/sweep.yaml: the MD sweep's initial densities and seeds (composed as ``sweep``)."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import constraint


@dataclass(frozen=True)
class Sweep:
    """conf/sweep.yaml: the rho0 grid and the seeds of every rho0."""

    rho0: list[float] = constraint(lo=0, lo_open=True, non_empty=True)   # rho_o, particles per cm^2
    seeds: list[int] = constraint(lo=0, non_empty=True)
