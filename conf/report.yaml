# The replication report (paper_figures/REPORT.md and REPORT.html): every number of the paper beside
# ours. Each row is declared here and filled from a stage output; nothing is typed in except the
# paper's own values, each quoted with where it stands in the paper (J. Lee & M. Leibig, J. Phys. I
# France 4, 507 (1994); /work/shared/paper/lee-leibig-1994-density-waves.tex).
#
# A row:
#   quantity      what is compared, in the paper's terms
#   source        the output file (JSON: `value`/`error` are dotted key paths; CSV: column names of
#                 the one row selected by `where`); its catalogue sidecar gives the id and config
#   value, error  where our value and its error are; error_kind says what the error is
#   divide_by     optional key path: report value/X and error/X (e.g. M(0) in units of W)
#   paper_value, paper_error   the paper's number and error bar (null: the paper gives none)
#   paper_precision  for a value the paper quotes without error bar, half a unit of its last digit
#                 (used in place of the paper's error in the verdict; see kinwave.pipeline.report)
#   paper_quote, paper_where   the paper's words and where they stand
#   config_keys   config entries of the source's run shown beside the catalogue id
#   note          one line on the difference, shown when the verdict is "differs"
defaults:
  - base/hydra
  - _self_

seed: 0                 # provenance only: the report draws no random numbers
title: "Replication report: Lee & Leibig, Density waves in granular flow (1994)"
intro: >-
  Each row: the paper's value as the paper states it, ours with its error, and the verdict: the
  difference in units of the combined error sigma = sqrt(err_ours^2 + err_paper^2), "agrees" when
  it is at most ${agreement_sigma} sigma, else "differs". Every number of ours is read from the stage output named in its row;
  the catalogue id (kinwave catalog show ID) gives the full config, seed and commit it came from.
# ~95 % two-sided for Gaussian errors: a true agreement is called "differs" 1 time in 20
agreement_sigma: 2.0

