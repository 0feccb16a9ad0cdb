"""``ref:`` references in stage configs: resolved from the nearest enclosing node, errors named."""

from __future__ import annotations

import pytest

from kinwave.pipeline.config_refs import ConfigRefError, resolve


def test_references_resolve_to_the_values_they_name() -> None:
    cfg = {"paper": {"md": {"dt": {"value": 5e-5}}}, "sweep": {"rho0": [10.0, 15.0]},
           "dt": "ref:paper.md.dt.value", "rho0": "ref:sweep.rho0.1", "grid": ["ref:sweep.rho0.0", 3]}
    out = resolve(cfg)
    assert out["dt"] == 5e-5 and out["rho0"] == 15.0 and out["grid"] == [10.0, 3]
    assert cfg["dt"] == "ref:paper.md.dt.value"  # the input is left as it was


def test_the_nearest_enclosing_node_wins() -> None:
    """md_run.yaml composed as the node ``md`` of another config finds its own md.paper and md.duration."""
    cfg = {"paper": {"dt": 1.0}, "duration": 99.0,
           "md": {"paper": {"dt": 2.0}, "duration": 15.0, "dt": "ref:paper.dt", "accuracy": {"duration_s": "ref:duration"}}}
    out = resolve(cfg)
    assert out["md"]["dt"] == 2.0 and out["md"]["accuracy"]["duration_s"] == 15.0


def test_a_reference_to_a_reference_is_followed() -> None:
    assert resolve({"a": 1, "b": "ref:a", "c": "ref:b"})["c"] == 1


@pytest.mark.parametrize("cfg, match", [
    ({"x": "ref:paper.md.dt"}, r"config key x: ref:paper.md.dt names nothing \(no enclosing node holds 'paper'\)"),
    ({"paper": {"md": {}}, "n": {"x": "ref:paper.md.dt"}}, r"config key n.x: ref:paper.md.dt names nothing \('dt' is missing\)"),
    ({"l": [1], "x": "ref:l.3"}, r"config key x: ref:l.3 names nothing"),
    ({"a": "ref:b", "b": "ref:a"}, r"refers to itself"),
])
def test_bad_references_name_the_key_and_the_path(cfg: dict, match: str) -> None:
    with pytest.raises(ConfigRefError, match=match):
        resolve(cfg)


def test_references_inside_a_longer_string_are_replaced_by_their_text() -> None:
    cfg = {"paper": {"u": [[10.0, -41]]}, "title": "U(rho0 = {ref:paper.u.0.0}), cm/s"}
    assert resolve(cfg)["title"] == "U(rho0 = 10.0), cm/s"


def test_a_nested_key_naming_its_own_name_takes_the_enclosing_value() -> None:
    """wave_velocity.yaml: ``md: {rho0: ref:rho0}`` is the stage's rho0, not md.rho0 itself."""
    out = resolve({"rho0": 22.5, "md": {"rho0": "ref:rho0", "grains": {"n": "ref:rho0"}}})
    assert out["md"]["rho0"] == 22.5 and out["md"]["grains"]["n"] == 22.5
