"""Parameters, validation and the initial state of the MD tube."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from md_points import close_pairs, random_centres

from kinwave import md
from kinwave.md import neighbours


def _min_distance(pos: np.ndarray, length: float) -> float:
    dx = pos[:, None, 0] - pos[None, :, 0]
    dy = pos[:, None, 1] - pos[None, :, 1]
    dy -= length * np.round(dy / length)
    r = np.hypot(dx, dy)
    np.fill_diagonal(r, np.inf)
    return float(r.min())


def test_max_density_of_the_paper_tube() -> None:
    # Square lattice of touching discs 5 across: 5 x 75 = 375 (rho = 25, the paper's rho_0);
    # staggered rows of 5 and 4, 43 pairs of rows of height sqrt(3) a in L = 15: 387 (25.8).
    assert md.max_density(md.Tube(), md.Grains()) == pytest.approx(387 / 15)


@pytest.mark.parametrize("rho0", [25.0, 387 / 15])
def test_densest_packings_are_placed_without_overlap(rho0: float) -> None:
    tube, grains = md.Tube(), md.Grains()
    s = md.initial_state(tube, grains, rho0, velocity_scale=1.0, rng=np.random.default_rng(0))
    assert s.n_particles == round(rho0 * 15)
    assert _min_distance(s.positions, tube.length) >= 2 * grains.radius * (1 - 1e-12)


def test_above_the_densest_packing_fails_naming_the_maximum() -> None:
    with pytest.raises(ValueError, match=r"rho0 = 26.*rho_max = 25.8"):
        md.initial_state(md.Tube(), md.Grains(), 26.0, velocity_scale=1.0, rng=np.random.default_rng(0))


@settings(max_examples=25, deadline=None)
@given(width=st.floats(0.2, 2.0), length=st.floats(0.6, 6.0), fraction=st.floats(0.01, 1.0),
       seed=st.integers(0, 2**32 - 1))
def test_initial_state_properties(width: float, length: float, fraction: float, seed: int) -> None:
    tube, grains = md.Tube(width=width, length=length), md.Grains()
    rho0 = fraction * md.max_density(tube, grains)
    if round(rho0 * width * length) < 2:
        return
    s = md.initial_state(tube, grains, rho0, velocity_scale=3.0, rng=np.random.default_rng(seed))
    p = s.positions
    assert s.n_particles == round(rho0 * width * length)
    assert np.all((p[:, 0] >= grains.radius) & (p[:, 0] <= width - grains.radius))
    assert np.all((p[:, 1] >= 0) & (p[:, 1] < length))
    assert _min_distance(p, length) >= 2 * grains.radius * (1 - 1e-12)
    # Zero net momentum up to the round-off of subtracting the mean of N normal draws.
    np.testing.assert_allclose(s.velocities.sum(axis=0), 0.0, atol=1e-12 * s.n_particles)
    assert s.velocities.std() > 0


def test_initial_state_is_seeded() -> None:
    tube, grains = md.Tube(), md.Grains()
    a = md.initial_state(tube, grains, 20.0, velocity_scale=5.0, rng=np.random.default_rng(7))
    b = md.initial_state(tube, grains, 20.0, velocity_scale=5.0, rng=np.random.default_rng(7))
    c = md.initial_state(tube, grains, 20.0, velocity_scale=5.0, rng=np.random.default_rng(8))
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)
    assert not np.array_equal(a.positions, c.positions)
    # Uniform density: the lattice is thinned to rows spread evenly over L, so each 1 cm region
    # holds rho0 W = 20 discs, give or take the one row (5 discs) a region boundary can cut.
    counts = np.bincount(a.positions[:, 1].astype(int), minlength=15)
    assert counts.sum() == 300 and np.all(np.abs(counts - 20) <= 5)


@pytest.mark.parametrize("field,value,match", [
    ("radius", 0.0, "grains.radius"), ("radius", -0.1, "grains.radius"),
    ("k_n", 0.0, "grains.k_n"), ("k_n", -1.0, "grains.k_n"), ("mass", 0.0, "grains.mass"),
    ("gamma_n", -1.0, "grains.gamma_n"), ("radius", float("nan"), "grains.radius"),
])
def test_bad_grains_are_refused(field: str, value: float, match: str) -> None:
    grains = dataclasses.replace(md.Grains(), **{field: value})
    with pytest.raises(ValueError, match=match):
        md.initial_state(md.Tube(), grains, 10.0, velocity_scale=1.0, rng=np.random.default_rng(0))


def test_bad_tube_rho0_and_dt_are_refused() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match=r"tube.width must be >= one diameter 2a = 0.2"):
        md.initial_state(md.Tube(width=0.15), md.Grains(), 10.0, velocity_scale=1.0, rng=rng)
    for rho0 in (0.0, -5.0):
        with pytest.raises(ValueError, match="rho0 must be > 0"):
            md.initial_state(md.Tube(), md.Grains(), rho0, velocity_scale=1.0, rng=rng)
    s = md.initial_state(md.Tube(), md.Grains(), 10.0, velocity_scale=1.0, rng=rng)
    for dt in (0.0, -1e-5):
        with pytest.raises(ValueError, match="dt must be a finite number > 0"):
            md.run(s, md.Tube(), md.Grains(), dt=dt, n_steps=10)
    with pytest.raises(ValueError, match="integrator must be one of"):
        md.run(s, md.Tube(), md.Grains(), dt=5e-5, n_steps=10, integrator="euler")
    with pytest.raises(ValueError, match="checkpoint_every must be an integer >= 1"):
        md.run(s, md.Tube(), md.Grains(), dt=5e-5, n_steps=10, checkpoint_every=0)


def test_steps_per_takes_whole_multiples_only() -> None:
    assert md.steps_per(5e-3, 5e-5, "sample_interval") == 100
    assert md.steps_per(0.3, 5e-5, "sample_interval") == 6000  # 0.3 / 5e-5 = 5999.999999999999 in floats
    assert md.steps_per(1e-4, 2.5e-5, "dt", "the reference dt") == 4
    assert md.steps_per(5e-5, 5e-5, "sample_interval") == 1
    for interval in (7e-5, 2e-5, 0.0, -5e-3, 1.00001e-2):
        with pytest.raises(ValueError, match="sample_interval = .* s must be a positive whole multiple of dt"):
            md.steps_per(interval, 5e-5, "sample_interval")
    with pytest.raises(ValueError, match="must be a positive whole multiple of the reference dt = 3e-05 s"):
        md.steps_per(1e-4, 3e-5, "dt", "the reference dt")


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), length=st.sampled_from([0.7, 3.0, 15.0]))
def test_neighbour_list_holds_every_close_pair(seed: int, length: float) -> None:
    x = random_centres(seed, length)
    n, cutoff = len(x), 0.25
    nbr = np.zeros((n, n + 1), dtype=np.int64)
    nn = np.zeros(n, dtype=np.int64)
    neighbours.build(x, 1.0, length, cutoff, nbr, nn, np.zeros_like(x))
    close = close_pairs(x, length, cutoff) & ~np.eye(n, dtype=bool)
    for i in range(n):
        listed = nbr[i, :nn[i]]
        assert list(listed) == sorted(np.nonzero(close[i])[0])  # all of them, sorted by index
