"""The MD engine against closed forms: Hertz contacts, restitution, free fall, momentum, order."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import beta

from kinwave import md
from kinwave.md import collision, forces
from kinwave.md.engine import _workspace

UNDAMPED = dataclasses.replace(md.Grains(), gamma_n=0.0, gamma_s=0.0)


def test_hertz_constant_from_its_integral() -> None:
    # t_c = 2 (delta_max/v) int_0^1 (1 - u^{5/2})^{-1/2} du with delta_max = (5 m_e v^2/(4 k))^{2/5};
    # the integral is (2/5) B(2/5, 1/2). The issue quotes 3.21807 to 6 digits.
    integral = 0.4 * beta(0.4, 0.5)
    assert 2 * integral == pytest.approx(2.94328, abs=1e-5)  # 2.94 (5 m_e/(4k))^{2/5} form
    assert 2 * integral * 1.25**0.4 == pytest.approx(3.21807, abs=5e-6)
    assert collision.HERTZ_CONSTANT == pytest.approx(3.21807, abs=5e-6)


@pytest.mark.parametrize("wall", [False, True], ids=["disc-disc", "disc-wall"])
@pytest.mark.parametrize("speed", [10.0, 100.0])
def test_undamped_contact_time_and_energy_recovery(wall: bool, speed: float) -> None:
    t_c = collision.hertz_contact_time(UNDAMPED, speed, wall)
    coarse = collision.head_on(UNDAMPED, speed, wall=wall, dt=t_c / 200)
    fine = collision.head_on(UNDAMPED, speed, wall=wall, dt=t_c / 400)
    # Velocity Verlet is second order: halving dt cuts the contact-time error about 4x
    # (measured 4.0); 3x leaves room for the step-phase of the crossing interpolation.
    err_coarse, err_fine = abs(coarse.duration / t_c - 1), abs(fine.duration / t_c - 1)
    assert err_fine < err_coarse / 3
    # Measured 3.2e-6 at t_c/400; the O(dt^2) truncation estimate (t_c/400)^2/t_c^2 x 0.5 ~ 3e-6.
    assert err_fine < 1e-5
    # Without damping the rebound speed equals the impact speed up to the integrator's
    # truncation error (measured |1 - e| = 2.3e-9 at t_c/400, falling faster than dt^2).
    assert abs(1 - fine.restitution) < 1e-7
    assert abs(1 - fine.restitution) < abs(1 - coarse.restitution)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
@pytest.mark.parametrize("wall", [False, True], ids=["disc-disc", "disc-wall"])
@pytest.mark.parametrize("speed", [10.0, 200.0])
def test_damped_restitution_against_the_contact_ode(integrator: str, wall: bool, speed: float) -> None:
    grains = md.Grains()
    ode = collision.contact_ode(grains, speed, wall, rtol=1e-12)
    dt = collision.hertz_contact_time(grains, speed, wall) / 1000
    eng = collision.head_on(grains, speed, wall=wall, dt=dt, integrator=integrator)
    # The damping term of Eq. (1a) switches on and off with the contact, a jump of
    # gamma_n m_e v that falls somewhere inside a step at onset and at parting: each costs at most
    # gamma_n dt in e (first order in dt, whatever the integrator), hence 2 gamma_n dt.
    assert eng.restitution == pytest.approx(ode.restitution, abs=2 * grains.gamma_n * dt)
    assert eng.duration == pytest.approx(ode.duration, abs=2 * dt)
    assert 0.5 < ode.restitution < 0.85  # restitution of a dissipative granular contact at this flow's impact speeds


def test_contact_ode_without_damping_is_hertz() -> None:
    for wall in (False, True):
        c = collision.contact_ode(UNDAMPED, 50.0, wall)
        assert c.duration == pytest.approx(collision.hertz_contact_time(UNDAMPED, 50.0, wall), rel=1e-8)
        assert c.restitution == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_free_fall(integrator: str) -> None:
    tube = md.Tube(width=1.0, length=100.0)
    state = md.State(np.array([[0.5, 90.0]]), np.array([[1.0, 20.0]]))
    dt, n = 5e-5, 4000
    traj = md.run(state, tube, md.Grains(), dt=dt, n_steps=n, integrator=integrator, sample_every=400)
    t = traj.times
    # Both integrators are exact for a constant force; what is left is round-off of ~4000 steps.
    np.testing.assert_allclose(traj.positions[:, 0, 1], 90.0 + 20.0 * t - 0.5 * 981.0 * t**2,
                               rtol=0, atol=1e-10)
    np.testing.assert_allclose(traj.velocities[:, 0, 1], 20.0 - 981.0 * t, rtol=0, atol=1e-10)
    # x: the disc drifts at 1 cm/s from 0.4 cm off the wall contact, so stays clear for 0.2 s.
    np.testing.assert_allclose(traj.positions[:, 0, 0], 0.5 + 1.0 * t, rtol=0, atol=1e-12)


def _cluster(seed: int) -> tuple[md.Tube, md.State]:
    """A squeezed 4x4 block of discs (overlaps 0.01 cm) in the middle of a wide tube."""
    rng = np.random.default_rng(seed)
    tube = md.Tube(width=6.0, length=6.0, gravity=0.0)
    g = np.arange(4) * 0.19
    pos = np.array([(2.7 + x, 2.7 + y) for y in g for x in g]) + rng.uniform(-0.002, 0.002, (16, 2))
    vel = rng.normal(0.0, 10.0, pos.shape)
    return tube, md.State(pos, vel)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pair_forces_conserve_momentum(integrator: str, seed: int) -> None:
    tube, state = _cluster(seed)
    grains = md.Grains()
    traj = md.run(state, tube, grains, dt=5e-6, n_steps=4000, integrator=integrator, sample_every=400)
    assert np.all((traj.positions[..., 0] > 2 * grains.radius)
                  & (traj.positions[..., 0] < tube.width - 2 * grains.radius))  # no wall touched
    p0 = state.velocities.sum(axis=0)
    p = traj.velocities.sum(axis=1)
    # Pair forces are exact negatives of each other; what is left is the round-off of summing
    # 16 accelerations of up to ~1e6 cm/s^2 over 4000 steps of 5e-6 s: ~1e-16 x 1e6 x 5e-6 x 16 x
    # sqrt(4000) ~ 1e-13 cm/s (and the cluster really interacts: speeds change by ~10 cm/s).
    np.testing.assert_allclose(p, np.broadcast_to(p0, p.shape), rtol=0, atol=1e-10)
    assert np.abs(traj.final.velocities - state.velocities).max() > 1.0


def _squeezed_lattice(gamma: float) -> tuple[md.Tube, md.Grains, md.State]:
    """5x5 discs in a tube 2 % narrower and shorter than touching: every contact stays closed,
    so the dynamics is smooth (the Hertz force is analytic for delta > 0)."""
    s = 0.198
    tube = md.Tube(width=5 * s, length=5 * s, gravity=0.0)
    grains = dataclasses.replace(md.Grains(), gamma_n=gamma, gamma_s=gamma)
    xs = 0.5 * s + s * np.arange(5)
    pos = np.array([(x, y) for y in xs for x in xs])
    vel = np.random.default_rng(1).normal(0.0, 0.2, pos.shape)
    return tube, grains, md.State(pos, vel - vel.mean(axis=0))


def _energy(tube: md.Tube, grains: md.Grains, pos: np.ndarray, vel: np.ndarray) -> float:
    return (forces.elastic_energy(pos, tube.width, tube.length, grains.radius, grains.k_n)
            + forces.kinetic_energy(vel, grains.mass))


def _orders(errors: list[float]) -> np.ndarray:
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


@pytest.mark.parametrize("integrator,order", [("verlet", 2.0), ("gear5", 5.0)])
def test_convergence_order_under_dt_halving(integrator: str, order: float) -> None:
    duration = 0.01  # ~3 periods of the lattice's fastest modes
    steps = [100, 200, 400]
    energy_err, traj_err = [], []
    for gamma in (0.0, 500.0):
        tube, grains, state = _squeezed_lattice(gamma)
        ref = md.run(state, tube, grains, dt=duration / 3200, n_steps=3200, integrator="gear5",
                     sample_every=3200).final
        e0 = _energy(tube, grains, state.positions, state.velocities)
        errs = []
        for n in steps:
            traj = md.run(state, tube, grains, dt=duration / n, n_steps=n, integrator=integrator,
                          sample_every=n // 20)
            errs.append(np.abs(traj.final.positions - ref.positions).max())
            if gamma == 0.0:
                e = [_energy(tube, grains, p, v) for p, v in zip(traj.positions, traj.velocities)]
                energy_err.append(np.max(np.abs(np.array(e) - e0)) / e0)
        traj_err.append(errs)
    # Measured trajectory orders: Verlet 2.00-2.05, Gear 5.2-6.2 (14 for the first, pre-asymptotic
    # halving with damping); energy (gamma = 0): Verlet 1.98-1.99, Gear 6.1-6.6. Allow 0.3 below
    # the nominal order for Verlet and 1 below for Gear, whose ratios scatter more.
    slack = 0.3 if integrator == "verlet" else 1.0
    for errs in traj_err:
        assert np.all(_orders(errs) > order - slack), (integrator, errs)
    assert np.all(_orders(energy_err) > order - slack), (integrator, energy_err)


def test_disc_sliding_on_a_wall_feels_minus_gamma_s_m_vy() -> None:
    tube = md.Tube(width=1.0, length=2.0, gravity=0.0)
    grains = md.Grains()
    for wall_x, vx in ((0.0, 0.0), (1.0, 0.0)):
        x = 0.099 if wall_x == 0.0 else 0.901  # pressed 0.001 cm into the wall, not moving across
        state = md.State(np.array([[x, 1.0]]), np.array([[vx, -37.5]]))
        ws = _workspace(state, tube, grains, 0.04, 0.5)
        acc = np.zeros((1, 2))
        forces.accelerations_csr(state.positions, state.velocities, ws.off, ws.idx, ws.p, acc,
                                 ws.worst, ws.partner)
        force = grains.mass * acc[0]
        # Eq. (1b) with m_e = m and v.s = -v_y (left wall, s = (0, -1)) or +v_y (right, s = (0, 1)):
        # exactly -gamma_s m v_y, up to the rounding of F/m x m (2 ulp).
        assert force[1] == pytest.approx(-grains.gamma_s * grains.mass * -37.5, rel=4e-16)
        sign = 1.0 if wall_x == 0.0 else -1.0
        assert force[0] == pytest.approx(sign * grains.k_n * 0.001**1.5, rel=1e-12)


def test_blow_up_guard_names_step_particles_and_cause() -> None:
    tube, grains = md.Tube(), md.Grains()
    state = md.initial_state(tube, grains, 25.0, velocity_scale=50.0, rng=np.random.default_rng(0))
    # at 40x the paper's dt the first step already moves discs 0.55 cm apart (the move guard);
    # with that guard at its widest the overlap guard could fire first: either names step, discs, cause
    pattern = (r"step \d+.*(disc \d+ overlaps (disc \d+|the (left|right) wall)|may close in by .* \(disc \d+, "
               r"the farthest from the mean velocity, moves at [\d.]+ cm/s\)).*dt = 0\.002 s")
    with pytest.raises(md.BlowUpError, match=pattern):
        md.run(state, tube, grains, dt=2e-3, n_steps=2000, sample_every=100)
    touching = md.State(np.array([[0.5, 1.0], [0.5, 1.0 + 2 * grains.radius - 0.095]]), np.zeros((2, 2)))
    with pytest.raises(md.BlowUpError, match=r"step 0 .*disc 0 overlaps disc 1 by 0\.09\d* cm, more than the "
                                             r"limit 0\.09 cm; likely cause: the time step"):
        md.run(touching, tube, grains, dt=5e-5, n_steps=10, sample_every=1)


def test_restitution_ode_matches_a_second_method() -> None:
    # The reference itself: DOP853 and Radau agree, so its tolerance is not what the test rests on.
    grains = md.Grains()
    ref = collision.contact_ode(grains, 100.0)
    k, g = grains.k_n / (0.5 * grains.mass), grains.gamma_n

    def rhs(_t, y):
        return [y[1], -k * max(y[0], 0.0) ** 1.5 - g * y[1]]

    def parted(_t, y):
        return y[0]

    parted.terminal, parted.direction = True, -1
    sol = solve_ivp(rhs, (0, 1.0), [0.0, 100.0], method="Radau", rtol=1e-11, atol=1e-13, events=parted)
    assert -sol.y_events[0][0][1] / 100.0 == pytest.approx(ref.restitution, abs=1e-7)
    assert math.isfinite(ref.max_overlap) and ref.max_overlap > 0


def _kernel_inputs(seed: int, skin: float, half: bool):
    from kinwave.md import neighbours

    tube, grains = md.Tube(length=5.0), md.Grains()
    s = md.initial_state(tube, grains, 25.0, velocity_scale=30.0, rng=np.random.default_rng(seed))
    s = md.run(s, tube, grains, dt=5e-5, n_steps=400, sample_every=400).final  # discs in contact
    n = s.n_particles
    nbr = np.zeros((n, neighbours.capacity(grains.radius, skin, 0.06) + 1), dtype=np.int64)
    nn = np.zeros(n, dtype=np.int64)
    neighbours.build(s.positions, tube.width, tube.length, 2 * grains.radius + skin, nbr, nn,
                     np.zeros_like(s.positions), half)
    p = forces.force_params(tube.width, tube.length, tube.gravity, grains.radius, grains.mass,
                            grains.k_n, grains.gamma_n, grains.gamma_s)
    return s, nbr, nn, p


def _forces_with(kernel, seed: int, skin: float, half: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s, nbr, nn, p = _kernel_inputs(seed, skin, half)
    n = s.n_particles
    acc, worst, partner = np.zeros((n, 2)), np.zeros(n), np.zeros(n, dtype=np.int64)
    kernel(s.positions, s.velocities, nbr, nn, p, acc, worst, partner)
    return acc, worst, partner


@pytest.mark.parametrize("seed", [0, 1])
def test_forces_do_not_depend_on_the_neighbour_list(seed: int) -> None:
    # What makes a resumed run bit for bit: lists built with different skins (as after a rebuild
    # at another step) hold different non-contacts, and the sums must not change in the last bit.
    for kernel, half in ((forces.accelerations_half, True), (forces.accelerations, False)):
        a = _forces_with(kernel, seed, 0.02, half)
        b = _forces_with(kernel, seed, 0.12, half)
        for u, w in zip(a, b):
            np.testing.assert_array_equal(u, w)
    full = _forces_with(forces.accelerations, seed, 0.08, False)
    half_ = _forces_with(forces.accelerations_half, seed, 0.08, True)
    assert (full[1] > 0).mean() > 0.5  # most discs are in contact
    # Same forces, summed in another order: round-off of sums of ~5 terms up to ~1e6 cm/s^2.
    np.testing.assert_allclose(half_[0], full[0], rtol=0, atol=1e-9 * np.abs(full[0]).max())
    np.testing.assert_array_equal(half_[1], full[1])
