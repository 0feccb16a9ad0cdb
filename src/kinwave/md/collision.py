"""Head-on collisions under Eq. (1a): the engine's contact time and restitution, and references.

``hertz_contact_time`` is the closed form for the undamped law F = k_n delta^{3/2}: with
m_e delta'' = -k_n delta^{3/2}, delta'(0) = v, the contact lasts

    t_c = 2 (delta_max / v) int_0^1 du / sqrt(1 - u^{5/2}),   delta_max = (5 m_e v^2 / (4 k_n))^{2/5},

i.e. t_c = (4/5) B(2/5, 1/2) (5/4)^{2/5} (m_e/k_n)^{2/5} v^{-1/5} = 3.21807 (m_e/k_n)^{2/5} v^{-1/5}.
``contact_ode`` integrates the damped 1D contact, delta'' = -(k_n/m_e) delta^{3/2} - gamma_n delta',
independently of the engine (scipy, tight tolerances). ``head_on`` runs the engine on two discs (or a
disc and a wall) meeting at speed v. ``python -m kinwave.md.collision`` prints the default grains'
contact time and restitution at impact speeds of the paper's flow as JSON lines.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from kinwave.md.engine import run
from kinwave.md.params import Grains, Tube
from kinwave.md.state import State
from kinwave.md.step_limits import HERTZ_CONSTANT, effective_mass, hertz_contact_time

@dataclass(frozen=True)
class Contact:
    """One head-on contact: its duration (s), restitution coefficient and largest overlap (cm)."""

    duration: float
    restitution: float
    max_overlap: float


def contact_ode(grains: Grains, speed: float, wall: bool = False, rtol: float = 1e-12) -> Contact:
    """The damped 1D contact delta'' = -(k_n/m_e) delta^{3/2} - gamma_n (m_d/m_e) delta', delta(0) = 0,
    delta'(0) = v, integrated until delta = 0 again (scipy DOP853); m_d = m_e (= 1) in the paper's
    law, ``grains.pair_mass`` / ``grains.wall_mass`` x m in the readings the sensitivity study tests."""
    m_e = effective_mass(grains, wall)
    k_over_m = grains.k_n / m_e
    g = grains.gamma_n * ((grains.wall_mass if wall else grains.pair_mass) * grains.mass / m_e)

    def rhs(_t, y):
        return [y[1], -k_over_m * max(y[0], 0.0) ** 1.5 - g * y[1]]

    def parted(_t, y):
        return y[0]

    parted.terminal = True
    parted.direction = -1
    t_max = 20.0 * hertz_contact_time(grains, speed, wall)
    sol = solve_ivp(rhs, (0.0, t_max), [0.0, speed], method="DOP853", rtol=rtol, atol=1e-14 * speed,
                    events=parted, dense_output=True)
    t_end = float(sol.t_events[0][0])
    v_end = float(sol.y_events[0][0][1])
    t = np.linspace(0.0, t_end, 2001)
    return Contact(t_end, -v_end / speed, float(sol.sol(t)[0].max()))


def head_on(grains: Grains, speed: float, *, wall: bool = False, dt: float | None = None,
            integrator: str = "verlet", max_overlap: float = 0.9) -> Contact:
    """Run the engine on two discs (or a disc and the left wall) touching at t = 0 and closing at
    ``speed`` along x, without gravity, until they have parted; measure the contact.

    The duration is where the overlap crosses zero again (linear interpolation between steps); the
    restitution is the parting over the closing speed, taken after the contact.
    """
    a = grains.radius
    t_c = hertz_contact_time(grains, speed, wall)
    dt = t_c / 200.0 if dt is None else dt
    tube = Tube(width=40 * a, length=40 * a, gravity=0.0)
    if wall:
        pos = np.array([[a, 20 * a]])
        vel = np.array([[-speed, 0.0]])
    else:
        pos = np.array([[20 * a - a, 20 * a], [20 * a + a, 20 * a]])
        vel = np.array([[0.5 * speed, 0.0], [-0.5 * speed, 0.0]])
    n_steps = int(math.ceil(4.0 * t_c / dt))
    traj = run(State(pos, vel), tube, grains, dt=dt, n_steps=n_steps, integrator=integrator,
               sample_every=1, max_overlap=max_overlap)
    if wall:
        overlap = a - traj.positions[:, 0, 0]
        v_after = traj.final.velocities[0, 0]
    else:
        overlap = 2 * a - (traj.positions[:, 1, 0] - traj.positions[:, 0, 0])
        v_after = traj.final.velocities[1, 0] - traj.final.velocities[0, 0]
    out = np.nonzero(overlap[1:] <= 0.0)[0]
    if len(out) == 0:
        raise RuntimeError(f"the contact at {speed} cm/s did not end within {n_steps} steps")
    k = int(out[0])  # overlap[k] > 0 >= overlap[k + 1]
    frac = overlap[k] / (overlap[k] - overlap[k + 1])
    duration = float(traj.times[k] + frac * dt)
    return Contact(duration, float(v_after / speed), float(overlap.max()))


def main(argv: list[str] | None = None) -> int:
    """Print contact time and restitution of the default grains at 10-200 cm/s as JSON lines."""
    del argv
    grains = Grains()
    paper_dt = 5.0e-5
    for wall in (False, True):
        for v in (10.0, 30.0, 100.0, 200.0):
            eng = head_on(grains, v, wall=wall)
            ode = contact_ode(grains, v, wall)
            undamped = hertz_contact_time(grains, v, wall)
            at_paper_dt = head_on(grains, v, wall=wall, dt=paper_dt)
            print(json.dumps({
                "contact": "disc-wall" if wall else "disc-disc", "speed_cm_s": v,
                "restitution_engine": eng.restitution, "restitution_ode": ode.restitution,
                "restitution_engine_paper_dt": at_paper_dt.restitution,
                "contact_time_s": eng.duration, "contact_time_ode_s": ode.duration,
                "hertz_undamped_contact_time_s": undamped,
                "steps_per_contact_at_paper_dt": eng.duration / paper_dt,
                "max_overlap_over_radius": eng.max_overlap / grains.radius,
            }))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
