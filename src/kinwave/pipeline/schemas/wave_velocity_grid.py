"""Schema of conf/wave_velocity_grid.yaml: a job of the wave velocities' Hydra multirun (stage
wave_velocity), with the keys of conf/wave_velocity.yaml (the grid is its ``sweep`` node already)."""

from __future__ import annotations

from kinwave.pipeline.schemas.wave_velocity import Config

__all__ = ["Config"]
