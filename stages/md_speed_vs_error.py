"""Stage md_speed_vs_error: velocity Verlet and Gear-5 at a range of dt on the paper's scene, error
three ways (trajectory, energy balance, observables) against cost; Pareto figure, JSON, and the
recommended integrator and dt for each scene (kinwave.studies.md_speed_vs_error.study).

The recommendation and the tracked figure rank by a cost model (step_cost / dt, the same on every
run); the measured costs vary from run to run, so they go to ``timings_file`` (untracked), with the
same figure against them beside it.
"""

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinwave.pipeline.stage_wrapper import Outputs, stage


@stage("md_speed_vs_error")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.md.scene import Scene
    from kinwave.pipeline import stage_metrics
    from kinwave.render import accuracy_figures
    from kinwave.studies.md_speed_vs_error.study import study

    sc = cfg.scene
    done = study(Scene.from_config(sc), rho0=sc.rho0, seed=sc.seed, integrator=sc.integrator,
                 conf=OmegaConf.to_container(cfg, resolve=True))
    result, timings = done.result, done.timings
    figs = Path(cfg.figures_dir)
    out.json(figs / "md_speed_vs_error.json", result.to_json())
    stage_metrics.write(out, figs, "md_speed_vs_error", result.to_json())
    out.figure(figs / "md_speed_vs_error.png", accuracy_figures.pareto(
        result, cost=result.model_cost, cost_label=f"cost: {result.cost['unit']} (step_cost / dt)"))
    out.json(cfg.timings_file, timings.to_json())
    out.figure(Path(cfg.timings_file).with_name("md_speed_vs_error_measured.png"), accuracy_figures.pareto(
        result, cost=timings.cpu_cost,
        cost_label=f"measured CPU s per simulated s (median of {cfg.cost.repeats} runs)"))


if __name__ == "__main__":
    main()
