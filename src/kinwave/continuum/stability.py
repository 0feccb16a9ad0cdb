"""Linear stability of uniform Bagnold flow in the tube (beyond the paper's Eq. (7)).

Conservative form of Eqs. (4a), (4b), (5) in the reading of :mod:`kinwave.continuum.closure`, with the
conserved variables U = (p, q), q = p v, and c(p) = D f_xx(p) / W:

    dp/dt + dq/dx = 0,
    dq/dt + d/dx[q^2/p + c(p) q^2/p^2] = -p g - f_xy(p) q|q| / (p^2 W).

Linearised about the uniform state (p0, q0 = p0 v0) of Eq. (6), U = U0 + U' exp(i(k x - w t)):

    A = dF/dU = [[0, 1], [v0^2 (c' - 1 - 2 c/p0), 2 v0 (1 + c/p0)]],
    B = dS/dU = [[0, 0], [b1, b2]],  b1 = g (p0 f_xy'/f_xy - 3),  b2 = 2 g / v0 (< 0: friction damps),

and det(-i w + i k A - B) = 0 gives the dispersion relation (two branches)

    w^2 - (k a22 + i b2) w - (k^2 a21 + i k b1) = 0,
    equivalently (w - k lam_+)(w - k lam_-) = i b2 (w - k U),

where lam_+- = v0 (1 + c/p0 +- sqrt(c' + c^2/p0^2)) are the dynamic (frozen) wave speeds, the
eigenvalues of A, and U = -b1/b2 is the kinetic wave speed Eq. (7). Long waves: w = k U + O(k^2).
Whitham's criterion: the uniform flow is linearly stable iff min(lam) <= U <= max(lam); otherwise
every k > 0 grows, at rate ~ k^2 (U - lam_+)(U - lam_-) / |b2| for small k. Derivation: docs/bagnold.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from kinwave.continuum.closure import Closure, FloatArray, kinetic_wave_speed, uniform_velocity


@dataclass(frozen=True)
class TubeModel:
    """Eqs. (4)-(5): the closure, gravity g (cm/s^2), tube width W (cm), shear-layer thickness D (cm)."""

    closure: Closure
    g: float
    W: float
    D: float

    def __post_init__(self) -> None:
        for name in ("g", "W", "D"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")

    def pressure_coefficient(self, p: ArrayLike) -> FloatArray:
        """c(p) = D f_xx(p) / W, the internal-pressure term of Eq. (5) per unit mass flux v^2."""
        return self.D * np.asarray(self.closure.f_xx(np.asarray(p, dtype=float))) / self.W

    def dpressure_coefficient(self, p: ArrayLike) -> FloatArray:
        """dc/dp."""
        return self.D * self.closure.dfxx(p) / self.W


def flux_jacobian(model: TubeModel, p: ArrayLike, q: ArrayLike) -> FloatArray:
    """A = dF/dU at (p, q), shape (..., 2, 2)."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    v = q / p
    c, dc = model.pressure_coefficient(p), model.dpressure_coefficient(p)
    out = np.zeros(np.broadcast(p, q).shape + (2, 2))
    out[..., 0, 1] = 1.0
    out[..., 1, 0] = v**2 * (dc - 1.0 - 2.0 * c / p)
    out[..., 1, 1] = 2.0 * v * (1.0 + c / p)
    return out


