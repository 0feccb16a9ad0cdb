# The interface model of interacting kinetic waves (Lee & Leibig 1994, last third of the paper):
# Fig 3 (density strips), Fig 4 (contrast M(t)), the contrast numbers and the speed-vs-error check.
# Units: L = 1, J0 = 1, R = 1 as in the paper ("We also choose the values J0 = 1 and R = 1",
# "400 interfaces initially placed randomly in the interval [0, 1] (i.e. L = 1)"), so densities are in
# units of R and times in the paper's unit R L / J0.
defaults:
  - base/hydra
  - paper@paper   # the paper's numbers (conf/paper.yaml): the model below is the paper's
  - _self_

seed: 0
length: ref:paper.interfaces.length.value     # L
j0: ref:paper.interfaces.j0.value             # J0, a quarter of the maximum flux
r: ref:paper.interfaces.r.value               # R, the density at which no flow occurs
rho_min: ref:paper.interfaces.rho_min.value   # densities drawn from [rho_min, rho_max] (rho0 = 0.55 R, W = 0.25 R)
rho_max: ref:paper.interfaces.rho_max.value
n0: ref:paper.interfaces.fig4_n0.value        # Fig 4's N0
workers: 2    # processes the independent runs of the ensembles are spread over (the machine's 2 cores); same numbers on 1

fig3:
  n0: ref:paper.interfaces.fig3_n0.value      # Fig 3's N0
  t: ref:paper.interfaces.fig3_t.value        # Fig 3(b)'s time

contrast:
  runs_paper: ref:paper.interfaces.fig4_runs.value   # Fig 4 panel (a): as many runs as the paper averaged
  t_max_linear: 0.02 # panel (a) time axis [R L / J0]: ~4 crossover times at N0 = 10^4
  n_linear: 101
  runs_many: 200     # panel (b): s.e. of the mean of M(t) - M(0) is 1.8% of it at t = 1e-5, <1% from 5e-5 on (measured)
  t_min_log: 1.0e-5  # panel (b) log time axis; 1e-5 is 0.025 of t_c = L R^2 / (N0 J0 W) = 4e-4
  t_max_log: 2.0
  n_log: 61

slope:
  # measured initial slope: per-run fit of s t + q t^2 to M(t) - M(0) at these t / t_c
  # (t_c = L R^2/(N0 J0 W), the time for a typical region to close); beyond ~0.3 t_c the cubic term
  # (second-generation collapses) would bias s at the level of the statistical error
  t_over_tc: [0.025, 0.05, 0.1, 0.2, 0.3]
  runs: 400          # s.e. of the fitted slope ~1% at N0 = 10^4 (measured: 1.2% at 100 runs of 2*10^4)

late:
  t: 0.5             # "late": M(t) nearly constant (Fig 4); here N(t) ~ 80 of 10^4 remain
  times: [0.1, 0.5, 2.0]  # reported too: M keeps creeping towards 2W as N(t) falls

count:              # N(t) of Fig 3's run (the paper's one run: paper.interfaces.fig3_remaining)
  n0: ref:fig3.n0
  t: ref:fig3.t
  seeds: 1000        # N(t) has sd ~3.6: the mean's s.e. ~0.1 with 1000 seeds

march:
  n0: 10000
  steps: [30, 100, 300, 1000, 3000, 10000, 30000]  # dt = t_max_log / steps
  repeats: 3         # wall times are medians of 3 runs (the machine is shared); they go to timings_file

accuracy:
  # The event-driven solver is exact up to round-off (mass conserved to ~1e-13, tests), so the
  # error of every number here is statistical, reported as a standard error over independent runs;
  # its size is set by runs_many / slope.runs / count.seeds above. The analytic curves are
  # evaluated by adaptive quadrature to ~1e-10.
  note: statistical errors only; see docs/interfaces.md
