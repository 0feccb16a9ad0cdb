# The replication report (paper_figures/REPORT.md and REPORT.html): every number of the paper beside
# ours. Each row is declared here and filled from a stage output; the paper's values, its words and
# where they stand come from conf/paper.yaml (J. Lee & M. Leibig, J. Phys. I France 4, 507 (1994)).
#
# A row:
#   quantity      what is compared, in the paper's terms
#   source        the output file (JSON: `value`/`error` are dotted key paths; CSV: column names of
#                 the one row selected by `where`); its catalogue sidecar gives the id and config
#   value, error  where our value and its error are; error_kind says what the error is
#   divide_by     optional key path: report value/X and error/X (e.g. M(0) in units of W)
#   paper_value, paper_error   the paper's number and error bar (null: the paper gives none)
#   paper_value_key, paper_error_key   instead: the paper's value and error derived in the source
#                 (e.g. where the paper's own four U change sign, with the error of its U)
#   paper_tolerance  why a verdict stands although the paper gives no error bar (an exact closed
#                 form; a single realisation). Without it and without paper_error: "no error stated"
#   paper_precision  with paper_tolerance: half a unit of the last digit of a number printed
#                 without "about" (used in place of the paper's error; see kinwave.publish.report)
#   fit_quality   key path of the chi2/dof of the fit our value comes from, shown beside it
#   within        {values, counts, min_count}: no verdict when ours lies outside the sampled range
#   paper_quote, paper_where   the paper's words and where they stand
#   config_keys   config entries of the source's run shown beside the catalogue id
#   note          one line on the difference, shown unless the verdict is a plain "agrees"
defaults:
  - base/hydra
  - paper@paper         # the paper's numbers (conf/paper.yaml)
  - verdict@verdict     # the one verdict rule (conf/verdict.yaml)
  - _self_

seed: 0                 # provenance only: the report draws no random numbers
title: "Replication report: Lee & Leibig, Density waves in granular flow (1994)"
intro: >-
  Each row: the paper's value as the paper states it, ours with its error, and the verdict: the
  difference in units of the combined error sigma = sqrt(err_ours^2 + err_paper^2), "agrees" when
  it is at most {ref:verdict.agreement_sigma} sigma (conf/verdict.yaml), else "differs". A verdict is given only where both
  sides have an error bar or the row states the paper's tolerance and its reason; otherwise both
  numbers and "no error stated". "Agrees, weak": the paper's own error bar does not exclude 0 at the
  same threshold. Every number of ours is read from the stage output named in its row; the
  catalogue id (kinwave catalog show ID) gives the full config, seed and commit it came from.

