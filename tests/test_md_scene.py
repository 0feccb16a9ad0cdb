"""kinwave.md.scene: the scene of an md_run config and one in-process MD run binned into region fields."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from stage_config import stage_config

from kinwave import md
from kinwave.analysis.fields import from_md_run as region_fields
from kinwave.md.scene import Scene


def test_scene_from_config_reads_the_md_run_config() -> None:
    conf = stage_config("md_run")
    sc = Scene.from_config(conf)
    assert sc.tube == md.Tube(**conf.tube) and sc.grains == md.Grains(**conf.grains)
    assert (sc.dt, sc.duration, sc.frame_interval) == (conf.dt, conf.duration, conf.sample_interval)
    assert (sc.velocity_scale, sc.jitter) == (conf.init.velocity_scale, conf.init.jitter)
    assert (sc.skin, sc.max_overlap) == (conf.engine.skin, conf.engine.max_overlap)


def test_scene_parameters_are_the_papers_symbols_of_the_scene() -> None:
    conf = stage_config("md_run")
    sc = Scene.from_config(conf)
    p = sc.parameters(18.7, 3, "gear5")
    assert (p["rho0"], p["seed"], p["integrator"]) == (18.7, 3, "gear5")
    assert (p["W"], p["L"], p["a"], p["m"], p["g"]) == (conf.tube.width, conf.tube.length, conf.grains.radius,
                                                         conf.grains.mass, conf.tube.gravity)
    assert (p["k_n"], p["gamma_n"], p["gamma_s"], p["dt"]) == (1.0e6, 5.0e2, 5.0e2, 5.0e-5)  # the paper's
    # N = rho0 W L, as the initial state draws it
    assert p["n_particles"] == sc.initial_state(18.7, 3).n_particles == round(18.7 * 15.0)


@pytest.fixture(scope="module")
def small() -> Scene:
    """A 3 cm tube at the paper's W, grains and dt, 0.05 s (1000 steps), frames every 5 ms."""
    sc = Scene.from_config(stage_config("md_run"))
    return dataclasses.replace(sc, tube=dataclasses.replace(sc.tube, length=3.0), duration=0.05)


def test_region_fields_of_one_run(small: Scene) -> None:
    f = region_fields(small, 10.0, 4, integrator="verlet", n_regions=3, sample_interval=1e-2)
    n = md.n_particles(small.tube, 10.0)
    assert f.counts.shape == (6, 3) and np.all(f.counts.sum(axis=1) == n)
    np.testing.assert_allclose(f.times, np.arange(6) * 1e-2, atol=1e-12)
    assert f.parameters == {"rho0": 10.0, "seed": 4, "dt": small.dt, "integrator": "verlet",
                            "m": small.grains.mass, "W": small.tube.width, "L": 3.0}
    again = region_fields(small, 10.0, 4, integrator="verlet", n_regions=3, sample_interval=1e-2)
    assert np.array_equal(f.counts, again.counts) and np.array_equal(f.velocity, again.velocity, equal_nan=True)


def test_region_fields_refuses_frames_between_steps(small: Scene) -> None:
    with pytest.raises(ValueError, match="sample_interval = 7e-05 s must be a positive whole multiple of dt"):
        region_fields(dataclasses.replace(small, frame_interval=7e-5), 10.0, 0, integrator="verlet",
                      n_regions=3, sample_interval=1e-2)
