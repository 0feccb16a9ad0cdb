"""Stage wave_velocity_table: pool the (rho0, seed) wave runs -> wave_velocity.csv/.md/.png, and the
beyond-the-paper checks flux_collapse.json/.png and dispersion.csv/.png (kinwave.analysis.pooling.wave_table)."""

from pathlib import Path

from omegaconf import DictConfig

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("wave_velocity_table")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.analysis import pooling
    from kinwave.analysis.flux_result import FluxDensity
    from kinwave.pipeline import stage_metrics
    from kinwave.render import md_figures, md_tables

    t = pooling.wave_table(pooling.load_runs(cfg.runs_glob), FluxDensity.read(cfg.flux_density),
                           cfg.paper_wave_velocity, n_sigma=cfg.verdict.agreement_sigma, **cfg.slope)
    figs = Path(cfg.figures_dir)
    out.text(figs / "wave_velocity.csv", t.frame.to_csv(index=False))
    out.text(figs / "wave_velocity.md", md_tables.wave_velocity(t.frame, collapse=t.collapse, dispersion=t.dispersion,
                                                                n_sigma=cfg.verdict.agreement_sigma))
    out.figure(figs / "wave_velocity.png", md_figures.wave_velocity(t.frame.to_dict("records"), t.slope_curve))
    out.json(figs / "flux_collapse.json", t.collapse)
    stage_metrics.write(out, figs, "wave_velocity_table",
                        {"rows": stage_metrics.keyed(t.frame.to_dict("records"), "rho0"), "collapse": t.collapse})
    out.figure(figs / "flux_collapse.png", md_figures.flux_collapse(t.own_curves, min_samples=cfg.slope.min_samples))
    out.text(figs / "dispersion.csv", t.dispersion_frame.to_csv(index=False))
    out.figure(figs / "dispersion.png", md_figures.dispersion(t.dispersion, length=t.length))


if __name__ == "__main__":
    main()
