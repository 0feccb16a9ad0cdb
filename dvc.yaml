# The replication pipeline. `make paper` runs `dvc repro`, which runs the stages below in data-flow
# order: MD -> analysis -> tables and studies -> continuum -> interfaces -> report -> metrics.
#
# Each stage is a thin Hydra app in stages/ called with explicit output paths. Its dependencies are
# declared by folder so that none can be forgotten: every subpackage of src/kinwave/ the stage script
# imports (directly or through other modules; tests/test_dvc_deps.py checks it), plus src/kinwave/io,
# src/kinwave/pipeline, the package's __init__.py and numba_cache.py, the stage script, its config
# files (the one it names and every one its `defaults:` list composes) and conf/base. `.dvcignore`
# keeps byte code out of the folder hashes.
#
# Every output git tracks (`cache: false`: paper_figures/) is `persist: true`. Without it `dvc repro`
# and `dvc exp run` delete the file before the stage's command starts, so a stage that fails (a bad
# `-S` value, a crash) would leave it deleted, and `dvc checkout` cannot bring back what is not in
# its cache; kept in place, it is replaced only by the stage wrapper's rename after a success. (DVC
# keeps no run cache for a stage with an uncached output either way, so this costs none.) The
# outputs under data/ are in DVC's cache and stay as they are: DVC deletes them before the command
# and `dvc checkout` restores them byte for byte; a persisted folder would keep files of an
# earlier run in its hash. A persisted folder of paper_figures/ (plots/) is emptied of what its
# stage did not write by the stage wrapper (Outputs.folder).
#
# `params:` names the config keys that set a stage's numbers, so that `dvc exp show`, `dvc params
# diff` and experiments see them:  dvc exp run -S 'conf/interfaces.yaml:n0=2000'
# The sweep's rho0 grid and seeds are read once, from conf/sweep.yaml, by the Hydra multiruns of
# md_sweep and wave_velocity (conf/md_sweep_grid.yaml, conf/wave_velocity_grid.yaml).

