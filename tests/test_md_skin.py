"""The neighbour-list skin is bookkeeping only: the trajectory is the same bits for any skin.

The pairs the kernel sums are the touching ones whatever else the list holds, in the same order,
so a correct list gives identical bits for any skin (seen: 0 difference after 2000 steps of the
paper scene). These runs are too short (0.1 s) for a pair to close in by a skin between two
builds, so a late rebuild or too narrow cells show only in tests/test_md_neighbour_contract.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.md import Grains, Tube, initial_state, run


@pytest.fixture(scope="module")
def flowing():
    tube, grains = Tube(), Grains()   # the paper's tube and discs (N = 375 at rho0 = 25)
    st = initial_state(tube, grains, 25.0, velocity_scale=10.0, rng=np.random.default_rng(1))
    return tube, grains, run(st, tube, grains, dt=5e-5, n_steps=4000, sample_every=4000).final


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_trajectory_is_the_same_bits_whatever_the_skin(flowing, integrator: str) -> None:
    tube, grains, state = flowing
    finals = []
    for skin_radii in (0.5, 0.8, 1.5):
        tr = run(state.copy(), tube, grains, dt=5e-5, n_steps=2000, sample_every=500, integrator=integrator,
                 skin=skin_radii * grains.radius)
        finals.append((tr.positions, tr.velocities))
    for positions, velocities in finals[1:]:
        np.testing.assert_array_equal(positions, finals[0][0])
        np.testing.assert_array_equal(velocities, finals[0][1])
