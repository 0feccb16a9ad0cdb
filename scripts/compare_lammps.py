#!/usr/bin/env python
"""Physics cross-check: the paper scene in kinwave and in LAMMPS, several seeds each.

Scene: the paper's (Lee & Leibig 1994, text after Eqs. (1a)-(1b)), read from conf/md_run.yaml
(rho0 = 25, W = 1, L = 15, a = 0.1, k_n = 1e6, gamma_n = gamma_s = 5e2, dt = 5e-5, the default mass,
the initial-state and engine settings). For every seed one initial state (kinwave.md.initial_state)
starts both engines; both are sampled every 5 ms (the paper's
Fig. 1 interval). After the transient (--transient, default 2 s: in this scene the centre-of-mass
velocity is inside its steady band from t = 0.4 s, conf/md_run.yaml) each engine's records are
pooled over seeds and compared: mean v_y of all particles, and j(rho) = rho <v_y | rho> in 15
regions of 1 cm^2 (kinwave.analysis.flux), errors by batch means (--blocks-per-seed blocks in each run). Writes ``crosscheck.json`` and
``crosscheck.png`` to --out and prints the summary.

    .venv/bin/python scripts/compare_lammps.py --seeds 0,1,2,3,4,5,6,7     # 30 s each, ~8 min
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from kinwave.analysis.fields import Fields, bin_fields
from kinwave.analysis.flux import FluxCurve, flux_density
from kinwave.io import provenance, safe_write
from kinwave.md import Grains, Tube, initial_state, lammps, run, steps_for
from kinwave.studies.lammps_comparison import curve_agreement, mean_velocity, pool, z_score

N_REGIONS = 15  # paper: "we divide the tube into 15 vertical regions of equal length"
SAMPLE_INTERVAL = 5.0e-3  # s, paper: fields "measured at every 5 ms"


def _parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="0,1,2,3", help="comma-separated seeds of the initial states")
    p.add_argument("--duration", type=float, default=None, help="simulated s per run (default: the config's)")
    p.add_argument("--transient", type=float, default=2.0, help="s discarded at least, before averaging")
    p.add_argument("--config", type=Path, default=Path("conf/md_run.yaml"),
                   help="the MD scene: rho0, dt, tube, grains, init, engine")
    p.add_argument("--blocks-per-seed", type=int, default=5, help="batch-means blocks in each run")
    p.add_argument("--min-samples", type=int, default=200,
                   help="compare j(rho) only where both engines have this many (region, time) samples")
    p.add_argument("--out", type=Path, default=Path("data/lammps_compare"))
    args = p.parse_args(argv)
    args.seeds = [int(s) for s in args.seeds.split(",") if s]
    return args


def _fields(times: np.ndarray, positions: np.ndarray, velocities: np.ndarray, tube: Tube) -> Fields:
    return bin_fields(times, positions, velocities, length=tube.length, width=tube.width,
                      n_regions=N_REGIONS)


def _drift_z(records: list[Fields], n_blocks: int) -> float:
    """Steadiness check of the averaged part: z of (mean v_y of its first half - its second half)."""
    halves = [pool([f.window(f.times[0], f.times[len(f.times) // 2]) for f in records]),
              pool([f.window(f.times[len(f.times) // 2]) for f in records])]
    (a, a_err), (b, b_err) = (mean_velocity(h, n_blocks=n_blocks) for h in halves)
    return z_score(a, a_err, b, b_err)


def _summary(curve: FluxCurve, v: tuple[float, float]) -> dict[str, object]:
    return {"mean_velocity": v[0], "mean_velocity_err": v[1], "flux_curve": curve.as_dict()}


def _plot(path: Path, curves: dict[str, FluxCurve], min_samples: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for (name, c), shift in zip(curves.items(), (-0.12, 0.12)):
        ok = c.n >= min_samples
        ax.errorbar(c.rho[ok] + shift, c.j[ok], yerr=c.j_err[ok], fmt="o", ms=3, capsize=2, label=name)
    ax.set_xlabel(r"density $\rho$ (cm$^{-2}$)")
    ax.set_ylabel(r"flux $j(\rho)=\rho\langle v_y|\rho\rangle$ (cm$^{-1}$ s$^{-1}$)")
    ax.set_title("paper scene, kinwave vs LAMMPS (points offset by $\\pm$0.12)", fontsize=9)
    ax.legend()
    fig.tight_layout()
    safe_write.save_figure(fig, path)


def main(argv: list[str]) -> int:
    args = _parse(argv)
    # composed as a stage composes it (its defaults list brings the paper's numbers, conf/paper.yaml)
    with initialize_config_dir(config_dir=str(args.config.resolve().parent), version_base="1.3"):
        cfg = compose(args.config.stem)
    args.duration = float(cfg.duration if args.duration is None else args.duration)
    tube, grains = Tube(**cfg.tube), Grains(**cfg.grains)
    n_steps = steps_for(args.duration, cfg.dt)
    every = steps_for(SAMPLE_INTERVAL, cfg.dt)
    records: dict[str, list[Fields]] = {"kinwave": [], "lammps": []}
    timing: dict[str, float] = {"kinwave": 0.0, "lammps": 0.0}
    for seed in args.seeds:
        state = initial_state(tube, grains, cfg.rho0, velocity_scale=cfg.init.velocity_scale,
                              jitter=cfg.init.jitter, rng=np.random.default_rng(seed))
        t0 = time.perf_counter()
        traj = run(state, tube, grains, dt=cfg.dt, n_steps=n_steps, sample_every=every,
                   skin=cfg.engine.skin, max_overlap=cfg.engine.max_overlap)
        timing["kinwave"] += time.perf_counter() - t0
        records["kinwave"].append(_fields(traj.times, traj.positions, traj.velocities, tube))
        t0 = time.perf_counter()
        res = lammps.run_lammps(state.positions, state.velocities, tube, grains, dt=cfg.dt,
                                n_steps=n_steps, dump_every=every)
        timing["lammps"] += time.perf_counter() - t0
        records["lammps"].append(_fields(res.times, res.positions, res.velocities, tube))
        print(f"seed {seed}: done ({timing['kinwave']:.0f} s kinwave, {timing['lammps']:.0f} s lammps so far)",
              file=sys.stderr, flush=True)
    t_cut = args.transient
    n_blocks = args.blocks_per_seed * len(args.seeds)
    curves, velocities, out = {}, {}, {}
    for name, recs in records.items():
        steady = [f.window(t_cut) for f in recs]
        pooled = pool(steady)
        curves[name] = flux_density(pooled, n_blocks=n_blocks)
        velocities[name] = mean_velocity(pooled, n_blocks=n_blocks)
        out[name] = _summary(curves[name], velocities[name])
        out[name]["drift_z_first_vs_second_half"] = _drift_z(steady, max(2, n_blocks // 2))
        out[name]["run_seconds_total"] = timing[name]
    agreement = curve_agreement(curves["kinwave"], curves["lammps"], min_samples=args.min_samples)
    v_k, v_l = velocities["kinwave"], velocities["lammps"]
    result = {
        "scene": OmegaConf.to_container(OmegaConf.masked_copy(cfg, [k for k in cfg if k not in ("out_dir", "figures_dir")]),
                                        resolve=True) | {"config_file": str(args.config)},
        "seeds": args.seeds, "duration": args.duration, "averaged_from": t_cut, "n_blocks": n_blocks,
        "engines": out,
        "mean_velocity_z": z_score(v_k[0], v_k[1], v_l[0], v_l[1]),
        "flux_agreement": agreement.as_dict(),
        "provenance": provenance.record(vars(args) | {"out": str(args.out), "config": str(args.config)}, seed=None,
                                        stage="compare_lammps"),
    }
    safe_write.write_json(args.out / "crosscheck.json", result)
    _plot(args.out / "crosscheck.png", curves, args.min_samples)
    print(json.dumps({"mean_velocity": {k: v for k, v in velocities.items()},
                      "mean_velocity_z": result["mean_velocity_z"], "averaged_from_s": t_cut,
                      "flux_chi2": agreement.chi2, "flux_dof": agreement.dof,
                      "flux_p_value": agreement.p_value, "max_abs_z": result["flux_agreement"]["max_abs_z"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
