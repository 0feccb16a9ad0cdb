"""Stage `report`: paper_figures/REPORT.md, REPORT.html and REPORT.json, the paper's numbers beside
ours with verdicts, from the rows declared in conf/report.yaml (see kinwave.pipeline.report). Last stage of
the pipeline: it reads the other stages' outputs and their catalogue sidecars, computes nothing else.

    python stages/report.py
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from kinwave.io import safe_write
from kinwave.pipeline import report, stage_wrapper


@hydra.main(config_path="../conf", config_name="report", version_base="1.3")
def main(cfg: DictConfig) -> None:
    root, out = stage_wrapper.project_root(), Path(cfg.figures_dir)
    specs = OmegaConf.to_container(cfg.rows, resolve=True)
    rows = [report.build_row(spec, root, float(cfg.agreement_sigma)) for spec in specs]  # type: ignore[union-attr]
    figures = [report.build_figure(spec, root) for spec in OmegaConf.to_container(cfg.figures, resolve=True)]  # type: ignore[union-attr]
    sections = [report.section(root / p) for p in cfg.get("sections", [])]
    paths = [
        safe_write.write_text(out / "REPORT.md", report.markdown(cfg.title, cfg.intro, rows, figures, out, sections)),
        safe_write.write_text(out / "REPORT.html", report.html_page(cfg.title, cfg.intro, rows, figures)),
        safe_write.write_json(out / "REPORT.json", {"agreement_sigma": cfg.agreement_sigma,
                                                "rows": [asdict(r) for r in rows]}),
    ]
    stage_wrapper.register_all(paths, stage="report", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
