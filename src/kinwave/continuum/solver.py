"""Conservative finite-volume solver of the nonlinear 1D tube equations, Eqs. (4a), (4b), (5).

Conserved variables (p, q = p v) on N periodic cells of width dx (equations in
:mod:`kinwave.continuum.stability`). Scheme:

- space: MUSCL linear reconstruction of (p, q) with central slopes (``limiter="none"``, second order
  for smooth solutions, used for the convergence study) or monotonised-central slopes (``"mc"``, for
  steep nonlinear waves), Rusanov (local Lax-Friedrichs) interface flux with the largest |dynamic
  wave speed| of the two interface states, source at the cell centre (midpoint rule);
- time: SSP-RK2 (Heun), second order;
- time step: dt = min(cfl * dx / max|lam|, source_cfl * min tau) with tau = p W / (2 f_xy |v|) the
  local friction relaxation time (1/|dS2/dq|). cfl <= 0.5 is the stability bound of MUSCL + SSP-RK2
  for advection; source_cfl <= 1 keeps the explicit friction relaxation well resolved.

As p -> p_max the friction f_xy diverges and tau -> 0, so dt shrinks automatically; the solver stops
with :class:`SolverStopped` (never returns non-finite or out-of-range states) when a state leaves
(0, p_max), a value is not finite, or dt falls below ``dt_min``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinwave.continuum.closure import FloatArray, uniform_velocity
from kinwave.continuum.stability import TubeModel

LIMITERS = ("none", "mc")


class SolverStopped(RuntimeError):
    """The finite-volume run cannot continue (state out of the model's range or dt too small)."""


@dataclass
class Run:
    """Result of :func:`integrate`: cell averages at the requested output times."""

    times: FloatArray
    p: FloatArray  # (n_out, N)
    q: FloatArray  # (n_out, N)
    n_steps: int
    dt_min: float


def _check_state(model: TubeModel, p: FloatArray, q: FloatArray, where: str) -> None:
    bad = ~np.isfinite(p) | ~np.isfinite(q) | (p <= 0.0) | (p >= model.closure.p_max)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise SolverStopped(
            f"{where}: packing fraction p={p[i]!r} (q={q[i]!r}) at cell {i} left the model's range "
            f"(0, p_max={model.closure.p_max}) or is not finite; the Bagnold closure is undefined there"
        )


def _slopes(u: FloatArray, limiter: str) -> FloatArray:
    fwd, bwd = np.roll(u, -1) - u, u - np.roll(u, 1)
    central = 0.5 * (fwd + bwd)
    if limiter == "none":
        return central
    mc = np.minimum(np.abs(central), 2.0 * np.minimum(np.abs(fwd), np.abs(bwd)))
    return np.where(fwd * bwd > 0.0, np.sign(central) * mc, 0.0)


def physical_flux(model: TubeModel, p: FloatArray, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """F(U) = (q, q^2/p + c(p) q^2/p^2)."""
    v = q / p
    return q, p * v**2 + model.pressure_coefficient(p) * v**2


def source(model: TubeModel, p: FloatArray, q: FloatArray) -> FloatArray:
    """S2 = -p g - sign(v) f_xy(p) v^2 / W: gravity and Bagnold wall friction (Eq. (5))."""
    v = q / p
    return -p * model.g - model.closure.f_xy(p) * v * np.abs(v) / model.W


def max_wave_speed(model: TubeModel, p: FloatArray, q: FloatArray) -> FloatArray:
    """max |lam_+-| of the flux Jacobian at each state."""
    v = q / p
    c, dc = model.pressure_coefficient(p), model.dpressure_coefficient(p)
    return np.abs(v) * (np.abs(1.0 + c / p) + np.sqrt(np.maximum(dc + (c / p) ** 2, 0.0)))


def rhs(model: TubeModel, p: FloatArray, q: FloatArray, dx: float, limiter: str = "none") -> tuple[FloatArray, FloatArray]:
    """Semi-discrete right-hand side dU/dt of the finite-volume scheme (periodic)."""
    if limiter not in LIMITERS:
        raise ValueError(f"limiter must be one of {LIMITERS}, got {limiter!r}")
    sp, sq = _slopes(p, limiter), _slopes(q, limiter)
    pl, ql = p + 0.5 * sp, q + 0.5 * sq  # left state at interface i+1/2
    pr, qr = np.roll(p - 0.5 * sp, -1), np.roll(q - 0.5 * sq, -1)  # right state at i+1/2
    _check_state(model, np.concatenate([pl, pr]), np.concatenate([ql, qr]), "reconstruction")
    f1l, f2l = physical_flux(model, pl, ql)
    f1r, f2r = physical_flux(model, pr, qr)
    alpha = np.maximum(max_wave_speed(model, pl, ql), max_wave_speed(model, pr, qr))
    h1 = 0.5 * (f1l + f1r) - 0.5 * alpha * (pr - pl)
    h2 = 0.5 * (f2l + f2r) - 0.5 * alpha * (qr - ql)
    dp = -(h1 - np.roll(h1, 1)) / dx
    dq = -(h2 - np.roll(h2, 1)) / dx + source(model, p, q)
    return dp, dq


def stable_time_step(model: TubeModel, p: FloatArray, q: FloatArray, dx: float, cfl: float, source_cfl: float) -> float:
    """dt = min(cfl dx / max|lam|, source_cfl * min(p W / (2 f_xy |v|)))."""
    v = np.abs(q / p)
    dt_adv = cfl * dx / float(np.max(max_wave_speed(model, p, q)))
    tau = p * model.W / (2.0 * model.closure.f_xy(p) * np.maximum(v, 1e-300))
    return min(dt_adv, source_cfl * float(np.min(tau)))


def integrate(
    model: TubeModel,
    p_init: FloatArray,
    q_init: FloatArray,
    length: float,
    t_out: FloatArray,
    *,
    cfl: float = 0.4,
    source_cfl: float = 0.5,
    limiter: str = "none",
    dt_min: float = 1e-9,
) -> Run:
    """Advance the cell averages from t = 0 to each time in ``t_out`` (SSP-RK2, adaptive dt).

    Raises ValueError for bad parameters and :class:`SolverStopped` if the run breaks down.
    """
    p, q = np.array(p_init, dtype=float), np.array(q_init, dtype=float)
    t_out = np.asarray(t_out, dtype=float)
    if p.ndim != 1 or p.shape != q.shape or p.size < 4:
        raise ValueError(f"p_init and q_init must be 1D arrays of equal length >= 4; got {p.shape}, {q.shape}")
    if not 0.0 < cfl <= 0.5:
        raise ValueError(f"cfl must lie in (0, 0.5], got {cfl}")
    if not 0.0 < source_cfl <= 1.0:
        raise ValueError(f"source_cfl must lie in (0, 1], got {source_cfl}")
    if not length > 0.0:
        raise ValueError(f"length must be > 0, got {length}")
    if t_out.ndim != 1 or t_out.size == 0 or np.any(t_out < 0.0) or np.any(np.diff(t_out) <= 0.0):
        raise ValueError("t_out must be a non-empty increasing 1D array of times >= 0")
    _check_state(model, p, q, "initial state")
    dx = length / p.size
    out_p, out_q = np.empty((t_out.size, p.size)), np.empty((t_out.size, p.size))
    t, n_steps, smallest = 0.0, 0, np.inf
    for j, t_target in enumerate(t_out):
        while t < t_target:
            dt = stable_time_step(model, p, q, dx, cfl, source_cfl)
            if not dt >= dt_min:
                raise SolverStopped(
                    f"time step {dt!r} s fell below dt_min={dt_min} s at t={t:.6g} s "
                    f"(max p = {p.max():.6g}, p_max = {model.closure.p_max}): friction diverging near p_max"
                )
            dt = min(dt, t_target - t)
            k1p, k1q = rhs(model, p, q, dx, limiter)
            p1, q1 = p + dt * k1p, q + dt * k1q
            _check_state(model, p1, q1, f"RK stage at t={t:.6g} s")
            k2p, k2q = rhs(model, p1, q1, dx, limiter)
            p = 0.5 * (p + p1 + dt * k2p)
            q = 0.5 * (q + q1 + dt * k2q)
            _check_state(model, p, q, f"step at t={t + dt:.6g} s")
            t += dt
            n_steps += 1
            smallest = min(smallest, dt)
        out_p[j], out_q[j] = p, q
    return Run(times=t_out, p=out_p, q=out_q, n_steps=n_steps, dt_min=float(smallest))


def kinetic_mode_initial_state(
    model: TubeModel, p0: float, n_cells: int, length: float, amplitude: float, omega: complex
) -> tuple[FloatArray, FloatArray]:
    """Cell averages of the uniform state plus amplitude * Re[(1, w/k) exp(i k x)], k = 2 pi / length.

    (1, w/k) is the eigenvector of the linearised equations for the root ``omega`` (mass equation:
    -i w p' + i k q' = 0); cell averages of exp(ikx) carry the factor sinc(k dx / 2).
    """
    if not 0.0 < amplitude < 0.1 * p0:
        raise ValueError(f"amplitude must lie in (0, 0.1 p0); got {amplitude}")
    k = 2.0 * np.pi / length
    dx = length / n_cells
    x = (np.arange(n_cells) + 0.5) * dx
    avg = np.exp(1j * k * x) * np.sinc(k * dx / (2.0 * np.pi))
    q0 = p0 * float(uniform_velocity(p0, model.closure, model.g, model.W))
    return p0 + amplitude * np.real(avg), q0 + amplitude * np.real(omega / k * avg)


def measured_omega(run: Run, t_fit_from: float) -> complex:
    """w of the first Fourier mode of p from a least-squares line through log of its complex amplitude.

    The mode amplitude a(t) ~ exp(-i w t): Im w = d ln|a|/dt, Re w = -d arg(a)/dt (phase unwrapped).
    """
    n = run.p.shape[1]
    a = np.fft.fft(run.p - run.p.mean(axis=1, keepdims=True), axis=1)[:, 1] / n
    sel = run.times >= t_fit_from
    if np.count_nonzero(sel) < 3:
        raise ValueError("need at least 3 output times at or after t_fit_from")
    t = run.times[sel]
    growth = np.polyfit(t, np.log(np.abs(a[sel])), 1)[0]
    phase = np.polyfit(t, np.unwrap(np.angle(a[sel])), 1)[0]
    return complex(-phase, growth)
