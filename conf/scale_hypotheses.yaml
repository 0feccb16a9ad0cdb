# Fig. 1 and Fig. 2 as the paper would print them under each bookkeeping hypothesis that makes its U
# twice ours (docs/wave_sensitivity.md), beside ours as measured, so that a reader holding the
# published figures can tell them apart: a time-base slip doubles the apparent band speed of
# Fig. 1 and leaves Fig. 2's flux axis; a clock at half its label doubles both.
defaults:
  - base/hydra
  - paper@paper              # the paper's numbers (conf/paper.yaml)
  - _self_
seed: 0                      # provenance only: no random draws
fields_file: data/bin_fields/fields.h5          # the paper scene's fields (stage bin_fields)
flux_file: paper_figures/flux_density.json      # its j(rho) (stage flux_density)
sensitivity_file: paper_figures/wave_sensitivity.json   # the factor s of U_paper = s U (stage wave_sensitivity)
strips: 200                  # strips of Fig. 1 drawn in every row: 1 s at the paper's 5 ms
hypotheses:                  # stride: frames per printed strip; time_factor: printed / true time;
                             # velocity_factor: printed / true velocity (j = rho v scales with it)
  as_measured: {label: "as measured", stride: 1, time_factor: 1.0, velocity_factor: 1.0}
  time_base_slip: {label: "time-base slip (10 ms frames labelled 5 ms)", stride: 2, time_factor: 0.5,
                   velocity_factor: 1.0}
  half_clock: {label: "clock at half its label (t x 1/2, v x 2)", stride: 2, time_factor: 0.5,
               velocity_factor: 2.0}
accuracy:
  note: >-
    Relabelling only: the figure is as exact as the fields and the j(rho) it redraws.
