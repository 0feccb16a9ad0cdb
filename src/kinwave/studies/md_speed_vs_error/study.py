"""The whole speed-against-error measurement on one scene (:func:`study`), in the order its phases
run: warm-up, stability scan, (a) divergence and trajectory deviations, (b) energy balances,
(c) observable runs and their dt-bias fits, cost timing, and the recommendation."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from kinwave.analysis import dt_bias
from kinwave.io.progress import Phases
from kinwave.md.engine import run
from kinwave.md.init import n_particles
from kinwave.md.scene import Scene
from kinwave.studies.md_speed_vs_error.bias import bias_table
from kinwave.studies.md_speed_vs_error.chaos import horizon, log_slope
from kinwave.studies.md_speed_vs_error.cost import (COST_UNIT, interleaved_costs, measured_step_cost, model_cost,
                                                    ranks_alike, stability_limit)
from kinwave.studies.md_speed_vs_error.measurements import (energy_errors, measure_divergence, observable_runs,
                                                            trajectory_deviations)
from kinwave.studies.md_speed_vs_error.observables import replicas
from kinwave.studies.md_speed_vs_error.recommendation import current_setting, recommendation
from kinwave.studies.md_speed_vs_error.result import SpeedVsError, StudyRun, Timings
from kinwave.studies.md_speed_vs_error.setting import Setting, key, steps


def study(scene: Scene, *, rho0: float, seed: int, integrator: str, conf: Mapping[str, Any]) -> StudyRun:
    """Speed against error of the integrators on ``scene`` at ``rho0`` (seed ``seed``; the scene's
    production run uses ``integrator`` at ``scene.dt`` for ``scene.duration`` s), with the options of
    conf/md_speed_vs_error.yaml in ``conf`` (integrators, dts, warmup, stability, trajectory,
    energy, observables, cost, recommendation).

    Returns the result (everything the inputs determine: stability limits, the three error measures,
    the dt-bias fits and verdicts, the recommended setting per scene) and the measured costs (CPU and
    wall seconds per simulated second, which vary from run to run, and the per-step cost ratio they
    imply, the check of the cost model the recommendation ranks by:
    :func:`kinwave.studies.md_speed_vs_error.cost.model_cost`)."""
    tube, grains = scene.tube, scene.grains
    engine = {"skin": scene.skin, "max_overlap": scene.max_overlap}
    integrators, dts = list(conf["integrators"]), conf["dts"]
    warm = float(conf["warmup"]["duration"])
    phases = Phases("md_speed_vs_error")
    state = scene.warmed(rho0, seed, integrator=integrator, duration=warm)
    phases.mark("warm-up")

    stab_s = conf["stability"]["duration"]
    stability = {i: stability_limit(state, tube, grains, integrator=i, dts=list(dts[i]), duration=stab_s,
                                    max_overlap=scene.max_overlap) for i in integrators}
    settings = [(i, float(dt)) for i in integrators for dt in dts[i]
                if stability[i]["largest_stable_dt"] is not None and dt <= stability[i]["largest_stable_dt"]]
    phases.mark("stability scan")

    t = conf["trajectory"]
    reference = (t["reference_integrator"], t["reference_dt"])
    divergence = measure_divergence(state, tube, grains, integrator=t["reference_integrator"],
                                    dt=t["divergence_dt"], duration=t["divergence_duration"],
                                    perturbation=t["perturbation"], ceiling=t["ceiling"], **engine)
    horizon_s = horizon(divergence["rate_per_s"], t["amplification"])
    phases.mark("divergence of two runs")
    traj = trajectory_deviations(state, tube, grains, settings, horizon_s=horizon_s, reference=reference, **engine)
    for r in traj.values():
        r["rms_deviation_over_radius"] = r["rms_deviation_cm"] / grains.radius
    phases.mark("trajectory deviations")
    energy = energy_errors(state, tube, grains, settings, duration=conf["energy"]["duration"], reference=reference,
                           **engine)
    phases.mark("energy balance")
    measured = {k: r for k, r in energy.items() if k != "reference"}
    order = {i: log_slope([r["dt"] for r in traj.values() if r["integrator"] == i],
                          [r["rms_deviation_cm"] for r in traj.values() if r["integrator"] == i]) for i in integrators}
    energy_order = {i: log_slope([r["dt"] for r in measured.values() if r["integrator"] == i],
                                 [r["relative_error"] for r in measured.values() if r["integrator"] == i])
                    for i in integrators}

    o = conf["observables"]
    obs_ref = (o["reference_integrator"], float(o["reference_dt"]))
    obs_settings = [obs_ref] + [s for s in settings if s != obs_ref
                                and energy[key(s)]["relative_error"] < o["asymptotic_energy_error"]]
    # run r of every setting starts from the warm state of seed `seed` + r (r = 0: `state`)
    counts = {key(s): replicas(s[1], o["replica_dt"]) for s in obs_settings}
    counts[key(obs_ref)] = max(counts[key(obs_ref)], o["reference_runs"])
    seeds = [int(seed) + r for r in range(max(counts.values()))]
    states = [state] + [scene.warmed(rho0, q, integrator=integrator, duration=warm) for q in seeds[1:]]
    phases.mark("warm-up of the other seeds")
    phases.start(f"observables: {sum(counts.values())} runs of {o['duration']:g} s on {o['workers']} processes")
    runs = observable_runs(states, tube, grains, obs_settings, counts=counts, duration=o["duration"],
                           settle=o["settle"], sample_interval=o["sample_interval"], n_regions=o["n_regions"],
                           n_blocks=o["n_blocks"], workers=o["workers"], **engine)
    phases.mark("observables")
    blown = {k: v for k, v in runs.items() if isinstance(v, str)}
    if key(obs_ref) in blown:
        raise RuntimeError(f"the observables' reference run blew up: {blown[key(obs_ref)]}")
    fitted = [s for s in obs_settings if key(s) not in blown]
    bias = bias_table(fitted, {k: v for k, v in runs.items() if k not in blown}, reference=obs_ref,
                      min_samples=o["min_samples"], order={i: o["bias_order"] for i in integrators},
                      run_length=o["duration"] - o["settle"], production_length=scene.duration - o["settle"])
    for r in bias["settings"].values():
        r["seeds"] = seeds[: r["replicas"]]
        r["run_duration_s"] = o["duration"]
        r["verdict"] = dt_bias.verdict(r, fraction=conf["recommendation"]["fraction"])

    def timed(s: Setting) -> Callable[[], float]:
        n = steps(conf["cost"]["duration"], s[1])
        return lambda: (run(state, tube, grains, dt=s[1], n_steps=n, integrator=s[0], sample_every=n,
                            keep=False, **engine), n * s[1])[1]

    measured_cost = interleaved_costs({key(s): timed(s) for s in [obs_ref] + settings}, conf["cost"]["repeats"])
    step_cost = {i: float(conf["cost"]["step_cost"][i]) for i in integrators}
    cost = {key(s): model_cost(s, step_cost) for s in [obs_ref] + settings}
    rows = [{"key": k, **r, "cost": cost[k]} for k, r in bias["settings"].items()]
    phases.mark("cost timing")

    sweep = {f"rho0={float(other):g}": scene.warmed(float(other), seed, integrator=integrator, duration=warm)
             for other in conf["recommendation"]["sweep_rho0"]
             if float(other) != float(rho0)}  # the scene itself is `paper_scene`
    rec = recommendation(rows, state=state, sweep_states=sweep, scene=scene, conf=conf, reference_key=key(obs_ref),
                         line_check=bias["line_check_worst"])
    phases.mark("recommendation (stability margin of each scene)")
    current = current_setting(bias["settings"], cost, rec["paper_scene"], current_key=key((integrator, float(scene.dt))),
                              integrator=integrator, dt=float(scene.dt))

    result = SpeedVsError(
        scene={"rho0": rho0, "W": tube.width, "L": tube.length, "N": n_particles(tube, rho0), "seed": seed,
               "warmup_s": warm},
        stability=stability, divergence=divergence, horizon_s=horizon_s, amplification=t["amplification"],
        trajectory=traj, trajectory_order=order, energy=energy, energy_order=energy_order,
        observables={"runs": {k: (v if isinstance(v, str) else {"seeds": seeds[: len(v)],
                                                                "replicas": [x.as_dict() for x in v]})
                              for k, v in runs.items()},
                     "replica_dt": o["replica_dt"], "seeds": seeds,
                     "stat_scale": bias["settings"][key(obs_ref)]["stat_scale"],
                     "blown_up": blown, "bias": bias,
                     "outside_asymptotic_range": sorted(k for k, r in measured.items()
                                                        if r["relative_error"] >= o["asymptotic_energy_error"])},
        cost={"unit": COST_UNIT, "step_cost": step_cost, "settings": cost},
        recommendation=rec, current_config=current)
    timings = Timings(note="medians of interleaved repeats on a machine that may be shared with other jobs",
                      cost=measured_cost, step_cost_measured=measured_step_cost(measured_cost, settings + [obs_ref]),
                      step_cost_model=step_cost,
                      model_ranks_as_measured=ranks_alike(cost, {k: c["cpu_s_per_simulated_s"]
                                                                 for k, c in measured_cost.items()}),
                      phase_seconds=phases.seconds)
    return StudyRun(result, timings)
