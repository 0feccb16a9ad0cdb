"""Cost of a setting and the stability scan: the cost model the recommendation ranks by, the
measured costs that check it, and the largest dt an integrator survives."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

import numpy as np

from kinwave.md.engine import BlowUpError, run
from kinwave.md.params import Grains, Tube
from kinwave.md.state import State
from kinwave.studies.md_speed_vs_error.setting import Setting, key, steps

COST_UNIT = "Verlet steps per simulated s"


def model_cost(setting: Setting, step_cost: Mapping[str, float]) -> float:
    """The cost the recommendation ranks by: ``step_cost[integrator] / dt``, in velocity-Verlet steps
    per simulated second (a step's CPU time relative to a Verlet step's, conf cost.step_cost).
    Unlike a measured time it is the same on every run and machine."""
    return float(step_cost[setting[0]]) / setting[1]


def measured_step_cost(costs: Mapping[str, Mapping[str, float]], settings: list[Setting]) -> dict[str, float | None]:
    """The CPU time of one step of each integrator relative to one Verlet step, from the measured
    ``costs`` (CPU s per simulated s of each setting): the median over the dts both were measured at
    of the ratio to Verlet's at the same dt (a step's cost grows with dt, as the neighbour list is
    rebuilt more often), the check of conf cost.step_cost; None for an integrator that shares no dt."""
    cpu = {s: costs[key(s)]["cpu_s_per_simulated_s"] for s in settings}
    out: dict[str, float | None] = {}
    for integrator in sorted({s[0] for s in settings}):
        ratios = [c / cpu[("verlet", s[1])] for s, c in cpu.items() if s[0] == integrator and ("verlet", s[1]) in cpu]
        out[integrator] = float(np.median(ratios)) if ratios else None
    return out


def ranks_alike(model: Mapping[str, float], measured: Mapping[str, float]) -> bool:
    """Whether ``model`` orders the settings by cost as ``measured`` does (every pair alike)."""
    keys = sorted(model)
    return all((model[a] < model[b]) == (measured[a] < measured[b]) for a in keys for b in keys if a != b)


def interleaved_costs(runs: dict[str, Callable[[], float]], repeats: int) -> dict[str, dict[str, float]]:
    """Wall (and CPU) seconds per simulated second of each of ``runs`` (each runs once and returns
    the simulated seconds it covered): median, min and max over ``repeats`` rounds, the runs
    interleaved within a round (A B C .. A B C ..) so a change of load on a shared machine hits all."""
    wall: dict[str, list[float]] = {k: [] for k in runs}
    cpu: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(repeats):
        for key, fn in runs.items():
            t0, c0 = time.perf_counter(), time.process_time()
            simulated = fn()
            wall[key].append((time.perf_counter() - t0) / simulated)
            cpu[key].append((time.process_time() - c0) / simulated)
    return {k: {"s_per_simulated_s": float(np.median(wall[k])), "min": float(np.min(wall[k])),
                "max": float(np.max(wall[k])), "cpu_s_per_simulated_s": float(np.median(cpu[k])),
                "repeats": repeats} for k in runs}


def survives(state: State, tube: Tube, grains: Grains, *, integrator: str, dt: float,
             duration: float, max_overlap: float) -> tuple[bool, str]:
    """Whether ``duration`` s from ``state`` run without the engine's blow-up guard firing; the
    guard's message if it fires."""
    n = steps(duration, dt)
    try:
        run(state, tube, grains, dt=dt, n_steps=n, integrator=integrator, sample_every=n, keep=False,
            max_overlap=max_overlap)
    except BlowUpError as exc:
        return False, str(exc)
    return True, ""


def stability_limit(state: State, tube: Tube, grains: Grains, *, integrator: str, dts: list[float],
                    duration: float, max_overlap: float) -> dict[str, object]:
    """Scan increasing ``dts``; the limit lies between the largest that survives ``duration`` and
    the first that blows up (every dt below that is tried too)."""
    rows = []
    for dt in sorted(dts):
        ok, msg = survives(state, tube, grains, integrator=integrator, dt=dt, duration=duration,
                           max_overlap=max_overlap)
        rows.append({"dt": dt, "stable": ok, "message": msg})
        if not ok:
            break
    stable = [r["dt"] for r in rows if r["stable"]]
    unstable = [r for r in rows if not r["stable"]]
    return {"integrator": integrator, "tested": rows, "duration_s": duration,
            "largest_stable_dt": max(stable) if stable else None,
            "first_unstable_dt": unstable[0]["dt"] if unstable else None,
            "blow_up_message": unstable[0]["message"] if unstable else None}
