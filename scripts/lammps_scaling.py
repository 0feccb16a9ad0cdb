#!/usr/bin/env python
"""Strong scaling of one tube: LAMMPS on 1..K MPI ranks against kinwave on 1..T threads, same state.

Per size N: the paper tube (conf/md_run.yaml) lengthened to L = N / (rho0 W), one seeded start
flowed by kinwave for --warm s (at most 2e7 particle-steps), then every variant runs the same
--particle-steps (at least 100 steps) from that state, the variants alternated in each of --repeats
rounds (the machine is shared: alternating spreads its load over all of them), medians reported.
kinwave is timed by the wall and process CPU time of one ``kinwave.md.run`` call (each thread count
compiled and run once before timing); LAMMPS by its own "Loop time" (start-up and set-up excluded)
and that times its "% CPU use". Prints one JSON line per (N, variant) and writes them to --out.

    .venv/bin/python scripts/lammps_scaling.py --sizes 3750,37500 --repeats 5
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from kinwave.io import provenance, safe_write
from kinwave.md import Grains, State, Tube, initial_state, lammps, run, steps_for

RHO0, WIDTH, DT = 25.0, 1.0, 5.0e-5  # the paper scene's rho0, W and dt (conf/paper.yaml)


def _parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default="3750,37500")
    p.add_argument("--ranks", default="1,2", help="LAMMPS MPI ranks to time")
    p.add_argument("--threads", default="1,2", help="kinwave threads to time")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--particle-steps", type=float, default=1e7)
    p.add_argument("--warm", type=float, default=1.0, help="s of flow before timing (capped at 2e7 particle-steps)")
    p.add_argument("--launcher", default="mpirun", help="MPI launcher of the LAMMPS runs")
    p.add_argument("--out", type=Path, default=Path("data/lammps_scaling/scaling.json"))
    return p.parse_args(argv)


def _kinwave(state: State, tube: Tube, grains: Grains, n_steps: int, threads: int) -> tuple[float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    run(state, tube, grains, dt=DT, n_steps=n_steps, sample_every=n_steps, keep=False, threads=threads)
    return time.perf_counter() - wall, time.process_time() - cpu


def _lammps(state: State, tube: Tube, grains: Grains, n_steps: int, ranks: int, launcher: str) -> tuple[float, float]:
    res = lammps.run_lammps(state.positions, state.velocities, tube, grains, dt=DT, n_steps=n_steps,
                            ranks=ranks, launcher=launcher)
    return res.loop_seconds, res.loop_seconds * res.loop_cpu_fraction * ranks


def main(argv: list[str]) -> int:
    args = _parse(argv)
    grains = Grains()
    rows = []
    for n in (int(s) for s in args.sizes.split(",")):
        tube = Tube(width=WIDTH, length=n / (RHO0 * WIDTH))
        start = initial_state(tube, grains, RHO0, velocity_scale=5.0, jitter=0.2, rng=np.random.default_rng(0))
        warm = min(steps_for(args.warm, DT), int(2e7 / n))
        end = run(start, tube, grains, dt=DT, n_steps=warm, sample_every=warm, keep=False).final
        state = State(end.positions.copy(), end.velocities.copy())
        n_steps = max(100, int(args.particle_steps / n))
        variants = {f"kinwave-{t}t": (lambda t=t: _kinwave(state, tube, grains, n_steps, t))
                    for t in (int(s) for s in args.threads.split(","))}
        variants |= {f"lammps-{k}r": (lambda k=k: _lammps(state, tube, grains, n_steps, k, args.launcher))
                     for k in (int(s) for s in args.ranks.split(","))}
        for t in (int(s) for s in args.threads.split(",")):
            _kinwave(state, tube, grains, 10, t)  # compile
        times: dict[str, list[tuple[float, float]]] = {k: [] for k in variants}
        loads = []
        for _ in range(args.repeats):
            for name, fn in variants.items():
                times[name].append(fn())
            loads.append(os.getloadavg()[0])
        for name, got in times.items():
            wall = statistics.median(w for w, _ in got)
            cpu = statistics.median(c for _, c in got)
            row = {"n": n, "variant": name, "steps": n_steps, "repeats": args.repeats, "start_time_s": warm * DT,
                   "wall_rate": n * n_steps / wall, "cpu_rate": n * n_steps / cpu,
                   "wall_rates": [n * n_steps / w for w, _ in got], "load_1min": loads}
            rows.append(row)
            print(json.dumps(row), flush=True)
    safe_write.write_json(args.out, {"rows": rows, "provenance": provenance.record(
        vars(args) | {"out": str(args.out)}, seed=0, stage="lammps_scaling")})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
