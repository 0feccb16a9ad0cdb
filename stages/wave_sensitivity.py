"""Stage wave_sensitivity: U(rho0) at rho0 = 10 and 22.5 (and v_mean, dj/drho) against the disc
mass, the integrator, the measurement window and the method (kinwave.studies.wave_sensitivity,
docs/wave_sensitivity.md)."""

from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from kinwave.io import safe_write
from kinwave.md.scene import Scene
from kinwave.pipeline import stage_wrapper
from kinwave.render import sensitivity_figures
from kinwave.studies import wave_sensitivity


@hydra.main(config_path="../conf", config_name="wave_sensitivity", version_base="1.3")
def main(cfg: DictConfig) -> None:
    sc = Scene.from_config(cfg.md)
    measure = dict(steady_cfg=OmegaConf.to_container(cfg.steady), n_blocks=cfg.waves.n_blocks,
                   max_lag=cfg.waves.max_lag, min_correlation=cfg.waves.min_correlation,
                   densest=OmegaConf.to_container(cfg.densest),
                   transient_windows=OmegaConf.to_container(cfg.transient_windows),
                   transient_max_lag=cfg.transient_max_lag, flux_n_blocks=cfg.flux_n_blocks, **cfg.slope)
    result = {"seeds": list(cfg.seeds), "duration": cfg.md.duration,
              "paper_U": OmegaConf.to_container(cfg.paper_U), "variants": {}, "runs": {}, "contacts": {},
              "paper_scale": {}}
    for name, var in cfg.variants.items():
        result["variants"][name], result["runs"][name] = {}, {}
        for rho0 in cfg.rho0s:
            key = f"{float(rho0):.1f}"
            runs = []
            for seed in cfg.seeds:
                f = wave_sensitivity.simulate(sc, float(rho0), int(seed), mass_factor=var.mass_factor,
                                         integrator=var.integrator, **cfg.fields)
                runs.append(wave_sensitivity.measure_run(f, float(rho0), **measure))
            result["runs"][name][key] = runs
            result["variants"][name][key] = wave_sensitivity.pool_point(runs, float(rho0), **cfg.slope)
        result["paper_scale"][name] = wave_sensitivity.paper_scale(result["variants"][name], result["paper_U"])
        result["contacts"][name] = wave_sensitivity.contacts(sc.grains, var.mass_factor, list(cfg.contact_speeds))
    figs = Path(cfg.figures_dir)
    paths = [safe_write.write_json(figs / "wave_sensitivity.json", result),
             safe_write.write_text(figs / "wave_sensitivity.md", sensitivity_figures.markdown(result)),
             sensitivity_figures.plot(result, figs / "wave_sensitivity.png")]
    stage_wrapper.register_all(paths, stage="wave_sensitivity", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
