"""Stage `bagnold`: calibrate the Bagnold continuum (Eqs. (4)-(7)) on the MD flux curve, predict U(rho0),
analyse its linear stability and check the dispersion relation with the finite-volume solver
(kinwave.continuum.study.run).

Outputs (in figures_dir): bagnold.json, bagnold_tables.md, bagnold_flux_fit.png, bagnold_wave_speed.png,
bagnold_dispersion.png, bagnold_stability.png, bagnold_solver_speed_vs_error.png.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("bagnold")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.continuum import study
    from kinwave.pipeline import stage_metrics
    from kinwave.render import continuum_figures as cf
    from kinwave.render.continuum_tables import markdown_tables

    res = study.run(OmegaConf.to_container(cfg, resolve=True))
    figs, f = Path(cfg.figures_dir), res.figures
    out.figure(figs / "bagnold_wave_speed.png", cf.wave_speed_figure(**f["wave_speed"]))
    out.figure(figs / "bagnold_dispersion.png", cf.dispersion_figure(**f["dispersion"]))
    out.figure(figs / "bagnold_stability.png", cf.stability_figure(**f["stability"]))
    out.figure(figs / "bagnold_solver_speed_vs_error.png", cf.solver_figure(**f["solver"]))
    out.figure(figs / "bagnold_flux_fit.png", cf.flux_fit_figure(**f["flux_fit"]))
    out.json(figs / "bagnold.json", res.report)
    stage_metrics.write(out, figs, "bagnold", res.report)
    out.text(figs / "bagnold_tables.md", markdown_tables(res.report))


if __name__ == "__main__":
    main()
