"""Stage md_speed_vs_error: velocity Verlet and Gear-5 at a range of dt on the paper's scene, error
three ways (trajectory, energy balance, observables) against cost; Pareto figure, JSON, and the
recommended integrator and dt for each scene (kinwave.studies.md_speed_vs_error; issue 6)."""

from pathlib import Path

import hydra
import numpy as np
from omegaconf import DictConfig

from kinwave.io import safe_write
from kinwave.md import Grains, State, Tube, initial_state, n_particles, run, steps_for
from kinwave.pipeline import stage_wrapper
from kinwave.render import accuracy_figures
from kinwave.studies import md_speed_vs_error as acc


def warmed(tube: Tube, grains: Grains, rho0: float, sc: DictConfig, duration: float, seed: int) -> State:
    """The scene's initial state for ``seed`` flowed for ``duration`` s at its own dt and
    integrator, as a fresh state (time 0, no integrator history) so every setting starts alike."""
    s0 = initial_state(tube, grains, rho0, velocity_scale=sc.init.velocity_scale,
                       rng=np.random.default_rng(seed), jitter=sc.init.jitter)
    end = run(s0, tube, grains, dt=sc.dt, n_steps=steps_for(duration, sc.dt), integrator=sc.integrator,
              sample_every=steps_for(duration, sc.dt), keep=False, skin=sc.engine.skin,
              max_overlap=sc.engine.max_overlap).final
    return State(end.positions.copy(), end.velocities.copy())


def safe_choice(rows: list[dict], state: State, tube: Tube, grains: Grains, cfg: DictConfig) -> dict | None:
    """The cheapest accepted row whose integrator still survives at stability_margin x its dt."""
    def survives(r: dict) -> bool:
        return acc.survives(state, tube, grains, integrator=r["integrator"],
                            dt=r["dt"] * cfg.recommendation.stability_margin,
                            duration=cfg.stability.duration, max_overlap=cfg.scene.engine.max_overlap)[0]

    r = acc.recommend(rows, fraction=cfg.recommendation.fraction, accept=survives)
    return None if r is None else {"key": r["key"], "integrator": r["integrator"], "dt": r["dt"],
                                   "cost": r["cost"], "worst_bias_over_stat": r["worst"],
                                   "worst_observable": r["worst_observable"]}


