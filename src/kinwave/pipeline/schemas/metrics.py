"""Schema of conf/metrics.yaml: the report's numbers as one flat file for `dvc metrics`, and the
tables behind `dvc plots`."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import at_least, non_empty, seed_range
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper


@dataclass(frozen=True)
class Inputs:
    """metrics.inputs: the files it reads."""

    report: str = non_empty()
    report_rows: str = non_empty()
    interfaces: str = non_empty()
    interfaces_h5: str = non_empty()
    contrast_theory: str = non_empty()
    flux_density: str = non_empty()
    eq7_fit: str = non_empty()
    md_speed_vs_error: str = non_empty()


@dataclass(frozen=True)
class Extra:
    """A metric beyond the report's rows: a value, its error and a closed form of ours (key paths)."""

    source: str = non_empty()
    value: str = non_empty()
    error: str = non_empty()
    reference: str = non_empty()


@dataclass(frozen=True)
class Config(Base):
    """conf/metrics.yaml as stage metrics receives it."""

    paper: Paper
    seed: int = seed_range()
    inputs: Inputs
    extra: list[Extra]
