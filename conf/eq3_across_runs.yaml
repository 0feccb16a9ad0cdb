# Eq. (3) across runs (paper, paragraph after Eq. (3): U(rho_o) = dj/drho at rho_o): U of each run
# against dJ/drho0 of the flux of homogeneous states J(rho0) = rho0 vbar(rho0) on a fine rho0 grid,
# and the transition J crosses (kinwave.studies.eq3_across_runs, kinwave.analysis.homogeneous_flux,
# docs/kinetic_limit.md).
defaults:
  - base/hydra
  - md_sweep@md              # the scene of the sweep: conf/md_run.yaml (paper parameters), Verlet
  - analysis/steady@steady
  - analysis/waves@waves
  - verdict@verdict          # the one agreement threshold of the project (conf/verdict.yaml)
  - _self_
workers: 2                   # processes (the pool of runs); one core each, serial MD
runs_file: null              # null: run the MD here; a path: the runs.json an earlier run of this stage
                             # wrote with the same run_sets, starts and measure (it is checked)
starts:                      # initial states (kinwave.md.init: lattice sites, random vacancies)
  lattice:                   # the sweep's start (conf/md_run.yaml init)
    jitter: ref:md.init.jitter
    velocity_scale: ref:md.init.velocity_scale
  random:                    # the same sites jittered by up to 1 a (the most the start allows) and a
    jitter: 1.0              # granular gas of 50 cm/s per component: the lattice melts within ~10 ms
    velocity_scale: 50.0     # (a disc crosses its diameter in 4 ms), before gravity has added 10 cm/s.
                             # A random placement proper cannot be made here: random sequential addition
                             # jams at packing fraction 0.547, rho = 17.4 cm^-2, below the transition
run_sets:
  grid:                      # the constitutive test: one long tube (L >= 30 agree, docs/kinetic_limit.md)
    lengths: [60.0]
    rho0s: [10.0, 11.25, 12.5, 13.75, 15.0, 16.25, 17.5, 18.75, 19.25, 19.75, 20.0, 20.25, 20.75,
            21.25, 21.75, 22.25, 22.5, 23.75, 25.0]   # steps of 1.25, and 0.5 over the sharp rise of J
    seeds: 2
    starts: [lattice]
    duration: 30.0           # s: steady from <= 6.5 s (kinetic_limit, L = 120 at 18.75), >= 23 s kept
  transition:                # does the branch depend on the start, the seed or L? (around the rise)
    lengths: [15.0, 60.0, 120.0]
    rho0s: [18.75, 20.25, 21.75]
    seeds: {15.0: 3, 60.0: 2, 120.0: 1}
    starts: [lattice, random]
    duration: 15.0
  paper_scene:               # the paper's scene (L = 15) at its four rho0: which branch?
    lengths: [ref:md.paper.md.length.value]
    rho0s:
      - ref:md.paper.waves.wave_velocity.value.0.0
      - ref:md.paper.waves.wave_velocity.value.1.0
      - ref:md.paper.waves.wave_velocity.value.2.0
      - ref:md.paper.waves.wave_velocity.value.3.0
    seeds: 3
    starts: [lattice, random]
    duration: 15.0
grid_length: 60.0           # cm: the L of the constitutive test (run_sets.grid)
paper_U_zero: ref:md.paper.waves.U_zero_rho.value   # the paper's "zero velocity at rho_o ~ 15"
fit:                         # J(rho0) per branch (kinwave.analysis.homogeneous_flux.segment_fit)
  degree: 2                  # a quadratic per segment: J's slope changes smoothly along a branch
  max_breaks: 2              # up to three segments: high-flux branch, a rise, low-flux branch
  min_points: 3              # a segment has >= 3 densities (a line with one degree of freedom)
measure:
  region_size: 1.0           # cm: the paper's regions, for U (the ridge of the space-time correlation)
  sample_interval: ref:md.paper.fields.sample_interval.value   # s, fields every 5 ms (paper)
  max_lag_check: [0.1, 0.2, 0.4, 0.8]   # s: U for each track length; half their range is U's method
                                        # systematic (as stage wave_velocity_table)
  flux_n_blocks: 10          # batch means of each run's conditional j(rho) (kinwave.analysis.wave_run)
  series_interval: 0.5       # s: the run's mean velocity in windows of 0.5 s (branch switching)
accuracy:
  note: >-
    The question: does U(rho0) equal dJ/drho0 where J is smooth, at the few-cm/s level of the
    U-dJ/drho0 differences near packing (10-35 %, kinetic_limit), and where does J jump?
    J = rho0 vbar with vbar from (seed, block) units of 2 x 30 s: +-0.2-0.5 cm/s, i.e. J to +-2-12; a
    centred difference over 1.25 cm^-2 then carries +-2-7 cm/s, one over 0.5 cm^-2 +-4-17 cm/s, so
    the fit per branch (kinwave.analysis.homogeneous_flux) is what resolves dJ/drho0 to a few cm/s.
    Cost: grid 2 x 30 s x 60 cm x (sum of rho0 = 351.5) = 2.5e10 particle-steps; transition and the
    paper's scene 1.0e10 (particle-steps are in the output), 3.5e10 in all: ~7 min of MD on two quiet
    cores at 4e7 particle-steps/s each (the stage's progress lines and run record give the measured time).
