# Wave velocity of density fluctuations in one MD run (rho0, seed) (paper, paragraph after Eq. (3)).
defaults:
  - base/hydra
  - paper@paper              # the paper's numbers (conf/paper.yaml)
  - sweep@sweep              # the sweep's rho0 grid and seeds (conf/sweep.yaml)
  - md_sweep@md              # the MD scene of the sweep (conf/md_sweep.yaml = conf/md_run.yaml + duration)
  - analysis/fields@fields
  - analysis/steady@steady
  - analysis/waves@waves
  - _self_
rho0: ref:sweep.rho0.3        # cm^-2, one of the sweep's (dvc.yaml sets it per job)
seed: 0
md:
  rho0: ref:rho0
  seed: ref:seed
trajectory: null             # path of an md_run trajectory of this (rho0, seed); null: run the MD in-process
max_lag_check: [0.1, 0.2, 0.4, 0.8]  # s; U over the whole steady record for several track lengths (method systematics)
flux_n_blocks: 10            # batch means for this run's own j(rho) (beyond the paper: one j(rho)?)
accuracy:
  note: >-
    U per run is the mean over waves.n_blocks blocks of the steady record; its error is from the
    (seed, block) scatter once the seeds are pooled (stage wave_velocity_table). See md_sweep.yaml for
    the duration and what it buys.