stages:
  md_paper:
    # The paper's MD scene of Figs 1-2 (rho0 = 25, W = 1, L = 15, dt = 5e-5), 30 s simulated.
    cmd: python stages/md_run.py out_dir=data/md/paper progress=false
    deps:
      - stages/md_run.py
      - conf/md_run.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/io
      - src/kinwave/pipeline
      - conf/paper.yaml
    params:
      - conf/md_run.yaml:
          - seed
          - rho0
          - duration
          - sample_interval
          - dt
          - integrator
          - tube
          - grains
          - init
          - engine
    outs:
      - data/md/paper/trajectory.h5
      - data/md/paper/md_run.catalog.json
      - data/md/paper/final_state.npz
  md_sweep:
    # The MD runs of the wave-velocity sweep: the paper scene at each rho0 and seed of
    # conf/sweep.yaml, one Hydra multirun of md_run jobs on the machine's cores (conf/md_sweep_grid.yaml).
    cmd: python stages/md_run.py --config-name md_sweep_grid -m
    deps:
      - stages/md_run.py
      - conf/md_run.yaml
      - conf/md_sweep.yaml
      - conf/md_sweep_grid.yaml
      - conf/sweep.yaml
      - conf/hydra/launcher/cores.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/io
      - src/kinwave/pipeline
      - conf/paper.yaml
    params:
      - conf/md_run.yaml:
          - sample_interval
          - dt
          - integrator
          - tube
          - grains
          - init
          - engine
      - conf/md_sweep.yaml:
          - duration
      - conf/sweep.yaml:
    outs:
      - data/md/sweep
  bin_fields:
    cmd: python stages/bin_fields.py trajectory=data/md/paper/trajectory.h5 out_dir=data/bin_fields figures_dir=paper_figures
    deps:
      - stages/bin_fields.py
      - conf/bin_fields.yaml
      - conf/analysis/fields.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/render
      - src/kinwave/io
      - src/kinwave/pipeline
      - data/md/paper/trajectory.h5
      - conf/paper.yaml
    params:
      - conf/bin_fields.yaml:
          - scene
          - fig1
      - conf/analysis/fields.yaml:
    outs:
      - data/bin_fields
      - paper_figures/fig1_fields.png:
          cache: false
          persist: true
      - paper_figures/bin_fields.catalog.json:
          cache: false
          persist: true
      - paper_figures/fig1_fields_color.png:
          cache: false
          persist: true
      - paper_figures/fig1_fields.pdf:
          cache: false
          persist: true
  flux_density:
    cmd: python stages/flux_density.py fields_file=data/bin_fields/fields.h5 out_dir=data/flux_density figures_dir=paper_figures
    deps:
      - stages/flux_density.py
      - conf/flux_density.yaml
      - conf/analysis/steady.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/render
      - src/kinwave/io
      - src/kinwave/pipeline
      - data/bin_fields/fields.h5
      - conf/paper.yaml
    params:
      - conf/flux_density.yaml:
          - flux
          - paper_window
          - extremum
          - blocking_check
      - conf/analysis/steady.yaml:
      - conf/paper.yaml:
          - waves.U_zero_rho.value
    metrics:
      - paper_figures/metrics/flux_density.json:
          cache: false
          persist: true
    outs:
      - data/flux_density
      - paper_figures/flux_density.json:
          cache: false
          persist: true
      - paper_figures/flux_density.catalog.json:
          cache: false
          persist: true
      - paper_figures/fig2_flux_density.png:
          cache: false
          persist: true
      - paper_figures/fig2_flux_density.pdf:
          cache: false
          persist: true
      - paper_figures/metrics/flux_density.catalog.json:
          cache: false
          persist: true
  wave_velocity:
    # U(rho0) of each MD run of the sweep (paragraph after Eq. (3)): one Hydra multirun of
    # wave_velocity jobs on the machine's cores (conf/wave_velocity_grid.yaml).
    cmd: python stages/wave_velocity.py --config-name wave_velocity_grid -m
    deps:
      - stages/wave_velocity.py
      - conf/wave_velocity.yaml
      - conf/wave_velocity_grid.yaml
      - conf/md_sweep.yaml
      - conf/md_run.yaml
      - conf/analysis
      - conf/hydra/launcher/cores.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/io
      - src/kinwave/pipeline
      - data/md/sweep
      - conf/paper.yaml
      - conf/sweep.yaml
    params:
      - conf/wave_velocity.yaml:
          - max_lag_check
          - flux_n_blocks
      - conf/analysis/fields.yaml:
      - conf/analysis/steady.yaml:
      - conf/analysis/waves.yaml:
      - conf/sweep.yaml:
    outs:
      - data/wave_velocity
  wave_velocity_table:
    # U(rho0) pooled over seeds against dj/drho (Eq. (3)) and the paper's four values.
    cmd: python stages/wave_velocity_table.py flux_density=paper_figures/flux_density.json out_dir=data/wave_velocity_table figures_dir=paper_figures
    deps:
      - stages/wave_velocity_table.py
      - conf/wave_velocity_table.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/render
      - src/kinwave/io
      - src/kinwave/pipeline
      - paper_figures/flux_density.json
      - data/wave_velocity
      - conf/paper.yaml
      - conf/verdict.yaml
    params:
      - conf/wave_velocity_table.yaml:
          - slope
      - conf/verdict.yaml:
      - conf/paper.yaml:
          - waves.wave_velocity.value
    metrics:
      - paper_figures/metrics/wave_velocity_table.json:
          cache: false
          persist: true
    outs:
      - paper_figures/wave_velocity.csv:
          cache: false
          persist: true
      - paper_figures/wave_velocity_table.catalog.json:
          cache: false
          persist: true
      - paper_figures/wave_velocity.md:
          cache: false
          persist: true
      - paper_figures/wave_velocity.png:
          cache: false
          persist: true
      - paper_figures/flux_collapse.json:
          cache: false
          persist: true
      - paper_figures/flux_collapse.png:
          cache: false
          persist: true
      - paper_figures/dispersion.csv:
          cache: false
          persist: true
      - paper_figures/dispersion.png:
          cache: false
          persist: true
      - paper_figures/metrics/wave_velocity_table.catalog.json:
          cache: false
          persist: true
  wave_sensitivity:
    # Why our U differs from the paper's: disc mass, integrator, window, method.
    cmd: python stages/wave_sensitivity.py out_dir=data/wave_sensitivity figures_dir=paper_figures
    deps:
      - stages/wave_sensitivity.py
      - conf/wave_sensitivity.yaml
      - conf/verdict.yaml
      - conf/md_sweep.yaml
      - conf/md_run.yaml
      - conf/analysis
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/studies
      - src/kinwave/render
      - src/kinwave/io
      - src/kinwave/pipeline
      - conf/paper.yaml
      - src/kinwave/workers.py
    params:
      - conf/wave_sensitivity.yaml:
          - seeds
          - rho0s
          - md
          - variants
          - contact_speeds
          - transient_windows
          - transient_max_lag
          - densest
          - flux_n_blocks
          - slope
          - scale
      - conf/verdict.yaml:
      - conf/md_run.yaml:
          - sample_interval
          - dt
          - integrator
          - tube
          - grains
          - init
          - engine
      - conf/analysis/fields.yaml:
      - conf/analysis/steady.yaml:
      - conf/analysis/waves.yaml:
      - conf/paper.yaml:
          - waves.wave_velocity.value
    metrics:
      - paper_figures/metrics/wave_sensitivity.json:
          cache: false
          persist: true
    outs:
      - paper_figures/wave_sensitivity.json:
          cache: false
          persist: true
      - paper_figures/wave_sensitivity.catalog.json:
          cache: false
          persist: true
      - paper_figures/wave_sensitivity.md:
          cache: false
          persist: true
      - paper_figures/wave_sensitivity.png:
          cache: false
          persist: true
      - paper_figures/metrics/wave_sensitivity.catalog.json:
          cache: false
          persist: true
  scale_hypotheses:
    # Fig. 1 and Fig. 2 as each bookkeeping hypothesis of the factor 2 in U would print them.
    cmd: python stages/scale_hypotheses.py out_dir=data/scale_hypotheses figures_dir=paper_figures
    deps:
      - stages/scale_hypotheses.py
      - conf/scale_hypotheses.yaml
      - conf/base
      - conf/paper.yaml
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/workers.py
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/studies
      - src/kinwave/render
      - src/kinwave/io
      - src/kinwave/pipeline
      - data/bin_fields/fields.h5
      - paper_figures/flux_density.json
      - paper_figures/wave_sensitivity.json
    params:
      - conf/scale_hypotheses.yaml:
          - strips
          - hypotheses
    outs:
      - paper_figures/scale_hypotheses.png:
          cache: false
          persist: true
      - paper_figures/scale_hypotheses.catalog.json:
          cache: false
          persist: true
  md_speed_vs_error:
    # Velocity Verlet and Gear-5 on the paper scene at a range of dt: error three ways against cost,
    # the Pareto figure and the recommended integrator and dt per scene.
    cmd: python stages/md_speed_vs_error.py out_dir=data/md_speed_vs_error figures_dir=paper_figures
    deps:
      - stages/md_speed_vs_error.py
      - conf/md_speed_vs_error.yaml
      - conf/md_run.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/studies
      - src/kinwave/render
      - src/kinwave/io
      - src/kinwave/pipeline
      - conf/paper.yaml
      - conf/sweep.yaml
      - src/kinwave/workers.py
    params:
      - conf/md_speed_vs_error.yaml:
          - integrators
          - dts
          - warmup
          - stability
          - trajectory
          - energy
          - observables
          - cost
          - recommendation
      - conf/md_run.yaml:
          - seed
          - rho0
          - duration
          - dt
          - integrator
          - tube
          - grains
          - init
          - engine
    metrics:
      - paper_figures/metrics/md_speed_vs_error.json:
          cache: false
          persist: true
    outs:
      - paper_figures/md_speed_vs_error.json:
          cache: false
          persist: true
      - paper_figures/md_speed_vs_error.catalog.json:
          cache: false
          persist: true
      - paper_figures/md_speed_vs_error.png:
          cache: false
          persist: true
      - paper_figures/metrics/md_speed_vs_error.catalog.json:
          cache: false
          persist: true
  bagnold:
    # The Bagnold continuum, Eqs. (4)-(7): calibrated on the MD j(rho), U(rho0), stability, FV check.
    cmd: python stages/bagnold.py out_dir=data/bagnold figures_dir=paper_figures
    deps:
      - stages/bagnold.py
      - conf/bagnold.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/analysis
      - src/kinwave/continuum
      - src/kinwave/render
      - src/kinwave/md      # type-only: analysis.flux is written against analysis.fields.Fields, which reads through md.h5md
      - src/kinwave/io
      - src/kinwave/pipeline
      - paper_figures/flux_density.json
      - paper_figures/wave_velocity.csv
      - conf/paper.yaml
      - conf/sweep.yaml
    params:
      - conf/bagnold.yaml:
          - physics
          - closure
          - inputs
          - fit
          - sensitivity
          - stability
          - solver
      - conf/paper.yaml:
          - waves.U_zero_rho.value
          - waves.wave_velocity.value
    metrics:
      - paper_figures/metrics/bagnold.json:
          cache: false
          persist: true
    outs:
      - paper_figures/bagnold.json:
          cache: false
          persist: true
      - paper_figures/bagnold.catalog.json:
          cache: false
          persist: true
      - paper_figures/bagnold_tables.md:
          cache: false
          persist: true
      - paper_figures/bagnold_flux_fit.png:
          cache: false
          persist: true
      - paper_figures/bagnold_wave_speed.png:
          cache: false
          persist: true
      - paper_figures/bagnold_dispersion.png:
          cache: false
          persist: true
      - paper_figures/bagnold_stability.png:
          cache: false
          persist: true
      - paper_figures/bagnold_solver_speed_vs_error.png:
          cache: false
          persist: true
      - paper_figures/metrics/bagnold.catalog.json:
          cache: false
          persist: true
  interfaces:
    # The interface model (last third of the paper): Fig 3, Fig 4, interfaces.json, speed vs error.
    cmd: python stages/interfaces.py out_dir=data/interfaces figures_dir=paper_figures
    deps:
      - stages/interfaces.py
      - conf/interfaces.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/workers.py
      - src/kinwave/interfaces
      - src/kinwave/render
      - src/kinwave/io
      - src/kinwave/pipeline
      - conf/paper.yaml
    params:
      - conf/interfaces.yaml:
          - seed
          - length
          - j0
          - r
          - rho_min
          - rho_max
          - n0
          - fig3
          - contrast
          - slope
          - late
          - count
          - march
      - conf/paper.yaml:
          - interfaces.m0_over_w.value
          - interfaces.m_late_over_w.value
          - interfaces.fig3_remaining.value
    metrics:
      - paper_figures/metrics/interfaces.json:
          cache: false
          persist: true
    outs:
      - data/interfaces
      - paper_figures/fig3_interfaces.png:
          cache: false
          persist: true
      - paper_figures/interfaces.catalog.json:
          cache: false
          persist: true
      - paper_figures/fig4_contrast.png:
          cache: false
          persist: true
      - paper_figures/interfaces.json:
          cache: false
          persist: true
      - paper_figures/interfaces_speed_vs_error.png:
          cache: false
          persist: true
      - paper_figures/fig3_interfaces.pdf:
          cache: false
          persist: true
      - paper_figures/fig4_contrast.pdf:
          cache: false
          persist: true
      - paper_figures/metrics/interfaces.catalog.json:
          cache: false
          persist: true
  # Does Eq. (3), U = dj/drho, hold in the MD, and at what scale? The matrix L x Delta x rho0 on a
  # pool of 2 processes, and our U(rho0) against the paper's shape and scale (docs/kinetic_limit.md).
  kinetic_limit:
    cmd: python stages/kinetic_limit.py out_dir=data/kinetic_limit figures_dir=paper_figures
    deps:
      - stages/kinetic_limit.py
      - conf/kinetic_limit.yaml
      - conf/verdict.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/io
      - src/kinwave/pipeline
      - paper_figures/wave_velocity.csv
      - paper_figures/wave_sensitivity.json
      - conf/analysis/steady.yaml
      - conf/analysis/waves.yaml
      - conf/md_run.yaml
      - conf/md_sweep.yaml
      - conf/paper.yaml
      - src/kinwave/analysis
      - src/kinwave/md
      - src/kinwave/render
      - src/kinwave/studies
      - src/kinwave/workers.py
    params:
      - conf/kinetic_limit.yaml:
          - seed
          - lengths
          - region_sizes
          - rho0s
          - seeds_per_length
          - md
          - waves
          - measure
          - slope
          - collapse
      - conf/verdict.yaml:
      - conf/paper.yaml:
          - waves.wave_velocity.value
    metrics:
      - paper_figures/metrics/kinetic_limit.json:
          cache: false
          persist: true
    outs:
      - data/kinetic_limit
      - paper_figures/kinetic_limit.csv:
          cache: false
          persist: true
      - paper_figures/kinetic_limit.md:
          cache: false
          persist: true
      - paper_figures/kinetic_limit.png:
          cache: false
          persist: true
      - paper_figures/kinetic_limit_appendix.png:
          cache: false
          persist: true
      - paper_figures/kinetic_limit.catalog.json:
          cache: false
          persist: true
      - paper_figures/metrics/kinetic_limit.catalog.json:
          cache: false
          persist: true
  # Eq. (3) across runs: U(rho0) against dJ/drho0 of the flux of homogeneous states J = rho0 vbar on
  # a fine rho0 grid (L = 60), and the transition between its two branches at L = 15, 60, 120 from two
  # starts (docs/kinetic_limit.md). One pool of 2 processes.
  eq3_across_runs:
    cmd: python stages/eq3_across_runs.py out_dir=data/eq3_across_runs figures_dir=paper_figures
    deps:
      - stages/eq3_across_runs.py
      - conf/eq3_across_runs.yaml
      - conf/verdict.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/io
      - src/kinwave/pipeline
      - conf/analysis/steady.yaml
      - conf/analysis/waves.yaml
      - conf/md_run.yaml
      - conf/md_sweep.yaml
      - conf/paper.yaml
      - src/kinwave/analysis
      - src/kinwave/md
      - src/kinwave/render
      - src/kinwave/studies
      - src/kinwave/workers.py
    params:
      - conf/eq3_across_runs.yaml:
          - workers
          - runs_file
          - starts
          - run_sets
          - grid_length
          - paper_U_zero
          - fit
          - measure
      - conf/verdict.yaml:
      - conf/paper.yaml:
          - waves.U_zero_rho.value
          - waves.wave_velocity.value
    metrics:
      - paper_figures/metrics/eq3_across_runs.json:
          cache: false
          persist: true
    outs:
      - data/eq3_across_runs
      - paper_figures/eq3_across_runs.json:
          cache: false
          persist: true
      - paper_figures/eq3_across_runs.csv:
          cache: false
          persist: true
      - paper_figures/eq3_across_runs.md:
          cache: false
          persist: true
      - paper_figures/eq3_across_runs.png:
          cache: false
          persist: true
      - paper_figures/eq3_across_runs.catalog.json:
          cache: false
          persist: true
      - paper_figures/metrics/eq3_across_runs.catalog.json:
          cache: false
          persist: true
  report:
    # The replication report: every row of conf/report.yaml filled from the outputs below.
    cmd: python stages/report.py out_dir=data/report figures_dir=paper_figures
    deps:
      - stages/report.py
      - conf/report.yaml
      - conf/verdict.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/analysis
      - src/kinwave/md      # type-only: analysis.flux is written against analysis.fields.Fields, which reads through md.h5md
      - src/kinwave/io
      - src/kinwave/pipeline
      - src/kinwave/publish
      - src/kinwave/render
      - paper_figures/interfaces.json
      - paper_figures/flux_density.json
      - paper_figures/wave_velocity.csv
      - paper_figures/bagnold.json
      - paper_figures/bagnold_wave_speed.png
      - paper_figures/wave_velocity.png
      - paper_figures/wave_sensitivity.png
      - paper_figures/md_speed_vs_error.png
      - paper_figures/fig1_fields.png
      - paper_figures/fig2_flux_density.png
      - paper_figures/fig3_interfaces.png
      - paper_figures/fig4_contrast.png
      - conf/paper.yaml
      - paper_figures/interfaces.catalog.json
      - paper_figures/flux_density.catalog.json
      - paper_figures/wave_velocity_table.catalog.json
      - paper_figures/bagnold.catalog.json
      - paper_figures/wave_sensitivity.catalog.json
      - paper_figures/md_speed_vs_error.catalog.json
      - paper_figures/bin_fields.catalog.json
      - paper_figures/kinetic_limit.md
      - paper_figures/kinetic_limit.png
      - paper_figures/kinetic_limit_appendix.png
      - paper_figures/kinetic_limit.csv
      - paper_figures/kinetic_limit.catalog.json
      - paper_figures/wave_sensitivity.json
      - paper_figures/eq3_across_runs.json
      - paper_figures/eq3_across_runs.png
      - paper_figures/scale_hypotheses.png
      - paper_figures/scale_hypotheses.catalog.json
    params:
      - conf/verdict.yaml:
      - conf/paper.yaml:
          - waves.U_zero_rho.value
          - waves.wave_velocity.value
          - interfaces.m0_over_w.value
          - interfaces.m_late_over_w.value
          - interfaces.fig3_remaining.value
    outs:
      - paper_figures/REPORT.md:
          cache: false
          persist: true
      - paper_figures/report.catalog.json:
          cache: false
          persist: true
      - paper_figures/REPORT.html:
          cache: false
          persist: true
      - paper_figures/REPORT.json:
          cache: false
          persist: true
  metrics:
    # The report's numbers as one flat metrics file, and the data of the `plots:` below.
    cmd: python stages/metrics.py out_dir=data/metrics figures_dir=paper_figures
    deps:
      - stages/metrics.py
      - conf/metrics.yaml
      - conf/report.yaml
      - conf/base
      - src/kinwave/__init__.py
      - src/kinwave/numba_cache.py
      - src/kinwave/analysis
      - src/kinwave/md      # type-only: analysis.flux is written against analysis.fields.Fields, which reads through md.h5md
      - src/kinwave/io
      - src/kinwave/pipeline
      - src/kinwave/publish
      - src/kinwave/studies/__init__.py
      - src/kinwave/studies/md_speed_vs_error/__init__.py
      - src/kinwave/studies/md_speed_vs_error/result.py
      - paper_figures/REPORT.json
      - paper_figures/interfaces.json
      - paper_figures/flux_density.json
      - data/flux_density/eq7_fit.json
      - paper_figures/md_speed_vs_error.json
      - data/interfaces/interfaces.h5
      - data/interfaces/contrast_theory.json
      - conf/paper.yaml
    outs:
      - paper_figures/metrics.json:
          cache: false
          persist: true
      - paper_figures/metrics.catalog.json:
          cache: false
          persist: true
      - paper_figures/plots:
          cache: false
          persist: true

