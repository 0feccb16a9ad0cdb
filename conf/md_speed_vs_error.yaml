# Speed against error of the MD integrators on the paper's scene (kinwave.studies.md_speed_vs_error.study).
# The scene (tube, grains, rho0 = 25, seed, init, engine guard, production duration, dt, integrator)
# is conf/md_run.yaml itself, composed as `scene`, so the verdict on it is about the real config.
defaults:
  - base/hydra
  - md_run@scene
  - paper@paper
  - sweep@sweep
  - _self_

seed: 0                     # the scene's seed is scene.seed; this one only labels the catalogue entry
scene:
  progress: false

integrators: [verlet, gear5]
# Time steps tried, s: multiples of 2.5e-5 (so every one is a whole multiple of the references
# below). Each list runs up to past the stability limit (measured by `stability`); settings that
# blow up are recorded and left out of the error measures.
dts:
  verlet: [2.5e-5, 5.0e-5, 1.0e-4, 1.5e-4, 2.0e-4, 2.5e-4, 3.0e-4, 3.5e-4, 4.0e-4]
  gear5: [2.5e-5, 5.0e-5, 7.5e-5, 1.0e-4, 1.25e-4, 1.5e-4]

warmup:                     # every measurement starts from one steady state of the scene
  duration: 1.0             # s at the scene's dt/integrator: steady from 0.4 s on (md_run.yaml accuracy)

stability:
  duration: 2.0             # s a setting must run without the blow-up guard firing (400-80000 steps;
                            # the guard fired within 40 steps of the start for every unstable dt seen)

trajectory:                 # (a)
  reference_integrator: gear5
  reference_dt: 1.25e-6     # s: 1/20 of the smallest dt tried; the deviations fall ~linearly in dt,
                            # so the reference's own error is ~5 % of the finest setting's
  divergence_dt: 5.0e-6     # s, the two runs measuring chaos (a property of the dynamics, not of dt)
  divergence_duration: 0.3  # s: a 1e-10 cm kick grows to 1e-4 cm in ~0.18 s (measured, seed 0)
  perturbation: 1.0e-10     # cm, kick of disc 0 along x
  ceiling: 1.0e-4           # cm (1e-3 a): separations below this grow linearly in the kick
  amplification: 2.0        # horizon = ln(2)/rate (~7 ms): chaos has at most doubled a deviation, so
                            # it measures truncation. At ln(10)/rate (22 ms) single near-contacts that
                            # open in one run and not the other already made the deviations erratic
                            # (gear5: 3.6e-3 a at dt = 2.5e-5 > 4.1e-3 a at 5e-5 x 0.9), while at 0.25,
                            # 1 and 5 ms both integrators' deviations halve exactly with dt (measured)

energy:                     # (b)
  duration: 0.012           # s sampled at every step (960 steps of the reference; 24 of dt = 5e-4)

