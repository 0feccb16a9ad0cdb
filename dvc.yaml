# The replication pipeline. `make paper` runs `dvc repro`, which runs the stages below.
# Each stage is a thin Hydra app in stages/ called with explicit output paths; its config file,
# code and input data are declared as deps so that editing one config reruns only what it affects.
# Each stage's block sits between its own `# >>> name` / `# <<< name` markers.
stages:
  # >>> bagnold
  bagnold:
    cmd: python stages/bagnold.py out_dir=data/bagnold figures_dir=paper_figures
    deps:
      - stages/bagnold.py
      - conf/bagnold.yaml
      - conf/base/hydra.yaml
      - src/kinwave/continuum/closure.py
      - src/kinwave/continuum/stability.py
      - src/kinwave/continuum/solver.py
      - src/kinwave/continuum/calibration.py
      - src/kinwave/continuum/study.py
      - src/kinwave/render/continuum_figures.py
      - src/kinwave/io/safe_write.py
      - src/kinwave/pipeline/stage_wrapper.py
      - src/kinwave/io/catalog.py
      - paper_figures/flux_density.json
      - paper_figures/wave_velocity.csv
    outs:
      - paper_figures/bagnold.json:
          cache: false
      - paper_figures/bagnold.json.catalog.json:
          cache: false
      - paper_figures/bagnold_tables.md:
          cache: false
      - paper_figures/bagnold_tables.md.catalog.json:
          cache: false
      - paper_figures/bagnold_flux_fit.png:
          cache: false
      - paper_figures/bagnold_flux_fit.png.catalog.json:
          cache: false
      - paper_figures/bagnold_wave_speed.png:
          cache: false
      - paper_figures/bagnold_wave_speed.png.catalog.json:
          cache: false
      - paper_figures/bagnold_dispersion.png:
          cache: false
      - paper_figures/bagnold_dispersion.png.catalog.json:
          cache: false
      - paper_figures/bagnold_stability.png:
          cache: false
      - paper_figures/bagnold_stability.png.catalog.json:
          cache: false
      - paper_figures/bagnold_solver_speed_vs_error.png:
          cache: false
      - paper_figures/bagnold_solver_speed_vs_error.png.catalog.json:
          cache: false
  # <<< bagnold
  # >>> analysis
  bin_fields:
    cmd: python stages/bin_fields.py trajectory=data/md/paper/trajectory.h5 out_dir=data/bin_fields figures_dir=paper_figures
    deps:
      - stages/bin_fields.py
      - conf/bin_fields.yaml
      - conf/analysis/fields.yaml
      - conf/base/hydra.yaml
      - src/kinwave/analysis/fields.py
      - src/kinwave/render/md_figures.py
      - src/kinwave/md/h5md.py
      - data/md/paper/trajectory.h5
    outs:
      - data/bin_fields
      - paper_figures/fig1_fields.png:
          cache: false
      - paper_figures/fig1_fields.png.catalog.json:
          cache: false
      - paper_figures/fig1_fields_color.png:
          cache: false
      - paper_figures/fig1_fields_color.png.catalog.json:
          cache: false
  flux_density:
    cmd: python stages/flux_density.py fields_file=data/bin_fields/fields.h5 out_dir=data/flux_density figures_dir=paper_figures
    deps:
      - stages/flux_density.py
      - conf/flux_density.yaml
      - conf/analysis/steady.yaml
      - conf/base/hydra.yaml
      - src/kinwave/analysis/fields.py
      - src/kinwave/analysis/steady.py
      - src/kinwave/analysis/flux.py
      - src/kinwave/render/md_figures.py
      - data/bin_fields/fields.h5
    outs:
      - paper_figures/flux_density.json:
          cache: false
      - paper_figures/flux_density.json.catalog.json:
          cache: false
      - paper_figures/fig2_flux_density.png:
          cache: false
      - paper_figures/fig2_flux_density.png.catalog.json:
          cache: false
  md_sweep:
    matrix:
      rho0: [10.0, 15.0, 18.7, 22.5, 25.0]
      seed: [0, 1, 2, 3]
    # paths containing '=' are quoted for Hydra's override parser (the shell passes the single quotes on)
    cmd: >-
      python stages/md_run.py --config-name md_sweep rho0=${item.rho0} seed=${item.seed} progress=false
      "out_dir='data/md/rho0=${item.rho0}/seed=${item.seed}'"
    deps:
      - stages/md_run.py
      - conf/md_run.yaml
      - conf/md_sweep.yaml
      - conf/base/hydra.yaml
      - src/kinwave/md/__init__.py
      - src/kinwave/md/params.py
      - src/kinwave/md/state.py
      - src/kinwave/md/init.py
      - src/kinwave/md/forces.py
      - src/kinwave/md/neighbours.py
      - src/kinwave/md/integrators.py
      - src/kinwave/md/engine.py
      - src/kinwave/md/h5md.py
      - src/kinwave/md/checkpoint.py
      - src/kinwave/pipeline/stage_wrapper.py
    outs:
      - data/md/rho0=${item.rho0}/seed=${item.seed}
  wave_velocity:
    matrix:
      rho0: [10.0, 15.0, 18.7, 22.5, 25.0]
      seed: [0, 1, 2, 3]
    cmd: >-
      python stages/wave_velocity.py rho0=${item.rho0} seed=${item.seed}
      "trajectory='data/md/rho0=${item.rho0}/seed=${item.seed}/trajectory.h5'"
      "out_dir='data/wave_velocity/rho0=${item.rho0}/seed=${item.seed}'"
    deps:
      - stages/wave_velocity.py
      - conf/wave_velocity.yaml
      - conf/analysis
      - conf/base/hydra.yaml
      - src/kinwave/analysis/fields.py
      - src/kinwave/analysis/steady.py
      - src/kinwave/analysis/flux.py
      - src/kinwave/analysis/waves.py
      - src/kinwave/md/h5md.py
      - data/md/rho0=${item.rho0}/seed=${item.seed}/trajectory.h5
    outs:
      - data/wave_velocity/rho0=${item.rho0}/seed=${item.seed}
  wave_velocity_table:
    cmd: python stages/wave_velocity_table.py flux_density=paper_figures/flux_density.json out_dir=data/wave_velocity_table figures_dir=paper_figures
    deps:
      - stages/wave_velocity_table.py
      - conf/wave_velocity_table.yaml
      - conf/base/hydra.yaml
      - src/kinwave/analysis/pooling.py
      - src/kinwave/analysis/flux.py
      - src/kinwave/analysis/waves.py
      - src/kinwave/render/md_figures.py
      - paper_figures/flux_density.json
      - data/wave_velocity
    outs:
      - paper_figures/wave_velocity.csv:
          cache: false
      - paper_figures/wave_velocity.csv.catalog.json:
          cache: false
      - paper_figures/wave_velocity.md:
          cache: false
      - paper_figures/wave_velocity.md.catalog.json:
          cache: false
      - paper_figures/wave_velocity.png:
          cache: false
      - paper_figures/wave_velocity.png.catalog.json:
          cache: false
      - paper_figures/flux_collapse.json:
          cache: false
      - paper_figures/flux_collapse.json.catalog.json:
          cache: false
      - paper_figures/flux_collapse.png:
          cache: false
      - paper_figures/flux_collapse.png.catalog.json:
          cache: false
      - paper_figures/dispersion.csv:
          cache: false
      - paper_figures/dispersion.csv.catalog.json:
          cache: false
      - paper_figures/dispersion.png:
          cache: false
      - paper_figures/dispersion.png.catalog.json:
          cache: false
  # <<< analysis
  # >>> md_paper
  md_paper:
    # The paper's MD scene of Figs 1-2 (rho0 = 25, W = 1, L = 15, dt = 5e-5), 30 s simulated.
    cmd: python stages/md_run.py out_dir=data/md/paper progress=false
    deps:
      - stages/md_run.py
      - conf/md_run.yaml
      - conf/base/hydra.yaml
      - src/kinwave/md/__init__.py
      - src/kinwave/md/params.py
      - src/kinwave/md/state.py
      - src/kinwave/md/init.py
      - src/kinwave/md/forces.py
      - src/kinwave/md/neighbours.py
      - src/kinwave/md/integrators.py
      - src/kinwave/md/engine.py
      - src/kinwave/md/h5md.py
      - src/kinwave/md/checkpoint.py
      - src/kinwave/pipeline/stage_wrapper.py
    outs:
      - data/md/paper/trajectory.h5
      - data/md/paper/trajectory.h5.catalog.json
      - data/md/paper/final_state.npz
      - data/md/paper/final_state.npz.catalog.json
  # <<< md_paper
  # >>> interfaces
  interfaces:
    # The interface model (last third of the paper): Fig 3, Fig 4, interfaces.json, speed vs error.
    cmd: python stages/interfaces.py out_dir=data/interfaces figures_dir=paper_figures
    deps:
      - stages/interfaces.py
      - conf/interfaces.yaml
      - conf/base/hydra.yaml
      - src/kinwave/interfaces/model.py
      - src/kinwave/interfaces/kernel.py
      - src/kinwave/interfaces/theory.py
      - src/kinwave/interfaces/march.py
      - src/kinwave/interfaces/ensemble.py
      - src/kinwave/render/interfaces_figures.py
      - src/kinwave/io/safe_write.py
      - src/kinwave/io/catalog.py
      - src/kinwave/io/provenance.py
      - src/kinwave/pipeline/stage_wrapper.py
    outs:
      - data/interfaces
      - paper_figures/fig3_interfaces.png:
          cache: false
      - paper_figures/fig3_interfaces.png.catalog.json:
          cache: false
      - paper_figures/fig4_contrast.png:
          cache: false
      - paper_figures/fig4_contrast.png.catalog.json:
          cache: false
      - paper_figures/interfaces.json:
          cache: false
      - paper_figures/interfaces.json.catalog.json:
          cache: false
      - paper_figures/interfaces_speed_vs_error.png:
          cache: false
      - paper_figures/interfaces_speed_vs_error.png.catalog.json:
          cache: false
  # <<< interfaces
  # >>> report
  report:
    # The replication report: every row of conf/report.yaml filled from the outputs below.
    cmd: python stages/report.py out_dir=data/report figures_dir=paper_figures
    deps:
      - stages/report.py
      - conf/report.yaml
      - conf/base/hydra.yaml
      - src/kinwave/pipeline/report.py
      - src/kinwave/io/catalog.py
      - src/kinwave/io/safe_write.py
      - src/kinwave/pipeline/stage_wrapper.py
      - paper_figures/interfaces.json
      - paper_figures/interfaces.json.catalog.json
      - paper_figures/flux_density.json
      - paper_figures/flux_density.json.catalog.json
      - paper_figures/wave_velocity.csv
      - paper_figures/wave_velocity.csv.catalog.json
      - paper_figures/bagnold.json
      - paper_figures/bagnold.json.catalog.json
      - paper_figures/bagnold_wave_speed.png
      - paper_figures/bagnold_wave_speed.png.catalog.json
      - paper_figures/wave_velocity.png
      - paper_figures/wave_velocity.png.catalog.json
      - paper_figures/wave_sensitivity.png
      - paper_figures/wave_sensitivity.png.catalog.json
      - paper_figures/md_speed_vs_error.png
      - paper_figures/md_speed_vs_error.png.catalog.json
      - paper_figures/fig1_fields.png
      - paper_figures/fig1_fields.png.catalog.json
      - paper_figures/fig2_flux_density.png
      - paper_figures/fig2_flux_density.png.catalog.json
      - paper_figures/fig3_interfaces.png
      - paper_figures/fig3_interfaces.png.catalog.json
      - paper_figures/fig4_contrast.png
      - paper_figures/fig4_contrast.png.catalog.json
      - paper_figures/kinetic_limit.md
      - paper_figures/kinetic_limit.md.catalog.json
    outs:
      - paper_figures/REPORT.md:
          cache: false
      - paper_figures/REPORT.md.catalog.json:
          cache: false
      - paper_figures/REPORT.html:
          cache: false
      - paper_figures/REPORT.html.catalog.json:
          cache: false
      - paper_figures/REPORT.json:
          cache: false
      - paper_figures/REPORT.json.catalog.json:
          cache: false
  # <<< report
  # >>> wave_sensitivity
  wave_sensitivity:
    cmd: python stages/wave_sensitivity.py out_dir=data/wave_sensitivity figures_dir=paper_figures
    deps:
      - stages/wave_sensitivity.py
      - conf/wave_sensitivity.yaml
      - conf/md_sweep.yaml
      - conf/md_run.yaml
      - conf/analysis/fields.yaml
      - conf/analysis/steady.yaml
      - conf/analysis/waves.yaml
      - conf/base/hydra.yaml
      - src/kinwave/studies/wave_sensitivity.py
      - src/kinwave/render/sensitivity_figures.py
      - src/kinwave/md
      - src/kinwave/analysis/fields.py
      - src/kinwave/analysis/steady.py
      - src/kinwave/analysis/flux.py
      - src/kinwave/analysis/waves.py
      - src/kinwave/analysis/pooling.py
    outs:
      - paper_figures/wave_sensitivity.json:
          cache: false
      - paper_figures/wave_sensitivity.json.catalog.json:
          cache: false
      - paper_figures/wave_sensitivity.md:
          cache: false
      - paper_figures/wave_sensitivity.md.catalog.json:
          cache: false
      - paper_figures/wave_sensitivity.png:
          cache: false
      - paper_figures/wave_sensitivity.png.catalog.json:
          cache: false
  # <<< wave_sensitivity
  # >>> md_speed_vs_error
  md_speed_vs_error:
    # Velocity Verlet and Gear-5 on the paper scene at a range of dt: error three ways against cost,
    # the Pareto figure and the recommended integrator and dt per scene (issue 6).
    cmd: python stages/md_speed_vs_error.py out_dir=data/md_speed_vs_error figures_dir=paper_figures
    deps:
      - stages/md_speed_vs_error.py
      - conf/md_speed_vs_error.yaml
      - conf/md_run.yaml
      - conf/base/hydra.yaml
      - src/kinwave/studies/md_speed_vs_error.py
      - src/kinwave/render/accuracy_figures.py
      - src/kinwave/analysis/fields.py
      - src/kinwave/analysis/flux.py
      - src/kinwave/md/__init__.py
      - src/kinwave/md/params.py
      - src/kinwave/md/state.py
      - src/kinwave/md/init.py
      - src/kinwave/md/forces.py
      - src/kinwave/md/neighbours.py
      - src/kinwave/md/integrators.py
      - src/kinwave/md/engine.py
      - src/kinwave/io/safe_write.py
      - src/kinwave/pipeline/stage_wrapper.py
      - src/kinwave/io/catalog.py
    outs:
      - paper_figures/md_speed_vs_error.json:
          cache: false
      - paper_figures/md_speed_vs_error.json.catalog.json:
          cache: false
      - paper_figures/md_speed_vs_error.png:
          cache: false
      - paper_figures/md_speed_vs_error.png.catalog.json:
          cache: false
  # <<< md_speed_vs_error
  # >>> kinetic_limit
  kinetic_limit:
    # Does Eq. (3), U = dj/drho, hold in the MD, and at what scale? The matrix L x Delta x rho0 on a
    # pool of 2 processes, and our U(rho0) against the paper's shape and scale (docs/kinetic_limit.md).
    cmd: python stages/kinetic_limit.py out_dir=data/kinetic_limit figures_dir=paper_figures
    deps:
      - stages/kinetic_limit.py
      - conf/kinetic_limit.yaml
      - conf/md_sweep.yaml
      - conf/md_run.yaml
      - conf/analysis/steady.yaml
      - conf/analysis/waves.yaml
      - conf/base/hydra.yaml
      - src/kinwave/md
      - src/kinwave/analysis
      - src/kinwave/studies
      - src/kinwave/io
      - src/kinwave/pipeline
      - src/kinwave/render/kinetic_limit_figures.py
      - paper_figures/wave_velocity.csv
      - paper_figures/wave_sensitivity.json
    outs:
      - data/kinetic_limit
      - paper_figures/kinetic_limit.csv:
          cache: false
      - paper_figures/kinetic_limit.csv.catalog.json:
          cache: false
      - paper_figures/kinetic_limit.md:
          cache: false
      - paper_figures/kinetic_limit.md.catalog.json:
          cache: false
      - paper_figures/kinetic_limit.png:
          cache: false
      - paper_figures/kinetic_limit.png.catalog.json:
          cache: false
  # <<< kinetic_limit
