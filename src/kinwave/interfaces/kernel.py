"""The compiled event loop of the interacting-kinetic-wave model (Lee & Leibig 1994, last third).

Plain arrays only; nothing here knows of files, configs or random numbers. One cohesive kernel:
the record layout, the flux and velocity it derives, the horizon heap and the passes that fill it
share one layout and are inlined into one loop, so they stay in one module.

State. Interface ``k`` is the left boundary of region ``k``; the ring of surviving interfaces is a
doubly linked list (``NXT``/``PRV``) over the original indices, in ascending index order (a
collision only unlinks). Interface ``k`` separates region ``PRV[k]`` (left) from region ``k``
(right) and moves at the paper's interface velocity
U(1,2) = (j(rho_1) - j(rho_2)) / (rho_1 - rho_2) (the unnumbered equation after Eq. (kvel2));
for densities closer than ``delta`` it uses the mean of the derivatives, the limit U -> j'(rho)
of a contact discontinuity (exact for the parabolic flux, whose U is linear in rho_1 + rho_2).
The flux is the paper's parabola j = J0 (rho/R)(1 - rho/R), evaluated here, or a user flux given
as tables ``jv``, ``dv`` of j and j' at the initial densities (the model never creates another
density).

Positions are stored unwrapped: interface ``k`` is at ``X[k] + U[k] (t - T[k])``; region ``k`` has
length ``x(NXT[k]) - x(k)``, plus ``length`` for the one region that holds the periodic seam
(``wrap``).

Derived, never stored. U[k] is a function of the two densities beside interface k. Region k's
collapse time is one too: it was computed when the region was last scheduled, at the later of
T[k], T[NXT[k]] (a collision sets T of the interface it leaves and reschedules the two regions
beside it, and nothing else changes a region), so recomputing it from the record gives the same
bits. A record is therefore only X, T, RHO (float64) and NXT, PRV (int32): 32 bytes, two to a
cache line.

Events. The collapse times of shrinking regions are kept in a 4-ary min-heap of (time, region)
nodes, but only up to a horizon: every live region that collapses by the horizon is in the heap,
later ones are not (a region rescheduled beyond the horizon costs nothing). When the heap runs
dry the horizon moves on: one pass along the ring pushes the regions that collapse before the
next horizon, chosen from a sample of the previous pass so that about ``1/TIER_FRACTION`` of the
live regions come in. The heap stays small (it holds the near future) and few of its entries go
stale. A heap entry is current iff its region is alive and its recomputed collapse time equals
the entry's (stale ones are skipped when they surface; a duplicate of a current entry is
harmless, the first one swallows the region). Events come out in time order, the order in which
they happen.

Compaction. Before a pass, when the live records fill less than 1/``COMPACT_BELOW`` of the slots
in use, they are moved together in their order (the ring runs in ascending slot order from its
head, the lowest live slot) and relinked as 0, 1, ..; values are copied, never recomputed, so the
results keep their bits, and the pass and the events read neighbouring records instead of
chasing links across the whole array. The heap is empty then, so no key needs renaming.

The contrast's numerator, sum |rho_k - rho_{k+1}|, is kept as a running sum updated at each
collision and summed afresh each time N has halved, which bounds its round-off drift.

Simultaneous collisions: a run of adjacent regions whose collapse times agree with the popped one to
within ``16 eps t`` (round-off of the time computation) is swallowed at once, and the interfaces
bounding the run merge into one, as when three interfaces meet at a point. Collisions at the same
time elsewhere on the ring are independent and are processed one after the other.

Software prefetches (LLVM ``llvm.prefetch``, a hint with no effect on results) start loading the
heap's grandchildren during a sift-down and the records the next event will read. Indices are
int32: N0 < 2^31.
"""

from __future__ import annotations

import llvmlite.ir as ir
import numba
import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)

_EPS = np.finfo(np.float64).eps

