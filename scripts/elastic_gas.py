"""Energy drift of Verlet and Gear-5 in an elastic gas (gamma_n = gamma_s = g = 0): the total energy
(kinetic + Hertz elastic, Eq. (1a) without damping) is then conserved by the equations, so its
change over the run is the integrator's error.

    python scripts/elastic_gas.py [--rho0 15] [--length 3] [--duration 5] [--velocity-scale 50]
                                  [--integrators verlet,gear5] [--dts 5e-5,2.5e-5]

Prints one JSON object a line: integrator, dt, N, E(0), relative change of E at the end, largest
relative deviation, and the slope of a straight-line fit of E(t)/E(0) - 1 (per s). A run the engine
stops (an overlap past its limit, a non-finite value) is a row too, with ``blow_up`` (the time and the
engine's message) and the energy drift up to the last frame before it (docs/md.md, "Gear-5 in an
elastic gas").
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from kinwave import md
from kinwave.md.engine import BlowUpError
from kinwave.md.forces import elastic_energy, kinetic_energy


def drift(times: np.ndarray, energy: np.ndarray) -> dict[str, float | None]:
    """The relative energy change at the end, its largest deviation and its slope (per s; None
    from a single frame)."""
    rel = energy / energy[0] - 1.0
    slope = float(np.polyfit(times, rel, 1)[0]) if len(times) > 1 else None
    return {"rel_change_end": float(rel[-1]), "max_abs_rel_dev": float(np.max(np.abs(rel))),
            "slope_per_s": slope}


def energy_series(integrator: str, dt: float, args: argparse.Namespace) -> dict[str, object]:
    """One run of the gas; its energy drift, or where and why the engine stopped it."""
    tube = md.Tube(width=1.0, length=args.length, gravity=0.0)
    grains = md.Grains(gamma_n=0.0, gamma_s=0.0)
    s0 = md.initial_state(tube, grains, args.rho0, velocity_scale=args.velocity_scale,
                          rng=np.random.default_rng(args.seed), jitter=0.2)
    every = int(round(args.sample / dt))
    frames: list[tuple[float, float]] = []

    def on_sample(s: md.State) -> None:
        frames.append((s.time, kinetic_energy(s.velocities, grains.mass)
                       + elastic_energy(s.positions, tube.width, tube.length, grains.radius, grains.k_n)))

    row: dict[str, object] = {"integrator": integrator, "dt": dt, "n": s0.n_particles}
    clock = time.process_time()
    try:
        md.run(s0, tube, grains, dt=dt, n_steps=int(round(args.duration / dt)), integrator=integrator,
               sample_every=every, on_sample=on_sample, keep=False)
    except BlowUpError as exc:
        row["blow_up"] = {"t_s": frames[-1][0] if frames else 0.0, "message": str(exc)}
    row["cpu_s"] = round(time.process_time() - clock, 2)
    t, e = (np.array(col) for col in zip(*frames))
    row.update({"E0_erg": float(e[0]), "t_end_s": float(t[-1]), **drift(t, e)})
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rho0", type=float, default=15.0)
    ap.add_argument("--length", type=float, default=3.0)
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--velocity-scale", type=float, default=50.0)
    ap.add_argument("--sample", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--integrators", default="verlet,gear5")
    ap.add_argument("--dts", default="5e-5,2.5e-5", help="time steps (s), comma-separated")
    args = ap.parse_args()
    for integrator in args.integrators.split(","):
        for dt in (float(s) for s in args.dts.split(",")):
            print(json.dumps(energy_series(integrator, dt, args)), flush=True)


if __name__ == "__main__":
    main()
