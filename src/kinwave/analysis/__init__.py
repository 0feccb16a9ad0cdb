"""The MD measurements of the paper: Fig. 1 fields, Fig. 2 j(rho), Eq. (3) wave velocities, pooling of seeds."""
