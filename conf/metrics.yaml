# Stage `metrics`: the replication report's numbers as one flat file (`dvc metrics show
# paper_figures/metrics.json`; each stage declares its own headline metrics, so dvc.yaml declares
# this one an output), and the small tables behind `dvc plots` (dvc.yaml, `plots:`). It reads the other
# stages' outputs and computes nothing new: the theory curves beside the measured ones it takes from
# the stages that computed them (Fig. 2's parabola: flux_density; Fig. 4's analytic M_1: interfaces).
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
  contrast_theory: data/interfaces/contrast_theory.json   # Fig. 4's analytic M_1(t) - M(0) at those times
  flux_density: paper_figures/flux_density.json
  eq7_fit: data/flux_density/eq7_fit.json    # Fig. 2's Eq. (7) parabola at the fitted densities (stage flux_density)
  md_speed_vs_error: paper_figures/md_speed_vs_error.json
# Beyond the report's rows: measured against a closed form of ours rather than a number of the paper.
extra:
  - source: ref:inputs.interfaces   # initial slope of M(t) against (J0 W^2/(R^2 L))(4 N0 + 2)/45
    value: slope
    error: slope_sem
    reference: slope_theory
