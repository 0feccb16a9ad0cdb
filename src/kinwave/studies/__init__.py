"""Studies that cross the parts of the paper: MD speed against error, wave-speed sensitivity, the LAMMPS comparison."""
