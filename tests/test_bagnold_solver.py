"""Finite-volume solver: steady uniform state, conservation, dispersion relation, convergence order, p -> p_max."""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.continuum.closure import bagnold_closure, uniform_velocity
from kinwave.continuum.solver import SolverStopped, integrate, kinetic_mode_initial_state, measured_omega, rhs
from kinwave.continuum.stability import TubeModel, dispersion_relation

G, W, D, L = 981.0, 1.0, 0.2, 15.0
MODEL = TubeModel(bagnold_closure(0.03, 0.88, 0.32), G, W, D)


def kinetic_run(p0, n, t_end=0.2, amplitude=1e-6, model=MODEL):
    k = 2 * np.pi / L
    w = complex(dispersion_relation(model, p0, np.array([k]))[0][0])
    p, q = kinetic_mode_initial_state(model, p0, n, L, amplitude, w)
    run = integrate(model, p, q, L, np.linspace(0.0, t_end, 21))
    return run, w, k


def test_uniform_state_is_a_discrete_steady_state():
    p0 = 0.4
    q0 = p0 * float(uniform_velocity(p0, MODEL.closure, G, W))
    for lim in ("none", "mc"):
        dp, dq = rhs(MODEL, np.full(32, p0), np.full(32, q0), L / 32, lim)
        # gravity and friction cancel to round-off: each is ~ g p0 ~ 400 in these units
        assert np.abs(dp).max() < 1e-12 and np.abs(dq).max() < 1e-11 * G * p0


def test_mass_is_conserved_in_a_nonlinear_run():
    n = 64
    x = (np.arange(n) + 0.5) * L / n
    p = 0.4 + 0.05 * np.sin(2 * np.pi * x / L)
    q = p * float(uniform_velocity(0.4, MODEL.closure, G, W))
    run = integrate(MODEL, p, q, L, np.array([0.05, 0.1]), limiter="mc")
    # conservative flux differences: the total changes only by round-off (~1e-16 per step and cell)
    assert run.p.sum(axis=1) == pytest.approx(np.full(2, p.sum()), rel=1e-12)


@pytest.mark.parametrize("rho0", [2.0, 15.0])
def test_measured_phase_speed_and_growth_rate_match_dispersion_relation(rho0):
    """rho0 = 2 lies in the Whitham-stable range (decaying mode), 15 in the unstable band (growing mode)."""
    p0 = rho0 * np.pi * 0.01
    run, w, k = kinetic_run(p0, 128)
    wm = measured_omega(run, 0.1)
    # truncation error at N = 128 (k dx = 0.05) measured ~ 2e-4 relative in the convergence study; 3e-3 bound
    # leaves room for the O((k dx)^2) coefficient varying with rho0
    assert abs(wm - w) / abs(w) < 3e-3, (wm, w)
    assert np.sign(wm.imag) == np.sign(w.imag)


def test_error_falls_at_second_order_under_refinement():
    p0 = 0.47
    errs_phase, errs = [], []
    for n in (32, 64, 128):
        run, w, k = kinetic_run(p0, n)
        wm = measured_omega(run, 0.1)
        errs_phase.append(abs(wm.real - w.real) / k)
        errs.append(abs(wm - w) / abs(w))
    order_phase = np.log2(np.array(errs_phase[:-1]) / np.array(errs_phase[1:]))
    # phase-speed error is in its asymptotic regime already (measured orders 1.97-2.0)
    assert np.all((order_phase > 1.8) & (order_phase < 2.2)), order_phase
    # the growth-rate error changes sign between N=64 and 128 (competing O(dx^2) space and time terms),
    # so the total error is only required to fall at least like N^-1.5 over the factor 4 in N
    assert errs[-1] < errs[0] * 4.0**-1.5, errs


def test_near_p_max_time_step_control_handles_diverging_friction():
    """A strong compressive impulse at p0 = 0.86 (p_max = 0.88): friction ~ (p_max - p)^-2 stops the inflow
    into dense cells; dt shrinks with the relaxation time and the state stays finite and below p_max."""
    n = 32
    x = (np.arange(n) + 0.5) * L / n
    p = np.full(n, 0.86)
    q = p * float(uniform_velocity(0.86, MODEL.closure, G, W)) + 1000.0 * np.sin(2 * np.pi * x / L)
    run = integrate(MODEL, p, q, L, np.array([0.01, 0.03]))
    dt_start = 0.4 * (L / n) / 1000.0  # CFL step for speeds ~ the impulse velocity
    assert run.dt_min < 1e-2 * dt_start  # the time step did shrink
    assert np.all(np.isfinite(run.p)) and np.all(np.isfinite(run.q))
    assert run.p.min() > 0.0 and run.p.max() < MODEL.closure.p_max
    assert run.p.max() > 0.87  # the impulse really drove cells towards p_max


def test_reconstruction_beyond_p_max_stops_with_clear_message():
    """Unlimited slopes overshoot p_max next to a near-jammed cell: the run must stop, not continue."""
    p = np.full(16, 0.86)
    p[5], p[6] = 0.87, 0.879  # central slope in cell 6 puts its left interface value at 0.8815 > 0.88
    q = p * float(uniform_velocity(0.86, MODEL.closure, G, W))
    with pytest.raises(SolverStopped, match="reconstruction.*p_max=0.88"):
        integrate(MODEL, p, q, L, np.array([0.01]), limiter="none")
    run = integrate(MODEL, p, q, L, np.array([0.01]), limiter="mc")  # the limited scheme does not overshoot
    assert run.p.max() < MODEL.closure.p_max


def test_initial_state_beyond_p_max_and_dt_floor_are_reported():
    n = 16
    p = np.full(n, 0.9)  # > p_max = 0.88
    with pytest.raises(SolverStopped, match="initial state"):
        integrate(MODEL, p, -10 * p, L, np.array([0.1]))
    p = np.full(n, 0.87)
    q = p * float(uniform_velocity(0.87, MODEL.closure, G, W))
    with pytest.raises(SolverStopped, match="dt_min"):
        integrate(MODEL, p, q, L, np.array([0.1]), dt_min=1.0)


def test_bad_solver_parameters():
    p = np.full(16, 0.4)
    q = -10 * p
    for kw, msg in ((dict(cfl=0.9), "cfl"), (dict(source_cfl=0.0), "source_cfl"), (dict(limiter="foo"), "limiter")):
        with pytest.raises(ValueError, match=msg):
            integrate(MODEL, p, q, L, np.array([0.01]), **kw)
    with pytest.raises(ValueError, match="t_out"):
        integrate(MODEL, p, q, L, np.array([0.2, 0.1]))
    with pytest.raises(ValueError, match="amplitude"):
        kinetic_mode_initial_state(MODEL, 0.4, 16, L, 0.5, 1.0 + 1.0j)
