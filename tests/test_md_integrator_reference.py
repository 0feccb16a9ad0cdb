"""The integrators against a high-accuracy solution of Eq. (1a) written here, not against themselves.

A reduced scene whose dynamics is smooth: four discs in a ring (a periodic tube of length
4 (2a - delta0), one column, no gravity; the engine needs a tube of at least three diameters), each pressed into its two neighbours by delta0, so that
no contact opens and the Hertz force k_n delta^{3/2} is analytic along the whole run. The motion is
along y only: Eq. (1a) alone, with its damping (the shear force of Eq. (1b) has no component).
The reference solves the same four equations with scipy's DOP853 at rtol 1e-13 (its own error,
~1e-16 cm, is far below the errors measured here). T is the period of the ring's oscillation,
2 pi / sqrt(4 kappa / m), the ring's fastest mode, with the linearised stiffness kappa = (3/2) k_n delta0^{1/2}.

Guards the order and the error constant of each integrator: Gear-5 with a corrector coefficient
off by 2 % (c2 x 1.02) falls to orders 4.35 and 4.20 and its error at dt = T/400 grows 8.5x
(2.5e-13 cm; measured; c3 x 1.02 is caught too, scripts/mutation_check.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from kinwave import md

GRAINS = md.Grains()                 # the paper's k_n, gamma_n, a; the default mass
A, M, K, GAMMA = GRAINS.radius, GRAINS.mass, GRAINS.k_n, GRAINS.gamma_n
DELTA0 = 0.01 * 2 * A                # each contact pressed by 1 % of a diameter
SPACING = 2 * A - DELTA0
N = 4
TUBE = md.Tube(width=1.0, length=N * SPACING, gravity=0.0)
T = 2 * math.pi / math.sqrt(4 * 1.5 * K * math.sqrt(DELTA0) / M)   # ~2.1e-3 s
DURATION = 2 * T
U = 0.3 * DELTA0 * 2 * math.pi / T   # velocity amplitude: the contacts swing by ~0.3 delta0


def start() -> md.State:
    y = SPACING * (np.arange(N) + 0.5)
    pos = np.column_stack([np.full(N, 0.5), y])
    vel = np.column_stack([np.zeros(N), [U, -U, 0.0, 0.0]])   # a mix of the ring's modes
    return md.State(pos, vel)


def _rhs(_t: float, s: np.ndarray) -> np.ndarray:
    """Eq. (1a) on the ring: disc i pressed by i - 1 below and i + 1 above (m_e = m/2)."""
    y, v = s[:N], s[N:]
    acc = np.zeros(N)
    for i in range(N):
        j = (i + 1) % N                       # the disc above i (across the seam for the last)
        gap = (y[j] - y[i]) % TUBE.length     # centre distance, j above i
        delta = 2 * A - gap
        closing = v[i] - v[j]                 # > 0 when the pair closes in
        f = K * delta**1.5 + GAMMA * (M / 2) * closing   # repulsive magnitude, on j upwards
        acc[j] += f / M
        acc[i] -= f / M
    return np.concatenate([v, acc])


@pytest.fixture(scope="module")
def reference() -> np.ndarray:
    s0 = start()
    sol = solve_ivp(_rhs, (0.0, DURATION), np.concatenate([s0.positions[:, 1], s0.velocities[:, 1]]),
                    method="DOP853", rtol=1e-13, atol=1e-16)
    assert sol.success
    return sol.y[:N, -1]


def _error(integrator: str, steps_per_period: int, ref: np.ndarray) -> float:
    n = 2 * steps_per_period
    final = md.run(start(), TUBE, GRAINS, dt=DURATION / n, n_steps=n, integrator=integrator,
                   sample_every=n).final
    assert np.all(final.positions[:, 0] == 0.5)          # nothing moved across the tube
    return float(np.abs(final.positions[:, 1] - ref).max())


def test_the_scene_keeps_every_contact_closed(reference) -> None:
    sol = solve_ivp(_rhs, (0.0, DURATION), np.concatenate([start().positions[:, 1], start().velocities[:, 1]]),
                    method="DOP853", rtol=1e-10, atol=1e-14, dense_output=True)
    y = sol.sol(np.linspace(0, DURATION, 400))[:N]
    gaps = np.diff(np.vstack([y, y[:1] + TUBE.length]), axis=0)
    assert gaps.max() < 2 * A and gaps.min() > 2 * A - 2 * DELTA0   # smooth: no contact opens


@pytest.mark.parametrize("integrator, order, error_t400", [
    # measured: Verlet orders 2.04 and 2.02, error 9.1e-9 cm at T/400; Gear-5 orders 5.10 and
    # 5.03 (the damping force depends on the velocity: fifth order), error 3.0e-14 cm at T/400
    # (DOP853 at rtol 1e-13 and 1e-14 differ by 5e-16 cm)
    ("verlet", 2.0, 9.1e-9),
    ("gear5", 5.0, 3.0e-14),
])
def test_order_and_error_against_the_reference(reference, integrator: str, order: float,
                                               error_t400: float) -> None:
    errs = [_error(integrator, n, reference) for n in (100, 200, 400)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # the order within 0.5 of the measured one (a 2 % corrector error drops Gear-5's to ~4);
    # the error at T/400 within 2x of the measured one (the same mutation: 10-40x)
    assert np.all(orders > order - 0.5), (integrator, errs, orders)
    assert errs[-1] < 2 * error_t400, (integrator, errs)
