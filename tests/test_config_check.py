"""Config checks name the key, the value and the allowed range; resource checks say how much is
needed and how much there is (kinwave.io.config_check, kinwave.md.run_config)."""

from __future__ import annotations

import math

import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave.io import config_check as cc
from kinwave.md import run_config


@pytest.mark.parametrize(("value", "ok"), [(1.5, True), (2, True), (0.0, False), (-1.0, False), (math.nan, False),
                                           (math.inf, False), (True, False), ("1.5", False), (None, False)])
def test_number(value: object, ok: bool) -> None:
    conf = {"a": {"b": value}}
    if ok:
        assert cc.number(conf, "a.b", lo=0.0, lo_open=True) == float(value)
    else:
        with pytest.raises(cc.ConfigError, match=r"config key 'a\.b' = .*: must be a finite number in \(0, inf\)"):
            cc.number(conf, "a.b", lo=0.0, lo_open=True)


@pytest.mark.parametrize("value", [-1, 1.5, 2.0, True, "3"])
def test_integer_refuses_negatives_floats_bools_strings(value: object) -> None:
    with pytest.raises(cc.ConfigError, match=r"config key 'seed' = .*: must be an integer in \[0, inf\)"):
        cc.integer({"seed": value}, "seed", lo=0)


def test_whole_multiple() -> None:
    assert cc.whole_multiple({"s": 5e-3}, "s", 5e-5, "dt") == 100   # decimal round-off is fine
    with pytest.raises(cc.ConfigError, match=r"'s' = 0\.00012345 s: must be a whole multiple of dt = 5e-05 s "
                                             r"\(nearest: 0\.0001 s\)"):
        cc.whole_multiple({"s": 1.2345e-4}, "s", 5e-5, "dt")
    with pytest.raises(cc.ConfigError, match=r"must be at least 100 x sample_interval"):
        cc.whole_multiple({"s": 1e-3}, "s", 5e-5, "sample_interval", at_least=100)


def test_missing_key_and_choice() -> None:
    with pytest.raises(cc.ConfigError, match=r"config key 'x\.y' is missing"):
        cc.lookup({"x": {}}, "x.y")
    with pytest.raises(cc.ConfigError, match=r"'integrator' = 'rk4' \(str\): must be one of verlet, gear5"):
        cc.choice({"integrator": "rk4"}, "integrator", ("verlet", "gear5"))


def test_resources_say_what_is_needed_and_what_there_is() -> None:
    with pytest.raises(cc.ResourceError, match=r"a run: needs about 2 GB of memory; 1 GB is available"):
        cc.fits_in_memory("a run", 2e9, have=int(1e9))
    assert cc.available_memory() > 0 and cc.free_disk("/nonexistent/below/tmp") > 0


def _md_conf(**changes: object) -> dict:
    conf = OmegaConf.to_container(stage_config("md_run", ["out_dir=/tmp/x"]))
    for key, value in changes.items():
        node = conf
        *parents, last = key.split(".")
        for p in parents:
            node = node[p]
        node[last] = value
    return conf


def test_the_paper_scene_plan() -> None:
    plan = run_config.check(_md_conf())
    assert (plan.n_particles, plan.n_steps, plan.sample_every, plan.checkpoint_every, plan.n_frames) == \
        (375, 600_000, 100, 40_000, 6001)


def test_a_tube_too_long_for_memory_is_refused_before_anything_is_allocated() -> None:
    with pytest.raises(cc.ResourceError, match=r"an MD run of 250000000 discs holding 902 frames: needs about "
                                               r"[\d.]+ TB of memory; [\d.]+ GB is available"):
        run_config.check(_md_conf(**{"tube.length": 1e7}))


def test_relations_between_values_name_the_keys() -> None:
    with pytest.raises(cc.ConfigError, match=r"tube\.width must be >= one diameter 2a = 0\.2, got 0\.1"):
        run_config.check(_md_conf(**{"tube.width": 0.1}))
    with pytest.raises(cc.ConfigError, match=r"'rho0' = 30\.0: must be a finite number in \(0, 25\.8\]"):
        run_config.check(_md_conf(rho0=30.0))
