"""Stage bin_fields: trajectory -> density/velocity fields in vertical regions (HDF5) + Fig. 1.

The config is checked first, then the trajectory (its catalogue hash, HDF5 integrity, its datasets,
finite frames without gaps, its scene against ``scene``: kinwave.analysis.field_inputs); the outputs appear only when all of it succeeded.
"""

from pathlib import Path

from omegaconf import DictConfig

from kinwave.pipeline.stage_wrapper import Outputs, config_dict, provenance_record, stage


@stage("bin_fields")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.analysis import field_inputs, fields
    from kinwave.render import md_figures

    field_inputs.check_config(config_dict(cfg))
    f = fields.from_h5md(cfg.trajectory, **cfg.fields, require_catalogued=True, scene=cfg.scene)
    field_inputs.check_window(cfg.trajectory, f.times, cfg.fig1.t_start, cfg.fig1.t_end)
    fields_path = Path(cfg.out_dir) / "fields.h5"
    fields.save(out.path(fields_path), f, provenance_record(cfg, stage="bin_fields", seed=cfg.seed))
    window = f.window(cfg.fig1.t_start, cfg.fig1.t_end)
    figs = Path(cfg.figures_dir)
    out.figure(figs / "fig1_fields.png", md_figures.fig1_grayscale(window), formats=("pdf",))
    out.figure(figs / "fig1_fields_color.png", md_figures.fig1_color(window))


if __name__ == "__main__":
    main()
