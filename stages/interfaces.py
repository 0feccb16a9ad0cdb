"""Stage `interfaces`: Fig 3, Fig 4, the contrast numbers and the marching comparison of the
interface model (Lee & Leibig 1994, last third; kinwave.interfaces.ensemble.study).

    python stages/interfaces.py n0=1000 seed=3
    python stages/interfaces.py -m n0=1000,10000 seed=0,1,2

Beside the ensemble's arrays (out_dir/interfaces.h5), out_dir/contrast_theory.json holds the analytic
first-generation contrast M_1(t) - M(0) at the times of Fig. 4(b)'s many-run ensemble, the theory
curve the plot data draws beside the measured mean.

The measured seconds of marching vary from run to run: they go to ``timings_file`` (untracked), with
the speed-against-error figure against them beside it; the tracked one is against the number of steps.
"""

from __future__ import annotations

import sys
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, provenance_record, stage


@stage("interfaces")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.interfaces import cost, ensemble
    from kinwave.pipeline import stage_metrics
    from kinwave.render import interfaces_figures

    conf = OmegaConf.to_container(cfg, resolve=True)
    line = cost.announce(*cost.study_cost(conf))  # refuses, before computing, what cannot fit
    if line:
        print(f"[kinwave] stage interfaces: {line}", file=sys.stderr, flush=True)
    res = ensemble.study(conf, conf["paper"]["interfaces"])
    figs = Path(cfg.figures_dir)
    out.figure(figs / "fig3_interfaces.png", interfaces_figures.density_strips(res.strips, length=cfg.length, r=cfg.r),
               formats=("pdf",))
    out.figure(figs / "fig4_contrast.png", interfaces_figures.contrast_figure(res.few, res.many), formats=("pdf",))
    steps = [row["steps"] for row in res.marching["marching"]]
    out.figure(figs / "interfaces_speed_vs_error.png", interfaces_figures.speed_vs_error(
        res.marching, cost=steps, cost_label="fixed time steps over the run (cost per step ~ interfaces left)"))
    out.json(figs / "interfaces.json", res.summary)
    stage_metrics.write(out, figs, "interfaces", res.summary)
    out.json(cfg.timings_file, res.timings)
    out.figure(Path(cfg.timings_file).with_name("interfaces_speed_vs_error_measured.png"),
               interfaces_figures.speed_vs_error(
                   res.marching, cost=[row["seconds"] for row in res.marching["marching"]],
                   exact_cost=res.marching["exact_seconds"],
                   cost_label=f"wall time of one run, s (median of {cfg.march.repeats})"))
    ensemble.save(out.path(Path(cfg.out_dir) / "interfaces.h5"), res.groups,
                  provenance_record(cfg, stage="interfaces", seed=cfg.seed))
    out.json(Path(cfg.out_dir) / "contrast_theory.json", {"t": res.many["t"], "M1_minus_M0": res.many["theory"]})


if __name__ == "__main__":
    main()