# A record is REC float64 slots: X, T, RHO, and one slot holding two int32 (indices into the
# int32 view of the record array: 2 REC k + NXT, 2 REC k + PRV)
REC = 4
X, T, RHO = 0, 1, 2
NXT, PRV = 6, 7
BYTES_PER_INTERFACE = 8 * REC
# A pass along the ring brings about (live regions)/TIER_FRACTION of them into the heap
TIER_FRACTION = 8
# Collapse times sampled per pass to place the next horizon (spread along the ring)
HORIZON_SAMPLES = 4096
# Before a pass, the live records are moved together when they fill less than 1/COMPACT_BELOW of
# the slots in use
COMPACT_BELOW = 2


def new_state(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Records for ``n`` interfaces, and writable views of their positions and densities (the
    caller fills both before :func:`run_events`)."""
    records = np.empty(REC * n)
    return records, records[X::REC], records[RHO::REC]


@intrinsic
def _prefetch(typingctx, arr, idx):
    """Hint the CPU to start loading arr[idx] into cache (no effect on results)."""
    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]], wraparound=False,
                                       boundscheck=False)
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]), "llvm.prefetch.p0i8")
        builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()
    return types.void(arr, idx), codegen


def flux_constants(jv: np.ndarray, dv: np.ndarray, j0: float, r: float, delta: float) -> tuple:
    """What the loop needs of the flux: the tables ``jv``, ``dv`` (empty for the parabola with
    J0 = j0, R = r), j0, r, J0/R, 1/R when R is a power of two (then multiplying by it is dividing
    by R, to the bit; else 0) and ``delta``."""
    scale = 1.0 / r if np.frexp(r)[0] == 0.5 else 0.0
    return (jv, dv, float(j0), float(r), float(j0) / float(r), scale, float(delta))


@numba.njit(cache=True, inline="always")
def _over_r(fx, y):
    """y / R, by a multiplication when R is a power of two (the same bits)."""
    scale = fx[5]
    if scale > 0.0:
        return y * scale
    return y / fx[3]


@numba.njit(cache=True, inline="always")
def _flux(rf, fx, k):
    """j at region k's density: the table ``jv`` when given, else J0 (rho/R)(1 - rho/R)."""
    jv = fx[0]
    if jv.size:
        return jv[k]
    x = _over_r(fx, rf[REC * k + RHO])
    return fx[2] * x * (1.0 - x)


@numba.njit(cache=True, inline="always")
def _flux_derivative(rf, fx, k):
    """j' at region k's density: the table ``dv`` when given, else (J0/R)(1 - 2 rho/R)."""
    dv = fx[1]
    if dv.size:
        return dv[k]
    return fx[4] * (1.0 - _over_r(fx, 2.0 * rf[REC * k + RHO]))


@numba.njit(cache=True, inline="always")
def _velocity(rf, fx, p, k):
    """Velocity of the interface between region p (left, density a) and region k (right, b):
    U(a, b) = (j(a) - j(b)) / (a - b), the mean of j'(a), j'(b) when |a - b| <= delta."""
    delta = fx[6]
    a = rf[REC * p + RHO]
    b = rf[REC * k + RHO]
    if abs(a - b) > delta:
        return (_flux(rf, fx, p) - _flux(rf, fx, k)) / (a - b)
    return 0.5 * (_flux_derivative(rf, fx, p) + _flux_derivative(rf, fx, k))


@numba.njit(cache=True, inline="always")
def _position(rf, k, u, t):
    """Where interface k (velocity u) is at time t."""
    return rf[REC * k + X] + u * (t - rf[REC * k + T])


@numba.njit(cache=True, inline="always")
def _region_length(rf, k, n, uk, un, t, seam, length):
    """Length at time t of region k, between interfaces k and n = NXT[k] (velocities uk, un);
    ``seam`` is 1 for the region across the periodic seam, else 0."""
    return _position(rf, n, un, t) - _position(rf, k, uk, t) + length * seam


@numba.njit(cache=True, inline="always")
def _collapse_time(rf, k, n, uk, un, seam, length):
    """When region k (between interfaces k and n = NXT[k], velocities uk, un) closes, from the
    time it was last scheduled, the later of T[k] and T[n]; inf if it does not shrink."""
    closing = uk - un
    if closing > 0.0 and n != k:
        t = max(rf[REC * k + T], rf[REC * n + T])
        return t + max(_region_length(rf, k, n, uk, un, t, seam, length), 0.0) / closing
    return np.inf


@numba.njit(cache=True, inline="always")
def _region_collapse_time(rf, ri, fx, k, wrap, length):
    """Collapse time of live region k, from its record and its neighbours'."""
    n = ri[2 * REC * k + NXT]
    return _collapse_time(rf, k, n, _velocity(rf, fx, ri[2 * REC * k + PRV], k), _velocity(rf, fx, k, n),
                          1 if k == wrap else 0, length)


# Heap node i lives in slots 2 (i + 3) (time, float64) and 2 (i + 3) + 1 (region, int64 view): with
# the three-node offset the four children 4i+1 .. 4i+4 of node i fill one 64-byte cache line.
@numba.njit(cache=True, inline="always")
def _ht(i):
    return 2 * i + 6


@numba.njit(cache=True, inline="always")
def _hk(i):
    return 2 * i + 7


@numba.njit(cache=True, inline="always")
def _heap_capacity(hf):
    return hf.size // 2 - 3


@numba.njit(cache=True, inline="always")
def _heap_set(hf, hi, i, t, key):
    hf[_ht(i)] = t
    hi[_hk(i)] = key


@numba.njit(cache=True)
def _heap_grown(hf, size):
    """A heap array with twice the room, holding the same ``size`` nodes."""
    new = np.empty(2 * (2 * _heap_capacity(hf) + 3))
    new[:_ht(size)] = hf[:_ht(size)]
    return new


@numba.njit(cache=True)
def _sift_down(hf, hi, size, i):
    t = hf[_ht(i)]
    key = hi[_hk(i)]
    while True:
        c = 4 * i + 1
        if c >= size:
            break
        g = 4 * c + 1  # the 16 grandchildren: four cache lines, fetched while this level compares
        if g < size:
            last = hf.size - 1
            for q in range(4):
                _prefetch(hf, min(_ht(g + 4 * q), last))
        best = c
        for q in range(c + 1, min(c + 4, size)):
            if hf[_ht(q)] < hf[_ht(best)]:
                best = q
        if hf[_ht(best)] >= t:
            break
        _heap_set(hf, hi, i, hf[_ht(best)], hi[_hk(best)])
        i = best
    _heap_set(hf, hi, i, t, key)


@numba.njit(cache=True)
def _heap_push(hf, hi, size, t, key):
    """Push (t, key) on a heap with room for it; returns the new size."""
    i = size
    while i > 0:
        parent = (i - 1) >> 2
        if hf[_ht(parent)] <= t:
            break
        _heap_set(hf, hi, i, hf[_ht(parent)], hi[_hk(parent)])
        i = parent
    _heap_set(hf, hi, i, t, key)
    return size + 1


@numba.njit(cache=True)
def _heap_pop(hf, hi, size):
    size -= 1
    if size > 0:
        _heap_set(hf, hi, 0, hf[_ht(size)], hi[_hk(size)])
        _sift_down(hf, hi, size, 0)
    return size


@numba.njit(cache=True)
def _push_near(hf, size, te, k, until):
    """Push region k's collapse time te if it falls by ``until`` (the horizon); grows the heap when
    full. Returns (heap array, size)."""
    if te <= until:
        if size == _heap_capacity(hf):
            hf = _heap_grown(hf, size)
        size = _heap_push(hf, hf.view(np.int64), size, te, k)
    return hf, size


@numba.njit(cache=True)
def _next_tier(rf, ri, fx, head, alive, wrap, length, lower, upper, t_end, hf, sample):
    """One pass along the ring: push on the (empty) heap every live region that collapses in
    (lower, upper], and place the horizon after ``upper`` so that the next pass brings in about
    alive / TIER_FRACTION regions, from a sample of the collapse times in (upper, t_end].

    Returns (heap array, size, next horizon, number of regions collapsing in (upper, t_end])."""
    stride = max(1, alive // HORIZON_SAMPLES)
    hi = hf.view(np.int64)
    size = 0
    later = 0
    taken = 0
    k = head
    uk = _velocity(rf, fx, ri[2 * REC * k + PRV], k)
    for i in range(alive):
        n = ri[2 * REC * k + NXT]
        un = _velocity(rf, fx, k, n)
        te = _collapse_time(rf, k, n, uk, un, 1 if k == wrap else 0, length)
        if lower < te <= upper:
            if size == _heap_capacity(hf):
                hf = _heap_grown(hf, size)
                hi = hf.view(np.int64)
            _heap_set(hf, hi, size, te, k)
            size += 1
        elif upper < te <= t_end:
            later += 1
            if i % stride == 0 and taken < sample.size:
                sample[taken] = te
                taken += 1
        k = n
        uk = un
    for i in range((size - 2) // 4, -1, -1):
        _sift_down(hf, hi, size, i)
    wanted = alive // TIER_FRACTION
    if later <= wanted or taken == 0:
        return hf, size, t_end, later
    chosen = np.sort(sample[:taken])
    return hf, size, chosen[min(taken - 1, (wanted * taken) // later)], later


@numba.njit(cache=True)
def _compact(rf, ri, span, alive, wrap, ids, jv, dv):
    """Move the ``alive`` live records among slots 0 .. span - 1 to slots 0 .. alive - 1, keeping
    their order, and relink them as the ring 0, 1, .., alive - 1 (head 0). The ring runs in
    ascending slot order from its head, the lowest live slot, so each record moves down (or stays)
    and no value changes: the run's arithmetic is the same, and the events and the records the
    passes walk become neighbours in memory. ``ids`` (the original index of each slot, empty when
    not kept) and a user flux's tables ``jv``, ``dv`` move along. Returns the new slot of ``wrap``."""
    i = 0
    moved_wrap = 0
    for k in range(span):
        if ri[2 * REC * k + NXT] < 0:
            continue
        if k == wrap:
            moved_wrap = i
        for q in range(REC - 1):
            rf[REC * i + q] = rf[REC * k + q]
        if ids.size:
            ids[i] = ids[k]
        if jv.size:
            jv[i] = jv[k]
            dv[i] = dv[k]
        i += 1
    for i in range(alive):
        ri[2 * REC * i + NXT] = i + 1 if i + 1 < alive else 0
        ri[2 * REC * i + PRV] = i - 1 if i > 0 else alive - 1
    return moved_wrap


@numba.njit(cache=True)
def _ring_jump_sum(head, rf, ri):
    """sum over the ring of |rho_k - rho_next(k)|, summed afresh."""
    total = 0.0
    k = head
    while True:
        n = ri[2 * REC * k + NXT]
        total += abs(rf[REC * k + RHO] - rf[REC * n + RHO])
        k = n
        if k == head:
            break
    return total


@numba.njit(cache=True)
def _ring_mass_and_min_length(head, t, rf, ri, fx, wrap, length):
    mass = 0.0
    shortest = np.inf
    k = head
    uk = _velocity(rf, fx, ri[2 * REC * k + PRV], k)
    while True:
        n = ri[2 * REC * k + NXT]
        un = _velocity(rf, fx, k, n)
        ell = _region_length(rf, k, n, uk, un, t, 1 if k == wrap else 0, length)
        mass += rf[REC * k + RHO] * ell
        shortest = min(shortest, ell)
        k = n
        uk = un
        if k == head:
            break
    return mass, shortest


@numba.njit(cache=True)
def _snapshot(head, alive, t, rf, ri, fx, buf_x, buf_rho, used, length):
    """Append the interface positions (in [0, length), ascending) and the densities to their right."""
    if used + alive > buf_x.size:
        cap = max(2 * buf_x.size, used + alive)
        new_x = np.empty(cap)
        new_rho = np.empty(cap)
        new_x[:used] = buf_x[:used]
        new_rho[:used] = buf_rho[:used]
        buf_x = new_x
        buf_rho = new_rho
    xs = np.empty(alive)
    rs = np.empty(alive)
    k = head
    lowest = 0
    for i in range(alive):
        x = _position(rf, k, _velocity(rf, fx, ri[2 * REC * k + PRV], k), t)
        x -= np.floor(x / length) * length
        if x >= length:  # round-off of the floor just below a multiple of length
            x = 0.0
        xs[i] = x
        rs[i] = rf[REC * k + RHO]
        if x < xs[lowest]:
            lowest = i
        k = ri[2 * REC * k + NXT]
    for i in range(alive):  # ring order, rotated to start at the leftmost interface
        j = (i + lowest) % alive
        buf_x[used + i] = xs[j]
        buf_rho[used + i] = rs[j]
    return buf_x, buf_rho, used + alive


@numba.njit(cache=True)
def run_events(rf, fx, length, times, want_snapshots, diagnostics):
    """Evolve the interface ring exactly from t = 0 through the last of ``times`` (ascending).

    ``rf``: the records of :func:`new_state`, with the initial interface positions (ascending in
    [0, length)) and region densities filled in; the run overwrites them. ``fx``: the flux, from
    :func:`flux_constants`. The run stops after the last requested time, when no
    region shrinks, or when fewer than three interfaces remain; the state then only translates, so
    later requested times are still filled in (every requested time is finite, hence below the
    'next event' time inf).

    Returns (count, sum_abs_jumps, snap_offsets, snap_x, snap_rho, t_last_event, n_removed,
    ev_t, ev_k, ev_mass, ev_min_length); the ``ev_*`` event log (one row per swallowed region:
    time, region index, total mass and shortest region just after the collision) is filled only
    with ``diagnostics``.
    """
    n = rf.size // REC
    ri = rf.view(np.int32)
    ntimes = times.size
    total_jump = 0.0
    for k in range(n):
        rf[REC * k + T] = 0.0
        ri[2 * REC * k + NXT] = k + 1 if k + 1 < n else 0
        ri[2 * REC * k + PRV] = k - 1 if k > 0 else n - 1
        total_jump += abs(rf[REC * k + RHO] - rf[REC * ((k + 1) % n) + RHO])
    wrap = n - 1

    hf = np.empty(2 * (max(n // TIER_FRACTION, 16) + 3))
    hi = hf.view(np.int64)
    size = 0
    sample = np.empty(2 * HORIZON_SAMPLES)
    t_end = times[ntimes - 1]
    horizon = -np.inf  # every live region collapsing by the horizon is in the heap
    upcoming = -np.inf  # the next horizon (the first pass only takes its sample)

    count = np.zeros(ntimes, np.int64)
    jumps = np.zeros(ntimes)
    snap_off = np.zeros(ntimes + 1, np.int64)
    buf_x = np.empty(n if want_snapshots else 0)
    buf_rho = np.empty(n if want_snapshots else 0)
    used = 0
    nlog = n if diagnostics else 0
    ev_t = np.empty(nlog)
    ev_k = np.empty(nlog, np.int64)
    ev_mass = np.empty(nlog)
    ev_min = np.empty(nlog)

    alive = n
    resum_at = n // 2
    head = 0
    span = n  # the records in use are slots 0 .. span - 1
    ids = np.arange(n if diagnostics else 0, dtype=np.int32)  # the original index of each slot
    removed = 0
    t_last = 0.0
    it = 0
    while True:
        t_next = np.inf
        k = p = s = -1
        uk = us = 0.0
        while alive >= 3:
            if size == 0:
                if horizon >= t_end:
                    break
                if alive <= span // COMPACT_BELOW:
                    wrap = _compact(rf, ri, span, alive, wrap, ids, fx[0], fx[1])
                    span = alive
                    head = 0
                hf, size, after, later = _next_tier(rf, ri, fx, head, alive, wrap, length, horizon, upcoming,
                                                    t_end, hf, sample)
                hi = hf.view(np.int64)
                horizon = max(horizon, upcoming)
                upcoming = after
                if later == 0:
                    horizon = t_end
                continue
            k = hi[_hk(0)]
            s = ri[2 * REC * k + NXT]
            if s >= 0:  # alive: is the entry its current collapse time?
                p = ri[2 * REC * k + PRV]
                uk = _velocity(rf, fx, p, k)
                us = _velocity(rf, fx, k, s)
                if _collapse_time(rf, k, s, uk, us, 1 if k == wrap else 0, length) == hf[_ht(0)]:
                    t_next = hf[_ht(0)]
                    break
            size = _heap_pop(hf, hi, size)
            if size > 0:
                _prefetch(rf, REC * hi[_hk(0)])
        while it < ntimes and times[it] < t_next:
            count[it] = alive
            jumps[it] = total_jump
            if want_snapshots:
                buf_x, buf_rho, used = _snapshot(head, alive, times[it], rf, ri, fx, buf_x, buf_rho, used, length)
            snap_off[it + 1] = used
            it += 1
        if it >= ntimes or t_next == np.inf:
            break

        size = _heap_pop(hf, hi, size)
        if size > 0:  # the next top's record is read first thing next round: start loading it
            _prefetch(rf, REC * hi[_hk(0)])
        t = t_next
        tol = t + 16.0 * _EPS * abs(t)
        nx = ri[2 * REC * s + NXT]
        un = _velocity(rf, fx, s, nx)
        up = _velocity(rf, fx, ri[2 * REC * p + PRV], p)
        first = k
        last = k
        m = 1
        if (_collapse_time(rf, s, nx, us, un, 1 if s == wrap else 0, length) <= tol
                or _collapse_time(rf, p, k, up, uk, 1 if p == wrap else 0, length) <= tol):
            # a neighbour closes at the same time: swallow the whole run of such regions
            while m < alive - 1 and _region_collapse_time(rf, ri, fx, ri[2 * REC * last + NXT], wrap, length) <= tol:
                last = ri[2 * REC * last + NXT]
                m += 1
            while m < alive - 1 and _region_collapse_time(rf, ri, fx, ri[2 * REC * first + PRV], wrap, length) <= tol:
                first = ri[2 * REC * first + PRV]
                m += 1
            p = ri[2 * REC * first + PRV]
            s = ri[2 * REC * last + NXT]
            us = _velocity(rf, fx, last, s)
            up = _velocity(rf, fx, ri[2 * REC * p + PRV], p)
            nx = ri[2 * REC * s + NXT]
            un = _velocity(rf, fx, s, nx)
        xs = _position(rf, s, us, t)
        total_jump -= abs(rf[REC * p + RHO] - rf[REC * first + RHO])
        seam = False
        r_ = first
        while True:
            after = ri[2 * REC * r_ + NXT]
            total_jump -= abs(rf[REC * r_ + RHO] - rf[REC * after + RHO])
            seam = seam or r_ == wrap
            ri[2 * REC * r_ + NXT] = -1
            if diagnostics:
                ev_t[removed] = t
                ev_k[removed] = ids[r_]
            removed += 1
            alive -= 1
            if r_ == head:
                head = s
            if r_ == last:
                break
            r_ = after
        total_jump += abs(rf[REC * p + RHO] - rf[REC * s + RHO])
        ri[2 * REC * p + NXT] = s
        ri[2 * REC * s + PRV] = p
        if seam:
            wrap = p
        rf[REC * s + X] = xs
        rf[REC * s + T] = t
        us = _velocity(rf, fx, p, s)
        te = _collapse_time(rf, p, s, up, us, 1 if p == wrap else 0, length)
        hf, size = _push_near(hf, size, te, p, min(horizon, t_end))
        if s != p:
            te = _collapse_time(rf, s, nx, us, un, 1 if s == wrap else 0, length)
            hf, size = _push_near(hf, size, te, s, min(horizon, t_end))
        hi = hf.view(np.int64)
        t_last = t
        if size > 0:  # by now the next top's record has arrived: start loading its neighbours
            nk = hi[_hk(0)]
            _prefetch(rf, REC * ri[2 * REC * nk + NXT])
            _prefetch(rf, REC * ri[2 * REC * nk + PRV])
        if alive <= resum_at:  # bound the drift of the running sum: O(N0) extra work in all
            total_jump = _ring_jump_sum(head, rf, ri)
            resum_at = alive // 2
        if diagnostics:
            mass, shortest = _ring_mass_and_min_length(head, t, rf, ri, fx, wrap, length)
            for i in range(removed - m, removed):
                ev_mass[i] = mass
                ev_min[i] = shortest

    return (count, jumps, snap_off, buf_x[:used], buf_rho[:used], t_last, removed,
            ev_t[:removed], ev_k[:removed], ev_mass[:removed], ev_min[:removed])
