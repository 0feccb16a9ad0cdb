"""The neighbour list misses no contact: a reduced scene of head-on pairs that close in fast.

Guards two errors a short run of the flowing tube does not show: a list rebuilt too late (the
rebuild threshold above half the skin, so that two discs closing in head-on cover more than the
skin between two builds) and a list built with cells narrower than the cutoff (a pair closer than
the cutoff that lies in cells two apart is left out). Each pair of discs approaches head-on at
+-v (the mean displacement is zero, so nothing but the pair's own motion triggers a rebuild):

- "late" pairs start 2a + 1.25 skin apart, outside the list: they touch only if the list is
  rebuilt before they have closed in by the whole skin, i.e. before either moved half of it;
- "listed" pairs start 2a + 0.9 skin apart, inside the cutoff: they touch before any rebuild, so
  only a complete first build sees them.

The reference is the same scene with the largest skin allowed (2a): every pair is in its first
list and touches before it is rebuilt, and its cells are wider than any pair's distance. The pairs
never meet each other, so every disc's force has a single term and a correct list gives the same
numbers whatever the skin (any list that holds the touching pair sums the same force).
"""

from __future__ import annotations

import numpy as np
import pytest

from kinwave import md

GRAINS = md.Grains()
A = GRAINS.radius
SKIN = 0.8 * A                                   # the engine's default skin
TUBE = md.Tube(width=1.0, length=12.0, gravity=0.0)
SPEED = 10.0                                     # cm/s each way: 20 cm/s of closing speed
DT = 5e-5                                        # the paper's time step
N_STEPS = 300                                    # 0.015 s: every pair touches and parts
LANES = (0.15, 0.45, 0.75)                       # x of the lanes: 0.3 apart, beyond contact (2a)
PITCH = 0.6                                      # y spacing of the pairs along a lane


def head_on_pairs() -> md.State:
    """Pairs along y in three lanes, alternately "late" and "listed" (module docstring)."""
    pos, vel = [], []
    for lane, x in enumerate(LANES):
        for k in range(int(TUBE.length / PITCH)):
            gap = 2 * A + (1.25 if k % 2 == 0 else 0.9) * SKIN
            y = k * PITCH + lane * PITCH / 3 + 0.05
            pos += [(x, y), (x, y + gap)]
            vel += [(0.0, SPEED), (0.0, -SPEED)]
    return md.State(np.array(pos), np.array(vel))


@pytest.fixture(scope="module")
def reference() -> md.Trajectory:
    return md.run(head_on_pairs(), TUBE, GRAINS, dt=DT, n_steps=N_STEPS, sample_every=N_STEPS,
                  skin=2 * A)


def test_the_reference_pairs_really_collide(reference) -> None:
    # every disc has bounced: its velocity along the tube changed sign (restitution e > 0)
    start = head_on_pairs().velocities[:, 1]
    assert np.all(np.sign(reference.final.velocities[:, 1]) == -np.sign(start))


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_no_contact_is_missed_whatever_the_skin(reference, integrator: str) -> None:
    """Guards the rebuild threshold (half the skin) and the cell size (at least the cutoff)."""
    ref = reference if integrator == "verlet" else md.run(
        head_on_pairs(), TUBE, GRAINS, dt=DT, n_steps=N_STEPS, sample_every=N_STEPS, skin=2 * A,
        integrator=integrator)
    got = md.run(head_on_pairs(), TUBE, GRAINS, dt=DT, n_steps=N_STEPS, sample_every=N_STEPS, skin=SKIN,
                 integrator=integrator).final
    # One force term per disc, the same whichever list holds the pair: equal up to the rounding
    # of the positions (~1e-15 cm); a contact missed for even one step changes a rebound velocity
    # by ~1 cm/s and its position by ~1e-4 cm.
    np.testing.assert_allclose(got.velocities, ref.final.velocities, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got.positions, ref.final.positions, rtol=0, atol=1e-12)
