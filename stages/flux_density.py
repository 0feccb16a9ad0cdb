"""Stage flux_density: fields -> steady state -> j(rho) with errors, Eq. (7) fit, Fig. 2, JSON
(kinwave.analysis.figure2.measure)."""

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("flux_density")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.analysis import fields, figure2
    from kinwave.pipeline import stage_metrics
    from kinwave.render import md_figures

    result = figure2.measure(fields.load(cfg.fields_file), OmegaConf.to_container(cfg, resolve=True),
                             cfg.paper.waves.U_zero_rho)
    figs = Path(cfg.figures_dir)
    out.json(figs / "flux_density.json", result)
    stage_metrics.write(out, figs, "flux_density", result)
    out.figure(figs / "fig2_flux_density.png", md_figures.fig2(result, min_samples=cfg.flux.min_samples),
               formats=("pdf",))


if __name__ == "__main__":
    main()
