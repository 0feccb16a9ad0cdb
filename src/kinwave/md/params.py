"""Parameters of the paper's MD scene: the tube and the grains, with their validation.

Lee & Leibig (1994), text after Eqs. (1a)-(1b): two vertical side walls a distance W apart,
periodic vertically with length L, gravity g; discs of radius a = 0.1 interacting by Eqs. (1a)-(1b)
with k_n = 1.0e6, gamma_n = gamma_s = 5.0e2 (CGS). The mass is not given in the paper; the default
is a disc of unit areal density, m = pi a^2 x 1 g cm^-2 (see docs/md.md for the restitution and
contact time it gives).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tube:
    """Walls at x = 0 and x = ``width`` (W), periodic in y on [0, ``length``) (L); gravity along -y."""

    width: float = 1.0
    length: float = 15.0
    gravity: float = 981.0


@dataclass(frozen=True)
class Grains:
    """Mono-disperse discs: radius a, mass m, Eq. (1a) k_n, gamma_n and Eq. (1b) gamma_s; the
    effective mass m_e of the damping in units of m, disc-disc (``pair_mass``: m_i m_j / (m_i + m_j)
    = 1/2 for equal discs) and disc-wall (``wall_mass``: 1, the wall's mass infinite), as the paper
    states them; other values are readings of Eqs. (1a)-(1b) the sensitivity study tests."""

    radius: float = 0.1
    mass: float = math.pi * 0.1**2
    k_n: float = 1.0e6
    gamma_n: float = 5.0e2
    gamma_s: float = 5.0e2
    pair_mass: float = 0.5
    wall_mass: float = 1.0


def _number(value: object) -> bool:
    """A real number: an int or float (numpy's too), not a bool."""
    return isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, (bool, np.bool_))


def _positive(name: str, value: float) -> None:
    if not (_number(value) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def _non_negative(name: str, value: float) -> None:
    if not (_number(value) and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")


def validate(tube: Tube, grains: Grains) -> None:
    """Raise ValueError naming the parameter and its allowed range for any unusable value."""
    _positive("grains.radius", grains.radius)
    _positive("grains.mass", grains.mass)
    _positive("grains.k_n", grains.k_n)
    _non_negative("grains.gamma_n", grains.gamma_n)
    _non_negative("grains.gamma_s", grains.gamma_s)
    _positive("grains.pair_mass", grains.pair_mass)
    _positive("grains.wall_mass", grains.wall_mass)
    _positive("tube.width", tube.width)
    _positive("tube.length", tube.length)
    _non_negative("tube.gravity", tube.gravity)
    d = 2.0 * grains.radius
    if tube.width < d * (1 - 1e-12):
        raise ValueError(f"tube.width must be >= one diameter 2a = {d:g}, got {tube.width!r}")
    if tube.length < 3.0 * d * (1 - 1e-12):
        # The neighbour search uses the minimum image in y; below ~3 diameters a disc could touch
        # two images of one neighbour.
        raise ValueError(f"tube.length must be >= 3 diameters = {3 * d:g}, got {tube.length!r}")


def validate_dt(dt: float) -> None:
    """The time step must be a finite number > 0."""
    _positive("dt", dt)


@dataclass(frozen=True)
class Lattice:
    """Sites of a row lattice filling the tube: ``rows`` rows a distance ``row_spacing`` apart."""

    kind: str            # "square" (every row alike) or "staggered" (odd rows shifted by half a column)
    columns: int         # discs in an even row
    column_spacing: float
    rows: int
    row_spacing: float

    @property
    def sites(self) -> int:
        if self.kind == "square":
            return self.columns * self.rows
        return (self.rows // 2) * (2 * self.columns - 1)

    def thinned(self, n: int, length: float) -> Lattice:
        """The same lattice with the fewest rows (spread evenly over ``length``) that hold n sites."""
        if self.kind == "square":
            rows = max(1, -(-n // self.columns))
        else:
            rows = 2 * max(1, -(-n // (2 * self.columns - 1)))
        rows = min(rows, self.rows)
        return Lattice(self.kind, self.columns, self.column_spacing, rows, length / rows)

    def min_distance(self) -> float:
        """Smallest centre-centre distance between two sites (periodic images included)."""
        if self.kind == "square":
            cands = [self.row_spacing]
            if self.columns > 1:
                cands.append(self.column_spacing)
            return min(cands)
        diag = math.hypot(0.5 * self.column_spacing, self.row_spacing)
        return min(self.column_spacing, diag, 2.0 * self.row_spacing)

    def positions(self, radius: float) -> np.ndarray:
        """The (sites, 2) site centres, rows starting at y = row_spacing / 2."""
        pts = []
        for r in range(self.rows):
            y = (r + 0.5) * self.row_spacing
            shift = 0.5 * self.column_spacing if (self.kind == "staggered" and r % 2) else 0.0
            n = self.columns - 1 if shift else self.columns
            for c in range(n):
                pts.append((radius + shift + c * self.column_spacing, y))
        return np.asarray(pts, dtype=np.float64)


def lattices(tube: Tube, grains: Grains) -> list[Lattice]:
    """Candidate packings of touching-or-separated discs that fit the tube exactly.

    Columns: as many as fit between the walls, spread evenly from x = a to x = W - a. Rows: as many
    as fit periodically in L at the closest row spacing the columns allow (a diameter for the square
    lattice; sqrt(d^2 - (s/2)^2) for staggered rows with column spacing s, an even number of rows).
    """
    d = 2.0 * grains.radius
    span = tube.width - d
    columns = int(math.floor(span / d * (1 + 1e-12))) + 1
    s = span / (columns - 1) if columns > 1 else 0.0
    out = []
    rows = int(math.floor(tube.length / d * (1 + 1e-12)))
    out.append(Lattice("square", columns, s if columns > 1 else d, rows, tube.length / rows))
    if columns > 1:
        h = math.sqrt(max(d * d - 0.25 * s * s, 0.25 * d * d))
        rows2 = 2 * int(math.floor(tube.length / (2 * h) * (1 + 1e-12)))
        if rows2 >= 2:
            out.append(Lattice("staggered", columns, s, rows2, tube.length / rows2))
    return out


def max_density(tube: Tube, grains: Grains) -> float:
    """The densest packing that fits (cm^-2): the most sites of the candidate lattices over W L.

    For the paper's tube (a = 0.1, W = 1, L = 15) the square lattice of touching discs 5 across
    holds 375 (rho = 25) and staggered rows of 5 and 4 hold 387 (rho = 25.8), the maximum returned.
    """
    validate(tube, grains)
    return max(lat.sites for lat in lattices(tube, grains)) / (tube.width * tube.length)
