"""Hard cases of the interface model (kinwave.interfaces.model).

With J0 = R = 1 the paper's parabola gives U(a, b) = (j(a) - j(b))/(a - b) = 1 - a - b, so the
states below use dyadic densities and positions: every velocity, position and collision time is
then exact in binary floating point and ties are exact ties.
"""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.interfaces.model import evolve, simulate
from kinwave.interfaces.theory import contrast_initial, contrast_initial_std


def _mass(positions: np.ndarray, densities: np.ndarray, length: float) -> float:
    widths = np.diff(np.append(positions, positions[0] + length))
    return float(np.sum(widths * densities))


def test_two_interfaces_translate_rigidly_forever() -> None:
    # both interfaces separate the same two densities, so both move at U = 1 - a - b = 1/8:
    # nothing ever collides, the pair goes round the ring
    x, rho = np.array([0.25, 0.5]), np.array([0.375, 0.5])
    run = evolve(x, rho, [0.0, 2.0, 100.0], diagnostics=True)
    np.testing.assert_array_equal(run.count, [2, 2, 2])
    assert run.n_events == 0
    np.testing.assert_array_equal(run.positions[1], [0.5, 0.75])           # + 2/8
    np.testing.assert_array_equal(run.positions[2], np.sort(np.mod(x + 12.5, 1.0)))
    np.testing.assert_array_equal(run.contrast, [0.125] * 3)                # (|a-b| + |b-a|)/2


def test_three_interfaces_one_collision_then_two() -> None:
    # regions a = 1/4 on [0, 1/4), b = 1/2 on [1/4, 1/2), c = 3/4 on [1/2, 1); interface velocities
    # U(c,a) = 0, U(a,b) = 1/4, U(b,c) = -1/4: b shrinks at 1/2 and is swallowed at t = 1/2 at
    # x = 3/8; the new a|c interface moves at U(a,c) = 0, so nothing moves after that
    x, rho = np.array([0.0, 0.25, 0.5]), np.array([0.25, 0.5, 0.75])
    run = evolve(x, rho, [0.25, 0.5, 10.0], diagnostics=True)
    np.testing.assert_array_equal(run.count, [3, 2, 2])
    np.testing.assert_array_equal(run.events["time"], [0.5])
    np.testing.assert_array_equal(run.events["region"], [1])
    np.testing.assert_array_equal(run.positions[0], [0.0, 0.3125, 0.4375])
    for k in (1, 2):
        np.testing.assert_array_equal(run.positions[k], [0.0, 0.375])
        np.testing.assert_array_equal(run.densities[k], [0.25, 0.75])
        assert _mass(run.positions[k], run.densities[k], 1.0) == _mass(x, rho, 1.0) == 0.5625
    np.testing.assert_array_equal(run.contrast, [(0.25 + 0.25 + 0.5) / 3, 0.5, 0.5])


