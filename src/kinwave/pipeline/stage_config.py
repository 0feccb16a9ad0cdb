"""A stage's resolved config: as a plain dict, checked against its schema, and its provenance."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from kinwave.io import config_schema, provenance
from kinwave.pipeline import config_refs, schemas


def config_dict(cfg: DictConfig) -> dict[str, Any]:
    """The fully resolved config of a stage as a plain dict, its ``ref:`` values replaced by what
    they name (kinwave.pipeline.config_refs): what the stage function and the catalogue see."""
    return config_refs.resolve(OmegaConf.to_container(cfg, resolve=True))  # type: ignore[arg-type]


def project_root() -> Path:
    """The directory stages run from: the repository root (Hydra is configured not to chdir)."""
    return Path(os.getcwd())


def provenance_record(cfg: DictConfig, *, stage: str, seed: int | None) -> dict[str, Any]:
    """The provenance record an HDF5 output stores as attributes."""
    return provenance.record(config_dict(cfg), seed, stage, project_root())


def check_config(conf: dict[str, Any], config_name: str) -> None:
    """ConfigError unless the resolved ``conf`` is what the schema of ``conf/<config_name>.yaml``
    (kinwave.pipeline.schemas) describes; no check for a config this package has no schema of."""
    schema = schemas.schema_for(config_name)
    if schema is not None:
        config_schema.validate(conf, schema)
