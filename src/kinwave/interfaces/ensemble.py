"""Ensembles of interface-model runs and the numbers read off them for the paper's Figs 3 and 4:
contrast curves, the measured initial slope, the late-time contrast, the crossover time, N(t) at
a fixed time, and fixed-step marching against the exact solver (speed against error); and
:func:`study`, all of it for one config (conf/interfaces.yaml) against the paper's numbers.

Every run draws its initial state from its own child of a ``numpy.random.SeedSequence``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from kinwave.interfaces import theory
from kinwave.interfaces.march import march
from kinwave.interfaces.model import evolve, initial_state, simulate
from kinwave.io import provenance
from kinwave.workers import map_in_order


@dataclass(frozen=True)
class Ensemble:
    """N(t) and M(t) of independent runs: arrays of shape (runs, times)."""

    times: np.ndarray
    count: np.ndarray
    contrast: np.ndarray

    def mean_and_sem(self) -> tuple[np.ndarray, np.ndarray]:
        """Mean of M(t) - M(0) over runs and its standard error (runs are independent)."""
        d = self.contrast - self.contrast[:, :1]
        return d.mean(axis=0), d.std(axis=0, ddof=1) / np.sqrt(d.shape[0])


def ensemble(
    n0: int, rho_min: float, rho_max: float, times: Sequence[float] | np.ndarray, runs: int,
    seed: np.random.SeedSequence, *, workers: int = 1, **model: Any,
) -> Ensemble:
    """``runs`` independent runs of ``simulate`` (no snapshots), seeded by children of ``seed``,
    spread over ``workers`` processes (the same numbers on one)."""
    t = np.asarray(times, dtype=float)
    tasks = [(n0, rho_min, rho_max, t, child, model) for child in seed.spawn(runs)]
    results = map_in_order(_one_run, tasks, workers=workers)
    count = np.array([r[0] for r in results], dtype=np.int64).reshape(runs, t.size)
    contrast = np.array([r[1] for r in results], dtype=float).reshape(runs, t.size)
    return Ensemble(t, count, contrast)


def _one_run(task: tuple[Any, ...]) -> tuple[np.ndarray, np.ndarray]:
    n0, rho_min, rho_max, t, child, model = task
    run = simulate(n0, rho_min, rho_max, t, seed=child, snapshots=False, **model)
    return run.count, run.contrast


def fitted_initial_slope(ens: Ensemble) -> tuple[float, float]:
    """Initial slope of M(t) from a per-run least-squares fit M(t) - M(0) = s t + q t^2 (the t^2
    term absorbs the curvature of the early regime); returns the mean of s and its standard error."""
    t = ens.times[1:]
    design = np.vstack([t, t * t]).T
    d = (ens.contrast - ens.contrast[:, :1])[:, 1:]
    s = np.linalg.lstsq(design, d.T, rcond=None)[0][0]
    return float(s.mean()), float(s.std(ddof=1) / np.sqrt(s.size))


def crossover_time(m0: float, slope: float, m_late: float) -> float:
    """Where the initial tangent M(0) + slope t reaches the late-time contrast."""
    return (m_late - m0) / slope


def _median_seconds(fn: Any, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def marching_comparison(
    n0: int, rho_min: float, rho_max: float, times: np.ndarray, steps: Sequence[int], repeats: int,
    seed: np.random.SeedSequence, *, length: float, j0: float, r: float,
) -> dict[str, Any]:
    """One initial state evolved exactly and by fixed-step marching with dt = times[-1]/steps.

    Errors against the exact run over ``times``: max |M_dt - M|, and max |N_dt - N|/N; costs are
    median wall times of ``repeats`` runs (compilation excluded by a warm-up call).
    """
    x, rho = initial_state(n0, rho_min, rho_max, length=length, r=r, rng=np.random.default_rng(seed))
    model = {"length": length, "j0": j0, "r": r}
    exact = evolve(x, rho, times, snapshots=False, **model)
    rows = []
    march(x, rho, times[:1], float(times[-1]), **model)  # compile
    for n_steps in steps:
        dt = float(times[-1]) / n_steps
        count, contrast = march(x, rho, times, dt, **model)
        rows.append({
            "steps": int(n_steps),
            "dt": dt,
            "max_abs_error_contrast": float(np.max(np.abs(contrast - exact.contrast))),
            "max_rel_error_count": float(np.max(np.abs(count - exact.count) / exact.count)),
            "seconds": _median_seconds(lambda dt=dt: march(x, rho, times, dt, **model), repeats),
        })
    exact_seconds = _median_seconds(lambda: evolve(x, rho, times, snapshots=False, **model), repeats)
    return {"n0": n0, "exact_seconds": exact_seconds, "exact_events": exact.n_events, "marching": rows,
            "exact_contrast": exact.contrast, "exact_count": exact.count}


# Each measured quantity of the study and the conf/paper.yaml entry of the paper's statement of it
PAPER_KEYS = {"m0": "m0_over_w", "m_late_over_w": "m_late_over_w", "slope": "linear_rise",
              "n_at_0486": "fig3_remaining", "crossover_time": "linear_rise"}


@dataclass(frozen=True)
class Study:
    """What :func:`study` measured: ``summary`` (the numbers, JSON-ready, beside the paper's),
    ``strips`` (Fig. 3: positions, densities, label per panel), ``few`` / ``many`` (Fig. 4 panels),
    ``marching`` (errors and measured seconds of fixed-step marching), ``groups`` (the arrays, by
    HDF5 group: name -> (data, unit)) and ``timings`` (the measured seconds, which vary run to run)."""

    summary: dict[str, Any]
    strips: list[tuple[np.ndarray, np.ndarray, str]]
    few: dict[str, Any]
    many: dict[str, Any]
    marching: dict[str, Any]
    groups: dict[str, dict[str, tuple[np.ndarray, str]]]
    timings: dict[str, Any]


def study(conf: Mapping[str, Any], paper: Mapping[str, Any]) -> Study:
    """The interface model of the paper's last third on one config (conf/interfaces.yaml: the model
    length, j0, r, rho_min, rho_max, n0, seed, workers and the fig3, contrast, slope, late, count,
    march options): Fig. 3's run, Fig. 4's ensembles, M(0) against 2W/3, the initial slope against the exact
    (J0 W^2/(R^2 L))(4 N0 + 2)/45, the late contrast against 2W, N(t = fig3.t) against the paper's
    count, and marching against the exact solver. ``paper``: the ``interfaces`` node of conf/paper.yaml."""
    model: dict[str, Any] = {"length": conf["length"], "j0": conf["j0"], "r": conf["r"]}
    dens = (conf["rho_min"], conf["rho_max"])
    n0, w = conf["n0"], (conf["rho_max"] - conf["rho_min"]) / 2.0
    s_fig3, s_few, s_many, s_slope, s_count, s_march = np.random.SeedSequence(conf["seed"]).spawn(6)
    c, sl, late_c, cnt, mc = conf["contrast"], conf["slope"], conf["late"], conf["count"], conf["march"]
    n_paper = paper["fig3_remaining"]["value"]
    workers = conf["workers"]

    fig3 = simulate(conf["fig3"]["n0"], *dens, [0.0, conf["fig3"]["t"]], seed=s_fig3, **model)
    t_lin = np.linspace(0.0, c["t_max_linear"], c["n_linear"])
    t_log = np.concatenate([[0.0], np.geomspace(c["t_min_log"], c["t_max_log"], c["n_log"])])
    t_late = np.asarray(late_c["times"], dtype=float)
    few = ensemble(n0, *dens, t_lin, c["runs_paper"], s_few, workers=workers, **model)
    many = ensemble(n0, *dens, np.unique(np.concatenate([t_log, t_late])), c["runs_many"], s_many,
                    workers=workers, **model)
    t_c = conf["length"] * conf["r"] ** 2 / (n0 * conf["j0"] * w)
    slope_ens = ensemble(n0, *dens, np.concatenate([[0.0], np.asarray(sl["t_over_tc"]) * t_c]), sl["runs"],
                         s_slope, workers=workers, **model)
    counts = ensemble(cnt["n0"], *dens, [cnt["t"]], cnt["seeds"], s_count, workers=workers, **model).count[:, 0]
    comparison = marching_comparison(mc["n0"], *dens, t_log, mc["steps"], mc["repeats"], s_march, **model)

    m0_theory = theory.contrast_initial(w, n0)
    slope_theory = theory.contrast_slope(n0, w, **model)
    slope, slope_sem = fitted_initial_slope(slope_ens)
    m0_runs = many.contrast[:, 0]
    late = {float(t): many.contrast[:, np.searchsorted(many.times, t)] for t in t_late}
    m_late = late[float(late_c["t"])]
    mean_few, _ = few.mean_and_sem()
    mean_many, sem_many = many.mean_and_sem()
    few_fig = {"t": t_lin, "mean": mean_few, "runs": c["runs_paper"], "n0": n0, "rho_min": conf["rho_min"],
               "rho_max": conf["rho_max"], "tangent": slope_theory * t_lin,
               "theory": theory.contrast_first_generation(t_lin, n0, w, **model) - m0_theory}
    many_fig = {"t": many.times, "mean": mean_many, "sem": sem_many, "runs": c["runs_many"], "n0": n0,
                "sd": (many.contrast - many.contrast[:, :1]).std(axis=0, ddof=1),
                "theory": theory.contrast_first_generation(many.times, n0, w, **model) - m0_theory,
                "tangent": slope_theory * many.times, "two_w": 2 * w, "m0": m0_theory}
    ours_t = fig3.count[-1]
    strips = [(fig3.positions[0], fig3.densities[0], f"(a) t = 0, {fig3.count[0]} interfaces (paper: "
                                                      f"{paper['fig3_n0']['value']})"),
              (fig3.positions[1], fig3.densities[1], f"(b) t = {fig3.times[1]:g} R L/J0, {ours_t} interfaces "
                                                      f"(paper: {n_paper}; over {counts.size} seeds "
                                                      f"{counts.mean():.1f} ± {counts.std(ddof=1):.1f} s.d.)")]

    t_cross = crossover_time(float(m0_runs.mean()), slope_theory, float(m_late.mean()))
    marching = {k: v for k, v in comparison.items() if not k.startswith("exact_c")}  # errors and seconds
    summary: dict[str, Any] = {
        "units": "densities in R, times in R L / J0 (L = J0 = R = 1)",
        "model": {"length": conf["length"], "j0": conf["j0"], "r": conf["r"], "rho_min": conf["rho_min"],
                  "rho_max": conf["rho_max"], "w": w, "n0": n0, "seed": conf["seed"]},
        "m0": float(m0_runs.mean()),
        "m0_sem": float(m0_runs.std(ddof=1) / np.sqrt(m0_runs.size)),
        "m0_theory": m0_theory,
        "m0_sd_one_run": float(m0_runs.std(ddof=1)),
        "m0_sd_one_run_theory": theory.contrast_initial_std(w, n0),
        "m_late_over_w": float(m_late.mean() / w),
        "m_late_over_w_sem": float(m_late.std(ddof=1) / np.sqrt(m_late.size) / w),
        "m_late_t": float(late_c["t"]),
        "m_over_w_at": {f"{t:g}": {"mean": float(v.mean() / w), "sem": float(v.std(ddof=1) / np.sqrt(v.size) / w),
                                   "mean_count": float(many.count[:, np.searchsorted(many.times, t)].mean())}
                        for t, v in late.items()},
        "slope": slope,
        "slope_sem": slope_sem,
        "slope_theory": slope_theory,
        "slope_definition": "dE[M]/dt at t = 0 [R/(R L/J0)]; measured by per-run fits of s t + q t^2 "
                            f"over t/t_c in {list(sl['t_over_tc'])}, t_c = {t_c:g}; theory (J0 W^2/(R^2 L))(4 N0 + 2)/45",
        "crossover_time": t_cross,
        "crossover_definition": f"(M(t = {late_c['t']:g}) - M(0)) / slope_theory: where the initial tangent meets the late contrast",
        "n_at_0486": {"mean": float(counts.mean()), "std": float(counts.std(ddof=1)),
                      "sem": float(counts.std(ddof=1) / np.sqrt(counts.size)), "seeds": int(counts.size),
                      "n0": cnt["n0"], "t": cnt["t"],
                      "fraction_of_seeds_at_or_above_paper": float(np.mean(counts >= n_paper)),
                      "fig3_run": int(ours_t)},
        "marching": {"n0": marching["n0"], "exact_events": marching["exact_events"],
                     "marching": [{k: v for k, v in row.items() if k != "seconds"} for row in marching["marching"]]},
        "paper": {name: {"entry": f"paper.interfaces.{entry}", **paper[entry]} for name, entry in PAPER_KEYS.items()},
    }
    summary["paper_vs_ours"] = [
        {"quantity": "m0", "paper": f"2W/3 = {m0_theory:.4f}", "ours": summary["m0"], "ours_sem": summary["m0_sem"]},
        {"quantity": "m_late_over_w", "paper": f"about {paper['m_late_over_w']['value']:g}",
         "ours": summary["m_late_over_w"], "ours_sem": summary["m_late_over_w_sem"], "at_t": summary["m_late_t"]},
        {"quantity": "slope", "paper": "linear rise, no value", "ours": slope, "ours_sem": slope_sem,
         "theory": slope_theory},
        {"quantity": "n_at_0486", "paper": n_paper, "ours": summary["n_at_0486"]["mean"],
         "ours_sd": summary["n_at_0486"]["std"], "ours_sem": summary["n_at_0486"]["sem"]},
        {"quantity": "crossover_time", "paper": "crossover seen, no value", "ours": t_cross},
    ]
    groups = {
        "fig3": {"positions_t0": (fig3.positions[0], "L"), "densities_t0": (fig3.densities[0], "R"),
                 "positions_t": (fig3.positions[1], "L"), "densities_t": (fig3.densities[1], "R")},
        "contrast_few": {"time": (few.times, "R L / J0"), "contrast": (few.contrast, "R"), "count": (few.count, "1")},
        "contrast_many": {"time": (many.times, "R L / J0"), "contrast": (many.contrast, "R"),
                          "count": (many.count, "1")},
        "slope_runs": {"time": (slope_ens.times, "R L / J0"), "contrast": (slope_ens.contrast, "R")},
        "count_at_t": {"count": (counts, "1")},
        "marching": {"time": (t_log, "R L / J0"), "exact_contrast": (comparison["exact_contrast"], "R"),
                     "exact_count": (comparison["exact_count"], "1")},
    }
    timings = {"note": "median wall seconds of fixed-step marching and of the exact solver on one initial state",
               "n0": mc["n0"], "repeats": mc["repeats"], "exact_seconds": comparison["exact_seconds"],
               "marching": [{"steps": r["steps"], "seconds": r["seconds"]} for r in comparison["marching"]]}
    return Study(summary, strips, few_fig, many_fig, marching, groups, timings)


def save(path: str | Path, groups: Mapping[str, Mapping[str, tuple[np.ndarray, str]]],
         record: dict[str, Any]) -> Path:
    """The arrays of :attr:`Study.groups` as an HDF5 file: one group each, every dataset with its
    ``unit`` attribute; the provenance ``record`` (:mod:`kinwave.io.provenance`) on the root."""
    with h5py.File(path, "w") as fh:
        provenance.to_hdf5_attrs(fh, record)
        for name, datasets in groups.items():
            grp = fh.create_group(name)
            for key, (data, unit) in datasets.items():
                grp.create_dataset(key, data=data).attrs["unit"] = unit
    return Path(path)
