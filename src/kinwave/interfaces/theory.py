"""The analytic early-time contrast M(t) of the interface model, parabolic flux (dotted line of
the paper's Fig. 4; derivation in docs/interfaces.md).

Notation: densities iid uniform on [rho0 - W, rho0 + W], N0 interfaces uniform on a ring of length
L, flux j = J0 (rho/R)(1 - rho/R), so U(a, b) = (J0/R)(1 - (a + b)/R) and a region of density b
between a (left) and c (right) changes length at (J0/R^2)(a - c): it shrinks iff c > a.

- M(0): E[M(0)] = 2W/3 for every N0 >= 2 (0 for N0 = 1); sd[M(0)] = 2W / sqrt(15 N0) (N0 >= 3).
- slope: dE[M]/dt at t = 0 is (J0 W^2 / (R^2 L)) (4 N0 + 2) / 45, exact for N0 >= 4; for large N0,
  (N0/L)(J0/R^2) W^2 K with K = 4/45; in the paper's time unit R L / J0: (W^2/R)(4 N0 + 2)/45.
- first generation: counting only collapses of the original regions with their original
  neighbours, M_1(t) = (2W/3 + E[g p(t)]) / (1 - E[p(t)]), g = |a - c| - |a - b| - |b - c|,
  p(t | a, c) = 1{c > a} P(l < t (J0/R^2)(c - a)), P(l < s) = 1 - (1 - s/L)^(N0 - 1).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import integrate

SLOPE_K = 4.0 / 45.0  # K = E[(gamma - alpha)^+ (g/W + 2/3)], alpha, beta, gamma iid U[-1, 1]


def contrast_initial(w: float, n0: int) -> float:
    """E[M(0)] at finite N0: 2W/3 for N0 >= 2 (each |rho_i - rho_{i+1}| has mean 2W/3), 0 for N0 = 1."""
    return 0.0 if n0 == 1 else 2.0 * w / 3.0


def contrast_initial_std(w: float, n0: int) -> float:
    """Exact standard deviation of M(0) over initial states.

    Var|a - b| = 2W^2/9 and Cov(|a - b|, |b - c|) = W^2/45 give, for N0 >= 3,
    Var M(0) = (N0 Var + 2 N0 Cov)/N0^2 = 4 W^2/(15 N0); N0 = 2: M = |a - b|; N0 = 1: M = 0.
    """
    if n0 == 1:
        return 0.0
    if n0 == 2:
        return w * math.sqrt(2.0 / 9.0)
    return 2.0 * w / math.sqrt(15.0 * n0)


def contrast_slope(n0: int, w: float, *, length: float = 1.0, j0: float = 1.0, r: float = 1.0) -> float:
    """Exact initial slope dE[M]/dt at t = 0, (J0 W^2/(R^2 L)) (4 N0 + 2)/45, for N0 >= 4."""
    if n0 < 4:
        raise ValueError(f"the slope formula needs n0 >= 4, got {n0}")
    return j0 * w * w / (r * r * length) * (4.0 * n0 + 2.0) / 45.0


def _collapse_cdf(s: float, n0: int, length: float) -> float:
    """P(l < s) for a spacing l of n0 uniform points on a ring of length L."""
    return 1.0 if s >= length else 1.0 - (1.0 - s / length) ** (n0 - 1)


def contrast_first_generation(
    times: np.ndarray, n0: int, w: float, *, length: float = 1.0, j0: float = 1.0, r: float = 1.0
) -> np.ndarray:
    """M_1(t): the contrast counting only collapses of original regions (exact to O(t^2)).

    In units of W, with d = (c - a)/W in (0, 2] (weight (2 - d)/4), kappa = t J0 W / R^2:
    E[p] = int (2 - d)/4 F(kappa d) dd and E[g p]/W = int [(2 - d)(d - 1) - (1 + (1 - d)^3)/3]/4
    F(kappa d) dd, F the spacing CDF.
    """
    out = np.empty(np.size(times))
    for i, t in enumerate(np.atleast_1d(np.asarray(times, dtype=float))):
        kappa = t * j0 * w / (r * r)
        kink = [length / kappa] if kappa > 0 and length / kappa < 2.0 else None

        def cdf(d: float, kappa: float = kappa) -> float:
            return _collapse_cdf(kappa * d, n0, length)

        p, _ = integrate.quad(lambda d: (2.0 - d) / 4.0 * cdf(d), 0.0, 2.0, points=kink)
        gp, _ = integrate.quad(
            lambda d: ((2.0 - d) * (d - 1.0) - (1.0 + (1.0 - d) ** 3) / 3.0) / 4.0 * cdf(d),
            0.0, 2.0, points=kink)
        out[i] = (2.0 / 3.0 + gp) * w / (1.0 - p)
    return out
