"""Eqs. (1a)-(1b) of Lee & Leibig (1994): Hertzian contact with normal and shear velocity damping.

On disc i from disc j in contact (overlap delta = a_i + a_j - |r| > 0, r = R_i - R_j, n = r/|r|,
s = n turned clockwise by pi/2, v = dr/dt, m_e = m_i m_j / (m_i + m_j)):

    F_n = k_n delta^{3/2} - gamma_n m_e (v . n)          (1a)   along n
    F_s = -gamma_s m_e (v . s)                             (1b)   along s

A wall is a disc with a_j = m_j = infinity: m_e = m_i, delta = a_i - (distance to the wall).
Nothing is clipped (the paper's law lets the damped normal force turn attractive just before the
discs part), and there is no rotation or Coulomb limit (the paper's law has neither).

The parameter vector ``p`` of every kernel holds, at the indices below, W, L, g, a, m, k_n, gamma_n,
gamma_s and m_e / m of a disc-disc (1/2) and a disc-wall contact (1). The kernels take compressed (CSR) neighbour lists (kinwave.md.neighbours).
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
from kinwave.md.neighbours import min_image, owners, padded_to_csr

P_W, P_L, P_G, P_A, P_M, P_KN, P_GN, P_GS, P_MEP, P_MEW = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9


def force_params(width: float, length: float, gravity: float, radius: float, mass: float,
                 k_n: float, gamma_n: float, gamma_s: float, pair_mass: float = 0.5,
                 wall_mass: float = 1.0) -> np.ndarray:
    """The parameter vector ``p`` in kernel order (``pair_mass``, ``wall_mass``: m_e / m of a
    disc-disc and a disc-wall contact, kinwave.md.params.Grains)."""
    return np.array([width, length, gravity, radius, mass, k_n, gamma_n, gamma_s, pair_mass, wall_mass],
                    dtype=np.float64)


# Floating-point licences for the force kernels: reciprocal instead of division, no signed zeros.
# No fused multiply-add ("contract"): LLVM fuses only where the CPU has FMA, and where it fuses
# depends on the code around an expression, so the same source would give other bits on an
# x86-64-v2 CPU than on one with FMA (docs/reproducibility.md), and in the serial and threaded builds
# of one loop. No reassociation (it could reorder a disc's sum over its neighbours, and the sum must
# not depend on which non-contacts the list holds) and no "no NaN / no inf" (the blow-up guard tests
# for them). The compiled code is deterministic: a resumed run repeats an uninterrupted one bit for
# bit, on any number of threads and on every x86-64 CPU.
FASTMATH = {"arcp", "nsz"}
# numpy's error model for the kernels: a float division by zero gives inf or NaN (which the guard
# catches) instead of a test and a branch before every division for Python's ZeroDivisionError.
KERNEL = {"cache": True, "fastmath": FASTMATH, "error_model": "numpy"}

# Below this many discs the serial kernel tests each listed pair with a branch instead of
# compacting the contacts first (kinwave.md.forces.accelerations_half_csr; the same bits either way).
PREDICTABLE_BELOW = 2000


@numba.njit(**KERNEL)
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


@numba.njit(**KERNEL)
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


@numba.njit(**KERNEL)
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


@numba.njit(**KERNEL)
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
    me = p[P_MEP] * m  # m_i m_j / (m_i + m_j) = m / 2 for equal masses
    mw = p[P_MEW] * m  # m for a wall of infinite mass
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
        px, py, dw, which = wall_forces(xi, vxi, vyi, a, W, kn, gn, gs, mw)
        fx += px
        fy += py
        if dw > wmax:
            wmax = dw
            wj = which
        acc[i, 0] = fx / m
        acc[i, 1] = fy / m - g
        worst[i] = wmax
        partner[i] = wj


@numba.njit(**KERNEL)
def compact_touching(x: np.ndarray, owner: np.ndarray, idx: np.ndarray, lo: int, hi: int,
                     length: float, d2: float, touch_i: np.ndarray, touch_j: np.ndarray) -> int:
    """Pass (1) of the half-list kernels: the pairs k = ``lo`` .. ``hi - 1`` of the list whose centres
    are closer than sqrt(``d2``), in order, into ``touch_i``/``touch_j`` from index ``lo`` on (a
    branch-free compaction: every pair is written, the count advances only for a contact). Returns
    the index after the last contact."""
    t = lo
    for k in range(np.uint64(lo), np.uint64(hi)):  # unsigned indices: no negative-index test a load
        i = np.uint64(owner[k])
        j = np.uint64(idx[k])
        dx = x[i, 0] - x[j, 0]
        dy = min_image(x[i, 1] - x[j, 1], length)
        touch_i[np.uint64(t)] = i
        touch_j[np.uint64(t)] = j
        t += dx * dx + dy * dy < d2
    return t


@numba.njit(**KERNEL)
def wall_params(p: np.ndarray) -> tuple[float, float, float, float, float, float, float, float]:
    """What :func:`finish_disc` takes of ``p``, read once before a loop over discs (the loop's stores
    could alias ``p``, so reads inside it would be repeated for every disc): a, W, k_n, gamma_n,
    gamma_s, the m_e of a wall contact, m and g."""
    return p[P_A], p[P_W], p[P_KN], p[P_GN], p[P_GS], p[P_MEW] * p[P_M], p[P_M], p[P_G]


@numba.njit(**KERNEL)
def finish_disc(i: int, xi: float, vxi: float, vyi: float, fx: float, fy: float, sums: np.ndarray,
                wp: tuple, acc: np.ndarray) -> float:
    """Disc i of the half-list kernels once all its pairs are summed: its own pairs' sum (``fx``,
    ``fy``) with the walls, the pairs-naming-i sum ``sums[i, 2:]`` (set back to zero) and gravity
    into ``acc[i]`` (``wp``: :func:`wall_params`); returns its wall overlap."""
    a, W, kn, gn, gs, mw, m, g = wp
    px, py, dw, _ = wall_forces(xi, vxi, vyi, a, W, kn, gn, gs, mw)
    acc[i, 0] = (sums[i, 2] + (fx + px)) / m
    acc[i, 1] = (sums[i, 3] + (fy + py)) / m - g
    sums[i, 2] = 0.0
    sums[i, 3] = 0.0
    return dw


@numba.njit(**KERNEL)
def finish_discs(lo: int, hi: int, x: np.ndarray, v: np.ndarray, sums: np.ndarray, p: np.ndarray,
                 acc: np.ndarray) -> float:
    """The last pass of the half-list kernels for discs ``lo`` .. ``hi - 1``
    (:func:`finish_disc`), ``sums`` set back to zero; returns the largest wall overlap."""
    wp = wall_params(p)
    most = 0.0
    for i in range(lo, hi):
        most = max(most, finish_disc(i, x[i, 0], v[i, 0], v[i, 1], sums[i, 0], sums[i, 1], sums, wp, acc))
        sums[i, 0] = 0.0
        sums[i, 1] = 0.0
    return most


@numba.njit(cache=True)
def add_pair(sums: np.ndarray, i: int, j: int, px: float, py: float) -> None:
    """Newton's third law into the half-list kernels' sums: the force (px, py) on disc i to its own
    pairs' sum ``sums[i, :2]``, minus it to the pairs-naming-j sum ``sums[j, 2:]``."""
    sums[i, 0] += px
    sums[i, 1] += py
    sums[j, 2] -= px
    sums[j, 3] -= py


