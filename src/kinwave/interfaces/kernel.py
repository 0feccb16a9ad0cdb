"""The compiled event loop of the interacting-kinetic-wave model (Lee & Leibig 1994, last third).

Plain arrays only; nothing here knows of files, configs or random numbers.

State. Interface ``k`` is the left boundary of region ``k``; the ring of surviving interfaces is a
doubly linked list (``NXT``/``PRV``) over the original indices. Interface ``k`` separates region
``PRV[k]`` (left) from region ``k`` (right) and moves at the paper's interface velocity
U(1,2) = (j(rho_1) - j(rho_2)) / (rho_1 - rho_2) (the unnumbered equation after Eq. (kvel2)),
built from the flux values ``J`` at the initial densities; for densities closer than ``delta`` it
uses the mean of the derivatives ``dv``, the limit U -> j'(rho) of a contact discontinuity (exact
for the parabolic flux, whose U is linear in rho_1 + rho_2).

Positions are stored unwrapped: interface ``k`` is at ``X[k] + U[k] (t - T[k])``; region ``k`` has
length ``x(NXT[k]) - x(k) + length * WRAP[k]``; exactly one region has ``WRAP = 1``, the one that
holds the periodic seam.

Events. Region ``k`` shrinks when its left boundary is faster than its right one; its collapse time
``TCOL[k]`` (inf if it does not shrink) is pushed on a min-heap together with the region's version
``VER[k]``. Rescheduling or removing a region bumps its version, so stale heap entries are skipped
when they surface (lazy invalidation), and the heap is compacted if it ever fills up.

The contrast's numerator, sum |rho_k - rho_{k+1}|, is kept as a running sum updated at each
collision and summed afresh each time N has halved, which bounds its round-off drift.

Simultaneous collisions: a run of adjacent regions whose collapse times agree with the popped one to
within ``16 eps t`` (round-off of the time computation) is swallowed at once, and the interfaces
bounding the run merge into one, as when three interfaces meet at a point. Collisions at the same
time elsewhere on the ring are independent and are processed one after the other.

Memory layout (this is where the run time goes: every event touches a few random interfaces and
pops the heap, i.e. cache misses). The state of interface k is one 64-byte record, slots
``8k .. 8k+7`` of a float64 array ``rf``, whose last two slots are four int32 (``ri``, a view):
X, T, U, TCOL, RHO, J (float64) and NXT, PRV, VER, WRAP (int32). The heap is 4-ary (half the depth
of a binary heap), each node a (time, key) pair side by side in ``hf``/``hi`` (a float64 array and
its int64 view); a key packs region and version, (VER << 32) | k. Software prefetches (LLVM
``llvm.prefetch``, a hint with no effect on results) start loading the heap's grandchildren during a
sift-down and the records the next steps will read. Indices are int32: N0 < 2^31.
"""

from __future__ import annotations

import llvmlite.ir as ir
import numba
import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)

_EPS = np.finfo(np.float64).eps

# float64 slots of an interface record, and int32 slots (indices into the int32 view)
X, T, U, TCOL, RHO, J = 0, 1, 2, 3, 4, 5
NXT, PRV, VER, WRAP = 12, 13, 14, 15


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


@numba.njit(cache=True, inline="always")
def _interface_velocity(rf, ri, dv, k, delta):
    """Velocity of interface k, U(a, b) = (j(a) - j(b)) / (a - b) for the densities a (left) and
    b (right) on its sides; the mean of j'(a), j'(b) when |a - b| <= delta (``dv`` is read only
    then: it lives outside the records)."""
    p = ri[16 * k + PRV]
    a = rf[8 * p + RHO]
    b = rf[8 * k + RHO]
    if abs(a - b) > delta:
        return (rf[8 * p + J] - rf[8 * k + J]) / (a - b)
    return 0.5 * (dv[p] + dv[k])


@numba.njit(cache=True, inline="always")
def _position(rf, k, t):
    return rf[8 * k + X] + rf[8 * k + U] * (t - rf[8 * k + T])


@numba.njit(cache=True, inline="always")
def _region_length(rf, ri, k, t, length):
    return _position(rf, ri[16 * k + NXT], t) - _position(rf, k, t) + length * ri[16 * k + WRAP]


@numba.njit(cache=True, inline="always")
def _key(k, v):
    return (np.int64(v) << 32) | np.int64(k)


@numba.njit(cache=True, inline="always")
def _key_region(key):
    return key & 0xFFFFFFFF


