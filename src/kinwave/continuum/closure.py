"""Bagnold's grain-inertia closure of the tube equations, Eqs. (4a), (4b), (5), (6), (7) of Lee & Leibig.

Dimensionally consistent reading (see ``docs/bagnold.md``): ``rho`` is a number density per unit area
(``rho = rho_B p``), each particle has mass ``m``, and Eq. (4b) is read per unit length of the tube,

    m rho W (dv/dt + v dv/dx) = -m rho W g - sign(v) m rho_B f_xy(p) v^2 - D d/dx[m rho_B f_xx(p) v^2],

i.e. the inertia and gravity terms carry the same factor ``m W`` (mass per unit length), and the
Bagnold stresses ``m rho_B f v^2`` are forces per unit length of wall (2D stresses). Dividing by
``m rho_B W`` leaves, in terms of the packing fraction ``p`` only,

    p (dv/dt + v dv/dx) = -p g - sign(v) f_xy(p) v^2 / W - (D / W) d/dx[f_xx(p) v^2].

With the paper's W = 1 cm this is numerically the literal Eq. (4b)/(5) (divided by rho_B); the uniform
solution Eq. (6) is the same in both readings. ``x`` points up, so the flow has ``v < 0``.

``f_xy`` and ``f_xx`` are dimensionless. Any callables work (vectorised over numpy arrays); the
derivatives are taken from the :class:`Closure` if given, else by a fourth-order central difference.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
PackingFunction = Callable[[FloatArray], FloatArray]

HEXAGONAL_PACKING = float(np.pi / (2.0 * np.sqrt(3.0)))  # densest packing of equal discs, 0.9069


def linear_concentration(p: ArrayLike, p_max: float, dim_exponent: float = 0.5) -> FloatArray:
    """Bagnold's linear concentration lambda(p) = 1 / ((p_max/p)^(1/2) - 1) of a 2D packing.

    ``dim_exponent`` is the exponent of (p_max/p): 1/2 for discs (2D), 1/3 for Bagnold's spheres (3D).
    Defined for 0 < p < p_max; lambda -> 0 as p -> 0 and diverges as p -> p_max.
    """
    p = np.asarray(p, dtype=float)
    if not 0.0 < p_max <= 1.0:
        raise ValueError(f"p_max must lie in (0, 1], got {p_max}")
    if np.any(p <= 0.0) or np.any(p >= p_max):
        raise ValueError(f"packing fraction p must lie in (0, p_max={p_max}); got range [{p.min()}, {p.max()}]")
    return 1.0 / ((p_max / p) ** dim_exponent - 1.0)


def central_derivative(f: PackingFunction, p: ArrayLike, upper: float) -> FloatArray:
    """df/dp by a fourth-order central difference whose step stays inside (0, upper).

    Step h = 1e-3 * min(p, upper - p): truncation error O(h^4 f^(5)), round-off O(eps f / h).
    """
    p = np.asarray(p, dtype=float)
    h = 1e-3 * np.minimum(p, upper - p)
    return (8.0 * (f(p + h) - f(p - h)) - (f(p + 2 * h) - f(p - 2 * h))) / (12.0 * h)


@dataclass(frozen=True)
class Closure:
    """The density dependence of wall friction f_xy(p) and internal pressure f_xx(p) in Eq. (5).

    ``p_max`` is the packing fraction up to which the closure is defined (friction may diverge there).
    ``df_xy`` / ``df_xx`` are optional analytic derivatives d/dp.
    """

    f_xy: PackingFunction
    f_xx: PackingFunction
    p_max: float
    df_xy: PackingFunction | None = None
    df_xx: PackingFunction | None = None

    def __post_init__(self) -> None:
        if not 0.0 < self.p_max <= 1.0:
            raise ValueError(f"p_max must lie in (0, 1], got {self.p_max}")

    def dfxy(self, p: ArrayLike) -> FloatArray:
        """d f_xy / dp."""
        if self.df_xy is not None:
            return np.asarray(self.df_xy(np.asarray(p, dtype=float)), dtype=float)
        return central_derivative(self.f_xy, p, self.p_max)

    def dfxx(self, p: ArrayLike) -> FloatArray:
        """d f_xx / dp."""
        if self.df_xx is not None:
            return np.asarray(self.df_xx(np.asarray(p, dtype=float)), dtype=float)
        return central_derivative(self.f_xx, p, self.p_max)


def bagnold_closure(
    prefactor: float,
    p_max: float,
    tan_alpha: float,
    lambda_power: float = 2.0,
    dim_exponent: float = 0.5,
) -> Closure:
    """Bagnold's grain-inertia law: f_xy = prefactor * lambda(p)^2, f_xx = f_xy / tan(alpha).

    ``lambda_power`` = 2 is Bagnold's law (stress ~ (lambda D dv/dy)^2); other powers and
    ``dim_exponent`` = 1/3 are the variants of the sensitivity table. Analytic derivatives:
    d ln f / d ln p = lambda_power * dim_exponent * s / (s - 1), s = (p_max/p)^dim_exponent.
    """
    for name, value in (("prefactor", prefactor), ("tan_alpha", tan_alpha), ("lambda_power", lambda_power),
                        ("dim_exponent", dim_exponent)):
        if not value > 0.0:
            raise ValueError(f"{name} must be > 0, got {value}")

    def f_xy(p: FloatArray) -> FloatArray:
        return prefactor * linear_concentration(p, p_max, dim_exponent) ** lambda_power

    def df_xy(p: FloatArray) -> FloatArray:
        s = (p_max / np.asarray(p, dtype=float)) ** dim_exponent
        return f_xy(p) * lambda_power * dim_exponent * s / ((s - 1.0) * p)

    return Closure(
        f_xy=f_xy,
        f_xx=lambda p: f_xy(p) / tan_alpha,
        p_max=p_max,
        df_xy=df_xy,
        df_xx=lambda p: df_xy(p) / tan_alpha,
    )


def bagnold_prefactor_estimate(n_walls: float, a_i: float, tan_alpha: float) -> float:
    """Bagnold's (1954) estimate of the friction prefactor A of f_xy = A lambda^2: A = n_walls a_i sin(alpha_i).

    Grain-inertia shear stress T = a_i sigma (lambda D du/dy)^2 sin(alpha_i) on each of ``n_walls`` walls,
    with du/dy ~ v / D over the shear layer; the calibration against the MD flux curve replaces it.
    """
    return n_walls * a_i * np.sin(np.arctan(tan_alpha))


def is_bagnold_2d(lambda_power: float, dim_exponent: float) -> bool:
    """Whether f_xy = A lambda^lambda_power is Bagnold's 2D law (power 2, exponent 1/2), the form for which
    the linear flux fit and the closed-form Whitham boundary hold."""
    return lambda_power == 2.0 and dim_exponent == 0.5


def _check_p(p0: ArrayLike, closure: Closure) -> FloatArray:
    p = np.asarray(p0, dtype=float)
    if np.any(~(p > 0.0)) or np.any(p >= closure.p_max):
        raise ValueError(f"p0 must lie in (0, p_max={closure.p_max}); got {p0}")
    return p


def uniform_velocity(p0: ArrayLike, closure: Closure, g: float, W: float) -> FloatArray:
    """Eq. (6): v0 = -sqrt(p0 g W / f_xy(p0)) (downward flow, x up); cm/s."""
    p = _check_p(p0, closure)
    return -np.sqrt(p * g * W / closure.f_xy(p))


def uniform_flux(p0: ArrayLike, closure: Closure, g: float, W: float, rho_B: float) -> FloatArray:
    """Flux of the uniform solution j = rho v = rho_B p0 v0(p0); particles / (cm s)."""
    p = _check_p(p0, closure)
    return rho_B * p * uniform_velocity(p, closure, g, W)


def kinetic_wave_speed(p0: ArrayLike, closure: Closure, g: float, W: float) -> FloatArray:
    """Eq. (7): U(p0) = -(1/2) sqrt(p0 g W / f_xy) (3 f_xy - p0 f_xy') / f_xy; cm/s.

    Equal to dj/drho of :func:`uniform_flux` (``rho = rho_B p``), the kinetic wave speed Eq. (3).
    """
    p = _check_p(p0, closure)
    f = closure.f_xy(p)
    return 0.5 * uniform_velocity(p, closure, g, W) * (3.0 * f - p * closure.dfxy(p)) / f


def closure_from_flux_curve(
    flux: Callable[[FloatArray], FloatArray], rho_B: float, g: float, W: float, p_max: float, tan_alpha: float
) -> Closure:
    """The closure whose uniform flow Eq. (6) has a given flux curve j(rho) (e.g. a fit of the MD curve).

    Inverting Eq. (6): v0 = j/rho, f_xy(p) = p g W / v0^2 = p g W (rho_B p)^2 / j(rho_B p)^2, and
    f_xx = f_xy / tan(alpha) as for Bagnold. Then Eq. (7) is dj/drho of the given curve, and the
    stability analysis adds what the flux curve alone cannot say. Derivatives by central differences.
    """
    if not tan_alpha > 0.0:
        raise ValueError(f"tan_alpha must be > 0, got {tan_alpha}")

    def f_xy(p: FloatArray) -> FloatArray:
        p = np.asarray(p, dtype=float)
        j = np.asarray(flux(rho_B * p), dtype=float)
        if np.any(~(j < 0.0)):
            raise ValueError("flux curve must be < 0 (downward flow) on (0, p_max)")
        return p * g * W * (rho_B * p) ** 2 / j**2

    return Closure(f_xy=f_xy, f_xx=lambda p: f_xy(p) / tan_alpha, p_max=p_max)


def parabola_closure(j0: float, r: float, rho_B: float, g: float, W: float, tan_alpha: float) -> Closure:
    """The closure whose uniform flow Eq. (6) has the flux parabola j = J0 (rho/R)(1 - rho/R) (the flux stage's
    fit of the MD curve; paper text before Fig. 3), defined up to p_max = min(1, R / rho_B).

    :func:`closure_from_flux_curve` of that parabola; its Eq. (7) is the parabola's slope dj/drho.
    """
    if not r > 0.0:
        raise ValueError(f"parabola R must be > 0, got {r}")
    return closure_from_flux_curve(lambda rr: j0 * rr / r * (1.0 - rr / r), rho_B, g, W, min(1.0, r / rho_B), tan_alpha)
