"""Why Gear-5 heats an elastic gas: its energy gain per oscillation and per collision.

    python scripts/gear5_stability.py linear       # the step's amplification on x'' = -w^2 x
    python scripts/gear5_stability.py collisions   # energy gained in one undamped head-on contact

``linear``: one step of the six-value Gear predictor-corrector in Nordsieck form (Pascal predictor
P, corrector r += c [h^2/2 a(r_p) - r_p[2]], kinwave.md.integrators) on the harmonic oscillator is
the matrix (I + c e^T) P with e^T r = -(z^2/2) r_0 - r_2, z = w dt. The modulus of its principal
eigenvalue (the one that carries the oscillation) minus 1 is the amplitude's relative growth a step;
printed for Gear's two corrector sets, c0 = 3/20 (forces that depend on the velocity; the engine's)
and 3/16 (forces of the position alone), with the growth over one period.

``collisions``: two discs (or a disc and a wall) of the default grains without damping meet head on
at speed v after 7 + u steps of free flight, u on a grid of 16 phases in [0, 1) (where in a step the
contact begins); the energy ratio e^2 - 1 of each contact, averaged over u, is the integrator's bias
per collision (zero for a time-reversible method). One JSON object a line.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from kinwave.md.collision import hertz_contact_time
from kinwave.md.engine import run
from kinwave.md.params import Grains, Tube
from kinwave.md.state import State

CORRECTORS = {"3/20": (3 / 20, 251 / 360, 1.0, 11 / 18, 1 / 6, 1 / 60),
              "3/16": (3 / 16, 251 / 360, 1.0, 11 / 18, 1 / 6, 1 / 60)}
PASCAL = np.array([[math.comb(j, i) for j in range(6)] for i in range(6)], dtype=float)


def principal_growth(z: float, corrector: tuple[float, ...]) -> float:
    """|lambda| - 1 of the step matrix's eigenvalue nearest exp(i z) (the oscillation's)."""
    e = np.zeros(6)
    e[0], e[2] = -0.5 * z * z, -1.0
    lam = np.linalg.eigvals((np.eye(6) + np.outer(corrector, e)) @ PASCAL)
    return float(abs(lam[np.argmin(abs(lam - np.exp(1j * z)))]) - 1.0)


def contact_energy_ratio(speed: float, dt: float, integrator: str, wall: bool, phase: float) -> float:
    """e^2 of one undamped head-on contact that begins ``phase`` of a step after step 7."""
    grains = Grains(gamma_n=0.0, gamma_s=0.0)
    a = grains.radius
    gap = (7.0 + phase) * dt * speed
    tube = Tube(width=40 * a, length=40 * a, gravity=0.0)
    if wall:
        pos, vel = np.array([[a + gap, 20 * a]]), np.array([[-speed, 0.0]])
    else:
        pos = np.array([[19 * a - gap / 2, 20 * a], [21 * a + gap / 2, 20 * a]])
        vel = np.array([[0.5 * speed, 0.0], [-0.5 * speed, 0.0]])
    n = int(math.ceil(3 * hertz_contact_time(grains, speed, wall) / dt)) + 34
    v = run(State(pos, vel), tube, grains, dt=dt, n_steps=n, integrator=integrator, sample_every=n,
            keep=False).final.velocities
    parting = -v[0, 0] if wall else v[1, 0] - v[0, 0]
    return (parting / speed) ** 2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", choices=("linear", "collisions"))
    ap.add_argument("--dts", default="5e-5,2.5e-5")
    ap.add_argument("--speeds", default="30,100,200")
    args = ap.parse_args()
    if args.part == "linear":
        for z in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8):
            row = {"w_dt": z}
            for name, corrector in CORRECTORS.items():
                g = principal_growth(z, corrector)
                row[f"c0={name}"] = {"growth_per_step": float(f"{g:.3e}"),
                                     "growth_per_period": float(f"{(1 + g) ** (2 * math.pi / z) - 1:.3e}")}
            print(json.dumps(row))
        return
    grains = Grains()
    for wall in (False, True):
        for dt in (float(s) for s in args.dts.split(",")):
            for speed in (float(s) for s in args.speeds.split(",")):
                row = {"contact": "disc-wall" if wall else "disc-disc", "dt": dt, "v_cm_s": speed,
                       "steps_per_contact": round(hertz_contact_time(grains, speed, wall) / dt, 1)}
                for integrator in ("verlet", "gear5"):
                    gain = [contact_energy_ratio(speed, dt, integrator, wall, u) - 1.0
                            for u in np.arange(16) / 16]
                    row[f"{integrator}_mean_dE_over_E"] = float(f"{np.mean(gain):.2e}")
                print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
