"""Stage scale_hypotheses: Fig. 1 and Fig. 2 as the paper would print them under each bookkeeping
hypothesis of the factor 2 in U, beside ours as measured (kinwave.studies.wave_sensitivity.as_printed,
kinwave.render.md_figures.printed_as; docs/wave_sensitivity.md)."""

import json
from pathlib import Path

from omegaconf import DictConfig

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("scale_hypotheses")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.analysis import fields
    from kinwave.analysis.flux_result import FluxDensity
    from kinwave.render import md_figures
    from kinwave.studies import wave_sensitivity as ws

    f = fields.load(cfg.fields_file)
    flux = FluxDensity.read(cfg.flux_file)
    fit = json.loads(Path(cfg.sensitivity_file).read_text())["paper_scale"]["baseline"]["fit"]
    rows = [(h.label, ws.as_printed(f, stride=h.stride, time_factor=h.time_factor, velocity_factor=h.velocity_factor,
                                    strips=cfg.strips), ws.flux_as_printed(flux.long.as_dict(), h.velocity_factor))
            for h in cfg.hypotheses.values()]
    title = (f"The paper's U is s = {fit['s']:.2f} ± {fit['s_err_scaled']:.2f} times ours: Fig. 1 and Fig. 2 as each "
             f"hypothesis would print them (rho0 = {f.parameters.get('rho0', float('nan')):g}, L = {f.length:g} cm)")
    out.figure(Path(cfg.figures_dir) / "scale_hypotheses.png",
               md_figures.printed_as(rows, min_samples=flux.min_samples,
                                     paper_extremum_rho=flux.paper_extremum_rho, title=title))


if __name__ == "__main__":
    main()
