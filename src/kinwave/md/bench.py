"""``kinwave bench md``: our MD engine against LAMMPS on the same tube scene, one core, same dt and steps.

Scene: the paper's tube (Lee & Leibig 1994, text after Eqs. (1a)-(1b)): W = 1, rho0 = 25, a = 0.1,
k_n = 1e6, gamma_n = gamma_s = 5e2, dt = 5e-5, with L = N / (rho0 W) for each size N (N = 375 is the
paper's L = 15). Each size starts from one seeded initial state, flowed by our engine for
``--warmup-time`` (1 s, the steady flow) or at most ``--warmup-particle-steps`` (so large tubes are
timed earlier in their flow; the row's ``start_time`` says when), so both engines are timed in a
flowing, colliding state; every kinwave variant (integrator, thread count) then runs a few untimed
steps, so that numba's compilation (or the loading of its cache) is never timed; then every
engine runs the same ``steps`` from that same state, ``--repeats`` times, interleaved (A B A B ...,
so a load change on the shared machine hits both), and the median time is reported. LAMMPS is
installed (Debian package, as root) only when asked with ``--install-lammps``.

Timed: our engine, the wall time of one ``kinwave.md.run`` call (Python dispatch included, sampling
only the last step); LAMMPS, its own "Loop time" (start-up, data-file reading and set-up excluded,
which favours LAMMPS), with its total process time beside it. On a shared machine wall time also
counts the time other jobs held the core, so each row also gives the rate per CPU second (our
process CPU time; LAMMPS's loop time x its "% CPU use") and both ratios. Output: one JSON object a
line, e.g. ``{"engine": "kinwave-verlet", "threads": 1, "n_particles": 375, "steps": ...,
"seconds": ..., "particle_steps_per_s": ..., "speedup_vs_lammps": ...}``; for N >=
``--thread-min-size`` also the threaded time loop (``run(..., threads=t)`` for each ``--threads``
t > 1, with its ``speedup_vs_serial``) and the force kernel alone, serial and threaded
(kinwave.md.parallel).

Baselines (``--baseline REV[+nocontract],...``): an earlier commit of the engine, checked out into
a temporary git worktree and run in a worker process of its own (the same interpreter, that
commit's ``src`` first on the path), timed in the same interleaved repeats from the same state:
so "ours against the old engine" and "ours against LAMMPS" are ratios of one run. ``+nocontract``
removes "contract" from that commit's ``FASTMATH`` (the force kernels' floating-point licences), for
the engine before it without fused multiply-adds. Each of our rows then has
``speedup_vs_<baseline>``; the baseline's own rows are named ``baseline-<spec>-<integrator>``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from kinwave.md import Grains, State, Tube, initial_state, lammps, run

PAPER_RHO0 = 25.0  # particles per cm^2, the paper's Fig. 1-2 scene
PAPER_DT = 5.0e-5  # s, the paper's time step
DEFAULT_SIZES = (375, 3750, 37500, 375000)
ENGINES = ("kinwave-verlet", "kinwave-gear5", "lammps")
# Initial velocity spread (cm/s) of the bench's start; any small value starts the flow (contract).
VELOCITY_SCALE = 10.0
# Untimed steps of every kinwave variant before timing: enough to call every compiled kernel once.
COMPILE_STEPS = 10


def default_steps(n_particles: int, particle_steps: float) -> int:
    """Steps per timed run: about ``particle_steps`` particle-steps, at least 100 steps."""
    return max(100, int(round(particle_steps / n_particles)))


def flowing_state(n_particles: int, *, warmup_time: float, seed: int,
                  warmup_particle_steps: float = float("inf")) -> tuple[Tube, Grains, State]:
    """The bench's start for size N: the paper's tube lengthened to hold N at rho0, flowed for
    ``warmup_time``, or for fewer steps if that would exceed ``warmup_particle_steps``."""
    tube = Tube(length=n_particles / (PAPER_RHO0 * Tube().width))
    grains = Grains()
    state = initial_state(tube, grains, PAPER_RHO0, velocity_scale=VELOCITY_SCALE,
                          rng=np.random.default_rng(seed))
    n_warm = int(min(round(warmup_time / PAPER_DT), warmup_particle_steps // state.n_particles))
    if n_warm > 0:
        state = run(state, tube, grains, dt=PAPER_DT, n_steps=n_warm, sample_every=n_warm).final
    return tube, grains, state


def _time_kinwave(integrator: str, threads: int = 1) -> Callable[[State, Tube, Grains, int], tuple[float, dict]]:
    def timed(state: State, tube: Tube, grains: Grains, steps: int) -> tuple[float, dict]:
        start = state.copy()
        t0, c0 = time.perf_counter(), time.process_time()
        run(start, tube, grains, dt=PAPER_DT, n_steps=steps, integrator=integrator, sample_every=steps,
            keep=False, threads=threads)
        return time.perf_counter() - t0, {"cpu_seconds": time.process_time() - c0}

    return timed


def _time_lammps(skin: float) -> Callable[[State, Tube, Grains, int], tuple[float, dict]]:
    def timed(state: State, tube: Tube, grains: Grains, steps: int) -> tuple[float, dict]:
        res = lammps.run_lammps(state.positions, state.velocities, tube, grains, dt=PAPER_DT,
                                n_steps=steps, skin=skin)
        return res.loop_seconds, {"cpu_seconds": res.loop_seconds * res.loop_cpu_fraction,
                                  "process_seconds": res.wall_seconds,
                                  "dangerous_builds": res.dangerous_builds}

    return timed


# The baseline's worker: reads one JSON request a line (state file, tube length, integrator, steps),
# runs that commit's kinwave.md.run on the state and answers with the wall and CPU seconds of the run.
_BASELINE_WORKER = """
import json, sys, time
import numpy as np
from kinwave.md import Grains, State, Tube, run
for line in sys.stdin:
    q = json.loads(line)
    d = np.load(q["state"])
    state = State(d["positions"], d["velocities"], time=float(d["time"]))
    tube = Tube(length=q["length"])
    t0, c0 = time.perf_counter(), time.process_time()
    run(state, tube, Grains(), dt=q["dt"], n_steps=q["steps"], integrator=q["integrator"],
        sample_every=q["steps"], keep=False)
    print(json.dumps({"seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0}),
          flush=True)
"""


class Baseline:
    """An earlier commit of the engine (``spec`` = REV or REV+nocontract) in a temporary worktree of
    this repository, with a worker process that times its ``run`` (see the module docstring)."""

    def __init__(self, spec: str, scratch: Path) -> None:
        self.spec = spec
        rev, _, variant = spec.partition("+")
        repo = Path(__file__).resolve().parents[3]
        self.tree = scratch / spec
        subprocess.run(["git", "-C", str(repo), "worktree", "add", "--detach", str(self.tree), rev],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.repo = repo
        if variant == "nocontract":
            forces = self.tree / "src" / "kinwave" / "md" / "forces.py"
            text = forces.read_text()
            licences = next(line for line in text.splitlines() if line.startswith("FASTMATH = "))
            forces.write_text(text.replace(licences, licences.replace('"contract", ', '')))
        env = dict(os.environ, PYTHONPATH=str(self.tree / "src"))
        env.pop("NUMBA_CACHE_DIR", None)  # its own cache, under its worktree
        self.worker = subprocess.Popen([sys.executable, "-c", _BASELINE_WORKER], cwd=self.tree, env=env,
                                       stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.state_file = scratch / f"{spec}-state.npz"

    def timer(self, integrator: str) -> Callable[[State, Tube, Grains, int], tuple[float, dict]]:
        def timed(state: State, tube: Tube, grains: Grains, steps: int) -> tuple[float, dict]:
            if grains != Grains():
                raise ValueError("a baseline runs the bench's default grains only")
            np.savez(self.state_file, positions=state.positions, velocities=state.velocities,
                     time=state.time)
            self.worker.stdin.write(json.dumps({"state": str(self.state_file), "length": tube.length,
                                                "dt": PAPER_DT, "steps": steps,
                                                "integrator": integrator}) + "\n")
            self.worker.stdin.flush()
            answer = json.loads(self.worker.stdout.readline())
            return answer["seconds"], {"cpu_seconds": answer["cpu_seconds"]}

        return timed

    def close(self) -> None:
        self.worker.stdin.close()
        self.worker.wait()
        subprocess.run(["git", "-C", str(self.repo), "worktree", "remove", "--force", str(self.tree)],
                       check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def ensure_lammps(install: bool) -> str | None:
    """The lmp executable; if absent and allowed (root with apt-get), install the Debian package."""
    exe = lammps.find_lammps()
    if exe is None and install and hasattr(os, "geteuid") and os.geteuid() == 0 and shutil.which("apt-get"):
        print("installing the Debian package lammps (apt-get install -y lammps) ...", file=sys.stderr)
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        for cmd in (["apt-get", "update", "-qq"], ["apt-get", "install", "-y", "-qq", "lammps"]):
            subprocess.run(cmd, env=env, check=False, stdout=subprocess.DEVNULL)
        exe = lammps.find_lammps()
    return exe


def _parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="kinwave bench md", description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default=",".join(map(str, DEFAULT_SIZES)),
                   help="comma-separated particle numbers N (tube length L = N / (rho0 W))")
    p.add_argument("--steps", type=int, default=0,
                   help="steps per timed run (default: about --particle-steps / N, at least 100)")
    p.add_argument("--particle-steps", type=float, default=1.0e7,
                   help="particle-steps per timed run when --steps is not given")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per engine and size (median)")
    p.add_argument("--warmup-time", type=float, default=1.0,
                   help="s of flow before timing (1 s: past the transient of the paper scene)")
    p.add_argument("--warmup-particle-steps", type=float, default=2.0e7,
                   help="cap on the warm-up's particle-steps (large N start less far into the flow)")
    p.add_argument("--engines", default=",".join(ENGINES), help=f"subset of {','.join(ENGINES)}")
    p.add_argument("--threads", default="1,2",
                   help="thread counts of the threaded time loop and force kernel (kinwave.md.parallel)")
    p.add_argument("--thread-min-size", type=int, default=37500,
                   help="time the threaded time loop and force kernel for sizes N >= this")
    p.add_argument("--skin", type=float, default=lammps.DEFAULT_SKIN, help="LAMMPS neighbour skin (cm)")
    p.add_argument("--baseline", default="",
                   help="comma-separated earlier commits of the engine timed in the same run, each REV or "
                        "REV+nocontract (that commit without FMA contraction), e.g. ee5e1b2,ee5e1b2+nocontract")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--install-lammps", action="store_true",
                   help="install the Debian package lammps if lmp is absent (root with apt-get only)")
    args = p.parse_args(argv)
    args.sizes = [int(s) for s in args.sizes.split(",") if s]
    args.engines = [e for e in args.engines.split(",") if e]
    args.threads = [int(t) for t in args.threads.split(",") if t]
    args.baseline = [b for b in args.baseline.split(",") if b]
    for spec in args.baseline:
        if spec.partition("+")[2] not in ("", "nocontract"):
            p.error(f"--baseline: {spec!r}: allowed REV or REV+nocontract")
    bad = [e for e in args.engines if e not in ENGINES]
    if bad:
        p.error(f"--engines: unknown {bad}; allowed {ENGINES}")
    if args.repeats < 1 or args.steps < 0 or any(n < 1 for n in args.sizes) or any(t < 1 for t in args.threads):
        p.error("--repeats, --sizes and --threads must be >= 1 and --steps >= 0")
    return args


def main(argv: list[str]) -> int:
    args = _parse(argv)
    os.environ["OMP_NUM_THREADS"] = "1"
    with tempfile.TemporaryDirectory(prefix="kinwave-bench-") as scratch:
        baselines = []
        try:
            for spec in args.baseline:
                baselines.append(Baseline(spec, Path(scratch)))
            return _bench(args, baselines)
        finally:
            for b in baselines:
                b.close()


def _bench(args: argparse.Namespace, baselines: list[Baseline]) -> int:
    timers = {e: _time_kinwave(e.removeprefix("kinwave-")) for e in args.engines if e != "lammps"}
    ours = list(timers)
    timers |= {f"baseline-{b.spec}-{e.removeprefix('kinwave-')}": b.timer(e.removeprefix("kinwave-"))
               for b in baselines for e in ours}
    missing_lammps = False
    if "lammps" in args.engines:
        if ensure_lammps(install=args.install_lammps) is None:
            missing_lammps = True
            print(json.dumps({"engine": "lammps", "error": lammps.INSTALL_HINT}), flush=True)
        else:
            timers["lammps"] = _time_lammps(args.skin)
    for n in args.sizes:
        tube, grains, state = flowing_state(n, warmup_time=args.warmup_time, seed=args.seed,
                                            warmup_particle_steps=args.warmup_particle_steps)
        steps = args.steps or default_steps(state.n_particles, args.particle_steps)
        work = state.n_particles * steps
        seconds: dict[str, list[float]] = {engine: [] for engine in timers}
        info: dict[str, list[dict]] = {engine: [] for engine in timers}
        threaded = {f"{e}@{t}": _time_kinwave(e.removeprefix("kinwave-"), t) for e in ours
                    if n >= args.thread_min_size for t in args.threads if t > 1}
        for engine in threaded:
            seconds[engine], info[engine] = [], []
        for engine, timed in (timers | threaded).items():  # compile (or load the cache) untimed
            if engine != "lammps":
                timed(state, tube, grains, COMPILE_STEPS)
        for _ in range(args.repeats):
            for engine, timed in (timers | threaded).items():
                s, extra = timed(state, tube, grains, steps)
                seconds[engine].append(s)
                info[engine].append(extra)
        rate = {e: work / statistics.median(v) for e, v in seconds.items()}
        cpu_rate = {e: work / statistics.median(x["cpu_seconds"] for x in v) for e, v in info.items()}
        for key, values in seconds.items():
            engine, _, threads = key.partition("@")
            row = {
                "engine": engine, "threads": int(threads or 1), "n_particles": state.n_particles, "start_time": state.time,
                "tube_length": tube.length, "steps": steps, "dt": PAPER_DT, "repeats": args.repeats,
                "seconds": statistics.median(values), "seconds_all": values,
                "particle_steps_per_s": rate[key],
                # per CPU second of the timed code (all threads): less hit by other jobs sharing the core
                "particle_steps_per_cpu_s": cpu_rate[key],
            }
            if threads:
                row["speedup_vs_serial"] = rate[key] / rate[engine]
            if engine in ours:
                for b in baselines:
                    old = f"baseline-{b.spec}-{engine.removeprefix('kinwave-')}"
                    row[f"speedup_vs_{b.spec}"] = rate[key] / rate[old]
                    row[f"speedup_vs_{b.spec}_cpu"] = cpu_rate[key] / cpu_rate[old]
            if engine == "lammps":
                row |= {"process_seconds": statistics.median(x["process_seconds"] for x in info[engine]),
                        "skin": args.skin,
                        "dangerous_builds": sum(x["dangerous_builds"] for x in info[engine])}
            elif "lammps" in rate:
                row["speedup_vs_lammps"] = rate[key] / rate["lammps"]
                row["speedup_vs_lammps_cpu"] = cpu_rate[key] / cpu_rate["lammps"]
            print(json.dumps(row), flush=True)
        if n >= args.thread_min_size:
            for row in kernel_threads(state, tube, grains, threads=args.threads, repeats=args.repeats,
                                      particle_evals=args.particle_steps):
                print(json.dumps(row), flush=True)
    return 1 if missing_lammps else 0


def kernel_threads(state: State, tube: Tube, grains: Grains, *, threads: list[int], repeats: int,
                   particle_evals: float) -> list[dict]:
    """Time the force kernel alone on ``state``: the engine's serial kernels (half list, the one its
    integrators use; full list) and the threaded engine's half-list kernel on each thread count
    (kinwave.md.parallel).

    ``steps`` here counts force evaluations of all N discs (no integration, no list rebuild), and
    ``particle_steps_per_s`` is N x evaluations / s; ``speedup_vs_serial`` is against the serial
    half-list kernel. Medians of ``repeats``, interleaved.
    """
    import numba

    from kinwave.md.engine import SKIN_RADII
    from kinwave.md.forces import accelerations_csr, accelerations_half_csr, force_params, half_work_arrays
    from kinwave.md.neighbours import build_csr, capacity
    from kinwave.md.parallel import accelerations_half_threaded

    x, v = state.positions, state.velocities
    n = len(x)
    skin = SKIN_RADII * grains.radius
    lists = {}
    for half in (False, True):
        cap = capacity(grains.radius, skin, 0.5 * grains.radius) + 1
        off, idx = np.zeros(n + 1, dtype=np.int64), np.empty(n * cap, dtype=np.int64)
        build_csr(x, tube.width, tube.length, 2 * grains.radius + skin, cap, off, idx, np.zeros_like(x), half)
        lists[half] = (off, idx)
    p = force_params(tube.width, tube.length, tube.gravity, grains.radius, grains.mass,
                     grains.k_n, grains.gamma_n, grains.gamma_s)
    acc, worst, partner = np.zeros((n, 2)), np.zeros(n), np.zeros(n, dtype=np.int64)
    off, idx = lists[True]
    calls = default_steps(n, particle_evals)
    work = {t: half_work_arrays(off, n, t, off[-1]) for t in [1, *threads]}
    variants: list[tuple[str, Callable[[], object], int]] = [
        ("serial-half-list", lambda: accelerations_half_csr(x, v, off, idx, *work[1], p, acc), 1),
        ("serial-full-list", lambda: accelerations_csr(x, v, *lists[False], p, acc, worst, partner), 1)]
    variants += [("threaded-half-list", lambda t=t: accelerations_half_threaded(x, v, off, idx, *work[t], p, acc), t)
                 for t in threads]
    for _, kernel, t in variants:  # compile (threaded variant: once per process) untimed
        numba.set_num_threads(t)
        kernel()
    seconds: dict[tuple[str, int], list[float]] = {(name, t): [] for name, _, t in variants}
    for _ in range(repeats):
        for name, kernel, t in variants:
            numba.set_num_threads(t)
            t0 = time.perf_counter()
            for _ in range(calls):
                kernel()
            seconds[(name, t)].append(time.perf_counter() - t0)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    serial = statistics.median(seconds[("serial-half-list", 1)])
    rows = []
    for (name, t), values in seconds.items():
        med = statistics.median(values)
        rows.append({"engine": f"kinwave-force-kernel-{name}", "threads": t, "n_particles": n,
                     "steps": calls, "repeats": repeats, "seconds": med, "seconds_all": values,
                     "particle_steps_per_s": n * calls / med, "speedup_vs_serial": serial / med})
    return rows
