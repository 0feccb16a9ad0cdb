"""Eq. (3) of Lee & Leibig (1994) across runs: U(rho_o) against dJ/drho_o of the flux of homogeneous
states J(rho_o) = rho_o vbar(rho_o), on a fine grid of rho_o, and the transition J crosses.

Lighthill-Whitham's kinetic wave speed of Eq. (3) is the derivative of the flux of homogeneous
states. Each run of a tube of length L at rho_o gives both sides: the ridge speed U of its density
pattern (kinwave.analysis.waves, regions of ``region_size``) and its mean velocity vbar, hence
J = (N / W L) vbar with no counting noise (N is exact). A grid of rho_o gives J(rho_o); its derivative
(kinwave.analysis.homogeneous_flux: a fit that does not straddle a kink) is compared with U.

The runs (:func:`tasks`): the fine grid (one L, several seeds, long runs, the lattice start) and the
transition set (a few rho_o around the sharp rise of J, at several L, from the lattice start and the
random start, a few seeds each, shorter runs) and the paper's scene (its L and four rho_o, both
starts). A run that two sets share (same L, rho_o, seed, start) runs once, at the longer duration.
Every run is a pure function of its seeded start; they go to a pool of processes, longest first.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TextIO

import numpy as np

from kinwave.analysis import fields, steady, wave_run, waves
from kinwave.analysis import homogeneous_flux as hf
from kinwave.io.progress import Progress
from kinwave.md.init import n_particles
from kinwave.md.params import Tube
from kinwave.md.scene import Scene
from kinwave.workers import check_workers, map_in_order


@dataclass(frozen=True, order=True)
class Task:
    """One run: tube length L (cm), rho_o (cm^-2), seed, start (a key of the config's ``starts``),
    duration (s), and the sets that use it."""

    length: float
    rho0: float
    seed: int
    start: str
    duration: float
    sets: tuple[str, ...] = ()

    def cost(self, width: float, dt: float) -> int:
        """Particle-steps of the run: N x duration / dt."""
        return n_particles(Tube(width=width, length=self.length, gravity=1.0), self.rho0) * round(self.duration / dt)

    def label(self) -> str:
        return f"L = {self.length:g} cm, rho0 = {self.rho0:g}, seed {self.seed}, {self.start} start, {self.duration:g} s"


def tasks(run_sets: Mapping[str, Mapping[str, Any]]) -> list[Task]:
    """Every run of ``run_sets`` (name -> {lengths, rho0s, seeds (per length or one count), starts,
    duration}), each (L, rho0, seed, start) once at the longest duration asked, longest first."""
    runs: dict[tuple[float, float, int, str], Task] = {}
    for name, s in run_sets.items():
        for length in s["lengths"]:
            seeds = s["seeds"]
            n_seeds = int({float(k): v for k, v in seeds.items()}[float(length)] if isinstance(seeds, Mapping) else seeds)
            if n_seeds < 1:
                raise ValueError(f"{name}.seeds at L = {length} must be >= 1, got {n_seeds}")
            for rho0 in s["rho0s"]:
                for start in s["starts"]:
                    for seed in range(n_seeds):
                        key = (float(length), float(rho0), seed, str(start))
                        old = runs.get(key)
                        duration = max(float(s["duration"]), old.duration if old else 0.0)
                        sets = (old.sets if old else ()) + (name,)
                        runs[key] = Task(*key, duration, sets)
    return sorted(runs.values(), key=lambda t: (-t.length * t.rho0 * t.duration, t))


def scene_for(md_conf: Mapping[str, Any], task: Task, start: Mapping[str, Any]) -> Scene:
    """The scene of ``md_conf`` with the task's tube length, duration and start (``init`` keys)."""
    return Scene.from_config({**md_conf, "duration": task.duration,
                              "tube": {**md_conf["tube"], "length": task.length},
                              "init": {**md_conf["init"], **start}})


def window_means(t: np.ndarray, x: np.ndarray, interval: float) -> list[float]:
    """Means of ``x`` over consecutive windows of ``interval`` s of the times ``t`` (a coarse record)."""
    k = np.floor((t - t[0]) / interval + 1e-9).astype(int)
    return [float(x[k == i].mean()) for i in range(int(k.max()) + 1) if np.any(k == i)]


def measure_run(f: fields.Fields, *, rho0: float, seed: int, steady_cfg: Mapping[str, Any],
                waves_cfg: Mapping[str, Any], max_lag_check: Sequence[float], flux_n_blocks: int,
                series_interval: float) -> dict[str, Any]:
    """What one run gives: its mean velocity over time (windows of ``series_interval`` s, for branch
    switching), and after its steady start (kinwave.analysis.wave_run.measure) U and the modes'
    phase speeds per block, U for each track length of ``max_lag_check`` (the method's systematics)
    and vbar per block (the same blocks). A run that reaches no steady state or shows no travelling
    pattern is recorded with the reason, not dropped."""
    vcm = f.centre_of_mass_velocity()
    half = len(vcm) // 2
    out: dict[str, Any] = {"N": int(f.counts[0].sum()), "v_series": window_means(f.times, vcm, series_interval),
                           "series_interval": series_interval, "v_last_half": float(vcm[half:].mean())}
    try:
        m = wave_run.measure(f, rho0=rho0, seed=seed, steady_cfg=dict(steady_cfg), waves_cfg=dict(waves_cfg),
                             max_lag_check=list(max_lag_check), flux_n_blocks=flux_n_blocks)
    except (steady.SteadyStateNotReached, ValueError) as exc:
        return {**out, "not_measured": str(exc)}
    kept = vcm[f.times >= m["steady_state_time"]]
    out.update(steady_state_time=m["steady_state_time"], U_blocks=m["U_blocks"], modes=m["modes"],
               mode_U_blocks=m["mode_U_blocks"], U_by_max_lag=m["U_by_max_lag"],
               v_blocks=[float(kept[b].mean()) for b in waves.blocks(len(kept), len(m["U_blocks"]))])
    return out


def _run(args: tuple[dict[str, Any], Task, dict[str, Any], dict[str, Any]]) -> dict[str, Any]:
    md_conf, task, start, measure = args
    scene = scene_for(md_conf, task, start)
    f = fields.from_md_run(scene, task.rho0, task.seed, integrator=measure["integrator"],
                           n_regions=max(3, int(round(task.length / measure["region_size"]))),
                           sample_interval=measure["sample_interval"])
    m = measure_run(f, rho0=task.rho0, seed=task.seed, steady_cfg=measure["steady_cfg"],
                    waves_cfg=measure["waves_cfg"], max_lag_check=measure["max_lag_check"],
                    flux_n_blocks=measure["flux_n_blocks"], series_interval=measure["series_interval"])
    return {"L": task.length, "W": scene.tube.width, "rho0": task.rho0, "seed": task.seed, "start": task.start,
            "duration": task.duration, "sets": list(task.sets), **m}


def run_all(md_conf: Mapping[str, Any], run_tasks: Sequence[Task], *, starts: Mapping[str, Mapping[str, Any]],
            measure: Mapping[str, Any], workers: int, stream: TextIO | None = None) -> list[dict[str, Any]]:
    """Every run of ``run_tasks`` on ``workers`` processes, in task order, with a progress line a run
    on ``stream`` (stderr by default): which run, how many are left, the time left at the
    particle-step rate so far (kinwave.io.progress)."""
    check_workers(workers)
    for t in run_tasks:
        if t.start not in starts:
            raise ValueError(f"start {t.start!r} is not one of the configured starts {sorted(starts)}")
    width, dt = float(md_conf["tube"]["width"]), float(md_conf["dt"])
    costs = [t.cost(width, dt) for t in run_tasks]
    bar = Progress(sum(costs), label="eq3_across_runs", unit="particle-step", stream=stream,
                   log_interval=0.0, tty_interval=0.0)

    def progress(i: int, _: dict[str, Any]) -> None:
        bar.update(costs[i], f"run {i + 1}/{len(run_tasks)} done ({run_tasks[i].label()}), "
                             f"{len(run_tasks) - i - 1} runs left")
        if bar.tty:
            bar.stream.write("\n")

    args = [(dict(md_conf), t, dict(starts[t.start]), dict(measure)) for t in run_tasks]
    return map_in_order(_run, args, workers=workers, on_result=progress)


def _measured(runs: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    return [r for r in runs if "not_measured" not in r]


def run_flux(run: Mapping[str, Any]) -> float:
    """J = (N / W L) vbar of one run: vbar over its steady record, or over its last half if it has none."""
    v = float(np.mean(run["v_blocks"])) if "v_blocks" in run else run["v_last_half"]
    return run["N"] / (run["W"] * run["L"]) * v


def density_row(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """U, vbar and J = (N / W L) vbar at one (L, rho0) from its runs' (seed, block) units, which carry
    both (so their covariance is measured); the seed-to-seed error of J beside it; U's method
    systematic, half the range of the seed-mean U over the track lengths."""
    ok = _measured(runs)
    r0 = runs[0]
    dens = r0["N"] / (r0["W"] * r0["L"])
    u_units = np.concatenate([r["U_blocks"] for r in ok])
    j_units = dens * np.concatenate([r["v_blocks"] for r in ok])
    n = len(u_units)
    u, u_err = waves.mean_and_error(u_units)
    j, j_err = waves.mean_and_error(j_units)
    lags = sorted(ok[0]["U_by_max_lag"], key=float)
    by_lag = [float(np.mean([r["U_by_max_lag"][lag] for r in ok])) for lag in lags]
    per_seed = [run_flux(r) for r in ok]
    return {"L": r0["L"], "rho0": r0["rho0"], "N": r0["N"], "rho": dens, "runs": len(runs), "seeds_measured": len(ok),
            "units": n, "U": float(u), "U_err": float(u_err), "U_sys": 0.5 * (max(by_lag) - min(by_lag)),
            "U_by_max_lag": dict(zip(lags, by_lag)), "v_mean": float(j / dens), "v_mean_err": float(j_err / dens),
            "J": float(j), "J_err": float(j_err),
            "J_err_seeds": float(np.std(per_seed, ddof=1) / np.sqrt(len(per_seed))) if len(per_seed) > 1 else float("nan"),
            "cov_UJ": float(np.cov(u_units, j_units, ddof=1)[0, 1] / n),
            "steady_state_time_max": max(r["steady_state_time"] for r in ok)}


def grid_rows(runs: Sequence[Mapping[str, Any]], *, fit_cfg: Mapping[str, Any],
              agreement_sigma: float) -> tuple[list[dict[str, Any]], hf.PiecewiseFit]:
    """One row per rho0 of the grid: U, J, dJ/drho0 of the piecewise fit, z and the verdict."""
    groups: dict[float, list[Mapping[str, Any]]] = {}
    for r in runs:
        groups.setdefault(r["rho0"], []).append(r)
    rows = [density_row(g) for _, g in sorted(groups.items()) if _measured(g)]
    fit = hf.segment_fit([r["rho"] for r in rows], [r["J"] for r in rows], [r["J_err"] for r in rows], **fit_cfg)
    for i, row in enumerate(rows):
        s = hf.slope_at(fit, i)
        z, sigma = hf.z_score(row["U"], row["U_err"], row["U_sys"], s, row["cov_UJ"])
        row.update(segment=fit.segments.index(fit.segment_of(i)), J_fit=fit.segment_of(i).value(row["rho"]),
                   dJ_drho=s.value, dJ_drho_err=s.error, dJ_drho_sys=s.systematic,
                   sigma=sigma, z=z,
                   holds=bool(abs(z) <= agreement_sigma))
    return rows, fit


def branch_flux(fit: hf.PiecewiseFit, rho: float) -> dict[str, float]:
    """J of each branch at ``rho``: the high-flux (|J| large, dilute) branch is the first segment of the
    fit, the low-flux (dense) branch the last; beyond its segment a branch is extended linearly from
    the segment's end point (its value and slope there)."""
    out = {}
    for name, seg, edge in (("high-flux", fit.segments[0], fit.segments[0].hi - 1),
                            ("low-flux", fit.segments[-1], fit.segments[-1].lo)):
        lo, hi = float(fit.rho[seg.lo]), float(fit.rho[seg.hi - 1])
        if lo <= rho <= hi:
            out[name] = seg.value(rho)
        else:
            x = float(fit.rho[edge])
            out[name] = seg.value(x) + seg.slope(x) * (rho - x)
    return out


def branch_of(fit: hf.PiecewiseFit, rho: float, J: float) -> str:
    """The branch whose J at ``rho`` is nearer ``J``."""
    b = branch_flux(fit, rho)
    return min(b, key=lambda k: abs(J - b[k]))


def classify_runs(runs: Sequence[Mapping[str, Any]], fit: hf.PiecewiseFit) -> list[dict[str, Any]]:
    """Each run's branch (from its J), and the share of its 0.5-s windows on the high-flux branch
    (a run that switches branches has a share between 0 and 1)."""
    out = []
    for r in runs:
        dens = r["N"] / (r["W"] * r["L"])
        windows = [branch_of(fit, dens, dens * v) for v in r["v_series"][1:]]  # the first window is the start
        out.append({"L": r["L"], "rho0": r["rho0"], "seed": r["seed"], "start": r["start"], "duration": r["duration"],
                    "J": run_flux(r), "v_mean": run_flux(r) / dens, "branch": branch_of(fit, dens, run_flux(r)),
                    "high_flux_share": float(np.mean([w == "high-flux" for w in windows])),
                    "U": float(np.mean(r["U_blocks"])) if "U_blocks" in r else float("nan"),
                    "measured": "not_measured" not in r})
    return out


def transition(rows: Sequence[Mapping[str, Any]], fit: hf.PiecewiseFit,
               classified: Sequence[Mapping[str, Any]], paper_rho0s: Sequence[float],
               paper_length: float) -> dict[str, Any]:
    """Where J leaves the high-flux branch (the end of the fit's first segment) and joins the low-flux
    one (the start of its last): J, vbar and U there, the mean slope of J across against the two
    branches' slopes; bistable if runs of one (L, rho0) sit on different branches; the branch of the
    paper's scene (L = ``paper_length``) at each of ``paper_rho0s`` (the majority of its runs)."""
    if len(fit.segments) < 2:
        return {"found": False, "bistable": False, "paper_scene_branch": {}}
    lo, hi = rows[fit.segments[0].hi - 1], rows[fit.segments[-1].lo]
    inside = rows[fit.segments[0].hi - 1:fit.segments[-1].lo + 1]
    groups: dict[tuple[float, float], list[Mapping[str, Any]]] = {}
    for c in classified:
        groups.setdefault((c["L"], c["rho0"]), []).append(c)
    by_group = [{"L": L, "rho0": rho0,
                 **{f"{start}_{b}": sum(1 for c in g if c["start"] == start and c["branch"] == b)
                    for start in sorted({c["start"] for c in g}) for b in ("high-flux", "low-flux")},
                 **{f"U_{start}": [c["U"] for c in g if c["start"] == start] for start in sorted({c["start"] for c in g})},
                 **{f"J_{start}": [c["J"] for c in g if c["start"] == start] for start in sorted({c["start"] for c in g})},
                 "switching": sum(1 for c in g if 0.1 < c["high_flux_share"] < 0.9)}
                for (L, rho0), g in sorted(groups.items())]
    both = [g for g in by_group if len({c["branch"] for c in groups[(g["L"], g["rho0"])]}) > 1]
    scene = {}
    for rho0 in paper_rho0s:
        g = groups.get((float(paper_length), float(rho0)), [])
        n_high = sum(1 for c in g if c["branch"] == "high-flux")
        scene[f"{rho0:g}"] = ("high-flux" if n_high == len(g) else "low-flux" if n_high == 0
                              else f"both ({n_high} of {len(g)} runs high-flux)") if g else "not run"
    return {"found": True, "rho0_low": lo["rho0"], "rho0_high": hi["rho0"], "J_low": lo["J"], "J_high": hi["J"],
            "J_low_err": lo["J_err"], "J_high_err": hi["J_err"], "v_low": lo["v_mean"], "v_high": hi["v_mean"],
            "v_low_err": lo["v_mean_err"], "v_high_err": hi["v_mean_err"],
            "mean_slope": (hi["J"] - lo["J"]) / (hi["rho"] - lo["rho"]),
            "mean_slope_err": math.hypot(hi["J_err"], lo["J_err"]) / (hi["rho"] - lo["rho"]),
            "branch_slopes": [lo["dJ_drho"], hi["dJ_drho"]],
            "U_inside": [{"rho0": r["rho0"], "U": r["U"], "U_err": r["U_err"]} for r in inside],
            "U_max_inside": max(r["U"] for r in inside), "breaks": fit.breaks,
            "bistable": bool(both), "bistable_at": [{"L": g["L"], "rho0": g["rho0"]} for g in both],
            "by_length_and_density": by_group, "paper_scene_branch": scene}


def zeros(rows: Sequence[Mapping[str, Any]], fit: hf.PiecewiseFit) -> dict[str, Any]:
    """The zero of U (linear between the bracketing densities, errors with U's systematic) and the
    zero of dJ/drho0 (kinwave.analysis.homogeneous_flux.slope_zero), and their difference."""
    u = hf.linear_zero([r["rho0"] for r in rows], [r["U"] for r in rows],
                       [math.hypot(r["U_err"], r["U_sys"]) for r in rows])
    d, d_err, how = hf.slope_zero(fit)
    out = {"U_zero": {"value": u[0], "error": u[1]} if u else {"value": float("nan"), "error": float("nan")},
           "dJ_zero": {"value": d, "error": d_err, "how": how}}
    out["zero_difference"] = {"value": out["U_zero"]["value"] - d,
                              "error": math.hypot(out["U_zero"]["error"], d_err)}
    return out


def study_runs(runs: Sequence[Mapping[str, Any]], *, grid_length: float, fit_cfg: Mapping[str, Any],
               agreement_sigma: float, paper_rho0s: Sequence[float], paper_length: float,
               paper_U_zero: float) -> dict[str, Any]:
    """Everything the stage reports, from the runs of :func:`run_all`."""
    grid = [r for r in runs if "grid" in r["sets"] and r["L"] == grid_length and r["start"] == "lattice"]
    rows, fit = grid_rows(grid, fit_cfg=fit_cfg, agreement_sigma=agreement_sigma)
    classified = classify_runs([r for r in runs if set(r["sets"]) & {"transition", "paper_scene"}], fit)
    return {"agreement_sigma": agreement_sigma, "rows": rows, "n_holds": sum(r["holds"] for r in rows),
            "n_rows": len(rows),
            "fit": {"breaks": fit.breaks, "bic": fit.bic,
                    "segments": [{"rho0_first": rows[s.lo]["rho0"], "rho0_last": rows[s.hi - 1]["rho0"],
                                  "degree": s.degree, "chi2": s.chi2, "dof": s.hi - s.lo - s.degree - 1}
                                 for s in fit.segments]},
            "transition": transition(rows, fit, classified, paper_rho0s, paper_length),
            **zeros(rows, fit), "paper_U_zero": paper_U_zero, "runs": classified,
            "not_measured": [{k: r[k] for k in ("L", "rho0", "seed", "start", "not_measured")}
                             for r in runs if "not_measured" in r]}


def check_runs(runs: Sequence[Mapping[str, Any]], run_tasks: Sequence[Task]) -> list[Mapping[str, Any]]:
    """``runs`` read back from an earlier run's runs.json, checked to be the runs of ``run_tasks``
    (same L, rho0, seed, start, duration, in order), else a ValueError naming the first mismatch."""
    if len(runs) != len(run_tasks):
        raise ValueError(f"runs_file holds {len(runs)} runs, the config asks for {len(run_tasks)}")
    for r, t in zip(runs, run_tasks):
        got = (r["L"], r["rho0"], r["seed"], r["start"], r["duration"])
        if got != (t.length, t.rho0, t.seed, t.start, t.duration):
            raise ValueError(f"runs_file run {got} is not the config's {t.label()}")
    return list(runs)