rows:
  - quantity: "Contrast at t = 0, M(0)/W (N0 = 10^4, densities in [{ref:paper.interfaces.rho_min.value}, {ref:paper.interfaces.rho_max.value}])"
    source: paper_figures/interfaces.json
    value: m0
    error: m0_sem
    error_kind: s.e. of the mean over runs
    divide_by: model.w
    paper_value: ref:paper.interfaces.m0_over_w.value
    paper_error: null
    paper_tolerance: "exact: the paper derives it"
    paper_quote: ref:paper.interfaces.m0_over_w.quote
    paper_where: ref:paper.interfaces.m0_over_w.where
    config_keys: [n0, contrast.runs_many, seed]
    note: ""
  - quantity: "Late-time contrast M(t)/W at t = 0.5 R L/J0"
    source: paper_figures/interfaces.json
    value: m_late_over_w
    error: m_late_over_w_sem
    error_kind: s.e. of the mean over runs
    paper_value: ref:paper.interfaces.m_late_over_w.value
    paper_error: null                  # the paper writes "approximately": its digits bound nothing
    paper_quote: ref:paper.interfaces.m_late_over_w.quote
    paper_where: ref:paper.interfaces.m_late_over_w.where
    config_keys: [n0, contrast.runs_many, late.t]
    note: "The paper writes \u2248 2W without an error bar; ours still rises with t as interfaces keep merging (interfaces.json: m_over_w_at), so the value depends on when 'long times' is read."
  - quantity: "Late-time contrast M(t)/W at t = 2 R L/J0"
    source: paper_figures/interfaces.json
    value: m_over_w_at.2.mean
    error: m_over_w_at.2.sem
    error_kind: s.e. of the mean over runs
    paper_value: ref:paper.interfaces.m_late_over_w.value
    paper_error: null
    paper_quote: ref:paper.interfaces.m_late_over_w.quote
    paper_where: ref:paper.interfaces.m_late_over_w.where
    config_keys: [n0, contrast.runs_many]
    note: "As the row above, at a later time. No contrast exceeds 2W, so M/W approaches 2 from below as only the largest contrasts survive."
  - quantity: "Interfaces left at t = {ref:paper.interfaces.fig3_t.value} of N0 = {ref:paper.interfaces.fig3_n0.value} (Fig. 3b)"
    source: paper_figures/interfaces.json
    value: n_at_0486.mean
    error: n_at_0486.std
    error_kind: "s.d. of one run: the paper's {ref:paper.interfaces.fig3_remaining.value} is one run"
    paper_value: ref:paper.interfaces.fig3_remaining.value
    paper_error: null
    paper_tolerance: "one realisation: weighed by the spread of one of our runs"
    paper_quote: ref:paper.interfaces.fig3_remaining.quote
    paper_where: ref:paper.interfaces.fig3_remaining.where
    config_keys: [count.n0, count.seeds]
    note: "The paper's count is a single realisation; compare it with the spread of one run, not the s.e. of the mean."
  - quantity: "Density of the flux extremum, rho at max |j| of the measured curve (Fig. 2; long average)"
    source: paper_figures/flux_density.json
    value: extremum_rho_curve
    error: extremum_rho_curve_err
    error_kind: "s.e. of the curve's own extremum, no model"
    paper_value: ref:paper.waves.U_zero_rho.value
    paper_error: null                  # "about 15": no error bar, and its digits bound nothing
    paper_quote: ref:paper.waves.U_zero_rho.quote
    paper_where: ref:paper.waves.U_zero_rho.where
    config_keys: [fields_file]
    note: "The paper's \u2248 15 is where its U changes sign, without an error bar; the measured j(rho) itself peaks at a higher density than both parabolas below."
  - quantity: "Density of the flux extremum from the parabola of Eq. (7) fitted to j(rho) (Fig. 2; long average)"
    source: paper_figures/flux_density.json
    value: extremum_rho
    error: extremum_rho_err
    error_kind: s.e. from the parabola fit of j(rho)
    fit_quality: fit_long.chi2_dof
    within: {values: long.rho, counts: long.n, min_count: min_samples}
    paper_value: ref:paper.waves.U_zero_rho.value
    paper_error: null
    paper_quote: ref:paper.waves.U_zero_rho.quote
    paper_where: ref:paper.waves.U_zero_rho.where
    config_keys: [fields_file]
    note: "A parabola with chi2/dof far above 1 does not describe the curve: its extremum is a property of the fit, not of j(rho); the row above is the curve's."
  - quantity: "Density of the flux extremum from the parabola (Fig. 2; the paper's {ref:paper.fields.flux_iterations.value}-iteration window)"
    source: paper_figures/flux_density.json
    value: fit_paper_window.extremum_rho
    error: fit_paper_window.extremum_rho_err
    error_kind: s.e. from the parabola fit of j(rho)
    fit_quality: fit_paper_window.chi2_dof
    within: {values: paper_window.rho, counts: paper_window.n, min_count: min_samples}
    paper_value: ref:paper.waves.U_zero_rho.value
    paper_error: null
    paper_quote: ref:paper.waves.U_zero_rho.quote
    paper_where: ref:paper.waves.U_zero_rho.where
    config_keys: [fields_file]
    note: "The same fit over the paper's averaging window of {ref:paper.fields.flux_iterations.value} iterations."
  - quantity: "Density where the wave velocity U changes sign (linear between the densities around it)"
    source: paper_figures/wave_sensitivity.json
    value: paper_scale.baseline.zero
    error: paper_scale.baseline.zero_err
    error_kind: "from the errors of the two U around it (2 seeds x 16 s)"
    paper_value_key: paper_scale.baseline.paper_zero   # the paper's four U, interpolated alike
    paper_error_key: paper_scale.baseline.paper_zero_err
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: "{ref:paper.waves.wave_velocity.where}: the paper's four U, interpolated as ours (it also writes '\u2248 15')"
    config_keys: [seeds, md.duration]
    note: "No reading of the stated model moves our zero to the paper's (docs/wave_sensitivity.md)."
  - quantity: "Wave velocity U(rho0 = {ref:paper.waves.wave_velocity.value.0.0}), cm/s"
    source: paper_figures/wave_velocity.csv
    where:
      rho0: ref:paper.waves.wave_velocity.value.0.0
    value: U
    error: U_err
    paper_value: ref:paper.waves.wave_velocity.value.0.1
    paper_error: ref:paper.waves.wave_velocity.value.0.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: ref:paper.waves.wave_velocity.where
    config_keys: [runs_glob]
    note: "Ours is about half the paper's at every density (the summary's s); no reading of the stated model (disc mass, damping, wall mass, integrator, dt) gives a uniform factor 2 with the paper's zero of U (docs/wave_sensitivity.md)."
  - quantity: "Wave velocity U(rho0 = {ref:paper.waves.wave_velocity.value.1.0}), cm/s"
    source: paper_figures/wave_velocity.csv
    where:
      rho0: ref:paper.waves.wave_velocity.value.1.0
    value: U
    error: U_err
    paper_value: ref:paper.waves.wave_velocity.value.1.1
    paper_error: ref:paper.waves.wave_velocity.value.1.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: ref:paper.waves.wave_velocity.where
    config_keys: [runs_glob]
    note: "Ours is about half the paper's at every density (the summary's s); no reading of the stated model (disc mass, damping, wall mass, integrator, dt) gives a uniform factor 2 with the paper's zero of U (docs/wave_sensitivity.md)."
  - quantity: "Wave velocity U(rho0 = {ref:paper.waves.wave_velocity.value.2.0}), cm/s"
    source: paper_figures/wave_velocity.csv
    where:
      rho0: ref:paper.waves.wave_velocity.value.2.0
    value: U
    error: U_err
    paper_value: ref:paper.waves.wave_velocity.value.2.1
    paper_error: ref:paper.waves.wave_velocity.value.2.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: ref:paper.waves.wave_velocity.where
    config_keys: [runs_glob]
    note: "Ours is about half the paper's at every density (the summary's s); no reading of the stated model (disc mass, damping, wall mass, integrator, dt) gives a uniform factor 2 with the paper's zero of U (docs/wave_sensitivity.md)."
  - quantity: "Wave velocity U(rho0 = {ref:paper.waves.wave_velocity.value.3.0}), cm/s"
    source: paper_figures/wave_velocity.csv
    where:
      rho0: ref:paper.waves.wave_velocity.value.3.0
    value: U
    error: U_err
    paper_value: ref:paper.waves.wave_velocity.value.3.1
    paper_error: ref:paper.waves.wave_velocity.value.3.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: ref:paper.waves.wave_velocity.where
    config_keys: [runs_glob]
    note: "Ours is about half the paper's at every density (the summary's s); no reading of the stated model (disc mass, damping, wall mass, integrator, dt) gives a uniform factor 2 with the paper's zero of U (docs/wave_sensitivity.md)."
  - quantity: "Bagnold model (Eqs. (5)-(7)) fitted to our j(rho): density where U = 0"
    source: paper_figures/bagnold.json
    value: U_zero.p_max_free.rho_zero
    paper_value: ref:paper.waves.U_zero_rho.value
    paper_error: null                  # neither side has an error: both shown, no verdict
    paper_quote: ref:paper.waves.U_zero_rho.quote
    paper_where: "{ref:paper.waves.U_zero_rho.where}; Eq. (7) gives U(p_o)"
    config_keys: [closure.p_max, closure.p_max_upper]
    note: "For Bagnold's f_xy ~ lambda^2 the flux extremum sits at p = 4 p_max / 9 (rho <= 12.8 for any p_max up to hexagonal packing), so the continuum cannot put U = 0 at 15; bagnold.json: sensitivity."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = {ref:paper.waves.wave_velocity.value.0.0})"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.0.0}].U
    error: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.0.0}].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: ref:paper.waves.wave_velocity.value.0.1
    paper_error: ref:paper.waves.wave_velocity.value.0.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: "{ref:paper.waves.wave_velocity.where} (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = {ref:paper.waves.wave_velocity.value.1.0})"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.1.0}].U
    error: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.1.0}].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: ref:paper.waves.wave_velocity.value.1.1
    paper_error: ref:paper.waves.wave_velocity.value.1.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: "{ref:paper.waves.wave_velocity.where} (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = {ref:paper.waves.wave_velocity.value.2.0})"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.2.0}].U
    error: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.2.0}].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: ref:paper.waves.wave_velocity.value.2.1
    paper_error: ref:paper.waves.wave_velocity.value.2.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: "{ref:paper.waves.wave_velocity.where} (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = {ref:paper.waves.wave_velocity.value.3.0})"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.3.0}].U
    error: U_table.p_max_free.[rho0={ref:paper.waves.wave_velocity.value.3.0}].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: ref:paper.waves.wave_velocity.value.3.1
    paper_error: ref:paper.waves.wave_velocity.value.3.2
    paper_quote: ref:paper.waves.wave_velocity.quote
    paper_where: "{ref:paper.waves.wave_velocity.where} (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."

