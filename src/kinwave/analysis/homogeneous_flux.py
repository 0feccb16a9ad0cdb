"""The flux of homogeneous states J(rho_o) = rho_o vbar(rho_o) and its derivative, the kinetic wave
speed of Eq. (3) of Lee & Leibig (1994) (Lighthill-Whitham: U(rho_o) = dJ/drho_o), from a grid of
runs; the kinks and jumps of J, and the zeros of U and of dJ/drho_o.

J is smooth on each flow branch and may rise sharply (or jump) between them; a derivative that
straddles such a kink mixes the branches. So J(rho) is fitted as a piecewise polynomial
(:func:`segment_fit`): the grid is cut into segments of at least ``min_points`` densities, each
fitted by a weighted polynomial of degree up to ``degree`` (fewer where a segment is short: it keeps
one degree of freedom), and the cuts (0 to ``max_breaks``) chosen by the smallest Bayesian
information criterion chi2 + k ln n (k: the parameters plus one per cut). Each fit is linear in the
J values, so the derivative at a grid point is sum_k w_k J_k with known weights: its error, and its
covariance with the U of the same runs, follow exactly (:func:`compare`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Segment:
    """The weighted polynomial fit of J on the grid points ``lo <= i < hi``: J(rho) = sum c_p x^p with
    x = rho - ``centre``; ``hat`` maps the segment's J values to the coefficients (c = hat @ J)."""

    lo: int
    hi: int
    degree: int
    centre: float
    hat: np.ndarray
    coef: np.ndarray
    chi2: float

    def basis(self, rho: float, derivative: int = 0) -> np.ndarray:
        """d^k/drho^k of the monomials x^0..x^degree at ``rho``."""
        x = rho - self.centre
        return np.array([math.perm(p, derivative) * x ** (p - derivative) if p >= derivative else 0.0
                         for p in range(self.degree + 1)])

    def value(self, rho: float) -> float:
        return float(self.basis(rho) @ self.coef)

    def slope_weights(self, rho: float) -> np.ndarray:
        """w with dJ/drho(rho) = w @ J[lo:hi]."""
        return self.basis(rho, 1) @ self.hat

    def slope(self, rho: float) -> float:
        return float(self.basis(rho, 1) @ self.coef)


def fit_segment(rho: np.ndarray, J: np.ndarray, err: np.ndarray, lo: int, hi: int, degree: int) -> Segment:
    """The weighted least-squares polynomial of ``degree`` through points lo..hi-1."""
    r, j, e = rho[lo:hi], J[lo:hi], err[lo:hi]
    if hi - lo < degree + 1:
        raise ValueError(f"a polynomial of degree {degree} needs >= {degree + 1} points, got {hi - lo}")
    centre = float(r.mean())
    design = np.vander(r - centre, degree + 1, increasing=True)
    w = 1.0 / e**2
    normal = design.T @ (w[:, None] * design)
    hat = np.linalg.solve(normal, design.T * w)
    coef = hat @ j
    chi2 = float(np.sum(w * (design @ coef - j) ** 2))
    return Segment(lo, hi, degree, centre, hat, coef, chi2)


def _degree(n_points: int, degree: int) -> int:
    """The degree a segment of ``n_points`` gets: up to ``degree``, keeping one degree of freedom."""
    return max(1, min(degree, n_points - 2))


@dataclass(frozen=True)
class PiecewiseFit:
    """The chosen segmentation of J(rho): its segments in order, and the criterion of every model tried."""

    rho: np.ndarray
    J: np.ndarray
    J_err: np.ndarray
    segments: list[Segment]
    bic: float

    def segment_of(self, i: int) -> Segment:
        return next(s for s in self.segments if s.lo <= i < s.hi)

    @property
    def breaks(self) -> list[tuple[float, float]]:
        """Each cut as the pair of grid densities it lies between."""
        return [(float(self.rho[s.lo - 1]), float(self.rho[s.lo])) for s in self.segments[1:]]


def segment_fit(rho: Sequence[float], J: Sequence[float], J_err: Sequence[float], *, degree: int,
                max_breaks: int, min_points: int) -> PiecewiseFit:
    """The piecewise polynomial of the module docstring through (rho, J +- J_err), rho increasing."""
    r, j, e = (np.asarray(x, dtype=np.float64) for x in (rho, J, J_err))
    if r.ndim != 1 or not (r.shape == j.shape == e.shape):
        raise ValueError(f"rho, J, J_err must be 1-d of one length, got {r.shape}, {j.shape}, {e.shape}")
    if np.any(np.diff(r) <= 0):
        raise ValueError("rho must be strictly increasing")
    if not np.all(np.isfinite(j)) or not np.all(e > 0):
        raise ValueError("J must be finite and J_err > 0 at every point")
    if min_points < 3:
        raise ValueError(f"min_points must be >= 3 (a line with one degree of freedom), got {min_points}")
    n = len(r)
    if n < min_points:
        raise ValueError(f"{n} densities are fewer than min_points = {min_points}")
    best: PiecewiseFit | None = None
    for n_breaks in range(max_breaks + 1):
        for cuts in itertools.combinations(range(min_points, n - min_points + 1), n_breaks):
            edges = (0, *cuts, n)
            if any(b - a < min_points for a, b in zip(edges[:-1], edges[1:])):
                continue
            segs = [fit_segment(r, j, e, a, b, _degree(b - a, degree)) for a, b in zip(edges[:-1], edges[1:])]
            k = sum(s.degree + 1 for s in segs) + n_breaks
            bic = sum(s.chi2 for s in segs) + k * math.log(n)
            if best is None or bic < best.bic - 1e-12:
                best = PiecewiseFit(r, j, e, segs, bic)
    assert best is not None
    return best


