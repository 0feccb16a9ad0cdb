# Stage `bagnold`: Bagnold continuum of the tube (paper Eqs. (4a), (4b), (5), (6), (7)), its calibration
# against the MD flux-density curve, linear stability and a finite-volume check. CGS units throughout.
defaults:
  - base/hydra
  - paper@paper           # the paper's numbers (conf/paper.yaml)
  - sweep@sweep           # the MD sweep's rho0 (conf/sweep.yaml)
  - _self_
seed: 0  # no random draws in this stage; kept for the catalogue's provenance record

physics:                  # the paper's MD scene (conf/paper.yaml), CGS
  g: ref:paper.md.g.value                # cm/s^2, gravitational acceleration
  W: ref:paper.md.width.value            # cm, tube width of Figs. 1-2
  particle_radius: ref:paper.md.radius.value   # cm; D = 2a and rho_B = 1/(pi a^2) follow
  shear_layer_in_diameters: ref:paper.continuum.shear_layer_in_diameters.value   # D = this * 2a
  tube_length: ref:paper.md.length.value # cm, L of the MD tube, the longest wavelength the MD can hold

closure:
  # p_max: random close packing of equal discs, 0.82-0.86 (e.g. Berryman, Phys. Rev. A 27, 1053 (1983):
  # 0.82 +- 0.02; Bideau & Troadec: 0.84); we take the middle 0.84. The hexagonal packing
  # pi/(2 sqrt 3) = 0.9069 is the bound, used as the upper limit of the fitted p_max.
  p_max: 0.84
  p_max_upper: 0.9069
  # Bagnold (1954), Proc. R. Soc. A 225, 49, grain-inertia regime: T = a_i sigma (lambda D)^2 (du/dy)^2 sin(alpha_i),
  # P = T / tan(alpha_i), with a_i = 0.042 and tan(alpha_i) = 0.32 (0.75 in the macro-viscous regime).
  # Quoted as commonly cited from Bagnold (1954) (a_i sin(alpha_i) = 0.013); NOT re-checked against the
  # original paper here (no access). So f_xx / f_xy = 1 / tan(alpha) = 1 / 0.32.
  tan_alpha: 0.32
  a_i: 0.042
  # two side walls carry the friction: starting value of the prefactor A = n_walls a_i sin(alpha_i),
  # with du/dy ~ v / D over the shear layer; the fit replaces it.
  n_walls: 2
  lambda_power: 2.0       # Bagnold: stress ~ lambda^2
  dim_exponent: 0.5       # lambda = 1/((p_max/p)^(1/2) - 1) for a 2D packing

inputs:
  flux_density: paper_figures/flux_density.json   # MD flux-density curve (flux stage), key "long"
  wave_velocity: paper_figures/wave_velocity.csv  # MD wave velocities (waves stage)
  flux_key: long
  parabola_key: fit_long  # the flux stage's parabola fit {J0, R} of that curve (paper's form, text before Fig. 3)

fit:
  rho_min: 1.0            # particles/cm^2: below, the MD has too few particles per region to define a flux
  n_min: 50               # minimum samples behind a flux point (column n); = flux.min_samples of conf/flux_density.yaml
  # Freeing p_max must lower chi2 by more than 3.84 (likelihood-ratio test, 1 extra parameter, 95 %)
  delta_chi2: 3.84

paper_wave_velocity: ref:paper.waves.wave_velocity.value   # (rho0, U, U_err) the paper measured, cm/s
paper_U_zero_rho: ref:paper.waves.U_zero_rho.value         # where the paper's U(rho0) changes sign
md_wave_densities: ref:sweep.rho0   # densities at which the MD shows travelling density waves: the sweep's

sensitivity:
  p_max: [0.82, 0.84, 0.86, 0.9069]
  forms:                  # variants of f_xy = A lambda^n with lambda = 1/((p_max/p)^e - 1)
    - {name: "Bagnold 2D (n=2, e=1/2)", lambda_power: 2.0, dim_exponent: 0.5}
    - {name: "3D lambda (n=2, e=1/3)", lambda_power: 2.0, dim_exponent: 0.333333333333}
    - {name: "n=1.5, e=1/2", lambda_power: 1.5, dim_exponent: 0.5}
    - {name: "n=3, e=1/2", lambda_power: 3.0, dim_exponent: 0.5}

stability:
  n_p: 160                # p0 grid of the diagram (packing fractions between p_lo and 0.995 p_max)
  p_lo: 0.005
  n_k: 120                # k grid, log-spaced from 2 pi / (10 L) to 2 pi / D (a grain diameter)
  k_dispersion_rho0: [ref:sweep.rho0.0, ref:sweep.rho0.1, ref:sweep.rho0.3, ref:sweep.rho0.4]  # w(k) drawn at these sweep densities
  # the pressure enters only through c = D f_xx / W = (D / tan alpha) A lambda^2 / W: scanning the shear-layer
  # thickness D (paper: "of order of D") by these factors equally scans 1 / tan(alpha)
  shear_layer_factors: [0.5, 1.0, 2.0, 5.0, 10.0]

solver:
  rho0: ref:sweep.rho0.1   # particles/cm^2, base state of the convergence study (the sweep's middle density)
  amplitude: 1.0e-6       # perturbation of p: nonlinear corrections to w are O(amplitude^2) ~ 1e-12, far below truncation
  cells: [16, 32, 64, 128, 256, 512]
  t_end: 0.3              # s: several friction relaxation times |v0|/(2g) ~ 0.02 s and ~ 1 radian of phase
  t_fit_from: 0.1         # s: the relaxation branch excited at O((k dx)^2) has decayed by exp(-|b2| t) < 1e-2
  n_out: 31
  cfl: 0.4                # <= 0.5, the MUSCL + SSP-RK2 stability bound
  source_cfl: 0.5         # dt <= 0.5 * local friction relaxation time

accuracy:
  # What this stage is after and why its resolution suffices:
  # - Eq. (6)/(7) are closed forms; dj/drho cross-check uses a 4th-order difference (error ~1e-9 relative).
  # - The fit is limited by the MD flux error bars, not by numerics (closed-form / 1e-13 solver tolerances).
  # - Stability diagram: 160 x 120 grid resolves the band boundaries to ~ 0.005 in p on the plot; the
  #   boundaries themselves are refined by Brent's method to 1e-12.
  # - Solver: relative error of w falls as N^-2 (second order); N = 512 gives ~1e-5, far below any
  #   difference between continuum and MD, so the check is limited only by its own order verification.
  target: "U(p0) to the MD error bars (~2-10 cm/s); w(k) check to < 1e-3 relative"
