"""Schema of conf/scale_hypotheses.yaml: Fig. 1 and Fig. 2 as each bookkeeping hypothesis of the
factor 2 in U would print them (docs/wave_sensitivity.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, non_empty, positive
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper


@dataclass(frozen=True)
class Hypothesis:
    """How the paper would have printed our fields: frames per strip, printed/true time and velocity."""

    label: str = non_empty()
    stride: int = at_least(1)
    time_factor: float = positive()
    velocity_factor: float = positive()


@dataclass(frozen=True)
class Config(Base):
    """conf/scale_hypotheses.yaml as stage scale_hypotheses receives it."""

    paper: Paper
    seed: int = at_least(0)
    fields_file: str = non_empty()
    flux_file: str = non_empty()
    sensitivity_file: str = non_empty()
    strips: int = at_least(2)
    hypotheses: dict[str, Hypothesis]
    accuracy: dict[str, Any]           # free-form notes
