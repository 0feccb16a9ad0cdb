# Wave velocities against the kinetic-wave prediction U = dj/drho (Eq. (3)) and the paper's values;
# beyond the paper: one j(rho) for all rho0? non-dispersive waves?
defaults:
  - base/hydra
  - paper@paper                  # the paper's numbers (conf/paper.yaml)
  - verdict@verdict              # the one verdict rule (conf/verdict.yaml)
  - _self_
seed: 0                          # provenance only: no random draws
# every wave.json matching runs_glob is used, grouped by its rho0 (the sweep's values and seeds are
# set once, in conf/sweep.yaml; for a Hydra multirun use runs_glob='data/runs/wave_velocity/*/wave.json')
runs_glob: data/wave_velocity/*/*/wave.json
flux_density: paper_figures/flux_density.json                # the paper scene's j(rho) and Eq. (7) fit
paper_wave_velocity: ref:paper.waves.wave_velocity.value   # the paper's (rho0, U, U_err), cm s^-1
slope:
  half_width: 3.0                # cm^-2; dj/drho from a quadratic through the points within rho0 +- 3
  min_samples: 50                # points with fewer (region, time) samples are not used
accuracy:
  note: >-
    The errors are statistical: U from the scatter of (seed, block) estimates; dj/drho from the
    fitted local quadratic (scaled by sqrt(chi2/dof) when > 1). The local quadratic over +-3 cm^-2 has
    a truncation error ~ j''' h^2 / 6, negligible against the statistical error for the smooth curves
    measured here.
