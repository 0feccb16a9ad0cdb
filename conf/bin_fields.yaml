# Density and velocity fields of an MD trajectory in equal vertical regions (paper, text before Fig. 1),
# and Fig. 1 (space-time strips of density and velocity).
defaults:
  - base/hydra
  - paper@paper              # the paper's numbers (conf/paper.yaml)
  - analysis/fields@fields
  - _self_
seed: 0                      # provenance only: binning draws no random numbers (the MD seed is in the trajectory)
trajectory: data/md/paper/trajectory.h5   # the paper scene L=15, W=1, rho0=25 (stage md_paper)
scene:                       # the scene the trajectory must be of (its /parameters W, L, rho0): another is refused
  width: ref:paper.md.width.value     # W, cm
  length: ref:paper.md.length.value   # L, cm
  rho0: ref:paper.md.rho0.value       # particles per cm^2
# fields: n_regions, sample_interval from conf/analysis/fields.yaml (the paper's regions and sampling)
fig1:
  t_start: 0.0               # s; the paper's strips start from the uniform initial state
  t_end: 3.0                 # s; 600 strips: formation of the dense region and several of its passages
accuracy:
  note: >-
    Exact counting, no approximation: each particle is counted in the region of its centre (regions
    [kL/n, (k+1)L/n), y wrapped into [0, L)); velocities are float32 trajectory values averaged in
    float64. Region area (L/n) W = 1 cm^2 makes the density a whole count.
