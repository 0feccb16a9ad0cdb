"""The OmegaConf resolvers of ``conf/``, registered when this module is imported.

``kw_run_name`` gives every Hydra job (and every multirun job) its own output directory
(``out_dir: data/runs/<stage>/${kw_run_name:${hydra:job.override_dirname}}``), ``kw_path_key``
names a job's untracked side files under ``.kinwave/``, ``kw_csv`` turns a grid of conf/sweep.yaml
into a Hydra sweep.
"""

from __future__ import annotations

import re
from typing import Any

from omegaconf import OmegaConf

from kinwave.io import kinwave_dir


def run_name(override_dirname: str) -> str:
    """A directory name for one Hydra job: its overrides, or ``default`` when there are none."""
    name = re.sub(r"[^A-Za-z0-9_.,=+-]", "_", override_dirname or "")
    return name or "default"


def sweep_values(values: Any) -> str:
    """A list of a config (``[10.0, 15.0]``) as the values of a Hydra sweep override (``10.0,15.0``):
    the grids of conf/sweep.yaml in ``hydra.sweeper.params``."""
    return ",".join(str(v) for v in values)


def path_key(path: str) -> str:
    """16 hex digits naming a folder by its path (for untracked side files of a job, whatever its length)."""
    return kinwave_dir.key(path)


if not OmegaConf.has_resolver("kw_run_name"):
    OmegaConf.register_new_resolver("kw_run_name", run_name)
if not OmegaConf.has_resolver("kw_path_key"):
    OmegaConf.register_new_resolver("kw_path_key", path_key)
if not OmegaConf.has_resolver("kw_csv"):
    OmegaConf.register_new_resolver("kw_csv", sweep_values)
