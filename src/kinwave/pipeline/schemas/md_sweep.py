"""Schema of conf/md_sweep.yaml: conf/md_run.yaml with the sweep's duration (stage md_run
``--config-name md_sweep``, and the node ``md`` of the wave stages), so the same keys."""

from __future__ import annotations

from kinwave.pipeline.schemas.md_run import Config, Scene

__all__ = ["Config", "Scene"]
