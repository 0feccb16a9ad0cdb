"""Stage bin_fields: trajectory -> density/velocity fields in vertical regions (HDF5) + Fig. 1."""

from pathlib import Path

import hydra
from omegaconf import DictConfig

from kinwave.analysis import fields
from kinwave.pipeline import stage_wrapper
from kinwave.render import md_figures


@hydra.main(config_path="../conf", config_name="bin_fields", version_base="1.3")
def main(cfg: DictConfig) -> None:
    f = fields.from_h5md(cfg.trajectory, **cfg.fields)
    out = fields.save(Path(cfg.out_dir) / "fields.h5", f,
                      stage_wrapper.provenance_record(cfg, stage="bin_fields", seed=cfg.seed))
    window = f.window(cfg.fig1.t_start, cfg.fig1.t_end)
    figs = Path(cfg.figures_dir)
    paths = [out,
             md_figures.fig1_grayscale(window, figs / "fig1_fields.png"),
             md_figures.fig1_color(window, figs / "fig1_fields_color.png")]
    stage_wrapper.register_all(paths, stage="bin_fields", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
