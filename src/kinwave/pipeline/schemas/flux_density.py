"""Schema of conf/flux_density.yaml: the flux-density relation j(rho) after the steady state
(paper, text before Fig. 2; Fig. 2) and the parabola of Eq. (7)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, non_empty, positive, seed_range
from kinwave.pipeline.schemas.analysis.steady import Steady
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper


@dataclass(frozen=True)
class Flux:
    """flux_density.flux: the long window's j(rho)."""

    n_blocks: int = at_least(2)       # batch means (an error needs >= 2)
    min_samples: int = at_least(1)    # (region, time) samples behind a fitted point


@dataclass(frozen=True)
class PaperWindow:
    """flux_density.paper_window: the paper's averaging window."""

    iterations: int = at_least(1)     # MD steps of dt
    n_blocks: int = at_least(2)


@dataclass(frozen=True)
class Extremum:
    """flux_density.extremum: the minimum of the measured curve (local quadratic)."""

    half_width: float = positive()    # cm^-2 around the lowest point
    min_samples: int = at_least(1)


@dataclass(frozen=True)
class Config(Base):
    """conf/flux_density.yaml as stage flux_density receives it."""

    paper: Paper
    steady: Steady
    seed: int = seed_range()
    fields_file: str = non_empty()    # output of stage bin_fields
    flux: Flux
    paper_window: PaperWindow
    extremum: Extremum
    blocking_check: list[int] = at_least(2)   # batch counts of the plateau check
    accuracy: dict[str, Any]          # free-form notes
