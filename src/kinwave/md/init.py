"""The initial state: uniform density rho0 on a lattice with random vacancies, jitter and velocities.

The paper (text after Eqs. (1a)-(1b)): "particles ... are initially filled with a uniform density of
rho_0". A start at rest without contacts falls as a rigid block forever, so the state gets small random
velocities (zero net momentum); the lattice sites it leaves empty are drawn at random, so the density
is uniform on average and the placement works up to the densest packing that fits
(:func:`kinwave.md.params.max_density`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.md.neighbours import build, capacity, min_image, wrap_y
from kinwave.md.params import Grains, Tube, lattices, max_density, validate
from kinwave.md.state import State


def n_particles(tube: Tube, rho0: float) -> int:
    """N = rho0 W L rounded to the nearest integer."""
    return int(round(rho0 * tube.width * tube.length))


def initial_state(tube: Tube, grains: Grains, rho0: float, *, velocity_scale: float,
                  rng: np.random.Generator, jitter: float = 0.25) -> State:
    """A seeded state of density ``rho0`` (cm^-2) with no overlaps.

    Sites: each candidate lattice of :func:`kinwave.md.params.lattices` thinned to the fewest rows
    that hold N, spread evenly over L; of these the one with the fewest vacancies (then the widest
    gap between neighbours); N of its sites are kept at random. Each disc in turn is then offered a
    random move, uniform in [-jitter a, jitter a] in each coordinate, taken only if it overlaps
    no other disc and no wall (so touching discs of a full lattice stay put, and discs beside
    vacancies spread into them). Velocities: normal with standard deviation
    ``velocity_scale`` (cm/s) per component, minus their mean (zero total momentum).
    """
    validate(tube, grains)
    if not (math.isfinite(rho0) and rho0 > 0):
        raise ValueError(f"rho0 must be > 0, got {rho0!r}")
    rho_max = max_density(tube, grains)
    n = n_particles(tube, rho0)
    if rho0 > rho_max * (1 + 1e-12):
        raise ValueError(f"rho0 = {rho0:g} exceeds the densest packing that fits the tube, "
                         f"rho_max = {rho_max:g} cm^-2 (W = {tube.width:g}, L = {tube.length:g}, "
                         f"a = {grains.radius:g})")
    if n < 1:
        raise ValueError(f"rho0 = {rho0:g} gives no particle in a tube of area {tube.width * tube.length:g}")
    if not (math.isfinite(velocity_scale) and velocity_scale >= 0):
        raise ValueError(f"velocity_scale must be >= 0, got {velocity_scale!r}")
    if not (0 <= jitter <= 1):
        raise ValueError(f"jitter must be in [0, 1], got {jitter!r}")
    d = 2.0 * grains.radius
    fits = [lat.thinned(n, tube.length) for lat in lattices(tube, grains) if lat.sites >= n]
    lat = min(fits, key=lambda t: (t.sites, -t.min_distance()))
    sites = lat.positions(grains.radius)
    keep = np.sort(rng.choice(len(sites), size=n, replace=False))
    pos = sites[keep]
    pos[:, 0] = np.clip(pos[:, 0], grains.radius, tube.width - grains.radius)  # rounding of a + c s
    amp = jitter * grains.radius
    moves = rng.uniform(-amp, amp, size=pos.shape)
    cutoff = d + 2.0 * math.sqrt(2.0) * amp
    nbr = np.zeros((n, capacity(grains.radius, cutoff - d, 0.0) + 1), dtype=np.int64)
    nn = np.zeros(n, dtype=np.int64)
    build(pos, tube.width, tube.length, cutoff, nbr, nn, np.zeros_like(pos))
    _jiggle(pos, moves, nbr, nn, grains.radius, tube.width, tube.length)
    vel = rng.normal(0.0, velocity_scale, size=pos.shape)
    vel -= vel.mean(axis=0)
    return State(np.ascontiguousarray(pos), np.ascontiguousarray(vel))


@numba.njit(cache=True)
def _jiggle(pos, moves, nbr, nn, radius, width, length):
    """Move each disc in turn by ``moves[i]`` unless that makes it overlap a disc or a wall."""
    d2 = 4.0 * radius * radius
    for i in range(pos.shape[0]):
        x = pos[i, 0] + moves[i, 0]
        y = pos[i, 1] + moves[i, 1]
        y = wrap_y(y, length)
        ok = radius <= x <= width - radius
        for k in range(nn[i]):
            j = nbr[i, k]
            dx = x - pos[j, 0]
            dy = min_image(y - pos[j, 1], length)
            if dx * dx + dy * dy < d2:
                ok = False
        if ok:
            pos[i, 0] = x
            pos[i, 1] = y