@numba.njit(**KERNEL)
def contact_forces(lo: int, hi: int, x: np.ndarray, v: np.ndarray, touch_i: np.ndarray,
                   touch_j: np.ndarray, p: np.ndarray, pair_force: np.ndarray) -> None:
    """Pass (2) of the chunked kernel for contacts ``lo`` .. ``hi - 1``: Eqs. (1a)-(1b) on
    ``touch_i[t]`` from ``touch_j[t]`` and their overlap into ``pair_force[t]``."""
    L, d, me = p[P_L], 2.0 * p[P_A], p[P_MEP] * p[P_M]
    kn, gn, gs = p[P_KN], p[P_GN], p[P_GS]
    for t in range(lo, hi):
        i = touch_i[t]
        j = touch_j[t]
        px, py, delta = contact(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], v[i, 0] - v[j, 0],
                                v[i, 1] - v[j, 1], L, d, kn, gn, gs, me)
        pair_force[t, 0] = px
        pair_force[t, 1] = py
        pair_force[t, 2] = delta


@numba.njit(**KERNEL)
def accelerations_half_csr(x: np.ndarray, v: np.ndarray, off: np.ndarray, idx: np.ndarray,
                           work_i: tuple, work_f: tuple, p: np.ndarray, acc: np.ndarray) -> float:
    """The serial engine's kernel: accelerations (N, 2) from Eqs. (1a)-(1b), walls and gravity into
    ``acc``, from a half neighbour list (j > i only, ``half=True``): each pair once, the force on j
    as minus that on i (Newton's third law). Returns the largest overlap of any pair or wall (0 if
    none), for the blow-up guard; :func:`overlaps_half_csr` names the discs when it is too large.

    Work arrays: ``work_i`` = (owner, touch_i, touch_j, chunk_end), ``owner[k]`` the first disc of
    pair k (:func:`kinwave.md.neighbours.owners`), touch_i/touch_j as long as the list;
    ``work_f`` = (sums (N, 4), zero on entry and on exit; pair_force, unused here).

    Three passes, none with a branch on the data but the walls': (1) the pairs of the list in order,
    those in contact compacted into touch_i/touch_j (:func:`compact_touching`); (2) their forces,
    summed into ``sums[i, :2]`` for the first disc and, with minus sign, into ``sums[j, 2:]``;
    (3) per disc, the walls, the two sums and gravity (:func:`finish_discs`). A loop over discs and
    their neighbours with "skip if not touching" is a coin toss per pair in a dense flow:
    mispredicted, it made that loop up to 1.5x slower on large or freshly started tubes (docs/md.md).
    Below ``PREDICTABLE_BELOW`` discs the processor's branch predictor learns the whole tube's
    contact pattern, and that loop is faster than the compaction: all three passes in one, the
    same sums in the same order (disc i's own pairs summed in registers, and disc i finished at the
    end of its row, when every pair (h, i), h < i, has been added).

    The sums stay independent of when the list was built: disc i gets the forces of the pairs
    (h, i), h < i, in increasing h, then of its own pairs (i, j) in increasing j plus the walls;
    non-contacts add nothing. It computes each pair once instead of twice (~1.4x faster on the paper
    scene than the full list); the results agree with the full list to round-off (the summation
    order differs), not bit for bit. :func:`accelerations_half_chunked` gives the same bits.
    """
    owner, touch_i, touch_j, _ = work_i
    sums = work_f[0]
    n = x.shape[0]
    L, d, me = p[P_L], 2.0 * p[P_A], p[P_MEP] * p[P_M]
    kn, gn, gs = p[P_KN], p[P_GN], p[P_GS]
    most = 0.0
    if n < PREDICTABLE_BELOW:  # the branch predictor learns a small tube's contacts: skip branches
        walls = 0.0
        wp = wall_params(p)
        for i in range(n):
            xi, yi, vxi, vyi = x[i, 0], x[i, 1], v[i, 0], v[i, 1]
            fx = 0.0  # disc i's own pairs' sum, sums[i, :2] of the compaction path, in registers
            fy = 0.0
            for k in range(np.uint64(off[i]), np.uint64(off[i + 1])):
                j = np.uint64(idx[k])  # unsigned indices: no test for a negative index a load
                px, py, delta = contact(xi - x[j, 0], yi - x[j, 1], vxi - v[j, 0], vyi - v[j, 1], L, d,
                                        kn, gn, gs, me)
                if delta <= 0.0:
                    continue
                fx += px
                fy += py
                sums[j, 2] -= px
                sums[j, 3] -= py
                most = max(most, delta)
            # every pair (h, i), h < i, is summed by now: disc i is finished
            walls = max(walls, finish_disc(i, xi, vxi, vyi, fx, fy, sums, wp, acc))
        return max(most, walls)
    end = compact_touching(x, owner, idx, 0, off[n], L, d * d, touch_i, touch_j)
    for t in range(np.uint64(end)):
        i = np.uint64(touch_i[t])
        j = np.uint64(touch_j[t])
        px, py, delta = contact(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], v[i, 0] - v[j, 0],
                                v[i, 1] - v[j, 1], L, d, kn, gn, gs, me)
        add_pair(sums, i, j, px, py)
        most = max(most, delta)
    return max(most, finish_discs(0, n, x, v, sums, p, acc))


