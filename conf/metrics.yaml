# Stage `metrics`: the replication report's numbers as one flat file (`dvc metrics show
# paper_figures/metrics.json`; each stage declares its own headline metrics, so dvc.yaml declares
# this one an output), and the small tables behind `dvc plots` (dvc.yaml, `plots:`). It reads the other
# stages' outputs and computes nothing new but the analytic curve of Fig. 4 at the ensemble's times.
defaults:
  - base/hydra
  - paper@paper              # the numbers the report rows name by {ref:paper...}
  - _self_
seed: 0                      # provenance only: no random draws
inputs:
  report: paper_figures/REPORT.json
  report_rows: conf/report.yaml      # the report's declared rows (the metric names come from them)
  interfaces: paper_figures/interfaces.json
  interfaces_h5: data/interfaces/interfaces.h5
  flux_density: paper_figures/flux_density.json
  md_speed_vs_error: paper_figures/md_speed_vs_error.json
# Beyond the report's rows: measured against a closed form of ours rather than a number of the paper.
extra:
  - source: ref:inputs.interfaces   # initial slope of M(t) against (J0 W^2/(R^2 L))(4 N0 + 2)/45
    value: slope
    error: slope_sem
    reference: slope_theory
