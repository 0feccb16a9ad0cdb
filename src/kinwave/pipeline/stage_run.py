"""One stage run under the wrapper's guarantees: config checked before anything is touched,
outputs committed only on success, the error policy applied, the run record written last."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.io import provenance, safe_write
from kinwave.pipeline import stage_errors
from kinwave.pipeline.outputs import Outputs
from kinwave.pipeline.run_record import write_run_record
from kinwave.pipeline.stage_config import check_config, config_dict, project_root


def run_stage(name: str, fn: Callable[[DictConfig, Outputs], None], cfg: DictConfig,
              config_name: str | None = None) -> list[Path]:
    """Run one stage function under the guarantees of kinwave.pipeline.stage_wrapper: the config,
    composed from ``conf/<config_name>.yaml`` (default: ``name``), is resolved and checked against
    its schema, and its output folders (``out_dir``, ``figures_dir``) against being writable,
    before the function runs and before any file is touched. Returns the outputs' paths."""
    root = project_root()
    out = Outputs(name, cfg, root)
    start, clock = provenance.now_utc(), time.perf_counter()
    stage_errors.log(f"stage {name}: started")
    try:
        conf = config_dict(cfg)  # the ``ref:`` values resolved
        check_config(conf, config_name or name)
        for key in ("out_dir", "figures_dir"):
            if isinstance(conf.get(key), str):
                safe_write.check_writable(conf[key])
        cfg = out.cfg = OmegaConf.create(conf)
        with stage_errors.one_line_warnings(name):
            fn(cfg, out)
        entries = out.commit()
    except BaseException as exc:
        out.discard()
        stage_errors.exit_for(name, exc)
        raise
    finally:
        out.release()
    wall = time.perf_counter() - clock
    write_run_record(name, root, entries, started=start, wall_s=wall, measured=out.run_values)
    stage_errors.log(f"stage {name}: done in {wall:.1f} s, {len(entries)} outputs")
    return [root / e["path"] for e in entries]