@hydra.main(config_path="../conf", config_name="md_speed_vs_error", version_base="1.3")
def main(cfg: DictConfig) -> None:
    sc = cfg.scene
    tube, grains = Tube(**sc.tube), Grains(**sc.grains)
    engine = {"skin": sc.engine.skin, "max_overlap": sc.engine.max_overlap}
    state = warmed(tube, grains, sc.rho0, sc, cfg.warmup.duration, sc.seed)

    stability = {i: acc.stability_limit(state, tube, grains, integrator=i, dts=list(cfg.dts[i]),
                                        duration=cfg.stability.duration, max_overlap=sc.engine.max_overlap)
                 for i in cfg.integrators}
    settings = [(i, float(dt)) for i in cfg.integrators for dt in cfg.dts[i]
                if stability[i]["largest_stable_dt"] is not None and dt <= stability[i]["largest_stable_dt"]]

    t = cfg.trajectory
    divergence = acc.measure_divergence(state, tube, grains, integrator=t.reference_integrator,
                                        dt=t.divergence_dt, duration=t.divergence_duration,
                                        perturbation=t.perturbation, ceiling=t.ceiling, **engine)
    horizon = acc.horizon(divergence["rate_per_s"], t.amplification)
    traj = acc.trajectory_deviations(state, tube, grains, settings, horizon_s=horizon,
                                     reference=(t.reference_integrator, t.reference_dt), **engine)
    for r in traj.values():
        r["rms_deviation_over_radius"] = r["rms_deviation_cm"] / grains.radius
    energy = acc.energy_errors(state, tube, grains, settings, duration=cfg.energy.duration,
                               reference=(t.reference_integrator, t.reference_dt), **engine)
    order = {i: acc.log_slope([r["dt"] for r in traj.values() if r["integrator"] == i],
                              [r["rms_deviation_cm"] for r in traj.values() if r["integrator"] == i])
             for i in cfg.integrators}
    energy_order = {i: acc.log_slope([r["dt"] for k, r in energy.items() if k != "reference" and r["integrator"] == i],
                                     [r["relative_error"] for k, r in energy.items()
                                      if k != "reference" and r["integrator"] == i]) for i in cfg.integrators}

    o = cfg.observables
    obs_ref = (o.reference_integrator, float(o.reference_dt))
    obs_settings = [obs_ref] + [s for s in settings if s != obs_ref
                                and energy[acc.key(s)]["relative_error"] < o.asymptotic_energy_error]
    # run r of every setting starts from the warm state of seed scene.seed + r (r = 0: `state`)
    counts = {acc.key(s): acc.replicas(s[1], o.replica_dt) for s in obs_settings}
    counts[acc.key(obs_ref)] = max(counts[acc.key(obs_ref)], o.reference_runs)
    seeds = [int(sc.seed) + r for r in range(max(counts.values()))]
    states = [state] + [warmed(tube, grains, sc.rho0, sc, cfg.warmup.duration, q) for q in seeds[1:]]
    runs = acc.observable_runs(states, tube, grains, obs_settings, counts=counts,
                               duration=o.duration, settle=o.settle, sample_interval=o.sample_interval,
                               n_regions=o.n_regions, n_blocks=o.n_blocks, **engine)
    blown = {k: v for k, v in runs.items() if isinstance(v, str)}
    if acc.key(obs_ref) in blown:
        raise RuntimeError(f"the observables' reference run blew up: {blown[acc.key(obs_ref)]}")
    fitted = [s for s in obs_settings if acc.key(s) not in blown]
    bias = acc.bias_table(fitted, {k: v for k, v in runs.items() if k not in blown}, reference=obs_ref,
                          min_samples=o.min_samples, order={i: o.bias_order for i in cfg.integrators},
                          run_length=o.duration - o.settle, production_length=sc.duration - o.settle)
    for k, r in bias["settings"].items():
        r["seeds"] = seeds[: r["replicas"]]
        r["run_duration_s"] = o.duration
        r["verdict"] = acc.verdict(r, fraction=cfg.recommendation.fraction)

    def one(s: tuple[str, float]):
        n = steps_for(cfg.cost.duration, s[1])
        return lambda: (run(state, tube, grains, dt=s[1], n_steps=n, integrator=s[0], sample_every=n,
                            keep=False, **engine), n * s[1])[1]

    cost = acc.interleaved_costs({acc.key(s): one(s) for s in [obs_ref] + settings}, cfg.cost.repeats)
    rows = [{"key": k, **r, "cost": cost[k][cfg.cost.basis]} for k, r in bias["settings"].items()]

    recommendation = {"fraction": cfg.recommendation.fraction,
                      "stability_margin": cfg.recommendation.stability_margin,
                      "rule": (f"cheapest setting (median {cfg.cost.basis}) whose fitted |bias| + 2 sigma "
                               f"is below {cfg.recommendation.fraction} x the statistical error of the "
                               f"scene's {sc.duration:g} s production run for the mean velocity and every "
                               f"compared j(rho), and whose integrator survives "
                               f"{cfg.recommendation.stability_margin} x its dt for {cfg.stability.duration:g} s "
                               f"from the scene's steady state"),
                      "paper_scene": safe_choice(rows, state, tube, grains, cfg),
                      "sweep_scenes": {}}
    for rho0 in cfg.recommendation.sweep_rho0:
        s_rho = warmed(tube, grains, rho0, sc, cfg.warmup.duration, sc.seed)
        recommendation["sweep_scenes"][f"rho0={rho0:g}"] = safe_choice(rows, s_rho, tube, grains, cfg)
    rec = recommendation["paper_scene"]
    # Resolution-limited: a cheaper setting than the choice fails only by its error bar (its point
    # estimate of |bias| is below the fraction), so more data could still change the choice. (The
    # reference has the smallest bias bound by construction; it is a genuine choice only when every
    # cheaper setting is biased by its point estimate alone.)
    unresolved = acc.unresolved_cheaper(rows, rec, fraction=cfg.recommendation.fraction)
    recommendation["resolution_limited"] = bool(unresolved)
    recommendation["unresolved_cheaper"] = unresolved
    recommendation["is_reference"] = rec is not None and rec["key"] == acc.key(obs_ref)
    # Diagnostic, not part of the rule: the largest |z| of a dt^2 term added to each integrator's line
    recommendation["line_check"] = bias["line_check_worst"]
    cur = acc.key((sc.integrator, float(sc.dt)))
    current = {"key": cur, "integrator": sc.integrator, "dt": float(sc.dt),
               "matches_recommendation": rec is not None and rec["key"] == cur,
               "accepted": cur in bias["settings"] and bias["settings"][cur]["verdict"] == "accepted",
               **({f: bias["settings"][cur][f] for f in ("verdict", "worst", "worst_observable", "worst_point_over_stat",
                                                         "worst_point_observable")} if cur in bias["settings"] else {}),
               "cost": cost.get(cur, {}).get(cfg.cost.basis),
               "cost_over_recommended": (cost[cur][cfg.cost.basis] / rec["cost"]
                                         if rec is not None and cur in cost else None)}

    result = {
        "scene": {"rho0": sc.rho0, "W": tube.width, "L": tube.length, "N": n_particles(tube, sc.rho0),
                  "seed": sc.seed, "warmup_s": cfg.warmup.duration},
        "machine_note": "wall times on a 2-core machine shared with other jobs: medians of interleaved repeats",
        "stability": stability,
        "divergence": divergence, "horizon_s": horizon, "amplification": t.amplification,
        "trajectory": traj, "trajectory_order": order,
        "energy": energy, "energy_order": energy_order,
        "observables": {"runs": {k: (v if isinstance(v, str) else {"seeds": seeds[: len(v)],
                                                                   "replicas": [x.as_dict() for x in v]})
                                 for k, v in runs.items()},
                        "replica_dt": o.replica_dt, "seeds": seeds,
                        "stat_scale": bias["settings"][acc.key(obs_ref)]["stat_scale"],
                        "blown_up": blown, "bias": bias,
                        "outside_asymptotic_range": sorted(
                            k for k, r in energy.items()
                            if k != "reference" and r["relative_error"] >= o.asymptotic_energy_error)},
        "cost": cost, "cost_basis": cfg.cost.basis,
        "recommendation": recommendation,
        "current_config": current,
    }
    figs = Path(cfg.figures_dir)
    paths = [safe_write.write_json(figs / "md_speed_vs_error.json", result),
             accuracy_figures.pareto(result, figs / "md_speed_vs_error.png")]
    stage_wrapper.register_all(paths, stage="md_speed_vs_error", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