observables:                # (c)
  duration: 30.0            # s per run = the scene's production duration (md_run.yaml), so each run's
                            # batch-means error is a direct sample of the scene's sigma_stat
  replica_dt: 2.5e-5        # s: a setting has round(dt / replica_dt) >= 1 independent runs (verlet
                            # 1.25e-5..2.5e-4: 1 1 2 4 6 8 10, the reference raised by reference_runs; gear5
                            # 2.5e-5..7.5e-5: 1 2 3), run r from the warm state of seed scene.seed + r.
                            # Why: the fit's slope error sigma_C limits
                            # the verdict, and the large-dt settings hold its lever arm and cost least
                            # (CPU s per simulated s ~ 1/dt). Runs proportional to dt give every setting the
                            # same number of steps (1.2e6, one 30 s run at 2.5e-5), so about equal CPU each
                            # (x 0.40 in sigma_C at replica_dt = 1.25e-5 would double the steps, past the
                            # stage's budget). Not all on the largest dt (the optimum for a straight
                            # line): every setting keeps weight, so chi2/dof and line_check test the line.
                            # Independent seeds rather than one long run: the runs' scatter checks their
                            # batch-means errors (replica_chi2_dof) and covers any slow mode a single run's
                            # batch means would miss
  reference_runs: 4         # runs of the reference at least (seeds scene.seed + 0..3). It anchors the small-dt
                            # end of every fit and sigma_stat is its error: from one run (10 batch means)
                            # sigma_stat is uncertain by 1/sqrt(2 x 9) = 24 %, from 4 by 12 %; with a single
                            # reference run (the first design) it came out 0.168 cm/s against 0.214 from all
                            # 38 runs and its value sat +1.6 sigma off the line. 3 more runs of the
                            # reference: 41 runs in all
  settle: 1.0               # s dropped at the start of each run (relaxation to the new dt's steady level)
  workers: 2                # processes the independent runs are spread over (the machine's 2 cores); same numbers on 1
  n_regions: ref:paper.fields.n_regions.value              # the paper's regions
  sample_interval: ref:paper.fields.sample_interval.value  # s, the paper's 5 ms, rounded to whole steps of each dt
  n_blocks: 10              # batch means of ~2.9 s blocks >> the ~0.4 s coherence time of the pattern
  min_samples: 1000         # densities of the flux curve compared: >= 1000 (time, region) samples per
                            # 30 s run (on average over a setting's runs) in every setting, and present in
                            # every run (rho = 20..28 in the paper scene, the body of Fig. 2)
  reference_integrator: verlet
  reference_dt: 1.25e-5     # s, the smallest dt of the observable fit (a quarter of the paper's)
  bias_order: 1.0           # p of the fit O_0 + C dt^p, both integrators: the damping force of Eq. (1a)
                            # switches on inside a step, an O(dt) error in every collision's restitution
                            # (docs/md.md), and the measured trajectory deviations fall ~linearly in dt.
                            # The lowest plausible order is the cautious one: extrapolated to small dt
                            # its bias falls slowest
  asymptotic_energy_error: 0.01   # settings whose energy-balance residual exceeds 1 % of the dissipated
                            # energy are outside their integrator's asymptotic range (near its stability
                            # limit): reported, neither fitted nor recommended

cost:
  duration: 0.25            # s simulated per timed run
  repeats: 5                # median of 5 runs, settings interleaved (A B C .. A B C ..): the machine is shared
  step_cost:                # what "cheapest" means: step_cost / dt, in Verlet steps per simulated s (the
                            # same on every run and machine, unlike a measured time). step_cost is the CPU
    verlet: 1.0             # time of one step relative to one velocity-Verlet step at the scene's N: both
    gear5: 1.25             # make one force evaluation per step, Gear-5 adds a predictor and a corrector of
                            # six derivatives: 1.23 and 1.28 measured (kinwave bench md, N = 375, two
                            # machines); this study measured 1.32, 1.27, 1.21 at dt = 2.5e-5, 5e-5, 1e-4.
                            # Each run measures it again (timings_file: step_cost_measured, and whether
                            # the model orders the settings as the measured CPU s per simulated s do)

recommendation:
  fraction: 0.5             # accepted: |bias| + 2 sigma_bias < 0.5 x the statistical error of the
                            # scene's production run, for the mean velocity and every compared j(rho)
  stability_margin: 1.5     # other scenes: recommended dt <= their largest stable dt / 1.5
  sweep_rho0: ref:sweep.rho0   # the scenes of the sweep (conf/sweep.yaml); the paper scene's own rho0 is skipped

accuracy:
  note: >-
    The accuracy a scene needs is its statistical error: each observable run is as long as the
    scene's production run (30 s); sigma_stat is the reference setting's pooled error times
    sqrt(its number of runs, 4), i.e. scaled from its effective duration to the production run's.
    Biases far below it cannot be measured directly (a difference of two 30 s runs has error
    1.4 sigma_stat), so each observable is fitted over all settings as O_0 + C dt^p (p = bias_order
    = 1, see there), each setting weighted by its own pooled error, and a setting passes when its
    fitted |bias| + 2 sigma is below `fraction` sigma_stat.
