# U(rho0) of every MD run of the sweep as one Hydra multirun on the cores of this machine: the
# measurement of conf/wave_velocity.yaml on the trajectory of each rho0 and seed of conf/sweep.yaml
# (stage md_sweep, conf/md_sweep_grid.yaml), two jobs at a time. The DVC stage wave_velocity runs
#   python stages/wave_velocity.py --config-name wave_velocity_grid -m
defaults:
  - wave_velocity
  - override hydra/launcher: cores
  - _self_

hydra:
  sweeper:
    params:                  # the grid of conf/sweep.yaml (composed by wave_velocity.yaml as `sweep`)
      rho0: ${kw_csv:${sweep.rho0}}
      seed: ${kw_csv:${sweep.seeds}}
trajectory: data/md/sweep/rho0=${rho0}/seed=${seed}/trajectory.h5
out_dir: data/wave_velocity/rho0=${rho0}/seed=${seed}
