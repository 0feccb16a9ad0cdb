"""kinwave.studies.md_speed_vs_error.study on a small scene (a 3 cm tube at the paper's W, grains,
rho0 and dt: N = 75), called directly: what the inputs determine is in the result, the measured
costs only in the timings, and the recommendation follows from both by the stated rule."""

from __future__ import annotations

import json

import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave.md.scene import Scene
from kinwave.studies.md_speed_vs_error import cost, measurements, setting
from kinwave.studies.md_speed_vs_error.result import SpeedVsError, Timings
from kinwave.studies.md_speed_vs_error.study import study

SMALL = ["scene.tube.length=3.0", "dts.verlet=[5e-5,1e-4]", "dts.gear5=[5e-5]", "observables.duration=1.5",
         "observables.replica_dt=5e-5", "observables.reference_runs=2", "scene.duration=1.5",
         "observables.settle=0.5", "observables.min_samples=20", "observables.n_blocks=4", "cost.repeats=1",
         "cost.duration=0.02", "recommendation.sweep_rho0=[25.0]", "stability.duration=0.1",
         "trajectory.divergence_duration=0.25", "energy.duration=0.002", "warmup.duration=0.3"]


@pytest.fixture(scope="module")
def small():
    cfg = stage_config("md_speed_vs_error", SMALL)
    sc = cfg.scene
    done = study(Scene.from_config(sc), rho0=sc.rho0, seed=sc.seed, integrator=sc.integrator,
                 conf=OmegaConf.to_container(cfg))
    # what the stage writes and its readers parse: the JSON form, read back
    return (SpeedVsError.from_json(json.loads(json.dumps(done.result.to_json()))).to_json(),
            Timings.from_json(json.loads(json.dumps(done.timings.to_json()))).to_json())


def test_measured_costs_are_only_in_the_timings(small):
    result, timings = small
    measured = set(result["trajectory"]) | {"verlet@1.25e-05"}  # every stable setting and the reference
    assert set(timings["cost"]) == measured == set(result["cost"]["settings"])
    assert all(c["cpu_s_per_simulated_s"] > 0 for c in timings["cost"].values())
    assert "cpu_s_per_simulated_s" not in json.dumps(result) and "seconds" not in json.dumps(result["cost"])
    assert timings["step_cost_measured"]["verlet"] == 1.0 and timings["step_cost_measured"]["gear5"] > 0
    assert isinstance(timings["model_ranks_as_measured"], bool)
    assert list(timings["phase_seconds"])[:2] == ["warm-up", "stability scan"] and "observables" in timings["phase_seconds"]


def test_the_measured_step_cost_compares_integrators_at_the_same_dt():
    # CPU s per simulated s: Verlet's step dearer at its larger dt, Gear-5 1.3x Verlet at 5e-5
    costs = {"verlet@5e-05": {"cpu_s_per_simulated_s": 0.4}, "verlet@0.0002": {"cpu_s_per_simulated_s": 0.2},
             "gear5@5e-05": {"cpu_s_per_simulated_s": 0.52}, "gear5@0.0001": {"cpu_s_per_simulated_s": 0.3}}
    settings = [("verlet", 5e-5), ("verlet", 2e-4), ("gear5", 5e-5), ("gear5", 1e-4)]
    got = cost.measured_step_cost(costs, settings)
    assert got["verlet"] == 1.0 and abs(got["gear5"] - 1.3) < 1e-12
    model = {setting.key(s): cost.model_cost(s, {"verlet": 1.0, "gear5": 1.3}) for s in settings}
    measured = {k: c["cpu_s_per_simulated_s"] for k, c in costs.items()}
    assert cost.ranks_alike(model, measured)
    measured["verlet@0.0002"] = 0.6   # dearer than verlet at 5e-5: the model's order no longer holds
    assert not cost.ranks_alike(model, measured)


def test_the_cost_model_is_step_cost_over_dt(small):
    result, _ = small
    step_cost = result["cost"]["step_cost"]
    for k, c in result["cost"]["settings"].items():
        integrator, dt = k.split("@")
        assert c == step_cost[integrator] / float(dt)


def test_recommendation_is_the_cheapest_accepted_setting(small):
    result, _ = small
    rows, cost = result["observables"]["bias"]["settings"], result["cost"]["settings"]
    accepted = {k: cost[k] for k, r in rows.items() if r["verdict"] == "accepted"}
    rec = result["recommendation"]["paper_scene"]
    cur = result["current_config"]
    if accepted:  # every setting here is far below its stability limit, so the margin admits it
        assert rec["key"] == min(accepted, key=accepted.get)
        assert cur["cost_over_recommended"] == cost[cur["key"]] / cost[rec["key"]]
    else:
        assert rec is None and cur["cost_over_recommended"] is None
    assert result["recommendation"]["sweep_scenes"] == {}  # the scene's own rho0 is not a second scene
    assert result["scene"]["N"] == 75 and cur["key"] == "verlet@5e-05"


def test_observable_runs_give_the_same_numbers_on_one_process_and_two():
    """The runs are independent (each a pure function of its start and setting): spreading them over
    two processes changes nothing but the wall time, a blow-up included."""
    import numpy as np

    from kinwave.md import Grains, Tube, initial_state

    tube, grains = Tube(length=3.0), Grains()
    states = [initial_state(tube, grains, 20.0, velocity_scale=10.0, rng=np.random.default_rng(s)) for s in (0, 1)]
    settings = [("verlet", 1e-4), ("gear5", 5e-5), ("gear5", 6e-4)]   # the last one blows up
    counts = {"verlet@0.0001": 2, "gear5@5e-05": 1, "gear5@0.0006": 2}
    kw = dict(counts=counts, duration=0.2, settle=0.05, sample_interval=5e-3, n_regions=3, n_blocks=2)
    one = measurements.observable_runs(states, tube, grains, settings, workers=1, **kw)
    two = measurements.observable_runs(states, tube, grains, settings, workers=2, **kw)
    assert one.keys() == two.keys()
    assert isinstance(one["gear5@0.0006"], str) and one["gear5@0.0006"] == two["gear5@0.0006"]
    for k in ("verlet@0.0001", "gear5@5e-05"):
        assert [json.dumps(o.as_dict()) for o in one[k]] == [json.dumps(o.as_dict()) for o in two[k]]


def test_the_result_reads_back_from_its_json_and_rejects_another_object():
    sections = {f: {"x": 1.5} for f in ("scene", "stability", "divergence", "trajectory", "trajectory_order",
                                        "energy", "energy_order", "observables", "cost", "recommendation",
                                        "current_config")}
    obj = {**sections, "horizon_s": 0.25, "amplification": 2.0}
    back = SpeedVsError.from_json(obj).to_json()
    # written in the fields' order, whatever the order read
    assert back == obj and list(back)[:5] == ["scene", "stability", "divergence", "horizon_s", "amplification"]
    with pytest.raises(ValueError, match=r"missing keys \['horizon_s'\], unknown keys \['horizon'\]"):
        SpeedVsError.from_json({**sections, "horizon": 0.25, "amplification": 2.0})
