"""Time integrators of the MD tube, each a compiled loop over many steps.

``verlet``: velocity Verlet. The force of Eqs. (1a)-(1b) depends on the velocity, which velocity
Verlet does not yet know at the new positions; it is evaluated at the new positions with the
velocity predicted by an Euler step, v* = v(t) + dt a(t), and then
v(t+dt) = v(t) + dt/2 [a(t) + a(x(t+dt), v*)]. As v* - v(t+dt) = O(dt^2), the step stays second
order for the damped equations (using the half-step velocity instead, as many DEM codes do, makes
the damping first order).

``gear5``: the fifth-order (six-value) Gear predictor-corrector the paper used, in Nordsieck form
r_k = dt^k/k! d^k x/dt^k, k = 0..5: a Pascal-triangle predictor, the force at the predicted position
and velocity, and the corrector r_k += c_k [dt^2/2 a - r_2^pred] with Gear's coefficients for
second-order equations whose force depends on the velocity, c = (3/20, 251/360, 1, 11/18, 1/6, 1/60)
(C. W. Gear, Numerical Initial Value Problems in Ordinary Differential Equations, 1971; Allen &
Tildesley, Computer Simulation of Liquids, 1987, appendix E: c_0 = 3/16 is for forces of the position
alone, 3/20 for forces that also depend on the velocity). c_0 is an argument of the loop
(``GEAR5_C0`` by default), so that the sensitivity study can run the other reading.

Both kernels stop at the first step where a value is not finite, an overlap exceeds
``max_overlap``, two discs may close in by more than ``max_step`` in one step or the neighbour list
overflows, and report it in ``err`` = (code, step, i, j) and ``errval`` (the overlap, or the
spread of the moves). The moves of a step (the drift, Verlet; the predicted move, Gear) are bounded
per coordinate: two discs close in by at most the diagonal of that box of moves, which must not
exceed ``max_step``. Beyond 2a a pair can cross from one side of the other to the other between
two steps with no step at an overlap, and no guard would fire (two discs at +-1e4 cm/s pass through
each other); a common motion of all discs (a free fall) moves no pair closer and is not limited.
The check adds four extrema to the loop over discs and changes no operation of the update;
they return the index of the step that failed, i.e. the number of steps
completed before it. The state left behind is for the report only (Verlet finds a non-finite value
in the pass that also starts the next step; the engine raises and discards it). The loops over discs are ``numba.prange``: a plain
``range`` in the serial build, threads in kinwave.md.parallel's build. They and the force kernels use
numba's numpy error model: a float division has no zero test in front of it (a zero divisor gives
inf or NaN, which the guard reports).
"""

from __future__ import annotations

import math

import numba

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.md.forces import P_L, accelerations_half_csr, overlaps_half_csr
from kinwave.md.neighbours import build_csr, mean_displacement, min_image, moved_too_far, owners, wrap_y

INTEGRATORS = ("verlet", "gear5")
GEAR5_C0 = 3.0 / 20.0  # Gear's c_0 for velocity-dependent forces (3/16 would be for forces of x alone)

ERR_NONFINITE, ERR_OVERLAP, ERR_NEIGHBOURS, ERR_STEP = 1, 2, 3, 4  # err[0]; 0 while all is well


@numba.njit(cache=True)
def neighbour_forces(x, v, off, idx, work_i, work_f, p, acc, worst, partner, max_overlap) -> float:
    """The forces of the half list (kinwave.md.forces.accelerations_half_csr, each pair once,
    Newton's third law, with its work arrays ``work_i``, ``work_f``); returns the largest overlap,
    and when it exceeds ``max_overlap`` fills ``worst``/``partner`` for the guard's report.
    kinwave.md.parallel compiles this and the loops below again with the chunked kernel on threads."""
    most = accelerations_half_csr(x, v, off, idx, work_i, work_f, p, acc)
    if most > max_overlap:
        overlaps_half_csr(x, off, idx, p, worst, partner)
    return most


@numba.njit(cache=True)
def forces_at(x, vpred, p, cutoff, cap, off, idx, work_i, work_f, xref, acc, worst, partner, err,
              k, max_overlap, rebuild) -> float:
    """Accelerations at (x, vpred) into ``acc``, rebuilding the neighbour list first if
    ``rebuild``; the largest overlap, or -1 (and ``err`` set) if the rebuilt list overflowed."""
    if rebuild and not refresh(x, p, cutoff, cap, off, idx, work_i[0], xref, err, k):
        return -1.0
    return neighbour_forces(x, vpred, off, idx, work_i, work_f, p, acc, worst, partner, max_overlap)


@numba.njit(cache=True)
def displacement(x, xref, i, length, mx, my) -> tuple[float, float, float]:
    """Disc i's displacement since the list was built and its squared distance from the previous
    step's mean displacement (mx, my), for :func:`kinwave.md.neighbours.moved_too_far`."""
    ddx = x[i, 0] - xref[i, 0]
    ddy = min_image(x[i, 1] - xref[i, 1], length)
    return ddx, ddy, (ddx - mx) ** 2 + (ddy - my) ** 2