def test_three_regions_vanish_at_one_point_at_once() -> None:
    # densities a..e = 1/8, 1/4, 3/8, 1/2, 5/8: the interfaces a|b, b|c, c|d, d|e move at
    # 5/8, 3/8, 1/8, -1/8 and start at 2 - U, so all four meet at x = 2 at t = 1 (two
    # simultaneous triple collisions at one point); b, c, d vanish together and the one a|e
    # interface left moves at U(a,e) = 1/4, like the e|a interface at x = 0.5 on the ring of 4
    x = np.array([0.5, 1.375, 1.625, 1.875, 2.125])
    rho = np.array([0.125, 0.25, 0.375, 0.5, 0.625])
    run = evolve(x, rho, [0.5, 1.0, 2.0], length=4.0, diagnostics=True)
    np.testing.assert_array_equal(run.count, [5, 2, 2])
    np.testing.assert_array_equal(np.sort(run.events["region"]), [1, 2, 3])
    np.testing.assert_array_equal(run.events["time"], [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(run.positions[1], [0.75, 2.0])
    np.testing.assert_array_equal(run.positions[2], [1.0, 2.25])
    np.testing.assert_array_equal(run.densities[2], [0.125, 0.625])
    np.testing.assert_allclose(run.events["mass"], _mass(x, rho, 4.0), rtol=1e-15)
    assert _mass(run.positions[2], run.densities[2], 4.0) == _mass(x, rho, 4.0)


def test_all_densities_equal_but_one() -> None:
    # seven regions of a = 1/4 and one of b = 3/4 on [1/2, 5/8). The a|a interfaces are contact
    # discontinuities moving at j'(a) = 1/2; both edges of b move at U(a,b) = 0. Each a|a interface
    # catches b's left edge at t = (distance along the ring) / (1/2): 1/4, 1/2, ..., 3/2; the b
    # region never changes and M(t) = 2 |a - b| / N(t) = 1 / N(t)
    x = np.arange(8) * 0.125
    rho = np.full(8, 0.25)
    rho[4] = 0.75
    run = evolve(x, rho, [0.2, 0.3, 0.6, 1.6], diagnostics=True)
    np.testing.assert_array_equal(run.events["time"], [0.25, 0.5, 0.75, 1.0, 1.25, 1.5])
    np.testing.assert_array_equal(run.count, [8, 7, 6, 2])
    np.testing.assert_allclose(run.contrast, 1.0 / run.count, rtol=1e-15)
    for pos, den in zip(run.positions, run.densities):
        k = int(np.nonzero(den == 0.75)[0][0])
        assert pos[k] == 0.5 and pos[(k + 1) % len(pos)] == 0.625
        assert _mass(pos, den, 1.0) == _mass(x, rho, 1.0)
    np.testing.assert_array_equal(run.positions[3], [0.5, 0.625])
    np.testing.assert_array_equal(run.densities[3], [0.75, 0.25])


@pytest.mark.parametrize("w", [1e-4, 1e-9])
def test_w_to_zero_is_the_same_evolution_slowed_by_1_over_w(w: float) -> None:
    # densities rho0 + W xi with rho0 = R/2 (where j'(rho0) = 0, no common drift): every
    # velocity is -W (xi_l + xi_r), so the state at time t/W with W is the state at t with W = 1/4
    # scaled, and the same seed draws the same xi (to rounding ~ eps/W relative: 2e-7 at 1e-9)
    n0, ref_w, taus = 200, 0.25, np.array([0.0, 0.002, 0.01, 0.05])
    ref = simulate(n0, 0.5 - ref_w, 0.5 + ref_w, taus / ref_w, seed=3)
    small = simulate(n0, 0.5 - w, 0.5 + w, taus / w, seed=3)
    np.testing.assert_array_equal(small.count, ref.count)
    assert ref.count[-1] < n0 / 2  # the evolution did happen
    # contrast / W agrees to the rounding of the densities, ~eps/W relative (2e-7 at W = 1e-9)
    np.testing.assert_allclose(small.contrast / w, ref.contrast / ref_w, rtol=2e-6)
    np.testing.assert_allclose(small.positions[-1], ref.positions[-1], atol=1e-6)
    # and M(0) = 2W/3 (paper) holds at every W, within 5 standard errors of the finite-N0 mean
    assert abs(small.contrast[0] - contrast_initial(w, n0)) < 5 * contrast_initial_std(w, n0)


def test_w_equal_zero_is_refused() -> None:
    with pytest.raises(ValueError, match="W = "):
        simulate(10, 0.5, 0.5, [1.0])


def test_densities_at_0_and_r_never_move() -> None:
    # j(0) = j(R) = 0: an interface between vacuum and jam has U = 0, so alternating 0 | R
    # regions stand still for ever (no event)
    x = np.array([0.0, 0.25, 0.5, 0.75])
    rho = np.array([0.0, 1.0, 0.0, 1.0])
    run = evolve(x, rho, [1.0, 1e6])
    np.testing.assert_array_equal(run.count, [4, 4])
    assert run.n_events == 0
    for pos in run.positions:
        np.testing.assert_array_equal(pos, x)
    np.testing.assert_array_equal(run.contrast, [1.0, 1.0])


def test_region_between_vacuum_and_jam_is_swallowed() -> None:
    # 0 | 1/2 | R: U(0, 1/2) = 1/2, U(1/2, R) = -1/2, U(R, 0) = 0: the middle region (length 1/4)
    # closes at rate 1 and vanishes at t = 1/4 at x = 3/8, leaving a standing 0 | R pair
    x, rho = np.array([0.0, 0.25, 0.5]), np.array([0.0, 0.5, 1.0])
    run = evolve(x, rho, [0.25, 5.0], diagnostics=True)
    np.testing.assert_array_equal(run.events["time"], [0.25])
    np.testing.assert_array_equal(run.positions[1], [0.0, 0.375])
    np.testing.assert_array_equal(run.densities[1], [0.0, 1.0])


def test_random_densities_over_the_whole_range_0_to_r() -> None:
    run = simulate(2000, 0.0, 1.0, [0.0, 0.01, 1e6], seed=2)
    assert run.count[-1] == 2 and run.n_events == 1998
    for pos, den in zip(run.positions, run.densities):
        assert np.all((den >= 0) & (den <= 1))
        np.testing.assert_allclose(_mass(pos, den, 1.0), _mass(run.positions[0], run.densities[0], 1.0),
                                   rtol=1e-12)  # round-off of ~2000 interface moves


def test_densities_outside_0_r_are_refused() -> None:
    for bad in (-1e-12, 1.0 + 1e-12):
        with pytest.raises(ValueError, match=r"densities must be finite and in \[0, R=1.0\]"):
            evolve(np.array([0.0, 0.5]), np.array([0.5, bad]), [1.0])


def test_ten_million_interfaces_to_the_end() -> None:
    # N0 = 10^7 (the paper's largest runs have 10^4): one run until fewer than three interfaces
    # are left. M(0) against 2W/3 within 5 standard errors of the finite-N0 mean.
    n0, w = 10**7, 0.25
    run = simulate(n0, 0.3, 0.8, [0.0, 1e9], seed=0, snapshots=False)
    assert run.count[0] == n0 and run.count[-1] == 2 and run.n_events == n0 - 2
    assert abs(run.contrast[0] - contrast_initial(w, n0)) < 5 * contrast_initial_std(w, n0)
    assert 0 < run.contrast[-1] <= 2 * w  # two regions left: M = |a - b| <= rho_max - rho_min
