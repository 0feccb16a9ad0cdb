# Sensitivity of the measured wave velocity U(rho0) to what the paper leaves open or we chose, and
# to readings of its stated model, at the paper's four densities (paper.waves.wave_velocity; our
# sweep, paper_figures/wave_velocity.md, finds about half of each). docs/wave_sensitivity.md.
defaults:
  - base/hydra
  - paper@paper              # the paper's numbers (conf/paper.yaml)
  - verdict@verdict          # the one verdict rule (conf/verdict.yaml)
  - md_sweep@md              # the scene: conf/md_run.yaml (paper parameters) ...
  - analysis/fields@fields   # ... binned as the paper: 15 regions, every 5 ms
  - analysis/steady@steady
  - analysis/waves@waves
  - _self_
seed: 0                      # provenance only; the runs use `seeds` (md.seed / md.rho0 are not used)
seeds: [0, 1]                # 2 independent runs per (variant, rho0)
workers: 2                   # processes the independent runs are spread over (the 2 cores); same numbers on 1
rho0s:                       # cm^-2: the paper's four densities, where ours is ~half the paper's
  - ref:paper.waves.wave_velocity.value.0.0
  - ref:paper.waves.wave_velocity.value.1.0
  - ref:paper.waves.wave_velocity.value.2.0
  - ref:paper.waves.wave_velocity.value.3.0
md:
  duration: 16.0             # s per run (see accuracy)
# One change at a time from the baseline (conf/md_run.yaml); a key a variant leaves out keeps the
# baseline's value. mass_factor multiplies grains.mass = pi a^2 x 1 g cm^-2 (the paper gives no mass;
# it enters only through k_n / m); gamma_factor multiplies gamma_n and gamma_s; pair_mass / wall_mass
# are the damping's effective mass m_e / m of a disc-disc / disc-wall contact (the paper: m_e =
# m_i m_j / (m_i + m_j), 1/2 and 1); gear_c0 is Gear-5's corrector coefficient of the position (ours
# 3/20, for velocity-dependent forces; 3/16 is the coefficient for forces of the position alone).
variants:
  baseline: {mass_factor: 1.0, integrator: verlet}
  mass_quarter: {mass_factor: 0.25, integrator: verlet}   # stiffer, shorter, more elastic contacts
  mass_half: {mass_factor: 0.5, integrator: verlet}
  mass_double: {mass_factor: 2.0, integrator: verlet}
  mass_quadruple: {mass_factor: 4.0, integrator: verlet}       # softer: contacts 1.74x longer and deeper
  gear5: {mass_factor: 1.0, integrator: gear5}          # the paper's 5th-order predictor-corrector, c0 = 3/20
  gear5_c0_3_16: {mass_factor: 1.0, integrator: gear5, gear_c0: 0.1875}
  gamma_half: {mass_factor: 1.0, integrator: verlet, gamma_factor: 0.5}   # gamma_n = gamma_s = 250
  damping_on_m: {mass_factor: 1.0, integrator: verlet, pair_mass: 1.0}    # disc-disc damping gamma m, not gamma m/2
  wall_mass_half: {mass_factor: 1.0, integrator: verlet, wall_mass: 0.5}
  wall_mass_double: {mass_factor: 1.0, integrator: verlet, wall_mass: 2.0}
  dt_1e-4: {mass_factor: 1.0, integrator: verlet, dt: 1.0e-4}             # twice the paper's dt
# The hypothesis tested per variant: U_paper = factor x U at every density (one common factor,
# the residual of each point within the verdict rule), that factor 2, and the zero of U where the
# paper's is. 2: the ratio of the paper's U to ours at both ends (paper_figures/wave_velocity.md).
scale:
  factor: 2.0
contact_speeds: [10.0, 100.0]   # cm/s: impact speeds of the flow (|v_mean| 14-73 cm/s, fluctuations ~10)
# Early windows from the uniform start (s): the pattern as it forms, as the paper might have read it.
transient_windows: [[0.0, 0.5], [0.5, 1.0], [1.0, 2.0], [2.0, 4.0]]
transient_max_lag: 0.2       # s; must stay below half the shortest window (0.25 s)
densest:                     # kinwave.studies.wave_sensitivity.densest_track
  smooth: 5                  # regions in the periodic running mean before taking the maximum: a band
                             # spans 2-5 regions; with 3 the maximum flickers inside the dense plateau at
                             # rho0 = 22.5 (segments cover 30-60 % of the record instead of 60-80 %)
  max_step: 1.5              # regions per 5 ms sample = 300 cm/s, 2.7x the paper's fastest wave (113 cm/s):
                             # a larger jump is another region becoming the densest, not a band moving
  min_duration: 0.05         # s; a band followed for fewer than 10 samples is flicker, not a band
flux_n_blocks: 10            # batch means for each run's own j(rho)
slope:                       # dj/drho at rho0 from the run's own j(rho), as wave_velocity_table.yaml
  half_width: 3.0
  min_samples: 50
accuracy:
  note: >-
    A factor 2 (20-60 cm/s) is what this stage must resolve, so +-2-3 cm/s per point suffices;
    the zero of U between 15 and 18.7 to +-0.5 cm^-2 (the paper's, interpolated, +-0.9).
    16 s per run, steady state from t_s <= 0.75 s: 5 blocks of ~3 s x 2 seeds = 10 (seed, block)
    estimates per point, U to +-0.5-2 cm/s (the sweep's 15 s x 4 seeds gave +-0.6-3.1), except
    where the pattern is intermittent (m/4, m/2 at rho0 = 22.5: blocks from -41 to +80, +-11-14); dj/drho from
    2 x 15 s of j(rho) to +-0.5-5 cm/s. Early windows: 2 seeds only, error = seed scatter (crude,
    +-1-20 cm/s), enough to see a factor 2. Cost: 96 runs of 16 s, 12 variants x 2 seeds x
    (150 + 225 + 280 + 338) discs x 3.2e5 steps, 7.6e9 particle-steps (lighter/heavier discs and
    Gear cost 1.4-2x a Verlet step of the baseline; dt = 1e-4 half).