@numba.njit(cache=True)
def not_finite(coords_sum) -> bool:
    """Whether a disc has a non-finite coordinate or velocity (given their sum)."""
    return not math.isfinite(coords_sum)


@numba.njit(cache=True)
def refresh(x, p, cutoff, cap, off, idx, owner, xref, err, k) -> bool:
    """Rebuild the (half) neighbour list and ``owner``, the first disc of each pair; False (and
    ``err`` set) if it overflowed."""
    most = build_csr(x, p[0], p[P_L], cutoff, cap, off, idx, xref, True)
    if most >= cap:
        err[0] = ERR_NEIGHBOURS
        err[1] = k
        err[2] = most
        err[3] = cap
        return False
    owners(off, owner)
    return True


@numba.njit(cache=True)
def guard(x, v, worst, partner, max_overlap, err, errval, k) -> bool:
    """True (and ``err``/``errval`` set) if a value is not finite or an overlap exceeds the limit.

    The step loops test each disc as they update it (a sum of its coordinates and velocities is not
    finite if one of them is not), the forces return the largest overlap and, when it exceeds the
    limit, fill ``worst``/``partner``; the loops then call this to find and report the first
    offender."""
    for i in range(x.shape[0]):
        if worst[i] > max_overlap:
            err[0] = ERR_OVERLAP
            err[1] = k
            err[2] = i
            err[3] = partner[i]
            errval[0] = worst[i]
            return True
        if not (math.isfinite(x[i, 0]) and math.isfinite(x[i, 1])
                and math.isfinite(v[i, 0]) and math.isfinite(v[i, 1])):
            err[0] = ERR_NONFINITE
            err[1] = k
            err[2] = i
            err[3] = -3
            return True
    return False


@numba.njit(cache=True)
def refuse_step(vel, max_step, lo_x, hi_x, lo_y, hi_y, err, errval, k) -> bool:
    """True (and ``err``/``errval`` set) if the box of the step's moves, [lo_x, hi_x] x [lo_y, hi_y],
    has a diagonal longer than ``max_step`` (a NaN move is left to the non-finite check). The disc
    named is the one whose velocity ``vel`` is farthest from the mean velocity."""
    spread = math.hypot(hi_x - lo_x, hi_y - lo_y)
    if not spread > max_step:
        return False
    n = vel.shape[0]
    mvx = 0.0
    mvy = 0.0
    for i in range(n):
        mvx += vel[i, 0]
        mvy += vel[i, 1]
    mvx /= n
    mvy /= n
    best = 0
    top = -1.0
    for i in range(n):
        off_mean = math.hypot(vel[i, 0] - mvx, vel[i, 1] - mvy)
        if not off_mean <= top:
            best = i
            top = off_mean
    err[0] = ERR_STEP
    err[1] = k
    err[2] = best
    err[3] = -4
    errval[0] = spread
    return True


@numba.njit(cache=True, error_model="numpy")
def verlet_steps(x, v, hist, vpred, n_steps, dt, p, cutoff, half_skin, max_overlap, max_step,
                 cap, off, idx, work_i, work_f, xref, worst, partner, err, errval) -> int:
    """``n_steps`` of velocity Verlet; ``hist[0]`` holds a(t) on entry and on exit.

    The second half-kick of a step, v += dt/2 a(t+dt), is done in the same pass over the discs as
    the first half-kick and drift of the next step (the same operations in the same order: one pass
    less over memory), and the last one after the loop; a disc found non-finite in that pass fails
    the step before."""
    acc = hist[0]
    n = x.shape[0]
    length = p[P_L]
    hdt = 0.5 * dt
    mx, my = mean_displacement(x, xref, length)
    for k in range(n_steps):
        sum_dx = 0.0
        sum_dy = 0.0
        e2 = 0.0
        lo_x = math.inf
        hi_x = -math.inf
        lo_y = math.inf
        hi_y = -math.inf
        n_bad = 0
        for i in numba.prange(n):
            if k > 0:
                for c in range(2):
                    v[i, c] += hdt * acc[i, c]
                n_bad += not_finite(x[i, 0] + x[i, 1] + v[i, 0] + v[i, 1])
            for c in range(2):
                vh = v[i, c] + hdt * acc[i, c]
                v[i, c] = vh
                x[i, c] += dt * vh
                vpred[i, c] = vh + hdt * acc[i, c]
            lo_x = min(lo_x, dt * v[i, 0])
            hi_x = max(hi_x, dt * v[i, 0])
            lo_y = min(lo_y, dt * v[i, 1])
            hi_y = max(hi_y, dt * v[i, 1])
            x[i, 1] = wrap_y(x[i, 1], length)
            ddx, ddy, e2_i = displacement(x, xref, i, length, mx, my)
            sum_dx += ddx
            sum_dy += ddy
            e2 = max(e2, e2_i)
        if n_bad > 0:
            guard(x, v, worst, partner, max_overlap, err, errval, k - 1)
            return k - 1
        if refuse_step(v, max_step, lo_x, hi_x, lo_y, hi_y, err, errval, k):  # v: the drift velocity
            return k
        rebuild, mx, my = moved_too_far(e2, mx, my, sum_dx / n, sum_dy / n, half_skin)
        most = forces_at(x, vpred, p, cutoff, cap, off, idx, work_i, work_f, xref, acc, worst,
                         partner, err, k, max_overlap, rebuild)
        if most < 0.0:
            return k
        if most > max_overlap:
            guard(x, v, worst, partner, max_overlap, err, errval, k)
            return k
    n_bad = 0
    for i in numba.prange(n):
        for c in range(2):
            v[i, c] += hdt * acc[i, c]
        n_bad += not_finite(x[i, 0] + x[i, 1] + v[i, 0] + v[i, 1])
    if n_bad > 0:
        guard(x, v, worst, partner, max_overlap, err, errval, n_steps - 1)
        return n_steps - 1
    return n_steps


