"""Stage flux_density: fields -> steady state -> j(rho) with errors, Eq. (7) fit, Fig. 2, JSON
(kinwave.analysis.figure2.measure); and the Eq. (7) parabola at the fitted densities, the theory
curve the plot data draws beside the points (out_dir/eq7_fit.json)."""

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
    out.json(figs / "flux_density.json", result.to_json())
    stage_metrics.write(out, figs, "flux_density", result.to_json())
    out.figure(figs / "fig2_flux_density.png", md_figures.fig2(result, min_samples=cfg.flux.min_samples),
               formats=("pdf",))
    out.json(Path(cfg.out_dir) / "eq7_fit.json", figure2.eq7_curve(result))


if __name__ == "__main__":
    main()
