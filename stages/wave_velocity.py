"""Stage wave_velocity: one (rho0, seed) run -> fields -> steady state -> wave velocity U (by blocks),
Fourier phase speeds and the run's own j(rho).

With ``trajectory=PATH`` it analyses an existing ``stages/md_run.py`` trajectory (the DVC sweep);
with ``trajectory=null`` (default) it runs the MD itself through the library, with the same
config (``md``, composed from conf/md_sweep.yaml; kinwave.analysis.fields.from_md_run), so that
``python stages/wave_velocity.py -m rho0=10,15,18.7,22.5 seed=0,1,2,3`` is the same sweep as a
Hydra multirun.
"""

from pathlib import Path

import hydra
import numpy as np
from omegaconf import DictConfig

from kinwave.analysis import fields, flux, steady, waves
from kinwave.io import safe_write
from kinwave.md.scene import Scene
from kinwave.pipeline import stage_wrapper


def load(cfg: DictConfig) -> fields.Fields:
    """Bin an existing trajectory, checking that it is the (rho0, seed) this job is labelled with."""
    f = fields.from_h5md(cfg.trajectory, **cfg.fields)
    for key in ("rho0", "seed"):
        if not np.isclose(float(f.parameters[key]), float(cfg[key])):
            raise ValueError(f"trajectory {cfg.trajectory} has {key}={f.parameters[key]}, but the job says "
                             f"{key}={cfg[key]}")
    return f


@hydra.main(config_path="../conf", config_name="wave_velocity", version_base="1.3")
def main(cfg: DictConfig) -> None:
    if cfg.trajectory is None:
        f = fields.from_md_run(Scene.from_config(cfg.md), cfg.md.rho0, cfg.md.seed,
                                   integrator=cfg.md.integrator, **cfg.fields)
    else:
        f = load(cfg)
    out = Path(cfg.out_dir)
    paths = [fields.save(out / "fields.h5", f, stage_wrapper.provenance_record(cfg, stage="wave_velocity", seed=cfg.seed))]
    state, kept = steady.steady_part(f, **cfg.steady)
    result = waves.measure_blocks(kept.density, kept.sample_interval, kept.length, **cfg.waves).as_dict()
    result["U_by_max_lag"] = {str(lag): waves.track_peak(kept.density, kept.sample_interval, kept.region_length,
                                                         max_lag=lag, min_correlation=cfg.waves.min_correlation).U
                              for lag in cfg.max_lag_check}
    result.update(rho0=cfg.rho0, seed=cfg.seed, steady_state_time=state.time, steady_state=state.as_dict(),
                  flux=flux.flux_density(kept, n_blocks=cfg.flux_n_blocks).as_dict(),
                  record_end=float(f.times[-1]))
    paths.append(safe_write.write_json(out / "wave.json", result))
    stage_wrapper.register_all(paths, stage="wave_velocity", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
