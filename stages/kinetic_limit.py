"""Stage kinetic_limit: does Eq. (3), U = dj/drho, hold in the MD, and at what scale? The matrix
L x Delta x rho0 (kinwave.studies.hydrodynamic_limit) and our U(rho0) against the paper's, shape
against scale (kinwave.studies.shape_vs_scale); docs/kinetic_limit.md."""

import json
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("kinetic_limit")
def main(cfg: DictConfig, out: Outputs) -> None:
    import pandas as pd

    from kinwave.pipeline import stage_metrics
    from kinwave.render import kinetic_limit_figures
    from kinwave.studies import hydrodynamic_limit

    c = OmegaConf.to_container(cfg, resolve=True)
    paper_u = {f"{float(r):.1f}": [float(u), float(e)] for r, u, e in c["shape"]["paper_U"]}
    measure = {**c["measure"], "integrator": c["md"]["integrator"], "steady_cfg": c["steady"],
               "waves_cfg": {k: c["waves"][k] for k in ("max_lag", "min_correlation", "modes", "mode_max_lag")}}
    result = hydrodynamic_limit.study(c["md"], lengths=c["lengths"], region_sizes=c["region_sizes"], rho0s=c["rho0s"],
                                      seeds_per_length=c["seeds_per_length"], base_seed=c["seed"],
                                      workers=c["workers"], measure=measure, slope=c["slope"],
                                      collapse_cfg=c["collapse"],
                                      agreement_sigma=c["verdict"]["agreement_sigma"],
                                      sweep_rows=pd.read_csv(c["shape"]["sweep_table"]).to_dict("records"),
                                      sensitivity=json.loads(Path(c["shape"]["sensitivity"]).read_text()),
                                      paper_u=paper_u)
    figs, data = Path(cfg.figures_dir), Path(cfg.out_dir)
    # the record beside the numbers keeps the verdict in words, as the report prints it
    out.json(data / "kinetic_limit.json", {**result, "conclusions": kinetic_limit_figures.conclusions(result)})
    stage_metrics.write(out, figs, "kinetic_limit", result)
    out.text(figs / "kinetic_limit.csv", kinetic_limit_figures.table_csv(result["rows"]))
    out.text(figs / "kinetic_limit.md", kinetic_limit_figures.markdown(result))
    out.figure(figs / "kinetic_limit.png", kinetic_limit_figures.figure(result))
    out.figure(figs / "kinetic_limit_appendix.png", kinetic_limit_figures.appendix_figure(result))


if __name__ == "__main__":
    main()
