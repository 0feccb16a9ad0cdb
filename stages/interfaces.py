"""Stage `interfaces`: Fig 3, Fig 4, the contrast numbers and the marching comparison of the
interface model (Lee & Leibig 1994, last third). Thin Hydra entry point: read the config, call
``kinwave.interfaces.model*``, write the outputs atomically, register them in the catalogue.

    python stages/interfaces.py n0=1000 seed=3
    python stages/interfaces.py -m n0=1000,10000 seed=0,1,2
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import h5py
import hydra
import numpy as np
from omegaconf import DictConfig

from kinwave.interfaces import theory
from kinwave.interfaces.ensemble import crossover_time, ensemble, fitted_initial_slope, marching_comparison
from kinwave.interfaces.model import simulate
from kinwave.io import provenance, safe_write
from kinwave.pipeline import stage_wrapper
from kinwave.render import interfaces_figures

PAPER = {
    "m0": ("2W/3", "text on Fig 4 (analytic calculation): 'It is also possible to show exactly that M(0) = 2W/3.'"),
    "m_late_over_w": (2.0, "next paragraph: 'At long times M(t) ~ 2W.' (the paper writes \\approx)"),
    "slope": (None, "abstract/intro and Fig 4: 'the density contrast ... increases linearly with time' (no value)"),
    "n_at_0486": (33, "Fig 3 text: 'after a time t = .486 ... there are only 33 interfaces which remain'"),
    "crossover_time": (None, "Fig 4 text: 'a linear increase in M(t) with a crossover to a nearly constant value' (no value)"),
}


def _write_h5(path: Path, cfg: DictConfig, groups: dict[str, dict[str, tuple[np.ndarray, str]]]) -> Path:
    with safe_write.atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as fh:
            provenance.to_hdf5_attrs(fh, stage_wrapper.provenance_record(cfg, stage="interfaces", seed=cfg.seed))
            for name, datasets in groups.items():
                grp = fh.create_group(name)
                for key, (data, unit) in datasets.items():
                    grp.create_dataset(key, data=data).attrs["unit"] = unit
    return path


@hydra.main(config_path="../conf", config_name="interfaces", version_base="1.3")
def main(cfg: DictConfig) -> None:
    out_dir, fig_dir = Path(cfg.out_dir), Path(cfg.figures_dir)
    model: dict[str, Any] = {"length": cfg.length, "j0": cfg.j0, "r": cfg.r}
    dens = (cfg.rho_min, cfg.rho_max)
    w = (cfg.rho_max - cfg.rho_min) / 2.0
    s_fig3, s_few, s_many, s_slope, s_count, s_march = np.random.SeedSequence(cfg.seed).spawn(6)

    fig3 = simulate(cfg.fig3.n0, *dens, [0.0, cfg.fig3.t], seed=s_fig3, **model)
    interfaces_figures.density_strips(
        fig_dir / "fig3_interfaces.png",
        [(fig3.positions[i], fig3.densities[i], f"({'ab'[i]}) t = {t:g} R L/J0, {fig3.count[i]} interfaces")
         for i, t in enumerate(fig3.times)], length=cfg.length, r=cfg.r)

    t_lin = np.linspace(0.0, cfg.contrast.t_max_linear, cfg.contrast.n_linear)
    t_log = np.concatenate([[0.0], np.geomspace(cfg.contrast.t_min_log, cfg.contrast.t_max_log, cfg.contrast.n_log)])
    t_late = np.asarray(cfg.late.times, dtype=float)
    t_many = np.unique(np.concatenate([t_log, t_late]))
    few = ensemble(cfg.n0, *dens, t_lin, cfg.contrast.runs_paper, s_few, **model)
    many = ensemble(cfg.n0, *dens, t_many, cfg.contrast.runs_many, s_many, **model)
    t_c = cfg.length * cfg.r**2 / (cfg.n0 * cfg.j0 * w)
    slope_ens = ensemble(cfg.n0, *dens, np.concatenate([[0.0], np.asarray(cfg.slope.t_over_tc) * t_c]),
                         cfg.slope.runs, s_slope, **model)
    counts = ensemble(cfg.count.n0, *dens, [cfg.count.t], cfg.count.seeds, s_count, **model).count[:, 0]
    comparison = marching_comparison(cfg.march.n0, *dens, t_log, cfg.march.steps, cfg.march.repeats,
                                     s_march, **model)

    m0_theory = theory.contrast_initial(w, cfg.n0)
    slope_theory = theory.contrast_slope(cfg.n0, w, **model)
    slope, slope_sem = fitted_initial_slope(slope_ens)
    m0_runs = many.contrast[:, 0]
    late = {float(t): many.contrast[:, np.searchsorted(many.times, t)] for t in t_late}
    m_late = late[float(cfg.late.t)]
    theory_lin = theory.contrast_first_generation(t_lin, cfg.n0, w, **model) - m0_theory
    theory_log = theory.contrast_first_generation(many.times, cfg.n0, w, **model) - m0_theory
    mean_few, _ = few.mean_and_sem()
    mean_many, sem_many = many.mean_and_sem()
    sd_many = (many.contrast - many.contrast[:, :1]).std(axis=0, ddof=1)
    interfaces_figures.contrast_figure(
        fig_dir / "fig4_contrast.png",
        few={"t": t_lin, "mean": mean_few, "theory": theory_lin, "tangent": slope_theory * t_lin,
             "runs": cfg.contrast.runs_paper, "n0": cfg.n0, "rho_min": cfg.rho_min, "rho_max": cfg.rho_max},
        many={"t": many.times, "mean": mean_many, "sem": sem_many, "sd": sd_many, "theory": theory_log,
              "tangent": slope_theory * many.times, "runs": cfg.contrast.runs_many, "n0": cfg.n0,
              "two_w": 2 * w, "m0": m0_theory})
    interfaces_figures.speed_vs_error(fig_dir / "interfaces_speed_vs_error.png", comparison)

    t_cross = crossover_time(float(m0_runs.mean()), slope_theory, float(m_late.mean()))
    n_paper = PAPER["n_at_0486"][0]
    summary = {
        "units": "densities in R, times in R L / J0 (L = J0 = R = 1)",
        "model": {"length": cfg.length, "j0": cfg.j0, "r": cfg.r, "rho_min": cfg.rho_min,
                  "rho_max": cfg.rho_max, "w": w, "n0": cfg.n0, "seed": cfg.seed},
        "m0": float(m0_runs.mean()),
        "m0_sem": float(m0_runs.std(ddof=1) / np.sqrt(m0_runs.size)),
        "m0_theory": m0_theory,
        "m0_sd_one_run": float(m0_runs.std(ddof=1)),
        "m0_sd_one_run_theory": theory.contrast_initial_std(w, cfg.n0),
        "m_late_over_w": float(m_late.mean() / w),
        "m_late_over_w_sem": float(m_late.std(ddof=1) / np.sqrt(m_late.size) / w),
        "m_late_t": float(cfg.late.t),
        "m_over_w_at": {f"{t:g}": {"mean": float(v.mean() / w), "sem": float(v.std(ddof=1) / np.sqrt(v.size) / w),
                                   "mean_count": float(many.count[:, np.searchsorted(many.times, t)].mean())}
                        for t, v in late.items()},
        "slope": slope,
        "slope_sem": slope_sem,
        "slope_theory": slope_theory,
        "slope_definition": "dE[M]/dt at t = 0 [R/(R L/J0)]; measured by per-run fits of s t + q t^2 "
                            f"over t/t_c in {list(cfg.slope.t_over_tc)}, t_c = {t_c:g}; theory (J0 W^2/(R^2 L))(4 N0 + 2)/45",
        "crossover_time": t_cross,
        "crossover_definition": f"(M(t = {cfg.late.t:g}) - M(0)) / slope_theory: where the initial tangent meets the late contrast",
        "n_at_0486": {"mean": float(counts.mean()), "std": float(counts.std(ddof=1)),
                      "sem": float(counts.std(ddof=1) / np.sqrt(counts.size)), "seeds": int(counts.size),
                      "n0": cfg.count.n0, "t": cfg.count.t,
                      "fraction_of_seeds_at_or_above_paper": float(np.mean(counts >= n_paper)),
                      "fig3_run": int(fig3.count[-1])},
        "marching": {k: v for k, v in comparison.items() if not k.startswith("exact_c")},
        "paper": {key: {"value": value, "where": where} for key, (value, where) in PAPER.items()},
    }
    summary["paper_vs_ours"] = [
        {"quantity": "m0", "paper": f"2W/3 = {m0_theory:.4f}", "ours": summary["m0"], "ours_sem": summary["m0_sem"]},
        {"quantity": "m_late_over_w", "paper": "about 2", "ours": summary["m_late_over_w"],
         "ours_sem": summary["m_late_over_w_sem"], "at_t": summary["m_late_t"]},
        {"quantity": "slope", "paper": "linear rise, no value", "ours": slope, "ours_sem": slope_sem,
         "theory": slope_theory},
        {"quantity": "n_at_0486", "paper": n_paper, "ours": summary["n_at_0486"]["mean"],
         "ours_sd": summary["n_at_0486"]["std"], "ours_sem": summary["n_at_0486"]["sem"]},
        {"quantity": "crossover_time", "paper": "crossover seen, no value", "ours": t_cross},
    ]
    json_path = safe_write.write_json(fig_dir / "interfaces.json", summary)
    h5_path = _write_h5(out_dir / "interfaces.h5", cfg, {
        "fig3": {"positions_t0": (fig3.positions[0], "L"), "densities_t0": (fig3.densities[0], "R"),
                 "positions_t": (fig3.positions[1], "L"), "densities_t": (fig3.densities[1], "R")},
        "contrast_few": {"time": (few.times, "R L / J0"), "contrast": (few.contrast, "R"), "count": (few.count, "1")},
        "contrast_many": {"time": (many.times, "R L / J0"), "contrast": (many.contrast, "R"), "count": (many.count, "1")},
        "slope_runs": {"time": (slope_ens.times, "R L / J0"), "contrast": (slope_ens.contrast, "R")},
        "count_at_t": {"count": (counts, "1")},
        "marching": {"time": (t_log, "R L / J0"), "exact_contrast": (comparison["exact_contrast"], "R"),
                     "exact_count": (comparison["exact_count"], "1")},
    })
    stage_wrapper.register_all(
        [fig_dir / "fig3_interfaces.png", fig_dir / "fig4_contrast.png",
         fig_dir / "interfaces_speed_vs_error.png", json_path, h5_path],
        stage="interfaces", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