@dataclass(frozen=True)
class Slope:
    """dJ/drho at grid point i: value, statistical error, the weight of J_i in it (for the covariance
    with the U of the same runs), and the method systematic (half the change to a fit of one degree
    more, or less where the segment is too short)."""

    value: float
    error: float
    self_weight: float
    systematic: float


def slope_at(fit: PiecewiseFit, i: int) -> Slope:
    """dJ/drho at grid point ``i`` from its segment (never across a cut)."""
    s = fit.segment_of(i)
    w = s.slope_weights(float(fit.rho[i]))
    n_pts = s.hi - s.lo
    alt = s.degree + 1 if n_pts >= s.degree + 3 else s.degree - 1
    systematic = 0.0
    if alt >= 1:
        other = fit_segment(fit.rho, fit.J, fit.J_err, s.lo, s.hi, alt)
        systematic = 0.5 * abs(other.slope(float(fit.rho[i])) - s.slope(float(fit.rho[i])))
    return Slope(float(w @ fit.J[s.lo:s.hi]), float(np.sqrt(np.sum((w * fit.J_err[s.lo:s.hi]) ** 2))),
                 float(w[i - s.lo]), systematic)


def z_score(U: float, U_err: float, U_sys: float, slope: Slope, cov_UJ: float) -> tuple[float, float]:
    """z = (U - dJ/drho) / sigma and sigma, sigma^2 = U_err^2 + slope.error^2 - 2 w_ii Cov(U, J_i) + U_sys^2 +
    slope.systematic^2: statistical errors with the covariance of U and J from the same runs, and
    both methods' systematics."""
    var = U_err**2 + slope.error**2 - 2.0 * slope.self_weight * cov_UJ + U_sys**2 + slope.systematic**2
    if not var > 0:
        raise ValueError(f"the variance of U - dJ/drho must be > 0, got {var}")
    return float((U - slope.value) / math.sqrt(var)), math.sqrt(var)


def linear_zero(x: Sequence[float], y: Sequence[float], y_err: Sequence[float]) -> tuple[float, float] | None:
    """The first rise of ``y`` through zero along increasing ``x`` (linear between the two bracketing
    points) and its error propagated from theirs; None if ``y`` does not change sign upwards."""
    for a in range(len(x) - 1):
        if y[a] < 0 <= y[a + 1]:
            dx, dy = x[a + 1] - x[a], y[a + 1] - y[a]
            zero = x[a] - y[a] * dx / dy
            # d zero / d y_a = -dx y_{a+1} / dy^2, d zero / d y_b = dx y_a / dy^2
            err = dx / dy**2 * math.hypot(y[a + 1] * y_err[a], y[a] * y_err[a + 1])
            return float(zero), float(err)
    return None


def slope_zero(fit: PiecewiseFit) -> tuple[float, float, str]:
    """Where dJ/drho changes sign upwards (the extremum of J): the root of a segment's derivative inside
    its range, error by the delta method from the coefficients' covariance ("root"); or, if the sign
    changes only across a cut, the cut's midpoint with half its width ("cut")."""
    for s in fit.segments:
        lo, hi = float(fit.rho[s.lo]), float(fit.rho[s.hi - 1])
        deriv = np.polynomial.Polynomial([p * c for p, c in enumerate(s.coef)][1:])
        for root in sorted(r.real for r in deriv.roots() if abs(r.imag) < 1e-12):
            x = root + s.centre
            if lo <= x <= hi and deriv.deriv()(root) > 0:
                cov_c = (s.hat * fit.J_err[s.lo:s.hi] ** 2) @ s.hat.T
                # d root / d c = -(d slope / d c) / (d slope / d x)
                grad = -s.basis(x, 1) / deriv.deriv()(root)
                return float(x), float(np.sqrt(grad @ cov_c @ grad)), "root"
    for left, right in zip(fit.segments[:-1], fit.segments[1:]):
        a, b = fit.rho[left.hi - 1], fit.rho[right.lo]
        if left.slope(float(a)) < 0 <= right.slope(float(b)):
            return float(0.5 * (a + b)), float(0.5 * (b - a)), "cut"
    return float("nan"), float("nan"), "none"