# The outputs the summary's sentences are generated from (kinwave.publish.summary); a missing one
# gives a sentence that says so.
summary:
  sources:
    wave_velocity: paper_figures/wave_velocity.csv
    wave_sensitivity: paper_figures/wave_sensitivity.json
    flux_density: paper_figures/flux_density.json
    kinetic_limit: paper_figures/kinetic_limit.csv
    eq3_across_runs: paper_figures/eq3_across_runs.json

# Generated section files (Markdown written by a stage), included after the table as they are
sections:
  - paper_figures/kinetic_limit.md   # stage kinetic_limit: does U = dj/drho hold, at which scale

figures:
  - name: "Does Eq. (3), U = dj/drho, hold? z by estimator and tube length"
    file: paper_figures/kinetic_limit.png
    headline: true
    paper: "Not a figure in the paper: the paper states Eq. (3) and compares its four U with its j(rho)."
  - name: "Eq. (3) across runs: J(rho0) with its branches, U(rho0) beside dJ/drho0"
    file: paper_figures/eq3_across_runs.png
    headline: true
    paper: "Not a figure in the paper."
  - name: "Fig. 1"
    file: paper_figures/fig1_fields.png
    paper: "Time evolution of (a) density and (b) velocity fields; tube W = {ref:paper.md.width.value} cm, L = {ref:paper.md.length.value} cm, rho_o = {ref:paper.md.rho0.value} cm^-2, fields every {ref:paper.fields.sample_interval.value} s in {ref:paper.fields.n_regions.value} regions."
  - name: "Fig. 2"
    file: paper_figures/fig2_flux_density.png
    paper: "Local flux as a function of local particle density (W = {ref:paper.md.width.value} cm, L = {ref:paper.md.length.value} cm, time average); parabolic, as in traffic flow."
  - name: "Fig. 3"
    file: paper_figures/fig3_interfaces.png
    paper: "Evolution of interacting kinetic waves: (a) {ref:paper.interfaces.fig3_n0.value} interfaces, densities in [{ref:paper.interfaces.rho_min.value}R, {ref:paper.interfaces.rho_max.value}R]; (b) when only {ref:paper.interfaces.fig3_remaining.value} interfaces remain (beside it, ours)."
  - name: "Fig. 4"
    file: paper_figures/fig4_contrast.png
    paper: "Contrast M(t) against t: average of {ref:paper.interfaces.fig4_runs.value} runs with N(0) = {ref:paper.interfaces.fig4_n0.value}, densities in [{ref:paper.interfaces.rho_min.value}, {ref:paper.interfaces.rho_max.value}]; linear at early times, constant late; dashed: analytic short-time result."
  - name: "Wave velocities U(rho_o) against dj/drho"
    file: paper_figures/wave_velocity.png
    paper: "Not a figure in the paper: its four values (rho_o, U) are in the text after Eq. (3)."
  - name: "Bagnold continuum, Eq. (7)"
    file: paper_figures/bagnold_wave_speed.png
    paper: "Not a figure in the paper: Eqs. (6)-(7) are given without numbers."
  - name: "Why our U differs: mass, readings of the model, integrator, window, method"
    file: paper_figures/wave_sensitivity.png
    paper: "Beyond the paper (docs/wave_sensitivity.md)."
  - name: "The factor 2 in U: Fig. 1 and Fig. 2 as each bookkeeping hypothesis would print them"
    file: paper_figures/scale_hypotheses.png
    paper: "Set beside the paper's Fig. 1 (band slopes, velocity scale) and Fig. 2 (flux scale) (docs/wave_sensitivity.md)."
  - name: "MD speed against error"
    file: paper_figures/md_speed_vs_error.png
    paper: "Beyond the paper: the paper used Gear-5 at dt = {ref:paper.md.dt.value} s without an error estimate."

accuracy:
  note: >-
    The report computes nothing but the verdicts; their accuracy is that of the errors the stages
    report (statistical, see each stage's accuracy block).
