"""kinwave.md.scene: the scene of an md_run config and one in-process MD run binned into region fields."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinwave import md
from kinwave.analysis.fields import from_md_run as region_fields
from kinwave.md.scene import Scene

ROOT = Path(__file__).resolve().parents[1]


def test_scene_from_config_reads_the_md_run_config() -> None:
    conf = OmegaConf.load(ROOT / "conf" / "md_run.yaml")
    sc = Scene.from_config(conf)
    assert sc.tube == md.Tube(**conf.tube) and sc.grains == md.Grains(**conf.grains)
    assert (sc.dt, sc.duration, sc.frame_interval) == (conf.dt, conf.duration, conf.sample_interval)
    assert (sc.velocity_scale, sc.jitter) == (conf.init.velocity_scale, conf.init.jitter)
    assert (sc.skin, sc.max_overlap) == (conf.engine.skin, conf.engine.max_overlap)


@pytest.fixture(scope="module")
def small() -> Scene:
    """A 3 cm tube at the paper's W, grains and dt, 0.05 s (1000 steps), frames every 5 ms."""
    sc = Scene.from_config(OmegaConf.load(ROOT / "conf" / "md_run.yaml"))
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
