# The flux-density relation j(rho) = rho <v(rho)> after the steady state (paper, text before Fig. 2;
# Fig. 2) with the parabolic fit of Eq. (7).
defaults:
  - base/hydra
  - paper@paper                 # the paper's numbers (conf/paper.yaml)
  - analysis/steady@steady
  - _self_
seed: 0                         # provenance only: no random draws (the MD seed is in the field file)
fields_file: data/bin_fields/fields.h5   # output of stage bin_fields (the paper scene)
# steady: the criterion of conf/analysis/steady.yaml (kinwave.analysis.steady)
flux:
  n_blocks: 20                  # batch means over the long window (blocks of >= 1 s >> correlation time)
  min_samples: 50               # points behind fewer (region, time) samples are drawn hollow / not fitted
paper_window:
  iterations: ref:paper.fields.flux_iterations.value   # the paper's averaging window, in MD steps
  n_blocks: 10                  # 0.5 s / 10 = 50 ms blocks: the error of this short window is only indicative
extremum:                       # minimum of the measured curve without the parabola (local quadratic)
  half_width: 3.0               # cm^-2 around the lowest point
  min_samples: 50
blocking_check: [5, 10, 20, 40] # batch counts for the plateau check of the long-window error

accuracy:
  note: >-
    Statistical: the long window's error bars come from batch means over n_blocks blocks (their own
    relative uncertainty ~ 1/sqrt(2(n_blocks-1)) = 16 %); blocking_check records the error of the
    best-sampled point for several block counts, so a plateau (blocks long enough) can be read off.
