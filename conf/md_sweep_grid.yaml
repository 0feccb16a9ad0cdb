# The MD runs of the wave-velocity sweep as one Hydra multirun on the cores of this machine: the
# scene of conf/md_sweep.yaml at every rho0 and seed of conf/sweep.yaml, one md_run job each, two at
# a time (the `cores` launcher: one job per core). The DVC stage md_sweep runs
#   python stages/md_run.py --config-name md_sweep_grid -m
# Each job is an ordinary md_run (resumable, catalogued with its own rho0 and seed); by hand, a part
# of the grid: the same command with e.g. rho0=10.0,15.0 after -m (an override replaces the grid's).
defaults:
  - md_sweep
  - sweep@sweep              # the grid, read once from conf/sweep.yaml
  - override hydra/launcher: cores
  - _self_

hydra:
  sweeper:
    params:                  # Hydra's sweep over the grid: "10.0,15.0,..." from the lists of conf/sweep.yaml
      rho0: ${kw_csv:${sweep.rho0}}
      seed: ${kw_csv:${sweep.seeds}}
progress: false              # a log line every few seconds per job, not a bar
out_dir: data/md/sweep/rho0=${rho0}/seed=${seed}
