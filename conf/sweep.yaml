# The MD sweep over the initial density, once: the paper's four rho0 of the wave velocities
# (paper.waves.wave_velocity, paragraph after Eq. (3)) and the Fig. 1 scene's rho0 = 25, each run
# with every seed below. Plain numbers (no interpolation, so `dvc exp run -S` can set them): the
# stage configs compose it as the node `sweep` (defaults: `- sweep@sweep`), the Hydra multiruns of
# the DVC stages md_sweep and wave_velocity take their grid from it (conf/*_grid.yaml). tests/test_paper_config.py checks the grid against conf/paper.yaml.
rho0: [10.0, 15.0, 18.7, 22.5, 25.0]   # cm^-2
seeds: [0, 1, 2, 3]                    # independent initial states per rho0 (kinwave.md.init)
