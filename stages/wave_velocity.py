"""Stage wave_velocity: one (rho0, seed) run -> fields -> steady state -> wave velocity U (by blocks),
Fourier phase speeds and the run's own j(rho) (kinwave.analysis.wave_run).

With ``trajectory=PATH`` it analyses an existing ``stages/md_run.py`` trajectory (the DVC sweep);
with ``trajectory=null`` (default) it runs the MD itself through the library, with the same
config (``md``, composed from conf/md_sweep.yaml), so that
``python stages/wave_velocity.py -m rho0=10,15,18.7,22.5 seed=0,1,2,3`` is the same sweep as a
Hydra multirun.
"""

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, provenance_record, stage


@stage("wave_velocity")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.analysis import fields, wave_run
    from kinwave.md.scene import Scene

    f = wave_run.run_fields(cfg.trajectory, Scene.from_config(cfg.md), rho0=cfg.md.rho0, seed=cfg.md.seed,
                            integrator=cfg.md.integrator, **cfg.fields)
    out_dir = Path(cfg.out_dir)
    fields.save(out.path(out_dir / "fields.h5"), f, provenance_record(cfg, stage="wave_velocity", seed=cfg.seed))
    out.json(out_dir / "wave.json", wave_run.measure(
        f, rho0=cfg.rho0, seed=cfg.seed, steady_cfg=OmegaConf.to_container(cfg.steady),
        waves_cfg=OmegaConf.to_container(cfg.waves), max_lag_check=list(cfg.max_lag_check),
        flux_n_blocks=cfg.flux_n_blocks))


if __name__ == "__main__":
    main()
