"""Stage md_run: one MD run of the tube, written as an H5MD trajectory, resumable.

Writes ``${out_dir}/trajectory.h5`` (frames every ``sample_interval``, marked complete) and
``${out_dir}/final_state.npz`` (the double-precision end state), both catalogued, only when the run
has finished: a failed or killed run leaves a finished run's files as they were. The whole config
is checked first (kinwave.md.run_config), before any file is touched. While it runs, its frames
and state are saved every ``checkpoint_interval`` under ``.kinwave/checkpoints/`` (not an output:
``dvc repro`` does not delete them); started again with the same config after a kill, the stage
resumes from the last good checkpoint and ends bit for bit where an uninterrupted run ends.
``engine.backend=lammps`` runs it on LAMMPS over ``engine.mpi_ranks`` MPI ranks (kinwave.md.backend).
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from kinwave.pipeline.stage_wrapper import Outputs, config_dict, project_root, provenance_record, stage


@stage("md_run")
def main(cfg: DictConfig, out: Outputs) -> None:
    from kinwave.md import backend, checkpoint, resumable, run_config
    from kinwave.md.scene import Scene

    conf = config_dict(cfg)
    fp = resumable.fingerprint(conf)
    folder = resumable.work_dir(project_root(), cfg.out_dir, fp)
    plan = run_config.check(conf, out_dir=cfg.out_dir, work_dir=folder)
    engine = backend.check(conf)
    traj_path = out.path(Path(cfg.out_dir) / "trajectory.h5")   # takes the lock on out_dir
    final_path = out.path(Path(cfg.out_dir) / "final_state.npz")
    scene = Scene.from_config(conf)
    final = engine.run(scene, cfg.rho0, cfg.seed, integrator=cfg.integrator, folder=folder, fp=fp,
                       checkpoint_every=plan.checkpoint_every, max_step=cfg.engine.max_step,
                       progress=cfg.progress)
    params = {**scene.parameters(cfg.rho0, cfg.seed, cfg.integrator), **engine.parameters(),
              "config_fingerprint": fp}
    resumable.write_trajectory(traj_path, folder, box=(scene.tube.width, scene.tube.length), parameters=params,
                               provenance=provenance_record(cfg, stage="md_run", seed=cfg.seed))
    checkpoint.save(final_path, final, {"fingerprint": fp})
    out.on_success(lambda: resumable.clear(folder))


if __name__ == "__main__":
    main()
