"""Plain fixed-step time marching of the interface model: the baseline the exact event-driven
solver (``kinwave.interfaces.model``) is compared against for speed and error.

Every step moves each interface by U dt with U(1,2) of the paper (parabolic flux), then swallows
every region whose length became <= 0: its two interfaces merge at their midpoint, and the merged
interface takes the velocity of the outer densities, as in the event-driven model. The error is
O(dt) (collisions are detected up to one step late and placed approximately); the cost is
O(N) per step, whatever happens in it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)


@numba.njit(cache=True)
def _swallow_collapsed(x, rho, n, length):
    """Remove regions of length <= 0 in place (merging their interfaces at the midpoint); returns
    the new number of interfaces. Region i lies between interfaces i and i+1 (the last wraps)."""
    changed = True
    while changed and n >= 3:
        changed = False
        m = 0
        i = 0
        while i < n:
            right = x[i + 1] if i + 1 < n else x[0] + length
            if right - x[i] <= 0.0 and n - (i - m) >= 3 and i + 1 < n:
                x[i + 1] = 0.5 * (x[i] + right)  # interface i goes, i+1 moves to the midpoint
                changed = True
                i += 1
                continue
            x[m] = x[i]
            rho[m] = rho[i]
            m += 1
            i += 1
        if m >= 3 and x[0] + length - x[m - 1] <= 0.0:  # the region across the seam
            x[0] = 0.5 * (x[m - 1] + x[0] + length) - length
            m -= 1
            changed = True
        n = m
    return n


@numba.njit(cache=True)
def march_kernel(x0, rho0, length, j0, r, dt, times):
    """Fixed-step marching from t = 0; returns (count, sum of |jumps|) at each requested time,
    sampled at the last step ending at or before it."""
    x = x0.copy()
    rho = rho0.copy()
    n = x.size
    u = np.empty(n)
    count = np.zeros(times.size, np.int64)
    jumps = np.zeros(times.size)
    t = 0.0
    it = 0
    while it < times.size:
        while it < times.size and times[it] < t + dt:
            s = 0.0
            for i in range(n):
                s += abs(rho[i] - rho[(i + 1) % n])
            count[it] = n
            jumps[it] = s
            it += 1
        if n < 3:  # nothing collides any more (the paper's model stops here too)
            t = np.inf
            continue
        for i in range(n):
            u[i] = (j0 / r) * (1.0 - (rho[i - 1 if i > 0 else n - 1] + rho[i]) / r)
        for i in range(n):
            x[i] += u[i] * dt
        n = _swallow_collapsed(x, rho, n, length)
        t += dt
    return count, jumps


def march(
    positions: np.ndarray, densities: np.ndarray, times: Sequence[float] | np.ndarray, dt: float,
    *, length: float = 1.0, j0: float = 1.0, r: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """N(t) and M(t) at ``times`` by fixed-step marching with step ``dt`` (parabolic flux)."""
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
    t = np.asarray(times, dtype=float)
    count, jumps = march_kernel(np.asarray(positions, float), np.asarray(densities, float),
                                float(length), float(j0), float(r), float(dt), t)
    return count, jumps / count
