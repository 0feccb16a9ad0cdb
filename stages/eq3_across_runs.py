"""Stage eq3_across_runs: Eq. (3) across runs. U(rho0) of each run against dJ/drho0 of the flux of
homogeneous states J(rho0) = rho0 vbar(rho0) on a fine rho0 grid, and the transition J crosses
(kinwave.studies.eq3_across_runs; docs/kinetic_limit.md)."""

import json
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("eq3_across_runs")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.pipeline import stage_metrics
    from kinwave.render import eq3_figures
    from kinwave.studies import eq3_across_runs as study

    c = OmegaConf.to_container(cfg, resolve=True)
    tasks = study.tasks(c["run_sets"])
    if c["runs_file"] is None:
        measure = {**c["measure"], "integrator": c["md"]["integrator"], "steady_cfg": c["steady"],
                   "waves_cfg": {k: c["waves"][k] for k in ("n_blocks", "max_lag", "min_correlation", "modes",
                                                            "mode_max_lag")}}
        runs = study.run_all(c["md"], tasks, starts=c["starts"], measure=measure, workers=c["workers"])
    else:
        runs = study.check_runs(json.loads(Path(c["runs_file"]).read_text())["runs"], tasks)
    result = study.study_runs(runs, grid_length=c["grid_length"], fit_cfg=c["fit"],
                              agreement_sigma=c["verdict"]["agreement_sigma"],
                              paper_rho0s=c["run_sets"]["paper_scene"]["rho0s"],
                              paper_length=c["run_sets"]["paper_scene"]["lengths"][0],
                              paper_U_zero=c["paper_U_zero"])
    result["particle_steps"] = sum(t.cost(c["md"]["tube"]["width"], c["md"]["dt"]) for t in tasks)
    figs, data = Path(cfg.figures_dir), Path(cfg.out_dir)
    out.json(data / "runs.json", {"runs": runs})
    out.json(figs / "eq3_across_runs.json", result)
    stage_metrics.write(out, figs, "eq3_across_runs", result)
    out.text(figs / "eq3_across_runs.csv", eq3_figures.table_csv(result["rows"]))
    out.text(figs / "eq3_across_runs.md", eq3_figures.markdown(result))
    out.figure(figs / "eq3_across_runs.png", eq3_figures.figure(result))


if __name__ == "__main__":
    main()
