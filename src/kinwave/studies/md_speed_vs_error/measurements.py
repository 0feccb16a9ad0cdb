"""The runs of the study: the divergence of two nearby runs, trajectory deviations and energy
balances against the reference, and the observable runs of every setting."""

from __future__ import annotations

import functools
import math

import numpy as np

from kinwave.md.energy import EnergyRecorder, energy_balance
from kinwave.md.engine import BlowUpError, run
from kinwave.md.params import Grains, Tube
from kinwave.md.state import State
from kinwave.studies.md_speed_vs_error.chaos import divergence_rate, rms_deviation
from kinwave.studies.md_speed_vs_error.observables import Observables, observables
from kinwave.studies.md_speed_vs_error.setting import Setting, key, multiple, steps
from kinwave.workers import map_in_order


def measure_divergence(state: State, tube: Tube, grains: Grains, *, integrator: str, dt: float,
                       duration: float, perturbation: float, ceiling: float, samples: int = 150,
                       **engine: float) -> dict[str, object]:
    """Two runs from ``state``, one with disc 0 moved by ``perturbation`` cm along x: their RMS
    separation against time and its exponential growth rate (:func:`divergence_rate`)."""
    n = steps(duration, dt)
    every = max(1, n // samples)
    kicked = state.copy()
    kicked.positions[0, 0] += perturbation
    a = run(state, tube, grains, dt=dt, n_steps=n, integrator=integrator, sample_every=every, **engine)
    b = run(kicked, tube, grains, dt=dt, n_steps=n, integrator=integrator, sample_every=every, **engine)
    sep = np.array([rms_deviation(p, q, tube.length) for p, q in zip(a.positions, b.positions)])
    rate = divergence_rate(a.times - a.times[0], sep, ceiling=ceiling)
    return {"times_s": (a.times - a.times[0]).tolist(), "separation_cm": sep.tolist(), "rate_per_s": rate,
            "integrator": integrator, "dt": dt, "perturbation_cm": perturbation, "ceiling_cm": ceiling}


def trajectory_deviations(state: State, tube: Tube, grains: Grains, settings: list[Setting], *,
                          horizon_s: float, reference: Setting, **engine: float) -> dict[str, dict[str, float]]:
    """RMS deviation (cm) from the reference run at the step of each setting nearest ``horizon_s``."""
    ref_int, ref_dt = reference
    want = {s: steps(horizon_s, s[1]) for s in settings}
    ref_steps = {s: n * multiple(s[1], ref_dt) for s, n in want.items()}
    every = math.gcd(*ref_steps.values())
    keep: dict[int, np.ndarray] = {}

    def grab(snap: State) -> None:
        if snap.step in ref_steps.values():
            keep[snap.step] = snap.positions.copy()

    run(state, tube, grains, dt=ref_dt, n_steps=max(ref_steps.values()), integrator=ref_int,
        sample_every=every, keep=False, on_sample=grab, include_start=False, **engine)
    out = {}
    for s, n in want.items():
        end = run(state, tube, grains, dt=s[1], n_steps=n, integrator=s[0], sample_every=n, keep=False,
                  **engine).final
        out[key(s)] = {"integrator": s[0], "dt": s[1], "time_s": n * s[1],
                       "rms_deviation_cm": rms_deviation(end.positions, keep[ref_steps[s]], tube.length)}
    return out


def _record(state: State, tube: Tube, grains: Grains, setting: Setting, n: int, **engine: float) -> EnergyRecorder:
    rec = EnergyRecorder(tube, grains)
    run(state, tube, grains, dt=setting[1], n_steps=n, integrator=setting[0], sample_every=1, keep=False,
        on_sample=rec, **engine)
    return rec


def energy_errors(state: State, tube: Tube, grains: Grains, settings: list[Setting], *, duration: float,
                  reference: Setting, **engine: float) -> dict[str, dict[str, object]]:
    """The energy balance of each setting over ~``duration`` s sampled at every step, with the
    quadrature floor (the balance of the reference trajectory sampled at the setting's spacing) and
    the dissipation error (its damping work against the reference's over the same interval, which
    is shorter than the chaos horizon, so the two runs still follow one another)."""
    ref_dt = reference[1]
    spans = {s: steps(duration, s[1]) for s in settings}
    ref_n = max(n * multiple(s[1], ref_dt) for s, n in spans.items())
    ref = _record(state, tube, grains, reference, ref_n, **engine).arrays()
    out: dict[str, dict[str, object]] = {"reference": energy_balance(ref, grains.mass, tube.gravity).as_dict()}
    for s, n in spans.items():
        k = multiple(s[1], ref_dt)
        floor = energy_balance({name: arr[: n * k + 1: k] for name, arr in ref.items()}, grains.mass,
                               tube.gravity)
        exact = energy_balance({name: arr[: n * k + 1] for name, arr in ref.items()}, grains.mass, tube.gravity)
        bal = energy_balance(_record(state, tube, grains, s, n, **engine).arrays(), grains.mass, tube.gravity)
        out[key(s)] = {"integrator": s[0], "dt": s[1], "time_s": n * s[1], **bal.as_dict(),
                       "quadrature_floor": floor.relative_error,
                       "dissipation_error": abs(bal.damping_work - exact.damping_work) / abs(exact.damping_work)}
    return out


def observable_runs(states: list[State], tube: Tube, grains: Grains, settings: list[Setting], *,
                    counts: dict[str, int], duration: float, settle: float, sample_interval: float,
                    n_regions: int, n_blocks: int, workers: int = 1,
                    **engine: float) -> dict[str, list[Observables] | str]:
    """The observables of ``counts[key(s)]`` runs of ``duration`` s of each setting s, run r from
    ``states[r]`` (the first ``settle`` s of each dropped), on ``workers`` processes; a setting one
    of whose runs blows up gets the guard's message of its first such run instead."""
    tasks = []
    for s in settings:
        n = counts[key(s)]
        if n > len(states):
            raise ValueError(f"{key(s)} needs {n} warm states, got {len(states)}")
        tasks += [(state, s) for state in states[:n]]
    one = functools.partial(_observable_run, tube=tube, grains=grains, duration=duration, settle=settle,
                            sample_interval=sample_interval, n_regions=n_regions, n_blocks=n_blocks, engine=engine)
    results = iter(map_in_order(one, tasks, workers=workers))
    out: dict[str, list[Observables] | str] = {}
    for s in settings:
        runs = [next(results) for _ in range(counts[key(s)])]
        failed = [(r, msg) for r, msg in enumerate(runs) if isinstance(msg, str)]
        out[key(s)] = f"replica {failed[0][0]}: {failed[0][1]}" if failed else runs
    return out


def _observable_run(task: tuple[State, Setting], *, tube: Tube, grains: Grains, duration: float, settle: float,
                    sample_interval: float, n_regions: int, n_blocks: int, engine: dict[str, float]) -> Observables | str:
    """The observables of one run (one task of :func:`observable_runs`), or the guard's message."""
    state, (integrator, dt) = task
    try:
        tr = run(state, tube, grains, dt=dt, n_steps=steps(duration, dt), integrator=integrator,
                 sample_every=max(1, int(round(sample_interval / dt))), **engine)
    except BlowUpError as exc:
        return str(exc)
    use = tr.times - tr.times[0] >= settle - 1e-12
    return observables(tr.times[use], tr.positions[use], tr.velocities[use], tube, n_regions=n_regions,
                       n_blocks=n_blocks)
