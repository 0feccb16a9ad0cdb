"""Stage `report`: paper_figures/REPORT.md, REPORT.html and REPORT.json: a summary generated from the
outputs (kinwave.publish.summary), then the paper's numbers beside ours with verdicts, from the rows
declared in conf/report.yaml (see kinwave.publish.report; the page: kinwave.render.report_page), by the one rule of conf/verdict.yaml. Last
stage of the pipeline: it reads the other stages' outputs and their catalogue sidecars, computes
nothing else.

    python stages/report.py
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, project_root, stage


@stage("report")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.publish import report, summary
    from kinwave.render import report_page as page

    root, figs, sigma = project_root(), Path(cfg.figures_dir), float(cfg.verdict.agreement_sigma)
    rows = [report.build_row(spec, root, sigma)
            for spec in OmegaConf.to_container(cfg.rows, resolve=True)]  # type: ignore[union-attr]
    figures = [report.build_figure(spec, root) for spec in OmegaConf.to_container(cfg.figures, resolve=True)]  # type: ignore[union-attr]
    sections = [page.section(root / p) for p in cfg.get("sections", [])]
    sources = dict(cfg.summary.sources)
    said = summary.sentences(rows, summary.load_sources(sources, root), sigma, sources,
                             OmegaConf.to_container(cfg.paper, resolve=True))  # type: ignore[arg-type]
    count = summary.tally(rows)
    out.text(figs / "REPORT.md", page.markdown(cfg.title, cfg.intro, rows, figures, figs, sections,
                                               summary.markdown(rows, said)))
    out.text(figs / "REPORT.html", page.html_page(cfg.title, cfg.intro, rows, figures, (count, said)))
    out.json(figs / "REPORT.json", {"agreement_sigma": sigma, "summary": {"tally": count, **said},
                                    "rows": [asdict(r) for r in rows]})


if __name__ == "__main__":
    main()
