# The MD runs of the wave-velocity sweep (paper, paragraph after Eq. (3): "we measure the wave
# velocities for several values of rho_o (keeping all other parameters fixed as above)"):
# conf/md_run.yaml (the paper scene's parameters) with the sweep's duration. One run by hand:
# stages/md_run.py --config-name md_sweep rho0=.. seed=..; the whole grid: conf/md_sweep_grid.yaml
# (the DVC stage md_sweep). As the `md` node, the scene of stages/wave_velocity.py (which runs
# the MD in-process when given no trajectory), wave_sensitivity and kinetic_limit.
defaults:
  - md_run
  - _self_
duration: 15.0   # s per (rho0, seed)
accuracy:
  note: >-
    15 s per run: the steady state (kinwave.analysis.steady) starts at t_s <= 0.5 s in every run of the sweep,
    leaving >= 14.5 s = 5 blocks of ~2.9 s, each >> the ~0.4 s coherence time of the pattern. Measured
    (make paper, 4 seeds x 15 s): U to +-0.6..3.1 cm/s (errors from the 20 (seed, block) estimates;
    the seed-to-seed errors agree within their own ~40 % uncertainty), below the paper's own
    +-2..11 cm/s and comparable to the method's track-length systematics (1.5-7 cm/s, wave_velocity.md).
    Cost: 20 runs, sum of N over the 5 rho0 of conf/sweep.yaml = 1368 discs x 3e5 steps x 4 seeds
    = 1.6e9 particle-steps.