@numba.njit(cache=True, error_model="numpy")
def gear5_steps(x, v, hist, vpred, acc, c0, n_steps, dt, p, cutoff, half_skin, max_overlap, max_step,
                cap, off, idx, work_i, work_f, xref, worst, partner, err, errval) -> int:
    """``n_steps`` of the six-value Gear predictor-corrector with corrector coefficient ``c0`` of
    the position; ``hist`` = (r2, r3, r4, r5)."""
    c1, c2, c3, c4, c5 = 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0
    n = x.shape[0]
    length = p[P_L]
    h2 = 0.5 * dt * dt
    mx, my = mean_displacement(x, xref, length)
    for k in range(n_steps):
        sum_dx = 0.0
        sum_dy = 0.0
        e2 = 0.0
        lo_x = math.inf
        hi_x = -math.inf
        lo_y = math.inf
        hi_y = -math.inf
        for i in numba.prange(n):
            # the predicted move r1 + ... + r5, summed as the update below sums it
            mvx = dt * v[i, 0] + hist[0, i, 0] + hist[1, i, 0] + hist[2, i, 0] + hist[3, i, 0]
            mvy = dt * v[i, 1] + hist[0, i, 1] + hist[1, i, 1] + hist[2, i, 1] + hist[3, i, 1]
            for c in range(2):
                r1 = dt * v[i, c]
                r2 = hist[0, i, c]
                r3 = hist[1, i, c]
                r4 = hist[2, i, c]
                r5 = hist[3, i, c]
                x[i, c] += r1 + r2 + r3 + r4 + r5
                vpred[i, c] = (r1 + 2.0 * r2 + 3.0 * r3 + 4.0 * r4 + 5.0 * r5) / dt
                hist[0, i, c] = r2 + 3.0 * r3 + 6.0 * r4 + 10.0 * r5
                hist[1, i, c] = r3 + 4.0 * r4 + 10.0 * r5
                hist[2, i, c] = r4 + 5.0 * r5
            x[i, 1] = wrap_y(x[i, 1], length)
            ddx, ddy, e2_i = displacement(x, xref, i, length, mx, my)
            sum_dx += ddx
            sum_dy += ddy
            e2 = max(e2, e2_i)
            lo_x = min(lo_x, mvx)
            hi_x = max(hi_x, mvx)
            lo_y = min(lo_y, mvy)
            hi_y = max(hi_y, mvy)
        if refuse_step(vpred, max_step, lo_x, hi_x, lo_y, hi_y, err, errval, k):
            return k
        rebuild, mx, my = moved_too_far(e2, mx, my, sum_dx / n, sum_dy / n, half_skin)
        most = forces_at(x, vpred, p, cutoff, cap, off, idx, work_i, work_f, xref, acc, worst,
                         partner, err, k, max_overlap, rebuild)
        if most < 0.0:
            return k
        n_bad = 0
        for i in numba.prange(n):
            for c in range(2):
                corr = h2 * acc[i, c] - hist[0, i, c]
                x[i, c] += c0 * corr
                v[i, c] = vpred[i, c] + c1 * corr / dt
                hist[0, i, c] += c2 * corr
                hist[1, i, c] += c3 * corr
                hist[2, i, c] += c4 * corr
                hist[3, i, c] += c5 * corr
            x[i, 1] = wrap_y(x[i, 1], length)
            n_bad += not_finite(x[i, 0] + x[i, 1] + v[i, 0] + v[i, 1])
        if n_bad > 0 or most > max_overlap:
            guard(x, v, worst, partner, max_overlap, err, errval, k)
            return k
    return n_steps