def source_jacobian_uniform(model: TubeModel, p0: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """(b1, b2) = (dS2/dp, dS2/dq) at the uniform state of Eq. (6)."""
    p = np.asarray(p0, dtype=float)
    cl = model.closure
    b1 = model.g * (p * cl.dfxy(p) / cl.f_xy(p) - 3.0)
    b2 = 2.0 * model.g / uniform_velocity(p, cl, model.g, model.W)
    return b1, b2


def dynamic_wave_speeds(model: TubeModel, p0: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The two characteristic speeds (lam_lo, lam_hi), lam_lo <= lam_hi, of the uniform flow; cm/s."""
    p = np.asarray(p0, dtype=float)
    v = uniform_velocity(p, model.closure, model.g, model.W)
    c, dc = model.pressure_coefficient(p), model.dpressure_coefficient(p)
    disc = dc + (c / p) ** 2
    if np.any(disc < 0.0):
        raise ValueError("closure gives c' + c^2/p^2 < 0: the equations are not hyperbolic there")
    a, b = v * (1.0 + c / p + np.sqrt(disc)), v * (1.0 + c / p - np.sqrt(disc))
    return np.minimum(a, b), np.maximum(a, b)


def dispersion_relation(model: TubeModel, p0: float, k: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Both roots w(k) (rad/s) for wavenumbers k (rad/cm): (kinetic branch, relaxation branch).

    Kinetic branch: the root with the larger Im w; it tends to w = k U (Eq. (7)) as k -> 0, the
    relaxation branch to w = i b2. The two imaginary parts sum to b2 at every k, and they can only
    be equal where U = (lam_lo + lam_hi)/2, so the labelling is continuous in k.
    """
    k = np.asarray(k, dtype=float)
    q0 = p0 * uniform_velocity(p0, model.closure, model.g, model.W)
    a = flux_jacobian(model, p0, q0)
    b1, b2 = source_jacobian_uniform(model, p0)
    bb = k * a[1, 1] + 1j * b2
    cc = k**2 * a[1, 0] + 1j * k * b1
    root = np.sqrt(bb**2 + 4.0 * cc + 0j)
    w1, w2 = 0.5 * (bb + root), 0.5 * (bb - root)
    kinetic = np.where(w1.imag >= w2.imag, w1, w2)
    relaxation = np.where(w1.imag >= w2.imag, w2, w1)
    return kinetic, relaxation


def small_k_diffusivity(model: TubeModel, p0: ArrayLike) -> FloatArray:
    """nu in w = k U - i nu k^2 + O(k^3): nu = (lam_hi - U)(U - lam_lo) / |b2|; nu < 0 means unstable."""
    lo, hi = dynamic_wave_speeds(model, p0)
    u = kinetic_wave_speed(p0, model.closure, model.g, model.W)
    _, b2 = source_jacobian_uniform(model, p0)
    return (hi - u) * (u - lo) / np.abs(b2)


def whitham_stable(model: TubeModel, p0: ArrayLike) -> FloatArray:
    """Whitham's criterion: True where lam_lo <= U(p0) <= lam_hi (uniform flow linearly stable)."""
    return small_k_diffusivity(model, p0) >= 0.0


def stability_boundaries(model: TubeModel, p_lo: float, p_hi: float, n_grid: int = 400) -> list[float]:
    """Packing fractions in (p_lo, p_hi) where U(p0) meets a dynamic wave speed (nu changes sign).

    Roots of (lam_hi - U)(U - lam_lo) bracketed on a uniform grid of ``n_grid`` points and refined by
    Brent's method to xtol 1e-12; a boundary closer than the grid spacing to another may be missed.
    """
    if not 0.0 < p_lo < p_hi < model.closure.p_max:
        raise ValueError(f"need 0 < p_lo < p_hi < p_max={model.closure.p_max}; got {p_lo}, {p_hi}")
    grid = np.linspace(p_lo, p_hi, n_grid)
    nu = small_k_diffusivity(model, grid)
    out = []
    for i in np.nonzero(np.sign(nu[:-1]) * np.sign(nu[1:]) < 0)[0]:
        out.append(float(brentq(lambda x: float(small_k_diffusivity(model, x)), grid[i], grid[i + 1], xtol=1e-12)))
    return out


def kinetic_speed_zero(model: TubeModel, p_lo: float, p_hi: float, n_grid: int = 400) -> float | None:
    """The packing fraction where U(p0) of Eq. (7) changes sign (the extremum of j), or None if U
    has no sign change on [p_lo, p_hi] (flux curve without extremum in range)."""
    if not 0.0 < p_lo < p_hi < model.closure.p_max:
        raise ValueError(f"need 0 < p_lo < p_hi < p_max={model.closure.p_max}; got {p_lo}, {p_hi}")
    cl, g, w = model.closure, model.g, model.W
    grid = np.linspace(p_lo, p_hi, n_grid)
    u = kinetic_wave_speed(grid, cl, g, w)
    idx = np.nonzero(np.sign(u[:-1]) * np.sign(u[1:]) < 0)[0]
    if idx.size == 0:
        return None
    i = int(idx[0])
    return float(brentq(lambda x: float(kinetic_wave_speed(x, cl, g, w)), grid[i], grid[i + 1], xtol=1e-13))


def bagnold_critical_packing(prefactor: float, tan_alpha: float, D: float, W: float) -> float:
    """Closed-form Whitham boundary for f_xy = A lambda^2, f_xx = f_xy / tan(alpha): p_c = 4 D A / (W tan alpha).

    With u = U/v0 = (3 - s)/2, s = p f'/f, and c = D f_xx / W, (U - lam_+)(U - lam_-) <= 0 reduces to
    (1 - s)^2 / 4 <= c/p (since c' = s c / p when f_xx is proportional to f_xy). Bagnold's lambda has
    s - 1 = lambda, so the condition is lambda^2 / 4 <= D A lambda^2 / (W tan(alpha) p): stable iff p0 <= p_c,
    independent of p_max (docs/bagnold.md, section 3).
    """
    return 4.0 * D * prefactor / (W * tan_alpha)


def parabola_critical_density(j0: float, r: float, D: float, g: float, tan_alpha: float) -> float:
    """Closed-form Whitham boundary of :func:`kinwave.continuum.closure.parabola_closure` (flux j = J0 (rho/R)(1 - rho/R),
    f_xx = f_xy / tan(alpha)): uniform flow stable iff rho0 <= rho_c = R^2 sqrt(D g / tan(alpha)) / |J0|.

    In the criterion (1 - s)^2 / 4 <= c/p of :func:`bagnold_critical_packing`, f_xy = p g W / v0^2 (Eq. (6)) with
    v0 = j / rho = (J0/R)(1 - x), x = rho/R, gives s - 1 = 2x / (1 - x) and c/p = D g / (v0^2 tan(alpha)), so the
    condition is x^2 <= D g R^2 / (J0^2 tan(alpha)) (docs/bagnold.md, section 6).
    """
    return r**2 * np.sqrt(D * g / tan_alpha) / abs(j0)