@numba.njit(**KERNEL)
def accelerations_half_chunked(x: np.ndarray, v: np.ndarray, off: np.ndarray, idx: np.ndarray,
                               work_i: tuple, work_f: tuple, p: np.ndarray, acc: np.ndarray) -> float:
    """:func:`accelerations_half_csr` in chunks that threads can share (kinwave.md.parallel
    compiles it with ``parallel=True``), giving the same bits on any number of threads.

    The list is cut into ``len(chunk_end)`` equal ranges of pairs. (1) Each range compacts its
    contacts in place (``chunk_end[c]`` = where its contacts end) and (2) computes their forces into
    ``pair_force`` (pairs, 3) = (F_x, F_y, overlap), one slot each: parallel, no race. (3) One thread
    adds them up in list order, exactly the serial kernel's sums; (4) per disc, walls and gravity,
    parallel. Pass (3) stays serial: it costs ~1/4 of the serial kernel.
    """
    owner, touch_i, touch_j, chunk_end = work_i
    sums, pair_force = work_f
    n = x.shape[0]
    pairs = off[n]
    chunks = chunk_end.shape[0]
    d = 2.0 * p[P_A]
    for c in numba.prange(chunks):
        lo = c * pairs // chunks
        chunk_end[c] = compact_touching(x, owner, idx, lo, (c + 1) * pairs // chunks, p[P_L], d * d,
                                        touch_i, touch_j)
    for c in numba.prange(chunks):
        contact_forces(c * pairs // chunks, chunk_end[c], x, v, touch_i, touch_j, p, pair_force)
    most = 0.0
    for c in range(chunks):
        for t in range(c * pairs // chunks, chunk_end[c]):
            add_pair(sums, touch_i[t], touch_j[t], pair_force[t, 0], pair_force[t, 1])
            most = max(most, pair_force[t, 2])
    for c in numba.prange(chunks):
        most = max(most, finish_discs(c * n // chunks, (c + 1) * n // chunks, x, v, sums, p, acc))
    return most


@numba.njit(**KERNEL)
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
    work_i, work_f = half_work_arrays(off, len(x), 1, off[-1])
    return accelerations_half_csr(x, v, off, idx, work_i, work_f, p, acc)


@numba.njit(cache=True)
def half_work_arrays(off: np.ndarray, n: int, chunks: int, room: int) -> tuple[tuple, tuple]:
    """The work arrays of the half-list kernels for ``n`` discs, lists of up to ``room`` pairs, cut
    in ``chunks`` ranges (the chunked kernel): (owner, touch_i, touch_j, chunk_end), owner filled
    for the list ``off``, and (sums, pair_force). Untouched pages of the large arrays cost no
    memory (the serial kernel never touches pair_force)."""
    owner = np.empty(room, dtype=np.int64)
    owners(off, owner)
    work_i = (owner, np.empty(room, dtype=np.int64), np.empty(room, dtype=np.int64),
              np.zeros(chunks, dtype=np.int64))
    return work_i, (np.zeros((n, 4)), np.empty((room, 3)))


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