rows:
  - quantity: "Contrast at t = 0, M(0)/W (N0 = 10^4, densities in [0.3, 0.8])"
    source: paper_figures/interfaces.json
    value: m0
    error: m0_sem
    error_kind: s.e. of the mean over runs
    divide_by: model.w
    paper_value: 0.6666666666666666   # 2/3
    paper_error: null                  # exact (analytic)
    paper_quote: "It is also possible to show exactly that M(0) = 2W/3."
    paper_where: "text on Fig. 4"
    config_keys: [n0, contrast.runs_many, seed]
    note: ""
  - quantity: "Late-time contrast M(t)/W at t = 0.5 R L/J0"
    source: paper_figures/interfaces.json
    value: m_late_over_w
    error: m_late_over_w_sem
    error_kind: s.e. of the mean over runs
    paper_value: 2.0
    paper_error: null                  # the paper writes "approximately", no error bar
    paper_precision: 0.5             # quoted as an approximate whole number: half a unit of its last digit
    paper_quote: "At long times M(t) \u2248 2W."
    paper_where: "paragraph after Fig. 4's analytic curve"
    config_keys: [n0, contrast.runs_many, late.t]
    note: "The paper's \u2248 has no error bar; ours still rises with t as interfaces keep merging (interfaces.json: m_over_w_at), so the value depends on when 'long times' is read."
  - quantity: "Late-time contrast M(t)/W at t = 2 R L/J0"
    source: paper_figures/interfaces.json
    value: m_over_w_at.2.mean
    error: m_over_w_at.2.sem
    error_kind: s.e. of the mean over runs
    paper_value: 2.0
    paper_error: null
    paper_precision: 0.5             # quoted as an approximate whole number: half a unit of its last digit
    paper_quote: "At long times M(t) \u2248 2W."
    paper_where: "paragraph after Fig. 4's analytic curve"
    config_keys: [n0, contrast.runs_many]
    note: "As the row above, at a later time. No contrast exceeds 2W, so M/W approaches 2 from below as only the largest contrasts survive."
  - quantity: "Interfaces left at t = 0.486 of N0 = 400 (Fig. 3b)"
    source: paper_figures/interfaces.json
    value: n_at_0486.mean
    error: n_at_0486.std
    error_kind: "s.d. of one run: the paper's 33 is one run"
    paper_value: 33
    paper_error: null
    paper_quote: "after a time t = .486 ... there are only 33 interfaces which remain"
    paper_where: "text on Fig. 3"
    config_keys: [count.n0, count.seeds]
    note: "The paper's count is a single realisation; compare it with the spread of one run, not the s.e. of the mean."
  - quantity: "Density of the flux extremum, rho at max |j| (Fig. 2; long average)"
    source: paper_figures/flux_density.json
    value: extremum_rho
    error: extremum_rho_err
    error_kind: s.e. from the parabola fit of j(rho)
    paper_value: 15.0
    paper_error: null
    paper_precision: 0.5             # quoted as an approximate whole number: half a unit of its last digit
    paper_quote: "a decrease to zero velocity at rho_o \u2248 15"
    paper_where: "paragraph after Eq. (3)"
    config_keys: [fields_file]
    note: "The paper's \u2248 15 (from where U changes sign) has no error bar; ours depends on the averaging window, see the next row."
  - quantity: "Density of the flux extremum (Fig. 2; the paper's 10,000-iteration window)"
    source: paper_figures/flux_density.json
    value: fit_paper_window.extremum_rho
    error: fit_paper_window.extremum_rho_err
    error_kind: s.e. from the parabola fit of j(rho)
    paper_value: 15.0
    paper_error: null
    paper_precision: 0.5             # quoted as an approximate whole number: half a unit of its last digit
    paper_quote: "a decrease to zero velocity at rho_o \u2248 15"
    paper_where: "paragraph after Eq. (3)"
    config_keys: [fields_file]
    note: "The same fit as the row above, over the paper's averaging window of 10,000 iterations."
  - quantity: "Wave velocity U(rho0 = 10.0), cm/s"
    source: paper_figures/wave_velocity.csv
    where: {rho0: 10.0}
    value: U
    error: U_err
    paper_value: -41.0
    paper_error: 2.0
    paper_quote: "(10.0, -41 \u00b1 2)"
    paper_where: "paragraph after Eq. (3)"
    config_keys: [runs_glob]
    note: "paper_figures/wave_velocity.md sets ours against our own dj/drho (Eq. (3)); the paper does not state the particle mass (conf/md_run.yaml), one input the MD's U depends on."
  - quantity: "Wave velocity U(rho0 = 15.0), cm/s"
    source: paper_figures/wave_velocity.csv
    where: {rho0: 15.0}
    value: U
    error: U_err
    paper_value: 5.0
    paper_error: 9.0
    paper_quote: "(15.0, 5 \u00b1 9)"
    paper_where: "paragraph after Eq. (3)"
    config_keys: [runs_glob]
    note: "paper_figures/wave_velocity.md sets ours against our own dj/drho (Eq. (3)); the paper does not state the particle mass (conf/md_run.yaml), one input the MD's U depends on."
  - quantity: "Wave velocity U(rho0 = 18.7), cm/s"
    source: paper_figures/wave_velocity.csv
    where: {rho0: 18.7}
    value: U
    error: U_err
    paper_value: 12.0
    paper_error: 11.0
    paper_quote: "(18.7, 12 \u00b1 11)"
    paper_where: "paragraph after Eq. (3)"
    config_keys: [runs_glob]
    note: "paper_figures/wave_velocity.md sets ours against our own dj/drho (Eq. (3)); the paper does not state the particle mass (conf/md_run.yaml), one input the MD's U depends on."
  - quantity: "Wave velocity U(rho0 = 22.5), cm/s"
    source: paper_figures/wave_velocity.csv
    where: {rho0: 22.5}
    value: U
    error: U_err
    paper_value: 113.0
    paper_error: 4.0
    paper_quote: "(22.5, 113.0 \u00b1 4)"
    paper_where: "paragraph after Eq. (3)"
    config_keys: [runs_glob]
    note: "paper_figures/wave_velocity.md sets ours against our own dj/drho (Eq. (3)); the paper does not state the particle mass (conf/md_run.yaml), one input the MD's U depends on."
  - quantity: "Bagnold model (Eqs. (5)-(7)) fitted to our j(rho): density where U = 0"
    source: paper_figures/bagnold.json
    value: U_zero.p_max_free.rho_zero
    paper_value: 15.0
    paper_error: null
    paper_precision: 0.5             # quoted as an approximate whole number: half a unit of its last digit
    paper_quote: "a decrease to zero velocity at rho_o \u2248 15"
    paper_where: "paragraph after Eq. (3); Eq. (7) gives U(p_o)"
    config_keys: [closure.p_max, closure.p_max_upper]
    note: "For Bagnold's f_xy ~ lambda^2 the flux extremum sits at p = 4 p_max / 9 (rho <= 12.8 for any p_max up to hexagonal packing), so the continuum cannot put U = 0 at 15; bagnold.json: sensitivity."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = 10.0)"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0=10.0].U
    error: U_table.p_max_free.[rho0=10.0].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: -41.0
    paper_error: 2.0
    paper_quote: "(10.0, -41.0 \u00b1 2.0)"
    paper_where: "paragraph after Eq. (3) (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = 15.0)"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0=15.0].U
    error: U_table.p_max_free.[rho0=15.0].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: 5.0
    paper_error: 9.0
    paper_quote: "(15.0, 5.0 \u00b1 9.0)"
    paper_where: "paragraph after Eq. (3) (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = 18.7)"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0=18.7].U
    error: U_table.p_max_free.[rho0=18.7].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: 12.0
    paper_error: 11.0
    paper_quote: "(18.7, 12.0 \u00b1 11.0)"
    paper_where: "paragraph after Eq. (3) (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."
  - quantity: "Bagnold continuum, Eq. (7), fitted to our j(rho): U(rho_o = 22.5)"
    source: paper_figures/bagnold.json
    value: U_table.p_max_free.[rho0=22.5].U
    error: U_table.p_max_free.[rho0=22.5].U_err_scaled
    error_kind: "fit error scaled by sqrt(chi2/dof)"
    paper_value: 113.0
    paper_error: 4.0
    paper_quote: "(22.5, 113.0 \u00b1 4.0)"
    paper_where: "paragraph after Eq. (3) (MD); the paper gives Eq. (7) but no continuum numbers"
    config_keys: [closure.p_max]
    note: "The Bagnold closure does not fit our MD flux curve (bagnold.json: fit chi2/dof), so its U(rho_o) inherits that misfit; docs/bagnold.md."

