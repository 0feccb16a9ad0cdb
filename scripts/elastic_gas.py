"""Energy drift of Verlet and Gear-5 in an elastic gas (gamma_n = gamma_s = g = 0): the total energy
(kinetic + Hertz elastic, Eq. (1a) without damping) is then conserved by the equations, so its
change over the run is the integrator's error.

    python scripts/elastic_gas.py [--rho0 15] [--length 3] [--duration 5] [--velocity-scale 50]

Prints one JSON object a line: integrator, dt, N, E(0), relative change of E at the end, largest
relative deviation, and the slope of a straight-line fit of E(t)/E(0) - 1 (per s).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from kinwave import md
from kinwave.md.forces import elastic_energy, kinetic_energy


def energy_series(integrator: str, dt: float, args: argparse.Namespace) -> dict[str, object]:
    tube = md.Tube(width=1.0, length=args.length, gravity=0.0)
    grains = md.Grains(gamma_n=0.0, gamma_s=0.0)
    s0 = md.initial_state(tube, grains, args.rho0, velocity_scale=args.velocity_scale,
                          rng=np.random.default_rng(args.seed), jitter=0.2)
    every = int(round(args.sample / dt))
    clock = time.process_time()
    tr = md.run(s0, tube, grains, dt=dt, n_steps=int(round(args.duration / dt)), integrator=integrator,
                sample_every=every)
    cpu = time.process_time() - clock
    e = np.array([kinetic_energy(v, grains.mass) + elastic_energy(x, tube.width, tube.length, grains.radius,
                                                                   grains.k_n)
                  for x, v in zip(tr.positions, tr.velocities)])
    rel = e / e[0] - 1.0
    return {"integrator": integrator, "dt": dt, "n": s0.n_particles, "E0_erg": float(e[0]),
            "rel_change_end": float(rel[-1]), "max_abs_rel_dev": float(np.max(np.abs(rel))),
            "slope_per_s": float(np.polyfit(tr.times, rel, 1)[0]), "cpu_s": round(cpu, 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rho0", type=float, default=15.0)
    ap.add_argument("--length", type=float, default=3.0)
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--velocity-scale", type=float, default=50.0)
    ap.add_argument("--sample", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    for integrator in ("verlet", "gear5"):
        for dt in (5e-5, 2.5e-5):
            print(json.dumps(energy_series(integrator, dt, args)), flush=True)


if __name__ == "__main__":
    main()
