"""Stage md_speed_vs_error on a reduced scene: it runs, writes and registers its outputs, and its
recommendation follows from its own numbers by the stated rule."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

from kinwave.io import catalog
from kinwave.studies.md_speed_vs_error.result import SpeedVsError, Timings

ROOT = Path(__file__).resolve().parents[1]
# The paper scene, but short: 2 s observable runs, few dts (verlet 1e-4 and the reference get 2
# runs), one cost repeat, no sweep scenes.
REDUCED = ["dts.verlet=[5e-5,1e-4,6e-4]", "dts.gear5=[5e-5,1e-4]", "observables.duration=2.0",
           "observables.replica_dt=5e-5", "observables.reference_runs=2",
           "scene.duration=2.0", "observables.settle=0.5", "observables.min_samples=50",
           "cost.repeats=1", "cost.duration=0.05", "recommendation.sweep_rho0=[]", "stability.duration=0.2",
           "trajectory.divergence_duration=0.25", "energy.duration=0.004", "warmup.duration=0.5"]


def test_reduced_stage_outputs_and_a_recommendation_derived_from_them(tmp_path: Path) -> None:
    env = dict(os.environ, MPLBACKEND="Agg")
    timings_file = tmp_path / "timings" / "timings.json"
    cmd = [sys.executable, str(ROOT / "stages" / "md_speed_vs_error.py"), *REDUCED,
           f"out_dir={tmp_path}", f"figures_dir={tmp_path}", f"timings_file={timings_file}"]
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    for name in ("md_speed_vs_error.json", "md_speed_vs_error.png"):
        assert (tmp_path / name).stat().st_size > 0
        assert catalog.entry_for(tmp_path / name, tmp_path) is not None
    r = json.loads((tmp_path / "md_speed_vs_error.json").read_text())
    timings = json.loads(timings_file.read_text())
    assert SpeedVsError.from_json(r).to_json() == r and Timings.from_json(timings).to_json() == timings
    # measured costs vary from run to run: only in the untracked timings file (and its figure)
    assert "cpu_s_per_simulated_s" not in json.dumps(r) and set(timings["cost"]) == set(r["cost"]["settings"])
    assert (timings_file.parent / "md_speed_vs_error_measured.png").stat().st_size > 0

    v = r["stability"]["verlet"]
    assert v["largest_stable_dt"] < v["first_unstable_dt"] == 6e-4  # 6e-4 is past the limit (4e-4)
    assert "time step dt = 0.0006 s" in v["blow_up_message"]
    assert "verlet@0.0006" not in r["trajectory"]  # unstable settings are not measured
    assert r["horizon_s"] == math.log(2.0) / r["divergence"]["rate_per_s"]

    rows = r["observables"]["bias"]["settings"]
    # runs in proportion to dt, run k of every setting from the warm state of seed k
    assert rows["verlet@0.0001"]["replicas"] == 2 and rows["verlet@0.0001"]["seeds"] == [0, 1]
    assert rows["verlet@1.25e-05"]["replicas"] == 2 and rows["verlet@5e-05"]["replicas"] == 1
    assert len(r["observables"]["runs"]["verlet@0.0001"]["replicas"]) == 2
    assert rows["verlet@0.0001"]["effective_duration_s"] == 2 * (2.0 - 0.5)
    fit = r["observables"]["bias"]["fits"]["mean_velocity"]
    assert set(fit["slope_err"]) == {"verlet", "gear5"} and fit["replica_dof"] >= 1
    cost = r["cost"]["settings"]
    accepted = {k: cost[k] for k, row in rows.items() if row["worst"] < r["recommendation"]["fraction"]}
    rec = r["recommendation"]["paper_scene"]
    # every accepted setting here (verlet <= 1e-4, gear5 5e-5) also survives 1.5 x its dt, the
    # stability margin, so the recommendation is the cheapest accepted one
    if accepted:
        assert rec is not None and cost[rec["key"]] == min(accepted.values())
    else:
        assert rec is None
    # resolution-limited exactly when a cheaper setting than the choice fails only by its error bar
    unresolved = [k for k, row in rows.items() if row["verdict"] == "unresolved"
                  and (rec is None or cost[k] < cost[rec["key"]])]
    assert sorted(r["recommendation"]["unresolved_cheaper"]) == sorted(unresolved)
    assert r["recommendation"]["resolution_limited"] == bool(unresolved)
    cur = r["current_config"]
    assert cur["key"] == "verlet@5e-05" and cur["matches_recommendation"] == (rec is not None and rec["key"] == cur["key"])
