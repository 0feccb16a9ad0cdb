"""The model of interacting kinetic waves (Lee & Leibig 1994, the last third of the paper).

N0 interfaces at uniform random positions on the periodic interval [0, L]; each region between
successive interfaces gets a density drawn uniformly from [rho0 - W, rho0 + W]; the interface
between densities rho_1 and rho_2 moves at

    U(1,2) = (j(rho_1) - j(rho_2)) / (rho_1 - rho_2)            (paper, eq. after Eq. (kvel2))

and when two interfaces meet the region between them is swallowed; the two merge into one whose
velocity follows from the outer densities. The default flux is the paper's parabola

    j(rho) = J0 (rho / R) (1 - rho / R)                          (paper, Eq. for j(rho))

The contrast is M(t) = (1/N) sum_i |rho_i - rho_{i+1}|, rho_{N+1} = rho_1 (paper, Eq. for M(t)).

Equal densities: the interface between two equal densities is a contact discontinuity; it is kept
(it counts in N(t) and adds 0 to the contrast) and moves at the limit of U, j'(rho).

A user flux is any callable j(rho) (vectorised over a numpy array, or scalar); it is evaluated
once at the N0 initial densities before the compiled event loop starts. That is all the loop
needs, because the model never creates new densities: U for any pair that can ever meet is the
secant of two precomputed values. j' (for equal or nearly equal densities) is taken from a
``derivative`` attribute of the callable when it has one, else by central differences.

The event loop itself is ``kinwave.interfaces.kernel.run_events``; it works in place on the
records of ``kinwave.interfaces.kernel.new_state``, into which the initial state is drawn directly
(no second copy of N0 positions and densities), so a run holds about
``kernel.BYTES_PER_INTERFACE`` bytes per initial interface (plus the j, j' tables of a user flux).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kinwave.interfaces import kernel

# Densities closer than this (in units of R) use U = (j'(a) + j'(b))/2 instead of the secant:
# there the secant's cancellation error, ~ eps j / |a - b| ~ 1e-10 J0/R, exceeds the error of the
# mean derivative, ~ |a - b|^2 j''' / 12 (zero for the parabola).
EQUAL_DENSITY_TOLERANCE = 1e-6
# Step of the central difference for j' of a user flux, in units of R (error ~ h^2 j''' / 6).
DERIVATIVE_STEP = 1e-6
# Random numbers drawn per call while the initial state is written into the records (bounds the
# temporaries; the draws are the same numbers as in one call)
DRAW_CHUNK = 1 << 16


@dataclass(frozen=True)
class ParabolicFlux:
    """The paper's flux j(rho) = J0 (rho/R)(1 - rho/R); J0 is a quarter of the maximum flux."""

    j0: float = 1.0
    r: float = 1.0

    def __call__(self, rho: Any) -> Any:
        x = np.asarray(rho, dtype=float) / self.r
        return self.j0 * x * (1.0 - x)

    def derivative(self, rho: Any) -> Any:
        """j'(rho) = (J0/R)(1 - 2 rho/R), the kinetic-wave velocity of Eq. (kvel)."""
        return (self.j0 / self.r) * (1.0 - 2.0 * np.asarray(rho, dtype=float) / self.r)


@dataclass(frozen=True)
class InterfaceRun:
    """Result of one run, sampled at the requested ``times``.

    ``count[i]`` = N(t_i), ``contrast[i]`` = M(t_i); ``positions[i]`` (ascending, in [0, L)) and
    ``densities[i]`` (density of the region to the right of each interface) when snapshots were
    kept, else empty lists. ``n_events`` is the number of swallowed regions up to the last
    requested time; ``t_last_event`` the time of the last collision processed.
    ``events`` (only with ``diagnostics=True`` in :func:`evolve`): per swallowed region its time,
    index, the total mass and the shortest region length just after the collision.
    """

    times: np.ndarray
    count: np.ndarray
    contrast: np.ndarray
    positions: list[np.ndarray]
    densities: list[np.ndarray]
    n_events: int
    t_last_event: float
    events: dict[str, np.ndarray] = field(default_factory=dict)


def _finite_positive(name: str, value: Any) -> float:
    if not isinstance(value, numbers.Real) or isinstance(value, bool) or not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def _check_times(times: Sequence[float] | np.ndarray) -> np.ndarray:
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"times must be a non-empty 1-D sequence, got shape {t.shape}")
    if not np.all(np.isfinite(t)) or np.any(t < 0):
        raise ValueError("times must be finite and >= 0")
    if np.any(np.diff(t) < 0):
        raise ValueError("times must be non-decreasing")
    return t


