"""Verlet neighbour list with a skin, built from a cell list: O(N) a build, periodic in y.

Every pair closer than ``2a + skin`` goes in the list of both discs (a full list) or, for the
serial engine, of the lower-numbered one (a half list), sorted by index. The list stays
valid while no two discs have closed in by more than the skin: it is rebuilt when the largest
displacement since the build, measured from the mean displacement of all discs (a common
translation, the bulk flow down the tube, moves no pair closer), may exceed half the skin
(:func:`moved_too_far`). Walls are not in the list: the force kernel checks them for every disc.

Layout: compressed rows (CSR): the neighbours of disc i are ``idx[off[i]:off[i + 1]]``. The engine
uses it: a disc has ~2.5 half-list neighbours in the paper's flow, so the padded (N, capacity) array
used before was ~95 % empty and each row a cache line of its own; compressed, the force kernel runs
2.3x faster at N = 375,000 (measured, one process, CPU time). int64 indices: int32 ones were 6 %
slower at N = 375 and no faster at 375,000. :func:`build` and :func:`padded_to_csr` give and take
the padded layout ``nbr[i, :nn[i]]`` for tests and diagnostics.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)


def capacity(radius: float, skin: float, max_overlap: float) -> int:
    """An upper bound on the neighbours of a disc within 2a + skin when no overlap exceeds
    ``max_overlap`` (cm): centres then lie at least s = 2a - max_overlap apart, and discs of
    diameter s around them fit in a circle of radius 2a + skin + s/2."""
    s = 2.0 * radius - max_overlap
    rc = 2.0 * radius + skin
    return int(math.ceil(((2.0 * rc + s) / s) ** 2))


@numba.njit(cache=True, inline="always")
def wrap_y(y: float, length: float) -> float:
    """A y coordinate brought back into the periodic tube [0, L)."""
    if y >= length:
        y -= length
    elif y < 0.0:
        y += length
        if y >= length:  # a tiny negative y rounds to L
            y = 0.0
    return y


@numba.njit(cache=True)
def min_image(dy: float, length: float) -> float:
    """The periodic image of a y separation closest to zero (written as selects: no branch)."""
    half = 0.5 * length
    return dy - length if dy > half else (dy + length if dy < -half else dy)


@numba.njit(cache=True)
def build_csr(x: np.ndarray, width: float, length: float, cutoff: float, cap: int, off: np.ndarray,
              idx: np.ndarray, xref: np.ndarray, half: bool) -> int:
    """Fill the compressed list ``off`` (N + 1,), ``idx`` (at least N x ``cap``) with every pair
    closer than ``cutoff``; remember the positions in ``xref``.

    A full list (j in the list of i and i in that of j), or with ``half`` each pair once, j > i;
    each row sorted by index. Cells at least ``cutoff`` wide, discs sorted by cell (a counting sort,
    so each cell's discs lie together in memory); a tube shorter than three cells is one cell long
    (all pairs). Returns the largest neighbour count; ``cap`` or more means the list overflowed
    (each row holds at most ``cap``).
    """
    n = x.shape[0]
    ncx = max(1, int(width / cutoff))
    ncy = int(length / cutoff)
    if ncy < 3:
        ncy = 1
    reach = 1 if ncy >= 3 else 0
    c2 = cutoff * cutoff
    ncell = ncx * ncy
    start = np.zeros(ncell + 1, dtype=np.int64)
    cell = np.empty(n, dtype=np.int64)
    cwx = width / ncx
    cwy = length / ncy
    for i in range(n):
        xref[i, 0] = x[i, 0]
        xref[i, 1] = x[i, 1]
        cx = min(max(int(x[i, 0] / cwx), 0), ncx - 1)
        cy = min(max(int(x[i, 1] / cwy), 0), ncy - 1)
        c = cy * ncx + cx
        cell[i] = c
        start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    sx = np.empty(n)
    sy = np.empty(n)
    for i in range(n):
        c = cell[i]
        k = fill[c]
        order[k] = i
        sx[k] = x[i, 0]
        sy[k] = x[i, 1]
        fill[c] = k + 1
    most = 0
    top = 0
    off[0] = 0
    for i in range(n):
        xi = x[i, 0]
        yi = x[i, 1]
        cx = cell[i] % ncx
        cy = cell[i] // ncx
        k = 0
        x0 = max(cx - 1, 0)
        x1 = min(cx + 2, ncx)
        for oy in range(-reach, reach + 1):
            ky = cy + oy
            shift = 0.0  # the periodic image of a row across the seam: no min_image per candidate
            if ky < 0:
                ky += ncy
                shift = -length
            elif ky >= ncy:
                ky -= ncy
                shift = length
            row = ky * ncx
            for m in range(start[row + x0], start[row + x1]):
                dx = xi - sx[m]
                dy = yi - sy[m] - shift
                if reach == 0:  # one cell holds the whole tube
                    dy = min_image(dy, length)
                j = order[m]
                idx[top + min(k, cap - 1)] = j   # no branch: the test below is a coin toss
                k += (dx * dx + dy * dy < c2) & ((j > i) if half else (j != i))
        most = max(most, k)
        k = min(k, cap)
        for s in range(top + 1, top + k):  # insertion sort: disc i sums its forces in increasing j
            val = idx[s]
            t = s - 1
            while t >= top and idx[t] > val:
                idx[t + 1] = idx[t]
                t -= 1
            idx[t + 1] = val
        top += k
        off[i + 1] = top
    return most


@numba.njit(cache=True)
def owners(off: np.ndarray, owner: np.ndarray) -> None:
    """``owner[k]`` = i for every pair k = ``off[i]`` .. ``off[i + 1] - 1`` of a compressed list."""
    for i in range(off.shape[0] - 1):
        for k in range(off[i], off[i + 1]):
            owner[k] = i


@numba.njit(cache=True)
def build(x: np.ndarray, width: float, length: float, cutoff: float, nbr: np.ndarray,
          nn: np.ndarray, xref: np.ndarray, half: bool = False) -> int:
    """:func:`build_csr` into the padded layout: the neighbours of disc i are ``nbr[i, :nn[i]]``.
    Returns the largest neighbour count; ``nbr.shape[1]`` or more means the list overflowed."""
    n = x.shape[0]
    cap = nbr.shape[1]
    off = np.empty(n + 1, dtype=np.int64)
    idx = np.empty(n * cap, dtype=np.int64)
    most = build_csr(x, width, length, cutoff, cap, off, idx, xref, half)
    for i in range(n):
        nn[i] = off[i + 1] - off[i]
        for k in range(nn[i]):
            nbr[i, k] = idx[off[i] + k]
    return most


@numba.njit(cache=True)
def padded_to_csr(nbr: np.ndarray, nn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The compressed (``off``, ``idx``) form of a padded list ``nbr[i, :nn[i]]``."""
    n = nn.shape[0]
    off = np.empty(n + 1, dtype=np.int64)
    off[0] = 0
    for i in range(n):
        off[i + 1] = off[i] + nn[i]
    idx = np.empty(off[n], dtype=np.int64)
    for i in range(n):
        for k in range(nn[i]):
            idx[off[i] + k] = nbr[i, k]
    return off, idx


@numba.njit(cache=True)
def mean_displacement(x: np.ndarray, xref: np.ndarray, length: float) -> tuple[float, float]:
    """The mean displacement of the discs since the list was built at ``xref`` (periodic in y)."""
    n = x.shape[0]
    sx = 0.0
    sy = 0.0
    for i in range(n):
        sx += x[i, 0] - xref[i, 0]
        sy += min_image(x[i, 1] - xref[i, 1], length)
    return sx / n, sy / n


@numba.njit(cache=True)
def moved_too_far(e2max: float, mx_old: float, my_old: float, mx: float, my: float,
                  half_skin: float) -> tuple[bool, float, float]:
    """Whether the list went stale in this step, and the mean displacement to measure from next.

    The step loops move the discs and, in the same pass, take the largest squared distance
    ``e2max`` of a disc's displacement d_i from the previous step's mean displacement m_old (the
    new mean m is known only at the end of the pass). As |d_i - m| <= |d_i - m_old| + |m - m_old|,
    the list is stale when sqrt(e2max) + |m - m_old| > half the skin: never later than the exact
    test, and earlier by at most one step's mean displacement (~1e-3 cm against a half skin of
    0.04 cm). Returns (stale, mean to use next: (0, 0) after a rebuild, else m)."""
    shift = math.sqrt((mx - mx_old) ** 2 + (my - my_old) ** 2)
    if math.sqrt(e2max) + shift > half_skin:
        return True, 0.0, 0.0
    return False, mx, my
