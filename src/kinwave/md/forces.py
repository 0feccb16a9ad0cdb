"""Eqs. (1a)-(1b) of Lee & Leibig (1994): Hertzian contact with normal and shear velocity damping.

On disc i from disc j in contact (overlap delta = a_i + a_j - |r| > 0, r = R_i - R_j, n = r/|r|,
s = n turned clockwise by pi/2, v = dr/dt, m_e = m_i m_j / (m_i + m_j)):

    F_n = k_n delta^{3/2} - gamma_n m_e (v . n)          (1a)   along n
    F_s = -gamma_s m_e (v . s)                             (1b)   along s

A wall is a disc with a_j = m_j = infinity: m_e = m_i, delta = a_i - (distance to the wall).
Nothing is clipped (the paper's law lets the damped normal force turn attractive just before the
discs part), and there is no rotation or Coulomb limit (the paper's law has neither).

The parameter vector ``p`` of every kernel holds, at the indices below, W, L, g, a, m, k_n, gamma_n,
gamma_s. The kernels take compressed (CSR) neighbour lists (kinwave.md.neighbours).
:func:`accelerations_half_csr`, the engine's, takes a half list, computes each pair once and returns
only the largest overlap of all (:func:`overlaps_half_csr` finds the discs for the blow-up guard's
report); :func:`accelerations_half_chunked` is the same sums cut in chunks for the threaded engine
(kinwave.md.parallel). :func:`accelerations_csr` takes a full list, disc i summing its own force over
its neighbours in increasing j and recording its largest overlap: an independent check of the
half-list kernels (tests, benchmark). :func:`accelerations` and :func:`accelerations_half` take the
padded layout ``nbr[i, :nn[i]]`` (tests, diagnostics). In all of them the sums do not depend on when
the list was built (non-contacts add nothing and the order is fixed by the indices), so a resumed
run repeats an uninterrupted one bit for bit.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.md.neighbours import min_image, padded_to_csr, reverse_csr

P_W, P_L, P_G, P_A, P_M, P_KN, P_GN, P_GS = 0, 1, 2, 3, 4, 5, 6, 7


def force_params(width: float, length: float, gravity: float, radius: float, mass: float,
                 k_n: float, gamma_n: float, gamma_s: float) -> np.ndarray:
    """The parameter vector ``p`` in kernel order."""
    return np.array([width, length, gravity, radius, mass, k_n, gamma_n, gamma_s], dtype=np.float64)


# Floating-point licences for the force kernels: reciprocal instead of division, no signed zeros.
# No contraction into fused multiply-adds (where the compiler fuses depends on the code around an
# expression and on the processor, so a refactor or another machine would change the last bit of a
# force and the chaotic flow then the trajectory), no reassociation (it could reorder a disc's sum
# over its neighbours, and the sum must not depend on which non-contacts the list holds or on the
# vector width) and no "no NaN / no inf" (the blow-up guard tests for them). The compiled code is
# deterministic: a resumed run repeats an uninterrupted one bit for bit, on any number of threads.
FASTMATH = {"arcp", "nsz"}


@numba.njit(cache=True, fastmath=FASTMATH)
def pair_force(dx: float, dy: float, dvx: float, dvy: float, delta: float, r: float,
               k_n: float, gamma_n: float, gamma_s: float, m_e: float) -> tuple[float, float]:
    """Eqs. (1a)-(1b): the force on i from j, given r = R_i - R_j = (dx, dy) of length ``r``,
    v = (dvx, dvy) and overlap ``delta`` > 0."""
    inv_r = 1.0 / r
    nx = dx * inv_r
    ny = dy * inv_r
    vn = dvx * nx + dvy * ny
    vs = dvx * ny - dvy * nx          # s = n turned clockwise by pi/2 = (n_y, -n_x)
    fn = k_n * delta * math.sqrt(delta) - gamma_n * m_e * vn
    fs = -gamma_s * m_e * vs
    return fn * nx + fs * ny, fn * ny - fs * nx


@numba.njit(cache=True, fastmath=FASTMATH)
def contact(dx: float, dy: float, dvx: float, dvy: float, length: float, d: float, k_n: float,
            gamma_n: float, gamma_s: float, m_e: float) -> tuple[float, float, float]:
    """The force of Eqs. (1a)-(1b) between two discs at separation (dx, dy) (periodic in y) and
    relative velocity (dvx, dvy), and their overlap; (0, 0, overlap <= 0) if they do not touch."""
    dy = min_image(dy, length)
    r2 = dx * dx + dy * dy
    if r2 >= d * d:
        return 0.0, 0.0, 0.0
    if r2 == 0.0:  # one centre: no normal direction; the full overlap d trips the blow-up guard
        return 0.0, 0.0, d
    r = math.sqrt(r2)
    delta = d - r
    px, py = pair_force(dx, dy, dvx, dvy, delta, r, k_n, gamma_n, gamma_s, m_e)
    return px, py, delta


@numba.njit(cache=True, fastmath=FASTMATH)
def wall_forces(xi: float, vxi: float, vyi: float, a: float, width: float, k_n: float,
                gamma_n: float, gamma_s: float, m: float) -> tuple[float, float, float, int]:
    """The walls on a disc at x = ``xi``: a disc of infinite radius and mass (m_e = m), r given as
    the unit normal n (left wall at x = 0: n = (1, 0), s = (0, -1); right wall at x = W:
    n = (-1, 0), s = (0, 1)). Returns the force, the larger wall overlap and which wall (-1, -2)."""
    fx = 0.0
    fy = 0.0
    worst = 0.0
    which = 0
    delta = a - xi
    if delta > 0.0:
        fx, fy = pair_force(1.0, 0.0, vxi, vyi, delta, 1.0, k_n, gamma_n, gamma_s, m)
        worst = delta
        which = -1
    delta = a - (width - xi)
    if delta > 0.0:
        px, py = pair_force(-1.0, 0.0, vxi, vyi, delta, 1.0, k_n, gamma_n, gamma_s, m)
        fx += px
        fy += py
        if delta > worst:
            worst = delta
            which = -2
    return fx, fy, worst, which


@numba.njit(cache=True, fastmath=FASTMATH)
def accelerations_csr(x: np.ndarray, v: np.ndarray, off: np.ndarray, idx: np.ndarray, p: np.ndarray,
                      acc: np.ndarray, worst: np.ndarray, partner: np.ndarray) -> None:
    """Accelerations (N, 2) from Eqs. (1a)-(1b), walls and gravity -g along y, written into ``acc``,
    from a full compressed neighbour list (kinwave.md.neighbours: the neighbours of disc i are
    ``idx[off[i]:off[i + 1]]``).

    ``worst[i]`` gets the largest overlap of disc i (0 if none) and ``partner[i]`` the disc it has it
    with (-1: left wall, -2: right wall), for the blow-up guard.
    """
    W, L, g, a, m = p[P_W], p[P_L], p[P_G], p[P_A], p[P_M]
    kn, gn, gs = p[P_KN], p[P_GN], p[P_GS]
    d = 2.0 * a
    me = 0.5 * m  # m_i m_j / (m_i + m_j) for equal masses
    for i in range(x.shape[0]):
        xi, yi = x[i, 0], x[i, 1]
        vxi, vyi = v[i, 0], v[i, 1]
        fx = 0.0
        fy = 0.0
        wmax = 0.0
        wj = 0
        for k in range(off[i], off[i + 1]):
            j = idx[k]
            px, py, delta = contact(xi - x[j, 0], yi - x[j, 1], vxi - v[j, 0], vyi - v[j, 1], L, d,
                                    kn, gn, gs, me)
            if delta <= 0.0:
                continue
            fx += px
            fy += py
            if delta > wmax:
                wmax = delta
                wj = j
        px, py, dw, which = wall_forces(xi, vxi, vyi, a, W, kn, gn, gs, m)
        fx += px
        fy += py
        if dw > wmax:
            wmax = dw
            wj = which
        acc[i, 0] = fx / m
        acc[i, 1] = fy / m - g
        worst[i] = wmax
        partner[i] = wj


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def find_contacts(lo: int, hi: int, x: np.ndarray, off: np.ndarray, idx: np.ndarray, p: np.ndarray,
                  slot: np.ndarray, touch_i: np.ndarray, touch_j: np.ndarray, tbeg: np.ndarray,
                  tend: np.ndarray) -> tuple[float, float]:
    """Pass (1) of the half-list kernel for discs ``lo`` .. ``hi - 1``: their listed pairs in list
    order, those whose centres are closer than 2a compacted into ``touch_i``/``touch_j`` from index
    ``off[lo]`` on, disc i's contacts at ``tbeg[i]`` .. ``tend[i] - 1``, and ``slot[k]``, where
    pair k's force will be (its contact, or the last slot, which holds zero). Branch-free: every
    pair is written, the count advances only for a contact (a branch per pair is a coin toss in a
    dense flow). Returns the smallest squared distance of a contact (inf if none) and the largest
    wall overlap of these discs (<= 0 if none)."""
    W, L, a = p[P_W], p[P_L], p[P_A]
    d2 = (2.0 * a) * (2.0 * a)
    zero = slot.shape[0]
    t = off[lo]
    near = math.inf
    wall = -math.inf
    for i in range(lo, hi):
        tbeg[i] = t
        xi = x[i, 0]
        yi = x[i, 1]
        for k in range(off[i], off[i + 1]):
            j = idx[k]
            dx = xi - x[j, 0]
            dy = min_image(yi - x[j, 1], L)
            r2 = dx * dx + dy * dy
            hit = r2 < d2
            touch_i[t] = i
            touch_j[t] = j
            slot[k] = t if hit else zero
            near = min(near, r2 if hit else math.inf)
            t += hit
        tend[i] = t
        wall = max(wall, max(a - xi, a - (W - xi)))
    return near, wall


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def contact_forces(lo: int, hi: int, x: np.ndarray, v: np.ndarray, touch_i: np.ndarray,
                   touch_j: np.ndarray, p: np.ndarray, fx: np.ndarray, fy: np.ndarray) -> None:
    """Pass (2) of the half-list kernel for contacts ``lo`` .. ``hi - 1``: Eqs. (1a)-(1b) on
    ``touch_i[t]`` from ``touch_j[t]`` into ``fx[t]``, ``fy[t]``. No branch (one centre on
    another, r = 0, has no normal direction: zero force, and its overlap 2a trips the guard), so
    the compiler can vectorise the loop; vector square roots and divisions round as scalar ones,
    and no sum runs across contacts: the same bits as one contact at a time."""
    L, d, me = p[P_L], 2.0 * p[P_A], 0.5 * p[P_M]
    kn, gn, gs = p[P_KN], p[P_GN], p[P_GS]
    for t in range(lo, hi):
        i = touch_i[t]
        j = touch_j[t]
        dx = x[i, 0] - x[j, 0]
        dy = min_image(x[i, 1] - x[j, 1], L)
        r2 = dx * dx + dy * dy
        same = r2 == 0.0
        r = math.sqrt(1.0 if same else r2)
        px, py = pair_force(dx, dy, v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], d - r, r, kn, gn, gs, me)
        fx[t] = 0.0 if same else px
        fy[t] = 0.0 if same else py


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def pair_forces(x: np.ndarray, v: np.ndarray, off: np.ndarray, idx: np.ndarray, work_i: tuple,
                work_f: tuple, p: np.ndarray) -> float:
    """Passes (1) and (2) of the half-list kernel over all pairs, one range of discs per chunk
    (``len(chunk)`` of them, ``numba.prange``: threads in kinwave.md.parallel's build). Each
    contact's force is computed once, in a slot of its own; nothing is summed across discs, so the
    results do not depend on the chunks or threads. Returns the largest overlap of a pair or wall
    (<= 0 if none)."""
    slot, touch_i, touch_j, tbeg, tend, _, _, chunk = work_i
    fx, fy = work_f
    n = x.shape[0]
    chunks = chunk.shape[0]
    near = np.empty(chunks)
    wall = np.empty(chunks)
    for c in numba.prange(chunks):
        lo = c * n // chunks
        hi = (c + 1) * n // chunks
        near[c], wall[c] = find_contacts(lo, hi, x, off, idx, p, slot, touch_i, touch_j, tbeg, tend)
        contact_forces(off[lo], tend[hi - 1] if hi > lo else off[lo], x, v, touch_i, touch_j, p,
                       fx, fy)
    # the largest overlap 2a - sqrt(r2) is that of the smallest r2 (both roundings are monotonic)
    return max(2.0 * p[P_A] - math.sqrt(near.min()), wall.max())


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def disc_acceleration(i: int, x: np.ndarray, v: np.ndarray, slot: np.ndarray, tbeg: np.ndarray,
                      tend: np.ndarray, roff: np.ndarray, rk: np.ndarray, fx: np.ndarray,
                      fy: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """Pass (3) of the half-list kernel for disc i: the forces of its pairs (h, i), h < i, in
    increasing h (minus those on h, Newton's third law), then of its own pairs (i, j) in increasing
    j plus the walls, and gravity. Non-contacts add nothing (a zero slot), so the sums do not depend
    on which non-contacts the list holds or on when it was built. The arrays are those of
    :func:`half_work_arrays` (passed one by one: a tuple of arrays costs a copy and reference
    counts at every call)."""
    lowx = 0.0
    lowy = 0.0
    for r in range(roff[i], roff[i + 1]):
        s = slot[rk[r]]
        lowx -= fx[s]
        lowy -= fy[s]
    ownx = 0.0
    owny = 0.0
    for t in range(tbeg[i], tend[i]):
        ownx += fx[t]
        owny += fy[t]
    px, py, _, _ = wall_forces(x[i, 0], v[i, 0], v[i, 1], p[P_A], p[P_W], p[P_KN], p[P_GN],
                               p[P_GS], p[P_M])
    m = p[P_M]
    return (lowx + (ownx + px)) / m, (lowy + (owny + py)) / m - p[P_G]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def accelerations_half_csr(x: np.ndarray, v: np.ndarray, off: np.ndarray, idx: np.ndarray,
                           work_i: tuple, work_f: tuple, p: np.ndarray, acc: np.ndarray) -> float:
    """The engine's kernel: accelerations (N, 2) from Eqs. (1a)-(1b), walls and gravity into
    ``acc``, from a half neighbour list (j > i only, ``half=True``): each pair once, the force on j
    as minus that on i (Newton's third law). Returns the largest overlap of any pair or wall (<= 0
    if none), for the blow-up guard; :func:`overlaps_half_csr` names the discs when it is too large.

    Work arrays (:func:`half_work_arrays`): ``work_i`` = (slot, touch_i, touch_j, tbeg, tend,
    roff, rk, chunk), the reverse list ``rk[roff[i]:roff[i + 1]]`` (the pairs (h, i) in increasing
    h) filled for ``off``; ``work_f`` = (fx, fy), a force slot per contact and a zero slot.

    Three passes: (1) the contacts compacted out of the list (:func:`find_contacts`), (2) their
    forces, vectorised (:func:`contact_forces`), (3) per disc, the sums (:func:`disc_acceleration`).
    The step loops of kinwave.md.integrators do pass (3) in the same loop as the kick and drift.
    It computes each pair once instead of twice; the results agree with the full list
    (:func:`accelerations_csr`) to round-off (the summation order differs), not bit for bit.
    """
    most = pair_forces(x, v, off, idx, work_i, work_f, p)
    slot, _, _, tbeg, tend, roff, rk, _ = work_i
    fx, fy = work_f
    for i in numba.prange(x.shape[0]):
        acc[i, 0], acc[i, 1] = disc_acceleration(i, x, v, slot, tbeg, tend, roff, rk, fx, fy, p)
    return most


@numba.njit(cache=True, fastmath=FASTMATH)
def overlaps_half_csr(x: np.ndarray, off: np.ndarray, idx: np.ndarray, p: np.ndarray,
                      worst: np.ndarray, partner: np.ndarray) -> None:
    """For the blow-up guard's report: ``worst[i]``, the largest overlap of disc i (0 if none),
    and ``partner[i]``, the disc it has it with (-1: left wall, -2: right wall), from a half list,
    with the overlaps computed exactly as :func:`accelerations_half_csr` computes them (ties go to
    the first found: pairs (h, i) in increasing h, then (i, j) in increasing j, then the walls)."""
    W, L, a = p[P_W], p[P_L], p[P_A]
    d = 2.0 * a
    n = x.shape[0]
    worst[:n] = 0.0
    partner[:n] = 0
    for i in range(n):
        for k in range(off[i], off[i + 1]):
            j = idx[k]
            _, _, delta = contact(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], 0.0, 0.0, L, d,
                                  0.0, 0.0, 0.0, 0.0)
            if delta > worst[i]:
                worst[i] = delta
                partner[i] = j
            if delta > worst[j]:
                worst[j] = delta
                partner[j] = i
        _, _, dw, which = wall_forces(x[i, 0], 0.0, 0.0, a, W, 0.0, 0.0, 0.0, 1.0)
        if dw > worst[i]:
            worst[i] = dw
            partner[i] = which


@numba.njit(cache=True)
def accelerations(x: np.ndarray, v: np.ndarray, nbr: np.ndarray, nn: np.ndarray, p: np.ndarray,
                  acc: np.ndarray, worst: np.ndarray, partner: np.ndarray) -> None:
    """:func:`accelerations_csr` from a full list in the padded layout ``nbr[i, :nn[i]]``."""
    off, idx = padded_to_csr(nbr, nn)
    accelerations_csr(x, v, off, idx, p, acc, worst, partner)


@numba.njit(cache=True)
def accelerations_half(x: np.ndarray, v: np.ndarray, nbr: np.ndarray, nn: np.ndarray, p: np.ndarray,
                       acc: np.ndarray, worst: np.ndarray, partner: np.ndarray) -> float:
    """:func:`accelerations_half_csr` and :func:`overlaps_half_csr` from a half list in the padded
    layout ``nbr[i, :nn[i]]``; returns the largest overlap."""
    off, idx = padded_to_csr(nbr, nn)
    overlaps_half_csr(x, off, idx, p, worst, partner)
    work_i, work_f = half_work_arrays(off, idx, len(x), 1, off[-1])
    return accelerations_half_csr(x, v, off, idx, work_i, work_f, p, acc)


@numba.njit(cache=True)
def half_work_arrays(off: np.ndarray, idx: np.ndarray, n: int, chunks: int,
                     room: int) -> tuple[tuple, tuple]:
    """The work arrays of :func:`accelerations_half_csr` for ``n`` discs and lists of up to
    ``room`` pairs, the discs cut in ``chunks`` ranges: (slot, touch_i, touch_j, tbeg, tend, roff,
    rk, chunk) with the reverse list filled for the list (``off``, ``idx``; call
    :func:`kinwave.md.neighbours.reverse_csr` after each build), and (fx, fy), one slot a pair and
    a zero slot. Untouched pages of the large arrays cost no memory."""
    work_i = (np.empty(room, dtype=np.int64), np.empty(room, dtype=np.int64),
              np.empty(room, dtype=np.int64), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
              np.zeros(n + 1, dtype=np.int64), np.empty(room, dtype=np.int64),
              np.zeros(chunks, dtype=np.int64))
    reverse_csr(off, idx, work_i[5], work_i[6])
    return work_i, (np.zeros(room + 1), np.zeros(room + 1))


def elastic_energy(positions: np.ndarray, width: float, length: float, radius: float,
                   k_n: float) -> float:
    """The Hertz elastic energy (2/5) k_n delta^{5/2} summed over overlapping pairs and walls
    (the potential of the first term of Eq. (1a)); O(N^2), for tests and diagnostics."""
    x = np.asarray(positions, dtype=np.float64)
    d = 2.0 * radius
    dx = x[:, None, 0] - x[None, :, 0]
    dy = x[:, None, 1] - x[None, :, 1]
    dy -= length * np.round(dy / length)
    r = np.hypot(dx, dy)
    iu = np.triu_indices(len(x), 1)
    delta = np.clip(d - r[iu], 0.0, None)
    walls = np.clip(radius - x[:, 0], 0.0, None)
    walls_r = np.clip(radius - (width - x[:, 0]), 0.0, None)
    return 0.4 * k_n * float(np.sum(delta**2.5) + np.sum(walls**2.5) + np.sum(walls_r**2.5))


def kinetic_energy(velocities: np.ndarray, mass: float) -> float:
    """(1/2) m sum |v|^2."""
    return 0.5 * mass * float(np.sum(np.asarray(velocities, dtype=np.float64) ** 2))
