# Every number of the paper the pipeline uses, once: J. Lee & M. Leibig, "Density waves in granular
# flow: a kinetic wave approach", J. Phys. I France 4, 507 (1994)
# (its TeX: ../shared/paper/lee-leibig-1994-density-waves.tex beside the checkout). Each entry: value (CGS, as the paper:
# "throughout this paper, numerical values are given in CGS unit"), the paper's words (its TeX
# written as plain text), and where they stand. Stage configs compose this file as the node `paper` (defaults: `- paper@paper`) and
# read a value by reference, e.g. `dt: ref:paper.md.dt.value` (kinwave.pipeline.config_refs); nothing else types these numbers.

md:                       # the MD scene of Figs. 1-2 (Eqs. (1a)-(1b) and the text after them)
  radius:
    value: 0.1            # a, cm
    quote: "particles of radii 0.1"
    where: "MD section, paragraph after Eqs. (1a)-(1b)"
  width:
    value: 1.0            # W, cm
    quote: "the velocity fields for L = 15 and W = 1"
    where: "MD section, paragraph on Fig. 1"
  length:
    value: 15.0           # L, cm (periodic)
    quote: "the velocity fields for L = 15 and W = 1"
    where: "MD section, paragraph on Fig. 1"
  rho0:
    value: 25.0           # particles per cm^2
    quote: "The initial density ρ_o is 25 particles per unit area."
    where: "MD section, paragraph on Fig. 1"
  k_n:
    value: 1.0e6          # dyn cm^-3/2, Eq. (1a)
    quote: "k_n = 1.0 × 10^6"
    where: "MD section, paragraph on Fig. 1"
  gamma_n:
    value: 5.0e2          # s^-1, Eq. (1a)
    quote: "γ_n = γ_s = 5.0 × 10^2"
    where: "MD section, paragraph on Fig. 1"
  gamma_s:
    value: 5.0e2          # s^-1, Eq. (1b)
    quote: "γ_n = γ_s = 5.0 × 10^2"
    where: "MD section, paragraph on Fig. 1"
  dt:
    value: 5.0e-5         # s
    quote: "with the time step 5.0 × 10^-5"
    where: "MD section, paragraph on Fig. 1"
  g:
    value: 981.0          # cm s^-2: the paper names gravity and CGS units but prints no value; standard g
    quote: "(throughout this paper, numerical values are given in CGS unit). The particles begin to move under the influence of gravity"
    where: "MD section, paragraph after Eqs. (1a)-(1b)"
  integrator:
    value: gear5
    quote: "use a fifth order predictor-corrector scheme to integrate the equations of motion"
    where: "MD section, paragraph after Eqs. (1a)-(1b)"

fields:                   # Fig. 1 and the measurement of Fig. 2
  n_regions:
    value: 15
    quote: "we divide the tube into 15 vertical regions of equal length"
    where: "MD section, paragraph on Fig. 1"
  sample_interval:
    value: 5.0e-3         # s
    quote: "measured at every 5 ms"
    where: "MD section, paragraph on Fig. 1"
  flux_iterations:
    value: 10000          # MD steps of dt averaged for Fig. 2
    quote: "The flux-density curve, obtained by averaging over 10,000 iterations"
    where: "MD section, paragraph on Fig. 2"

waves:                    # Eq. (3) and the paragraph after it
  U_zero_rho:
    value: 15.0           # particles per cm^2 where U(rho0) = dj/drho changes sign
    quote: "a decrease to zero velocity at ρ_o ≈ 15"
    where: "paragraph after Eq. (3)"
  wave_velocity:
    value:                # (rho0 cm^-2, U cm/s, error of U cm/s); lab frame, y up, flow downward
      - [10.0, -41.0, 2.0]
      - [15.0, 5.0, 9.0]
      - [18.7, 12.0, 11.0]
      - [22.5, 113.0, 4.0]
    quote: "we find (10.0, -41 ± 2), (15.0, 5 ± 9), (18.7, 12 ± 11) and (22.5, 113.0 ± 4)"
    where: "paragraph after Eq. (3)"

continuum:                # Eqs. (4)-(7)
  shear_layer_in_diameters:
    value: 1.0            # the shear-layer thickness in grain diameters D
    quote: "We assume the thickness of the shear layer to be of order of D."
    where: "paragraph after Eq. (5)"

interfaces:               # the interface model, Figs. 3-4
  length:
    value: 1.0            # L
    quote: "400 interfaces initially placed randomly in the interval [0, 1] (i.e. L = 1)"
    where: "interface-model section, paragraph on Fig. 3"
  j0:
    value: 1.0            # J0
    quote: "We also choose the values J_o = 1 and R = 1."
    where: "interface-model section, paragraph on Fig. 3"
  r:
    value: 1.0            # R, the jamming density
    quote: "We also choose the values J_o = 1 and R = 1."
    where: "interface-model section, paragraph on Fig. 3"
  rho_min:
    value: 0.3            # units of R
    quote: "The densities are chosen at random from the interval [0.3, 0.8] (i.e. ρ_o = .55R, W = .25R)."
    where: "interface-model section, paragraph on Fig. 3"
  rho_max:
    value: 0.8
    quote: "The densities are chosen at random from the interval [0.3, 0.8] (i.e. ρ_o = .55R, W = .25R)."
    where: "interface-model section, paragraph on Fig. 3"
  fig3_n0:
    value: 400
    quote: "there are 400 interfaces initially placed randomly in the interval [0, 1]"
    where: "interface-model section, paragraph on Fig. 3; caption of Fig. 3"
  fig3_t:
    value: 0.486          # units of R L / J0
    quote: "the system after a time t = .486 (where time is measured in the units of RL/J_o)"
    where: "interface-model section, paragraph on Fig. 3"
  fig3_remaining:
    value: 33
    quote: "there are only 33 interfaces which remain along the interval"
    where: "interface-model section, paragraph on Fig. 3; caption of Fig. 3"
  fig4_n0:
    value: 10000
    quote: "M(t) − M(0) averaged over 10 simulations with N_0 = 10,000 interfaces"
    where: "interface-model section, paragraph on Fig. 4; caption of Fig. 4"
  fig4_runs:
    value: 10
    quote: "M(t) − M(0) averaged over 10 simulations with N_0 = 10,000 interfaces"
    where: "interface-model section, paragraph on Fig. 4; caption of Fig. 4"
  m0_over_w:
    value: 0.6666666666666666   # M(0) / W = 2/3, exact
    quote: "It is also possible to show exactly that M(0) = 2W/3."
    where: "interface-model section, paragraph on Fig. 4's analytic curve"
  m_late_over_w:
    value: 2.0            # M(t) / W at long times, "approximately"
    quote: "At long times M(t) ≈ 2W."
    where: "interface-model section, paragraph after Fig. 4's analytic curve"
  linear_rise:
    value: null           # no number: the shape of M(t) - M(0) (Fig. 4)
    quote: "At early times, there is a linear increase in M(t) with a crossover to a nearly constant value at late times."
    where: "interface-model section, paragraph on Fig. 4"
