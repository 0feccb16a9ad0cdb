"""Stage metrics: the report's numbers as one flat metrics file (metrics.json) and the tables
behind `dvc plots` (plots/*.csv), from the outputs of the other stages."""

import json
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, project_root, stage


def _json(path: str) -> dict:
    return json.loads(Path(path).read_text())


@stage("metrics")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.analysis.flux_result import FluxDensity
    from kinwave.pipeline import config_refs
    from kinwave.publish import metrics, plot_data
    from kinwave.studies.md_speed_vs_error.result import SpeedVsError

    declared = OmegaConf.to_container(OmegaConf.load(cfg.inputs.report_rows))
    specs = config_refs.resolve({"rows": declared["rows"], "paper": OmegaConf.to_container(cfg.paper)})["rows"]  # their {ref:paper...}
    values = metrics.metrics(specs, _json(cfg.inputs.report)["rows"])  # type: ignore[arg-type]
    values |= metrics.key_metrics(OmegaConf.to_container(cfg.extra, resolve=True), project_root())  # type: ignore[arg-type]
    figs = Path(cfg.figures_dir)
    out.json(figs / "metrics.json", values)
    plots = out.folder(figs / "plots")  # its files depend on the config: no stale one kept
    out.text(plots / "flux_density.csv", plot_data.csv_text(
        plot_data.flux_curve(FluxDensity.read(cfg.inputs.flux_density), _json(cfg.inputs.eq7_fit))))
    out.text(plots / "contrast.csv", plot_data.csv_text(
        plot_data.contrast_curve(Path(cfg.inputs.interfaces_h5), _json(cfg.inputs.contrast_theory))))
    for integrator, rows in plot_data.md_pareto(SpeedVsError.from_json(_json(cfg.inputs.md_speed_vs_error))).items():
        out.text(plots / f"md_pareto_{integrator}.csv", plot_data.csv_text(rows))


if __name__ == "__main__":
    main()
