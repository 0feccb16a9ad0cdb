# @package _global_
# Hydra settings shared by every stage (included from each stage's defaults list).
# - no chdir: stages write to fixed paths taken from the config, relative to the repository root,
#   so DVC can declare them as outputs;
# - Hydra's own timestamped logs go to the ignored .hydra_runs/, never under data/.
hydra:
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [out_dir, figures_dir, progress]
  # the wall time of a whole multirun, untracked (.kinwave/runs/; kinwave.pipeline.multirun_record)
  callbacks:
    multirun_record:
      _target_: kinwave.pipeline.multirun_record.MultirunRecord
  run:
    dir: .hydra_runs/${hydra.job.name}/${now:%Y%m%d-%H%M%S-%f}
  sweep:
    dir: .hydra_runs/${hydra.job.name}/multirun-${now:%Y%m%d-%H%M%S-%f}
    subdir: ${hydra.job.num}
# Where a stage run by hand writes: its own folder per job, named after the stage and the job's
# overrides (dvc.yaml passes fixed paths instead). Kept here rather than in each stage's config so
# that a stage config holds plain values only, which `dvc exp run -S 'conf/<stage>.yaml:key=value'`
# can rewrite (DVC resolves every interpolation of the file it edits, and cannot resolve Hydra's).
out_dir: data/runs/${hydra:job.name}/${kw_run_name:${hydra:job.override_dirname}}
figures_dir: ${out_dir}
# Where a stage that measures run-dependent values (wall times of its speed-against-error study)
# writes them: untracked by git and DVC, per stage and job.
timings_file: .kinwave/timings/${kw_path_key:${out_dir}}/timings.json
