"""A stage's config as the stage sees it: composed by Hydra from conf/ (defaults lists, the paper's
numbers of conf/paper.yaml, the sweep of conf/sweep.yaml) and resolved, without running the stage."""

from __future__ import annotations

from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

import kinwave.pipeline.stage_wrapper  # noqa: F401  (registers the kw_run_name resolver of conf/)
from kinwave.pipeline import config_refs

CONF = Path(__file__).resolve().parents[1] / "conf"


def stage_config(name: str, overrides: list[str] | None = None) -> DictConfig:
    """conf/<name>.yaml composed with ``overrides`` and resolved (the ``hydra`` node dropped)."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(name, overrides=overrides or [], return_hydra_config=True)
        HydraConfig.instance().set_config(cfg)
        OmegaConf.set_readonly(cfg, False)
        OmegaConf.set_struct(cfg, False)
        cfg.pop("hydra")
        return OmegaConf.create(config_refs.resolve(OmegaConf.to_container(cfg, resolve=True)))
