"""kinwave.interfaces.ensemble.study on a reduced config: the numbers against the exact results, the
paper's numbers beside ours, and no measured time among what the inputs determine."""

from __future__ import annotations

import json

import numpy as np
import pytest
from stage_config import stage_config

from kinwave.interfaces import ensemble

REDUCED = ["n0=600", "fig3.n0=60", "contrast.runs_paper=2", "contrast.runs_many=6", "contrast.n_linear=11",
           "contrast.n_log=12", "slope.runs=6", "count.n0=100", "count.seeds=30", "march.n0=300",
           "march.steps=[10,100]", "march.repeats=1"]


@pytest.fixture(scope="module")
def reduced():
    cfg = stage_config("interfaces", REDUCED)
    return cfg, ensemble.study(cfg, cfg.paper.interfaces)


def test_study_numbers_against_the_exact_results(reduced):
    cfg, res = reduced
    s = res.summary
    assert s["m0_theory"] == pytest.approx(2 * 0.25 / 3)   # 2W/3, W = (0.8 - 0.3) / 2
    # 6 runs of 600 regions: M(0) has s.e. ~ 2W/sqrt(15 * 600 * 6) ~ 1.8e-3; 5 s.e.
    assert abs(s["m0"] - s["m0_theory"]) < 5 * 0.5 / np.sqrt(15 * 600 * 6)
    assert s["n_at_0486"]["seeds"] == 30 and s["n_at_0486"]["t"] == cfg.paper.interfaces.fig3_t.value
    assert res.groups["count_at_t"]["count"][0].shape == (30,)


def test_the_papers_numbers_stand_beside_ours(reduced):
    _, res = reduced
    paper = res.summary["paper"]
    assert paper["n_at_0486"]["value"] == 33 and "33 interfaces" in paper["n_at_0486"]["quote"]
    assert paper["m0"]["value"] == pytest.approx(2 / 3)
    assert "(paper: 33;" in res.strips[1][2] and "(paper: 400)" in res.strips[0][2]


def test_measured_seconds_only_in_the_timings(reduced):
    _, res = reduced
    assert "seconds" not in json.dumps(res.summary)
    assert len(res.timings["marching"]) == 2 and res.timings["exact_seconds"] > 0


def test_an_ensemble_gives_the_same_numbers_on_one_process_and_two():
    """The runs are independent, each seeded by its own child of the seed: spreading them over two
    processes changes nothing but the wall time."""
    times = [0.0, 1e-3, 0.1]
    one, two = (ensemble.ensemble(300, 0.3, 0.8, times, 5, np.random.SeedSequence(7), workers=w,
                                  length=1.0, j0=1.0, r=1.0) for w in (1, 2))
    assert np.array_equal(one.count, two.count) and np.array_equal(one.contrast, two.contrast)
    assert one.count.shape == (5, 3) and one.count.dtype == np.int64 and np.all(one.count[:, 0] == 300)