# Heap node i lives in slots 2 (i + 3) (time, float64) and 2 (i + 3) + 1 (key, int64 view): with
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
def _is_current(hi, i, ri):
    key = hi[_hk(i)]
    return (key >> 32) == ri[16 * _key_region(key) + VER]


@numba.njit(cache=True, inline="always")
def _heap_set(hf, hi, i, t, key):
    hf[_ht(i)] = t
    hi[_hk(i)] = key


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
def _heap_compact(hf, hi, size, ri):
    """Drop stale entries and re-heapify; returns the new size (at most the number of regions)."""
    m = 0
    for i in range(size):
        if _is_current(hi, i, ri):
            _heap_set(hf, hi, m, hf[_ht(i)], hi[_hk(i)])
            m += 1
    for i in range((m - 2) // 4, -1, -1):
        _sift_down(hf, hi, m, i)
    return m


@numba.njit(cache=True)
def _schedule(k, t, rf, ri, length, hf, hi, size, t_end):
    """(Re)compute region k's collapse time at time t (new version); push it if the region shrinks
    and collapses by ``t_end`` (later events are never popped)."""
    ri[16 * k + VER] += 1
    n = ri[16 * k + NXT]
    closing = rf[8 * k + U] - rf[8 * n + U]
    if closing > 0.0 and n != k:
        te = t + max(_region_length(rf, ri, k, t, length), 0.0) / closing
        rf[8 * k + TCOL] = te
        if te > t_end:
            return size
        if size == _heap_capacity(hf):
            size = _heap_compact(hf, hi, size, ri)
        size = _heap_push(hf, hi, size, te, _key(k, ri[16 * k + VER]))
    else:
        rf[8 * k + TCOL] = np.inf
    return size


@numba.njit(cache=True)
def _ring_jump_sum(head, rf, ri):
    """sum over the ring of |rho_k - rho_next(k)|, summed afresh."""
    total = 0.0
    k = head
    while True:
        n = ri[16 * k + NXT]
        total += abs(rf[8 * k + RHO] - rf[8 * n + RHO])
        k = n
        if k == head:
            break
    return total


@numba.njit(cache=True)
def _ring_mass_and_min_length(head, t, rf, ri, length):
    mass = 0.0
    shortest = np.inf
    k = head
    while True:
        ell = _region_length(rf, ri, k, t, length)
        mass += rf[8 * k + RHO] * ell
        shortest = min(shortest, ell)
        k = ri[16 * k + NXT]
        if k == head:
            break
    return mass, shortest


@numba.njit(cache=True)
def _snapshot(head, alive, t, rf, ri, length, buf_x, buf_rho, used):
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
        x = _position(rf, k, t)
        x -= np.floor(x / length) * length
        if x >= length:  # round-off of the floor just below a multiple of length
            x = 0.0
        xs[i] = x
        rs[i] = rf[8 * k + RHO]
        if x < xs[lowest]:
            lowest = i
        k = ri[16 * k + NXT]
    for i in range(alive):  # ring order, rotated to start at the leftmost interface
        j = (i + lowest) % alive
        buf_x[used + i] = xs[j]
        buf_rho[used + i] = rs[j]
    return buf_x, buf_rho, used + alive


@numba.njit(cache=True)
def run_events(x0, rho, jv, dv, length, delta, times, want_snapshots, diagnostics):
    """Evolve the interface ring exactly from t = 0 through the last of ``times`` (ascending).

    ``x0``: initial interface positions, ascending in [0, length); ``rho``, ``jv``, ``dv``: density
    of each region and j, j' there. The run stops after the last requested time, when no region
    shrinks, or when fewer than three interfaces remain; the state then only translates, so later
    requested times are still filled in (every requested time is finite, hence below the 'next
    event' time inf).

    Returns (count, sum_abs_jumps, snap_offsets, snap_x, snap_rho, t_last_event, n_removed,
    ev_t, ev_k, ev_mass, ev_min_length); the ``ev_*`` event log (one row per swallowed region:
    time, region index, total mass and shortest region just after the collision) is filled only
    with ``diagnostics``.
    """
    n = x0.size
    ntimes = times.size
    rf = np.empty(8 * n)
    ri = rf.view(np.int32)
    total_jump = 0.0
    for k in range(n):
        rf[8 * k + X] = x0[k]
        rf[8 * k + T] = 0.0
        ri[16 * k + VER] = 0
        ri[16 * k + WRAP] = 0
        rf[8 * k + RHO] = rho[k]
        rf[8 * k + J] = jv[k]
        rf[8 * k + TCOL] = np.inf
        ri[16 * k + NXT] = k + 1 if k + 1 < n else 0
        ri[16 * k + PRV] = k - 1 if k > 0 else n - 1
        total_jump += abs(rho[k] - rho[(k + 1) % n])
    ri[16 * (n - 1) + WRAP] = 1
    for k in range(n):
        rf[8 * k + U] = _interface_velocity(rf, ri, dv, k, delta)

    hf = np.empty(2 * (2 * n + 8 + 3))  # room for 2 n + 8 nodes; compacted when full
    hi = hf.view(np.int64)
    size = 0
    t_end = times[ntimes - 1]
    for k in range(n):
        size = _schedule(k, 0.0, rf, ri, length, hf, hi, size, t_end)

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
    removed = 0
    t_last = 0.0
    it = 0
    while True:
        t_next = np.inf
        while size > 0:
            if not _is_current(hi, 0, ri):
                size = _heap_pop(hf, hi, size)
                if size > 0:
                    _prefetch(rf, 8 * _key_region(hi[_hk(0)]))
                continue
            t_next = hf[_ht(0)]
            break
        if alive < 3:
            t_next = np.inf
        while it < ntimes and times[it] < t_next:
            count[it] = alive
            jumps[it] = total_jump
            if want_snapshots:
                buf_x, buf_rho, used = _snapshot(head, alive, times[it], rf, ri, length, buf_x, buf_rho, used)
            snap_off[it + 1] = used
            it += 1
        if it >= ntimes or t_next == np.inf:
            break

        k = _key_region(hi[_hk(0)])
        size = _heap_pop(hf, hi, size)
        if size > 0:  # the next top's record is read first thing next round: start loading it
            _prefetch(rf, 8 * _key_region(hi[_hk(0)]))
        t = t_next
        tol = t + 16.0 * _EPS * abs(t)
        first = k
        last = k
        m = 1
        while m < alive - 1 and rf[8 * ri[16 * last + NXT] + TCOL] <= tol:
            last = ri[16 * last + NXT]
            m += 1
        while m < alive - 1 and rf[8 * ri[16 * first + PRV] + TCOL] <= tol:
            first = ri[16 * first + PRV]
            m += 1
        p = ri[16 * first + PRV]
        s = ri[16 * last + NXT]
        _prefetch(rf, 8 * ri[16 * s + NXT])  # read when s is rescheduled, after the relinking
        xs = _position(rf, s, t)
        total_jump -= abs(rf[8 * p + RHO] - rf[8 * first + RHO])
        wsum = 0
        r = first
        while True:
            after = ri[16 * r + NXT]
            total_jump -= abs(rf[8 * r + RHO] - rf[8 * after + RHO])
            wsum += ri[16 * r + WRAP]
            ri[16 * r + VER] += 1
            rf[8 * r + TCOL] = np.inf
            if diagnostics:
                ev_t[removed] = t
                ev_k[removed] = r
            removed += 1
            alive -= 1
            if r == head:
                head = s
            if r == last:
                break
            r = after
        total_jump += abs(rf[8 * p + RHO] - rf[8 * s + RHO])
        ri[16 * p + NXT] = s
        ri[16 * s + PRV] = p
        ri[16 * p + WRAP] += wsum
        rf[8 * s + X] = xs
        rf[8 * s + T] = t
        rf[8 * s + U] = _interface_velocity(rf, ri, dv, s, delta)
        size = _schedule(p, t, rf, ri, length, hf, hi, size, t_end)
        if s != p:
            size = _schedule(s, t, rf, ri, length, hf, hi, size, t_end)
        t_last = t
        if size > 0:  # by now the next top's record has arrived: start loading its neighbours
            nk = _key_region(hi[_hk(0)])
            _prefetch(rf, 8 * ri[16 * nk + NXT])
            _prefetch(rf, 8 * ri[16 * nk + PRV])
        if alive <= resum_at:  # bound the drift of the running sum: O(N0) extra work in all
            total_jump = _ring_jump_sum(head, rf, ri)
            resum_at = alive // 2
        if diagnostics:
            mass, shortest = _ring_mass_and_min_length(head, t, rf, ri, length)
            for i in range(removed - m, removed):
                ev_mass[i] = mass
                ev_min[i] = shortest

    return (count, jumps, snap_off, buf_x[:used], buf_rho[:used], t_last, removed,
            ev_t[:removed], ev_k[:removed], ev_mass[:removed], ev_min[:removed])
