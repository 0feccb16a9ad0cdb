"""The same-run slopes of dj/drho are phase speeds: a measurement-path check on one MD run.

With N fixed, Cov(j, rho)/Var(rho) over (time, region) samples is, by Parseval, the power-weighted
mean over Fourier modes of c_m = Re<j_m rho_m*>/<|rho_m|^2>, and by continuity c_m is mode m's phase
speed (kinwave.analysis.kinetic_limit.mode_decomposition; docs/kinetic_limit.md). On one run of the
paper scene's parameters (L, rho0 and seed below, regions of 1 cm, fields every 5 ms, after its steady
start) this prints one JSON object a line: the regression slope and the same slope rebuilt from the
modes (equal to round-off), the ridge U, and per mode m its power share, c_m and the phase speed U_m
of kinwave.analysis.waves.mode_speeds (an independent measurement: the phase drift of rho_m); and
the instrument slope at each lag of the kinetic_limit config's ``measure.iv_scan_lags``.

    python scripts/same_run_slopes.py [--rho0 10] [--length 15] [--duration 10] [--seed 0]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from kinwave.analysis import fields, kinetic_limit as kl, steady, waves
from kinwave.md.scene import Scene
from kinwave.pipeline.config_refs import resolve
from kinwave.pipeline.stage_wrapper import project_root


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rho0", type=float, default=10.0)
    ap.add_argument("--length", type=float, default=15.0)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    with initialize_config_dir(config_dir=str(project_root() / "conf"), version_base="1.3"):
        cfg = compose(config_name="kinetic_limit", overrides=["out_dir=x", "figures_dir=x", "timings_file=x"])
    c = resolve(OmegaConf.to_container(cfg, resolve=True))
    md = {**c["md"], "duration": args.duration, "tube": {**c["md"]["tube"], "length": args.length}}
    scene = Scene.from_config(md)
    traj = scene.run(args.rho0, args.seed, integrator=md["integrator"])
    n = int(round(args.length))
    half = fields.from_trajectory(traj.times, traj.positions, traj.velocities, length=args.length,
                                  width=scene.tube.width, n_regions=2 * n,
                                  sample_interval=c["measure"]["sample_interval"])
    whole = fields.from_trajectory(traj.times, traj.positions, traj.velocities, length=args.length,
                                   width=scene.tube.width, n_regions=n, sample_interval=c["measure"]["sample_interval"])
    state, kept = steady.steady_part(whole, **c["steady"])
    h = half.window(state.time)
    rf = kl.from_half_binned(h.counts, h.velocity, length=args.length, width=scene.tube.width)
    dec = kl.mode_decomposition(rf)
    est = kl.estimates(kl.moments(rf, lag=1, modes=[1]), n_modes=1, region_length=rf.region_length, length=args.length)
    dt = kept.sample_interval
    u = waves.track_peak(kept.density, dt, kept.region_length, max_lag=c["waves"]["max_lag"],
                         min_correlation=c["waves"]["min_correlation"]).U
    modes = [int(m) for m in dec["modes"] if 2 * m < n]
    um = waves.mode_speeds(kept.density, dt, args.length, modes, max_lag=c["waves"]["mode_max_lag"])
    print(json.dumps({"rho0": args.rho0, "L": args.length, "seed": args.seed, "steady_from": state.time,
                      "slope_ols": dec["slope"], "slope_from_modes": dec["slope_from_modes"], "U_ridge": u,
                      "slope_eiv": est["slope_eiv"], "vbar": est["v_mean"]}))
    base = kl.moments(rf, lag=1, modes=[1])
    lags = c["measure"]["iv_scan_lags"]
    scan = [kl.estimates(kl.with_lag(base, s), n_modes=1, region_length=rf.region_length, length=args.length)
            for s in kl.lag_moments(rf, lags)]
    print(json.dumps({"iv_lags": lags, "slope_iv": [e["slope_iv"] for e in scan],
                      "iv_correlation": [e["iv_correlation"] for e in scan]}))
    share = dec["power"] / dec["power"].sum()
    for i, m in enumerate(modes):
        print(json.dumps({"mode": m, "power_share": float(share[i]), "c_m": float(dec["ratio"][i]),
                          "U_m_phase": float(um[i])}))


if __name__ == "__main__":
    main()
