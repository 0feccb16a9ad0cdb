"""Schema of conf/bin_fields.yaml: trajectory -> fields in vertical regions and Fig. 1. Types only
for what kinwave.analysis.field_inputs.check_config states the range of (trajectory, fig1)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.pipeline.schemas.analysis.fields import Fields
from kinwave.io.config_schema import positive, seed_range
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper


@dataclass(frozen=True)
class Fig1:
    """bin_fields.fig1: the window of the space-time strips."""

    t_start: float   # s
    t_end: float     # s


@dataclass(frozen=True)
class Scene:
    """bin_fields.scene: the scene the trajectory must be of."""

    width: float = positive()    # W, cm
    length: float = positive()   # L, cm
    rho0: float = positive()     # particles per cm^2


@dataclass(frozen=True)
class Config(Base):
    """conf/bin_fields.yaml as stage bin_fields receives it."""

    paper: Paper
    fields: Fields
    seed: int = seed_range()
    trajectory: str              # an md_run trajectory (H5MD)
    scene: Scene
    fig1: Fig1
    accuracy: dict[str, Any]     # free-form notes
