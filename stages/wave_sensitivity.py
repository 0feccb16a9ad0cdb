"""Stage wave_sensitivity: U(rho0) at the two ends of the paper's sweep (and v_mean, dj/drho) against
the disc mass, the integrator, the measurement window and the method
(kinwave.studies.wave_sensitivity.study, docs/wave_sensitivity.md)."""

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("wave_sensitivity")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.md.scene import Scene
    from kinwave.pipeline import stage_metrics
    from kinwave.render import sensitivity_figures
    from kinwave.studies import wave_sensitivity

    conf = OmegaConf.to_container(cfg, resolve=True)
    result = wave_sensitivity.study(Scene.from_config(cfg.md), conf, conf["paper"]["waves"]["wave_velocity"]["value"])
    figs = Path(cfg.figures_dir)
    out.json(figs / "wave_sensitivity.json", result)
    stage_metrics.write(out, figs, "wave_sensitivity", result)
    out.text(figs / "wave_sensitivity.md", sensitivity_figures.markdown(result))
    out.figure(figs / "wave_sensitivity.png", sensitivity_figures.plot(result))


if __name__ == "__main__":
    main()
