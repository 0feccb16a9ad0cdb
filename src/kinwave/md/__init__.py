"""Molecular dynamics of discs in a vertical tube: Lee & Leibig (1994), Eqs. (1a)-(1b).

Coordinates: x across the tube (walls at x = 0 and x = W), y along it (periodic on [0, L)), gravity
along -y; CGS units. See docs/md.md.
"""

from kinwave.md.engine import BlowUpError, run, steps_for, steps_per
from kinwave.md.init import initial_state, n_particles
from kinwave.md.params import Grains, Tube, max_density
from kinwave.md.state import State, Trajectory

__all__ = ["BlowUpError", "Grains", "State", "Trajectory", "Tube", "initial_state", "max_density",
           "n_particles", "run", "steps_for", "steps_per"]