# Generated section files (Markdown written by a stage), included after the table as they are
sections:
  - paper_figures/kinetic_limit.md   # stage kinetic_limit: does U = dj/drho hold, at which scale

figures:
  - name: "Fig. 1"
    file: paper_figures/fig1_fields.png
    paper: "Time evolution of (a) density and (b) velocity fields; tube W = 1, L = 15, rho_o = 25, fields every 5 ms in 15 regions."
  - name: "Fig. 2"
    file: paper_figures/fig2_flux_density.png
    paper: "Local flux as a function of local particle density (W = 1, L = 15, time average); parabolic, as in traffic flow."
  - name: "Fig. 3"
    file: paper_figures/fig3_interfaces.png
    paper: "Evolution of interacting kinetic waves: (a) 400 interfaces, densities in [0.3R, 0.8R]; (b) when only 33 interfaces remain."
  - name: "Fig. 4"
    file: paper_figures/fig4_contrast.png
    paper: "Contrast M(t) against t: average of 10 runs with N(0) = 10,000, densities in [0.3, 0.8]; linear at early times, constant late; dashed: analytic short-time result."
  - name: "Wave velocities U(rho_o) against dj/drho"
    file: paper_figures/wave_velocity.png
    paper: "Not a figure in the paper: its four values (rho_o, U) are in the text after Eq. (3)."
  - name: "Bagnold continuum, Eq. (7)"
    file: paper_figures/bagnold_wave_speed.png
    paper: "Not a figure in the paper: Eqs. (6)-(7) are given without numbers."
  - name: "Why our U differs: mass, integrator, window, method"
    file: paper_figures/wave_sensitivity.png
    paper: "Beyond the paper (docs/wave_sensitivity.md)."
  - name: "MD speed against error"
    file: paper_figures/md_speed_vs_error.png
    paper: "Beyond the paper: the paper used Gear-5 at dt = 5e-5 without an error estimate."

accuracy:
  note: >-
    The report computes nothing but the verdicts; their accuracy is that of the errors the stages
    report (statistical, see each stage's accuracy block).

out_dir: data/runs/report/${kw_run_name:${hydra:job.override_dirname}}
figures_dir: ${out_dir}
