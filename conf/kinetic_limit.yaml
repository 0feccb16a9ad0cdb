# Does Eq. (3), U(rho_o) = dj/drho at rho_o (paper, paragraph after Eq. (3)), hold in the MD, and at
# what scale? Matrix L x Delta x rho0 (kinwave.studies.hydrodynamic_limit, docs/kinetic_limit.md),
# and the shape-against-scale comparison of our U(rho0) with the paper's (kinwave.studies.shape_vs_scale).
defaults:
  - base/hydra
  - md_sweep@md              # the scene of the sweep: conf/md_run.yaml (paper parameters), Verlet
  - analysis/steady@steady
  - analysis/waves@waves
  - verdict@verdict          # the one agreement threshold of the project (conf/verdict.yaml)
  - _self_
seed: 0                      # base seed: the runs of each (L, rho0) use seeds seed, seed + 1, ...
lengths: [15.0, 30.0, 60.0, 120.0]       # L, cm (the paper's tube is 15)
region_sizes: [0.5, 1.0, 2.0, 3.0]       # Delta, cm: the nearest whole number of regions in L (the paper: 1)
rho0s:                       # cm^-2: the paper's four (0.4, 0.6, 0.75, 0.9 x 25) and its Fig. 1 scene's 25
  - ref:md.paper.waves.wave_velocity.value.0.0
  - ref:md.paper.waves.wave_velocity.value.1.0
  - 18.75                    # 0.75 x 25, which the paper prints as 18.7 (docs/kinetic_limit.md)
  - ref:md.paper.waves.wave_velocity.value.3.0
  - ref:md.paper.md.rho0.value
seeds_per_length:            # L x seeds = 120 cm at every L: the same disc-seconds, so alike error bars
  15.0: 8
  30.0: 4
  60.0: 2
  120.0: 1
workers: 2                   # processes (the pool of runs); one core each, serial MD
md:
  duration: 15.0             # s per run: steady from t_s <= 0.5 s in the sweep, >= 14.5 s kept
waves:
  modes: [1, 2]              # Fourier modes L/m (the coarsest, 5 regions of 3 cm at L = 15, allows up to 2)
measure:
  sample_interval: 5.0e-3    # s, fields every 5 ms (paper)
  n_blocks: 5                # (seed, block) units per run: U's scatter and the jackknife of the moments
  flux_n_blocks: 10          # batch means of each run's conditional j(rho) (kinwave.analysis.flux)
  iv_crossings: 1.0          # instrument lag = the time the mean flow needs to carry the grains across
                             # one region (Delta / |vbar|), at least one sample: its counting noise is new
  iv_scan_lags: [1, 2, 3, 4, 6, 8, 12, 16, 24, 32]   # samples: the instrument at each lag; with no plateau,
                             # half its spread over the strong lags is its systematic (in its error)
slope:                       # the conditional dj/drho at rho0 (kinwave.analysis.flux.local_slope)
  half_width: 3.0            # cm^-2, as the wave-velocity table
  half_width_steps: 2.5      # ... at least 2.5 density steps 1/(Delta W) (>= 4 points at Delta = 0.5)
  min_samples: 50
  min_reliability: 0.3       # errors in variables only where the noise is < 70 % of Var(rho): it divides
                             # by 1 - noise/Var, so below 0.3 it triples the errors and any error of the
                             # noise model (rho0 = 25 near packing: 0.07, slopes of 600 cm/s)
  min_instrument: 0.3        # instrument only where Cov(rho(t), rho(t + tau)) / Var(rho) >= 0.3 (weaker:
                             # the full run gave slopes of -129 +- 126 at 0.02)
collapse:                    # chi2/dof of one cubic j(rho) through every rho0's points within half_width
  half_width: 3.0
  degree: 3
shape:                       # section 1: our U(rho0) against the paper's (existing stage outputs)
  sweep_table: paper_figures/wave_velocity.csv       # Verlet, 4 seeds x 15 s (stage wave_velocity_table)
  sensitivity: paper_figures/wave_sensitivity.json   # Gear-5 and Verlet at the paper's four densities (stage wave_sensitivity)
  paper_U: ref:md.paper.waves.wave_velocity.value   # (rho0, U, U_err) of the paper, cm/s (conf/paper.yaml)
accuracy:
  note: >-
    What has to be decided: whether U and dj/drho differ, at each (L, Delta, rho0). At L = 15,
    Delta = 1 they differ by 15-40 cm/s (paper_figures/wave_velocity.md), so the errors must be a few
    cm/s. Measured (full matrix): U to +-0.3-2 cm/s (+-9 at rho0 = 18.75, L = 60, where the pattern
    is intermittent near the zero of U) and the unbiased dj/drho to +-0.1-4 cm/s, from 40 (seed, block)
    units at L = 15 and 5 at L = 120; the differences to resolve at the paper's scale are 5-40 cm/s.
    Cost: 1 run of 15 s for every 120 cm of tube per rho0: (10 + 15 + 18.75 + 22.5 + 25) x 120 cm
    x 4 lengths = 43,800 discs x 3e5 steps = 1.3e10 particle-steps, ~330 s of one core at the
    engine's 4e7 particle-steps/s; measured 699 s CPU in all (17 min wall on one core of the loaded
    machine), i.e. ~6 min wall on 2 workers on a quiet machine (docs/kinetic_limit.md).