plots:
  - Fig. 2, j(rho) with the parabola of Eq. (7):
      template: linear
      x: rho
      y:
        paper_figures/plots/flux_density.csv: [j, j_fit]
      x_label: rho [particles / cm^2]
      y_label: j [particles / (cm s)]
  - Wave velocity U(rho0) against dj/drho (Eq. (3)) and the paper:
      template: linear
      x: rho0
      y:
        paper_figures/wave_velocity.csv: [U, djdrho_curve, djdrho_fit, U_paper]
      x_label: rho0 [particles / cm^2]
      y_label: velocity [cm / s]
  - Fig. 4, contrast M(t) with the first-generation analytic curve:
      template: linear
      x: t
      y:
        paper_figures/plots/contrast.csv: [M_minus_M0, analytic]
      x_label: t [R L / J0]
      y_label: M(t) - M(0) [R]
  - MD speed against error (Pareto):
      template: scatter
      x: particle_steps_per_simulated_s
      y:
        paper_figures/plots/md_pareto_verlet.csv: worst_bias_over_stat
        paper_figures/plots/md_pareto_gear5.csv: worst_bias_over_stat
      x_label: particle-steps per simulated s (N/dt)
      y_label: worst |bias| / statistical error
  - paper_figures/fig1_fields.png
  - paper_figures/fig2_flux_density.png
  - paper_figures/fig3_interfaces.png
  - paper_figures/fig4_contrast.png
