# MD run of discs falling down a vertical tube: Lee & Leibig (1994), Eqs. (1a)-(1b) and the text
# after them. Defaults are the paper's scene of Figs 1-2 (CGS units throughout).
defaults:
  - base/hydra
  - paper@paper              # the paper's numbers (conf/paper.yaml), read below by relative interpolation
  - _self_                   # (relative, so they resolve also where this file is a node, e.g. `scene`)

seed: 0                    # seeds the initial lattice vacancies, jitter and velocities
rho0: ref:paper.md.rho0.value   # initial uniform density, particles per cm^2 (the paper's Figs 1-2)
duration: 30.0             # simulated time, s (see accuracy: below)
sample_interval: ref:paper.fields.sample_interval.value   # s between stored frames (the paper's 5 ms)
dt: ref:paper.md.dt.value   # time step, s (the paper's)
integrator: verlet         # verlet | gear5 (the paper's fifth-order predictor-corrector, paper.md.integrator)

tube:
  width: ref:paper.md.width.value       # W, cm
  length: ref:paper.md.length.value     # L, cm, periodic
  gravity: ref:paper.md.g.value         # g, cm s^-2, along -y
grains:
  radius: ref:paper.md.radius.value     # a, cm
  # m, g: not in the paper; a disc of unit areal density, pi a^2 x 1 g cm^-2 = 0.0314159 g. With
  # k_n and gamma_n below it gives restitution 0.64 / 0.76 disc-disc and 0.55 / 0.69 disc-wall
  # at 10 / 100 cm/s, contacts of 1.0-1.6 ms (disc-disc) and 1.3-2.2 ms (disc-wall), i.e. 20-44
  # steps of dt (`python -m kinwave.md.collision`, docs/md.md).
  mass: 0.031415926535897934
  k_n: ref:paper.md.k_n.value           # Eq. (1a), dyn cm^-3/2
  gamma_n: ref:paper.md.gamma_n.value   # Eq. (1a), s^-1
  gamma_s: ref:paper.md.gamma_s.value   # Eq. (1b), s^-1

init:
  velocity_scale: 5.0      # cm/s, std of each initial velocity component (zero net momentum);
                           # any nonzero value breaks the rigid-block fall of a perfect lattice
  jitter: 0.2              # random moves of lattice sites up to 0.2 a per coordinate (no overlaps)

engine:
  backend: kinwave         # kinwave (this package's engine, one process) | lammps (one tube on
                           # mpi_ranks MPI processes, kinwave.md.lammps_run; integrator verlet only;
                           # the same trajectory, final state and catalogue entries; docs/lammps.md)
  mpi_ranks: 1             # lammps: MPI ranks of the one run, >= 1 (1: lmp alone, no launcher)
  mpi_launcher: mpirun     # lammps, mpi_ranks > 1: the command that starts the ranks (`-n ranks` is
                           # appended); e.g. srun inside a Slurm allocation, "mpirun --oversubscribe"
  skin: 0.08               # cm, Verlet-list skin (0.8 a: rebuilt every ~40 steps in the paper scene)
  max_overlap: 0.9         # fraction of a: a larger overlap stops the run as a blow-up. This soft
                           # law overlaps deeply: 0.30 a / 0.38 a at 100 cm/s (disc-disc / disc-wall),
                           # 0.52 a / 0.67 a at 200 cm/s; the paper scene's frames show <= 0.17 a
  max_step: 2.0            # radii: two discs that may close in by more in one step stop the run
                           # (beyond 2a they can pass through each other unseen); at dt = 5e-5 s a
                           # spread of 4000 cm/s between velocities (a common fall is not limited)

checkpoint_interval: 2.0   # simulated s between checkpoints (a killed run resumes from the last)
progress: true             # tqdm bar: simulated time, steps/s, time left

accuracy:
  # Figs 1-2 need the density and velocity of 15 regions of 1 cm every 5 ms, and (Fig. 2) their
  # time average in the steady state. dt = 5e-5 s resolves a contact by 20-44 steps (the
  # restitution then differs from the exact contact ODE by <= 0.016, set by the damping force
  # switching on and off inside a step); frames in single precision (1e-6 cm) are far finer than 1 cm
  # regions. Duration: in the paper scene the centre-of-mass velocity overshoots to -37 cm/s at
  # t = 0.2-0.3 s and is inside the +-2 sd band of its steady 0.1 s block means (-13.7 +- 2.3 cm/s)
  # from t = 0.4 s on (seed 0, a 60 s run, docs/md.md): 30 s leaves > 29 s = 5800 frames of steady
  # state, the steady mean velocity to +-0.2 cm/s (batch means of 5 s).
  duration_s: ref:duration
