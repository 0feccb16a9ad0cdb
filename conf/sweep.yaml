# The wave-velocity sweep of the paper (paragraph after Eq. (3): "we measure the wave velocities for
# several values of rho_o (keeping all other parameters fixed as above)"): the four densities the
# paper quotes U for, plus the Fig. 1 scene's 25, in particles per cm^2; each with these MD seeds.
# Read once: by dvc.yaml (`vars:`, the md_sweep and wave_velocity matrices) and by the stage configs.
rho0: [10.0, 15.0, 18.7, 22.5, 25.0]
seeds: [0, 1, 2, 3]