def _flux_tables(flux: Callable[[Any], Any], rho: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    """j and j' at each density; ValueError if the flux gives anything but finite numbers."""

    def call(f: Callable[[Any], Any], x: np.ndarray) -> np.ndarray:
        try:
            out = np.asarray(f(x), dtype=float)
        except (TypeError, ValueError):  # a scalar-only function (math.*): point by point below
            out = np.empty(0)
        if out.shape != x.shape:
            out = np.array([float(f(float(v))) for v in x])
        if not np.all(np.isfinite(out)):
            raise ValueError("flux must return finite values at every density in [rho_min, rho_max]")
        return out

    jv = call(flux, rho)
    deriv = getattr(flux, "derivative", None)
    if deriv is not None:
        dv = call(deriv, rho)
    else:
        h = DERIVATIVE_STEP * r
        dv = (call(flux, rho + h) - call(flux, rho - h)) / (2.0 * h)
    return jv, dv


def evolve(
    positions: np.ndarray,
    densities: np.ndarray,
    times: Sequence[float] | np.ndarray,
    *,
    length: float = 1.0,
    j0: float = 1.0,
    r: float = 1.0,
    flux: Callable[[Any], Any] | None = None,
    snapshots: bool = True,
    diagnostics: bool = False,
) -> InterfaceRun:
    """Evolve a given initial state exactly (event by event) and sample it at ``times``.

    ``positions``: interface positions, ascending, in [0, length);
    ``densities[k]``: density of the region between interface k and k+1 (periodic), in [0, r].
    """
    length = _finite_positive("length", length)
    j0 = _finite_positive("j0", j0)
    r = _finite_positive("r", r)
    t = _check_times(times)
    x = np.asarray(positions, dtype=float)  # read only: copied into the kernel's records
    rho = np.asarray(densities, dtype=float)
    if x.ndim != 1 or x.shape != rho.shape or not 1 <= x.size < 2**31:
        raise ValueError("positions and densities must be 1-D arrays of the same length in [1, 2**31 - 1]")
    if not np.all(np.isfinite(x)) or np.any(x < 0) or np.any(x >= length) or np.any(np.diff(x) < 0):
        raise ValueError(f"positions must be finite, ascending and in [0, length={length})")
    if not np.all(np.isfinite(rho)) or np.any(rho < 0) or np.any(rho > r):
        raise ValueError(f"densities must be finite and in [0, R={r}]")
    flux = _checked_flux(flux, j0, r)
    records, xs, ds = kernel.new_state(x.size)
    xs[:] = x
    ds[:] = rho
    return _run(records, ds, t, length=length, r=r, flux=flux, snapshots=snapshots, diagnostics=diagnostics)


def _checked_flux(flux: Callable[[Any], Any] | None, j0: float, r: float) -> Callable[[Any], Any]:
    if flux is None:
        return ParabolicFlux(j0, r)
    if not callable(flux):
        raise ValueError(f"flux must be None (the parabola) or a callable j(rho), got {flux!r}")
    return flux


def _run(records: np.ndarray, densities: np.ndarray, t: np.ndarray, *, length: float, r: float,
         flux: Callable[[Any], Any], snapshots: bool, diagnostics: bool) -> InterfaceRun:
    """The event loop on filled-in records (``densities``: their view of the region densities).
    The paper's parabola is evaluated inside the loop; any other flux is tabulated first."""
    delta = EQUAL_DENSITY_TOLERANCE * r
    if type(flux) is ParabolicFlux:
        fx = kernel.flux_constants(np.empty(0), np.empty(0), flux.j0, flux.r, delta)
    else:
        fx = kernel.flux_constants(*_flux_tables(flux, np.ascontiguousarray(densities), r), 1.0, 1.0, delta)
    (count, jumps, off, sx, srho, t_last, removed,
     ev_t, ev_k, ev_mass, ev_min) = kernel.run_events(records, fx, length, t, snapshots, diagnostics)
    pos = [sx[off[i]:off[i + 1]] for i in range(t.size)] if snapshots else []
    den = [srho[off[i]:off[i + 1]] for i in range(t.size)] if snapshots else []
    events = {"time": ev_t, "region": ev_k, "mass": ev_mass, "min_length": ev_min} if diagnostics else {}
    return InterfaceRun(times=t, count=count, contrast=jumps / count, positions=pos, densities=den,
                        n_events=int(removed), t_last_event=float(t_last), events=events)


def _check_initial_state(n0: int, rho_min: float, rho_max: float, r: float) -> None:
    if not isinstance(n0, numbers.Integral) or isinstance(n0, bool) or not 1 <= n0 < 2**31:
        raise ValueError(f"n0 must be an integer in [1, 2**31 - 1], got {n0!r}")
    for name, v in (("rho_min", rho_min), ("rho_max", rho_max)):
        if not isinstance(v, numbers.Real) or not np.isfinite(v) or not 0 <= v <= r:
            raise ValueError(f"{name} must be a finite density in [0, R={r}], got {v!r}")
    if not rho_max > rho_min:
        raise ValueError(
            f"rho_max must exceed rho_min (W = (rho_max - rho_min)/2 > 0), got {rho_min!r}, {rho_max!r}")


def _draw_initial_state(rho_min: float, rho_max: float, length: float, rng: np.random.Generator,
                        positions: np.ndarray, densities: np.ndarray) -> None:
    """Fill ``positions`` (n0 sorted uniform points on [0, L)) and ``densities`` (uniform in
    [rho_min, rho_max]) in place, DRAW_CHUNK numbers at a time.

    Sorted uniform points without a sort, O(n0): with S_k the partial sums of n0 + 1 iid
    exponentials, (S_1, ..., S_n0)/S_{n0+1} has the law of the order statistics of n0 iid U(0, 1).
    The partial sums are accumulated left to right across chunks, as one cumulative sum would."""
    n0 = positions.size
    buf = np.empty(DRAW_CHUNK + 1)
    total = 0.0
    for start in range(0, n0 + 1, DRAW_CHUNK):
        m = min(DRAW_CHUNK, n0 + 1 - start)
        buf[0] = total
        rng.standard_exponential(out=buf[1:m + 1])
        np.cumsum(buf[:m + 1], out=buf[:m + 1])
        total = buf[m]
        stop = min(start + m, n0)
        positions[start:stop] = buf[1:stop - start + 1]
    top = np.nextafter(length, 0.0)  # round-off: every point stays below L
    for start in range(0, n0, DRAW_CHUNK):
        chunk = positions[start:start + DRAW_CHUNK]
        np.minimum(chunk * (length / total), top, out=chunk)
    for start in range(0, n0, DRAW_CHUNK):
        densities[start:start + DRAW_CHUNK] = rng.uniform(rho_min, rho_max, min(DRAW_CHUNK, n0 - start))


def initial_state(
    n0: int, rho_min: float, rho_max: float, *, length: float, r: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """The paper's random initial state: n0 uniform random positions on [0, L), in ascending order,
    and n0 region densities uniform in [rho_min, rho_max] = [rho0 - W, rho0 + W]."""
    _check_initial_state(n0, rho_min, rho_max, r)
    positions, densities = np.empty(int(n0)), np.empty(int(n0))
    _draw_initial_state(rho_min, rho_max, length, rng, positions, densities)
    return positions, densities


def simulate(
    n0: int,
    rho_min: float,
    rho_max: float,
    times: Sequence[float] | np.ndarray,
    *,
    length: float = 1.0,
    j0: float = 1.0,
    r: float = 1.0,
    flux: Callable[[Any], Any] | None = None,
    seed: int | np.random.SeedSequence | np.random.Generator = 0,
    snapshots: bool = True,
) -> InterfaceRun:
    """One run of the paper's model from a random initial state, sampled at ``times``.

    Time is in the units of ``length``/(``j0``/``r``); with L = J0 = R = 1 that is the paper's
    unit R L / J0. ``seed`` seeds the ``numpy.random.Generator`` that draws the initial state.
    ``snapshots=False`` keeps only N(t) and M(t) (positions of 10^7 interfaces are big).
    """
    length = _finite_positive("length", length)
    r = _finite_positive("r", r)
    if isinstance(seed, numbers.Integral) and (isinstance(seed, bool) or seed < 0):
        raise ValueError(f"seed must be an integer >= 0, a SeedSequence or a Generator, got {seed!r}")
    j0 = _finite_positive("j0", j0)
    t = _check_times(times)
    _check_initial_state(n0, rho_min, rho_max, r)
    flux = _checked_flux(flux, j0, r)
    rng = np.random.default_rng(seed)
    records, xs, ds = kernel.new_state(int(n0))
    _draw_initial_state(rho_min, rho_max, length, rng, xs, ds)
    return _run(records, ds, t, length=length, r=r, flux=flux, snapshots=snapshots, diagnostics=False)
