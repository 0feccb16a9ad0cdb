"""Stage flux_density: fields -> steady state -> j(rho) with errors, Eq. (7) fit, Fig. 2, JSON."""

from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from kinwave.analysis import fields, flux, steady
from kinwave.pipeline.stage_wrapper import Outputs, stage
from kinwave.render import md_figures


@stage("flux_density")
def main(cfg: DictConfig, out: Outputs) -> None:
    f = fields.load(cfg.fields_file)
    state, long = steady.steady_part(f, **cfg.steady)
    dt = float(f.parameters["dt"])
    paper_end = state.time + cfg.paper_window.iterations * dt
    if paper_end > f.times[-1]:
        raise ValueError(f"paper_window.iterations={cfg.paper_window.iterations} x dt={dt} s runs past the "
                         f"end of the record ({f.times[-1]} s)")
    paper = f.window(state.time, paper_end)
    curve_long = flux.flux_density(long, n_blocks=cfg.flux.n_blocks)
    curve_paper = flux.flux_density(paper, n_blocks=cfg.paper_window.n_blocks)
    fit_long = flux.fit_parabola(curve_long, min_samples=cfg.flux.min_samples)
    try:
        fit_paper = flux.fit_parabola(curve_paper, min_samples=cfg.flux.min_samples).as_dict()
    except ValueError:  # too few well-sampled points in 10^4 steps: reported as null
        fit_paper = None
    best = int(np.argmax(curve_long.n))
    ext, ext_err = flux.curve_extremum(curve_long, **cfg.extremum)
    result = {
        "long": curve_long.as_dict(),
        "paper_window": curve_paper.as_dict(),
        "fit_long": fit_long.as_dict(),
        "fit_paper_window": fit_paper,
        "extremum_rho": fit_long.extremum_rho,
        "extremum_rho_err": fit_long.extremum_rho_err,
        "extremum_rho_curve": ext,
        "extremum_rho_curve_err": ext_err,
        "paper_extremum_rho": cfg.paper_extremum_rho,
        "paper_extremum_rho_source": f"{cfg.paper.waves.U_zero_rho.where}: '{cfg.paper.waves.U_zero_rho.quote}'",
        "steady_state_time": state.time,
        "steady_state": state.as_dict(),
        "averaging_window": {
            "long": {"t_start": state.time, "t_end": float(long.times[-1]), "samples": len(long.times),
                     "n_blocks": cfg.flux.n_blocks},
            "paper_window": {"t_start": state.time, "t_end": paper_end, "iterations": cfg.paper_window.iterations,
                             "dt": dt, "samples": len(paper.times), "n_blocks": cfg.paper_window.n_blocks},
            "sample_interval": f.sample_interval,
        },
        "blocking_check": {
            "rho": float(curve_long.rho[best]),
            "j_err_by_n_blocks": {str(b): float(flux.flux_density(long, n_blocks=b).j_err[best])
                                  for b in cfg.blocking_check},
        },
        "min_samples": cfg.flux.min_samples,
        "md_parameters": f.parameters,
    }
    figs = Path(cfg.figures_dir)
    out.json(figs / "flux_density.json", result)
    out.figure(figs / "fig2_flux_density.png", md_figures.fig2(result, min_samples=cfg.flux.min_samples))


if __name__ == "__main__":
    main()
