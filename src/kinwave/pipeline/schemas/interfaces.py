"""Schema of conf/interfaces.yaml: the interface model of interacting kinetic waves (the paper's
last third, Figs. 3-4), in the paper's units L = 1, J0 = 1, R = 1 (densities in R, times in R L / J0)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, constraint, positive, relation_error, seed_range
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper


@dataclass(frozen=True)
class Fig3:
    """interfaces.fig3: the run of Fig. 3."""

    n0: int = at_least(1)          # N0, interfaces at t = 0
    t: float = positive()          # Fig. 3(b)'s time


@dataclass(frozen=True)
class Contrast:
    """interfaces.contrast: M(t) of Fig. 4, panels (a) linear and (b) log time axis."""

    runs_paper: int = at_least(1)
    t_max_linear: float = positive()
    n_linear: int = at_least(2)
    runs_many: int = at_least(2)   # a standard error needs >= 2 runs
    t_min_log: float = positive()
    t_max_log: float = positive()
    n_log: int = at_least(2)

    @staticmethod
    def relations(value: dict[str, Any], key: str) -> None:
        if not value["t_max_log"] > value["t_min_log"]:
            raise relation_error(f"{key}.t_max_log", value["t_max_log"],
                                 f"greater than {key}.t_min_log = {value['t_min_log']!r}")


@dataclass(frozen=True)
class Slope:
    """interfaces.slope: the measured initial slope of M(t)."""

    t_over_tc: list[float] = constraint(lo=0, lo_open=True, non_empty=True)  # fit times in units of t_c = L R^2 / (N0 J0 W)
    runs: int = at_least(2)


@dataclass(frozen=True)
class Late:
    """interfaces.late: the late contrast."""

    t: float = positive()
    times: list[float] = constraint(lo=0, lo_open=True, non_empty=True)

    @staticmethod
    def relations(value: dict[str, Any], key: str) -> None:
        if value["t"] not in value["times"]:
            raise relation_error(f"{key}.t", value["t"], f"one of {key}.times = {value['times']!r}")


@dataclass(frozen=True)
class Count:
    """interfaces.count: N(t) of Fig. 3's run over many seeds."""

    n0: int = at_least(1)
    t: float = positive()
    seeds: int = at_least(1)


@dataclass(frozen=True)
class March:
    """interfaces.march: time marching against the exact event-driven solver."""

    n0: int = at_least(1)
    steps: list[int] = constraint(lo=1, non_empty=True)   # dt = t_max_log / steps
    repeats: int = at_least(1)       # wall times are medians of repeats runs


@dataclass(frozen=True)
class Config(Base):
    """conf/interfaces.yaml as stage interfaces receives it."""

    paper: Paper
    seed: int = seed_range()
    length: float = positive()     # L
    j0: float = positive()         # J0, a quarter of the maximum flux
    r: float = positive()          # R, the density of no flow
    rho_min: float = at_least(0)   # densities drawn from [rho_min, rho_max], units of R
    rho_max: float = positive()
    n0: int = at_least(1)          # Fig. 4's N0
    workers: int = at_least(1)     # processes the independent runs are spread over
    fig3: Fig3
    contrast: Contrast
    slope: Slope
    late: Late
    count: Count
    march: March
    accuracy: dict[str, Any]       # free-form notes
