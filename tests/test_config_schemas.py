"""The typed schema of every stage config (kinwave.pipeline.schemas, checked by
kinwave.io.config_schema.validate in the stage wrapper before a stage runs).

The validator on a toy schema, type by type and range by range; every stage's config as Hydra
composes it (by default and with the overrides dvc.yaml passes) accepted by its schema, and a
string or NaN at one of its own numbers refused naming the key; a schema for every stage and a
config for every schema; and through a real stage, exit 2 and one line for a bad value and for a
key Hydra cannot compose, exit 1 and a traceback for a bug.
"""

from __future__ import annotations

import copy
import math
import os
import pkgutil
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, Literal

import pytest
import yaml
from dvc_pipeline import config_name, load_stages, stage_script
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave.io.config_check import ConfigError
from kinwave.io.config_schema import at_least, constraint, in_range, non_empty, omittable, positive, validate
from kinwave.pipeline import schemas, stage_wrapper

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


# --------------------------------------------------------------------------- the validator

@dataclass(frozen=True)
class Inner:
    t: float = positive()
    n: int = at_least(1)


@dataclass(frozen=True)
class Item:
    source: str = non_empty()
    weight: float = in_range(0, 1, hi_open=True)


@dataclass(frozen=True)
class Toy:
    seed: int = at_least(0)
    dt: float = positive()
    flag: bool
    name: str
    method: Literal["verlet", "gear5"]
    path: str | None
    grid: list[float] = at_least(0)
    point: tuple[float, float]
    by_name: dict[str, int]
    inner: Inner
    rows: list[Item]
    notes: Any
    wide: float = constraint(finite=False)
    extra: str = omittable()


GOOD: dict[str, Any] = {
    "seed": 0, "dt": 5e-5, "flag": True, "name": "", "method": "verlet", "path": None, "grid": [0.0, 2.5],
    "point": [1.0, 2], "by_name": {"a": 1}, "inner": {"t": 0.5, "n": 3},
    "rows": [{"source": "a.json", "weight": 0.0}, {"source": "b.json", "weight": 0.5}],
    "notes": {"anything": [1, "x", None]}, "wide": 1.0,
}


def _parts(key: str) -> list[str | int]:
    return [int(p) if p.isdigit() else p for p in re.findall(r"[^.\[\]]+", key)]


def _set(conf: dict[str, Any], key: str | tuple[Any, ...], value: Any) -> dict[str, Any]:
    """A deep copy of ``conf`` with ``value`` at ``key``: dotted (``rows[1].source``) or its parts."""
    out = copy.deepcopy(conf)
    *head, last = _parts(key) if isinstance(key, str) else key
    node: Any = out
    for part in head:
        node = node[part]
    node[last] = value
    return out


def _refused(conf: dict[str, Any], schema: type = Toy, **kw: Any) -> str:
    with pytest.raises(ConfigError) as info:
        validate(conf, schema, **kw)
    return str(info.value)


def test_a_good_config_passes_and_is_not_modified():
    before = copy.deepcopy(GOOD)
    assert validate(GOOD, Toy) is None
    assert GOOD == before and type(GOOD["point"]) is list and GOOD["point"][1] == 2 and type(GOOD["point"][1]) is int


@pytest.mark.parametrize("key, value", [
    ("dt", 1),                   # an int where a float belongs
    ("path", "data/x.h5"),       # the other arm of str | None
    ("point", (1.0, 2.0)),       # a tuple as well as a list
    ("wide", math.inf), ("wide", math.nan),   # a field that allows non-finite numbers
    ("rows[0].weight", 0.0),     # the closed lower bound of [0, 1)
    ("notes", float("nan")),     # Any: free-form
    ("extra", "given"),          # an omittable key, present
])
def test_allowed_values_pass(key, value):
    validate(_set(GOOD, key, value), Toy)


@pytest.mark.parametrize("key, value, message", [
    ("seed", True, "config key 'seed' = True (bool): must be an integer in [0, inf)"),
    ("seed", 1.0, "config key 'seed' = 1.0 (float): must be an integer in [0, inf)"),
    ("seed", "3", "config key 'seed' = '3' (str): must be an integer"),
    ("seed", -1, "config key 'seed' = -1: must be an integer in [0, inf)"),
    ("dt", "abc", "config key 'dt' = 'abc' (str): must be a finite number in (0, inf)"),
    ("dt", math.nan, "config key 'dt' = nan: must be a finite number in (0, inf)"),
    ("dt", math.inf, "config key 'dt' = inf: must be a finite number"),
    ("dt", -math.inf, "config key 'dt' = -inf: must be a finite number"),
    ("dt", 0, "config key 'dt' = 0: must be a finite number in (0, inf)"),
    ("dt", False, "config key 'dt' = False (bool): must be a finite number"),
    ("dt", None, "config key 'dt' = None (NoneType): must be a finite number"),
    ("flag", 1, "config key 'flag' = 1 (int): must be true or false"),
    ("flag", "true", "config key 'flag' = 'true' (str): must be true or false"),
    ("name", 3, "config key 'name' = 3 (int): must be a string"),
    ("method", "rk4", "config key 'method' = 'rk4' (str): must be one of verlet, gear5"),
    ("method", "VERLET", "config key 'method' = 'VERLET' (str): must be one of verlet, gear5"),
    ("path", 3, "config key 'path' = 3 (int): must be a string or null"),
    ("grid", 0.5, "config key 'grid' = 0.5 (float): must be a list, each item a finite number in [0, inf)"),
    ("grid", [0.1, -1.0], "config key 'grid[1]' = -1.0: must be a finite number in [0, inf)"),
    ("grid", [0.1, math.nan], "config key 'grid[1]' = nan: must be a finite number"),
    ("point", [1.0], "config key 'point' = [1.0]: must be a list of 2 items"),
    ("point", [1.0, "x"], "config key 'point[1]' = 'x' (str): must be a finite number"),
    ("by_name", {"a": 1.5}, "config key 'by_name.a' = 1.5 (float): must be an integer"),
    ("by_name", {1: 1}, "config key 'by_name[1]' = 1 (int): must be a string"),
    ("by_name", [1], "config key 'by_name' = [1] (list): must be a mapping"),
    ("inner", 3, "config key 'inner' = 3 (int): must be a mapping of t, n"),
    ("inner.t", math.nan, "config key 'inner.t' = nan: must be a finite number in (0, inf)"),
    ("inner.n", 0, "config key 'inner.n' = 0: must be an integer in [1, inf)"),
    ("rows[1].source", "", "config key 'rows[1].source' = '': must be a non-empty string"),
    ("rows[1].source", " ", "config key 'rows[1].source' = ' ': must be a non-empty string"),
    ("rows[0].weight", 1.0, "config key 'rows[0].weight' = 1.0: must be a finite number in [0, 1)"),
    ("rows[0].weight", -0.5, "config key 'rows[0].weight' = -0.5: must be a finite number in [0, 1)"),
    ("extra", 3, "config key 'extra' = 3 (int): must be a string"),
])
def test_refused_values_name_the_key_the_value_and_what_is_allowed(key, value, message):
    said = _refused(_set(GOOD, key, value))
    assert said.startswith(message), said


def test_a_key_the_schema_lacks_is_refused_with_the_parameters():
    assert _refused({**GOOD, "durration": 1}) == (
        "config key 'durration' is not a parameter of this stage; its parameters: seed, dt, flag, name, "
        "method, path, grid, point, by_name, inner, rows, notes, wide, extra")
    assert _refused(_set(GOOD, "inner.x", 1)) == (
        "config key 'inner.x' is not a parameter of this stage; the parameters under 'inner': t, n")


def test_a_key_the_config_lacks_is_refused_unless_omittable():
    conf = copy.deepcopy(GOOD)
    del conf["rows"][1]["weight"]
    assert _refused(conf) == "config key 'rows[1].weight' is missing (must be a finite number in [0, 1))"
    assert "extra" not in GOOD  # omittable: GOOD passes without it (test above)


def test_where_prefixes_every_key():
    assert _refused({"t": "abc", "n": 1}, Inner, where="md.inner") == \
        "config key 'md.inner.t' = 'abc' (str): must be a finite number in (0, inf)"
    assert _refused(3, Inner) == "the config = 3 (int): must be a mapping of t, n"  # type: ignore[arg-type]


def test_a_config_error_is_a_value_error_and_a_bad_schema_a_type_error():
    assert issubclass(ConfigError, ValueError)
    with pytest.raises(TypeError, match="not a dataclass"):
        validate({}, dict)

    @dataclass
    class Unsupported:
        s: set[int]

    with pytest.raises(TypeError, match="do not support"):
        validate({"s": {1}}, Unsupported)


# --------------------------------------------------------------------------- every stage

STAGES = load_stages()
SWEEP = yaml.safe_load((CONF / "sweep.yaml").read_text())


def _dvc_call(stage: dict[str, Any]) -> tuple[str, list[str]]:
    """The config a dvc.yaml stage composes and the overrides its command passes (a multirun's job
    at the sweep's first rho0 and seed)."""
    argv = shlex.split(" ".join(str(stage["cmd"]).split()))[2:]
    if "-m" in argv:
        argv = [a for a in argv if a != "-m"] + [f"rho0={SWEEP['rho0'][0]}", f"seed={SWEEP['seeds'][0]}"]
    if "--config-name" in argv:
        i = argv.index("--config-name")
        argv = argv[:i] + argv[i + 2:]
    return config_name(stage, stage_script(stage)), argv


CALLS = {name: _dvc_call(s) for name, s in STAGES.items()}
CONFIGS = sorted({c for c, _ in CALLS.values()})


@cache
def _composed(name: str, overrides: tuple[str, ...] = ()) -> dict[str, Any]:
    return OmegaConf.to_container(stage_config(name, list(overrides)))  # type: ignore[return-value]


@pytest.mark.parametrize("name", CONFIGS)
def test_the_default_config_of_every_stage_fits_its_schema(name):
    conf = _composed(name)
    before = copy.deepcopy(conf)
    stage_wrapper.check_config(conf, name)
    assert conf == before


@pytest.mark.parametrize("stage", list(STAGES))
def test_the_config_dvc_passes_fits_its_schema(stage):
    name, overrides = CALLS[stage]
    stage_wrapper.check_config(_composed(name, tuple(overrides)), name)


def _own_leaves(node: dict[Any, Any], prefix: tuple[Any, ...] = ()):
    """The key paths of the scalar leaves of a config file's own YAML (lists not entered)."""
    for k, v in node.items():
        if k in ("defaults", "hydra"):
            continue
        if isinstance(v, dict):
            yield from _own_leaves(v, (*prefix, k))
        elif not isinstance(v, list):
            yield (*prefix, k)


def _get(conf: dict[str, Any], path: tuple[Any, ...]) -> Any:
    for part in path:
        conf = conf[part]
    return conf


def _first_number(name: str) -> tuple[Any, ...]:
    """The key path of the first float (else int) leaf of the stage's own config file, as resolved
    (of the whole config for a file with no number of its own, such as a sweep's grid)."""
    conf = _composed(name)
    leaves = []
    own = list(_own_leaves(yaml.safe_load((CONF / f"{name}.yaml").read_text())))
    numbers = [p for p in own if type(_get(conf, p)) in (float, int)]
    for path in numbers or list(_own_leaves(conf)):
        value = _get(conf, path)
        if type(value) in (float, int):
            leaves.append((type(value) is not float, path))
    return min(leaves, key=lambda t: t[0])[1]


@pytest.mark.parametrize("name", CONFIGS)
@pytest.mark.parametrize("bad, shown", [("abc", "'abc' (str)"), (math.nan, "nan")])
def test_a_string_or_nan_at_a_number_of_every_stage_is_refused_naming_the_key(name, bad, shown):
    path = _first_number(name)
    with pytest.raises(ConfigError) as info:
        stage_wrapper.check_config(_set(_composed(name), path, bad), name)
    key = ".".join(map(str, path))
    assert str(info.value).startswith(f"config key '{key}' = {shown}"), str(info.value)


def test_the_numbers_picked_are_the_stages_own():
    picked = {name: ".".join(_first_number(name)) for name in ("interfaces", "md_sweep", "kinetic_limit", "metrics")}
    assert picked == {"interfaces": "length", "md_sweep": "duration", "kinetic_limit": "md.duration",
                      "metrics": "seed"}


def test_every_stage_has_a_schema_and_every_schema_a_config():
    scripts = sorted((ROOT / "stages").glob("*.py"))
    names = {config_name({"cmd": f"python stages/{p.name}"}, p) for p in scripts} | set(CONFIGS)
    assert not [n for n in sorted(names) if schemas.schema_for(n) is None]
    modules = [m.name.removeprefix(f"{schemas.__name__}.") for m in
               pkgutil.walk_packages(schemas.__path__, f"{schemas.__name__}.") if not m.ispkg]
    files = {m: CONF / ("base/hydra.yaml" if m == "base" else f"{m.replace('.', '/')}.yaml") for m in modules}
    assert {"paper", "base", "sweep", "analysis.fields", "analysis.steady", "analysis.waves"} <= set(files)
    assert not [str(f) for f in files.values() if not f.is_file()]
    assert schemas.schema_for("no_such_config") is None


# --------------------------------------------------------------------------- through a stage

def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    env.pop("KINWAVE_TRACEBACK", None)
    env.pop("HYDRA_FULL_ERROR", None)
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


def _interfaces(tmp_path: Path, *overrides: str) -> subprocess.CompletedProcess[str]:
    out = tmp_path / "out"
    return _run([str(ROOT / "stages" / "interfaces.py"), *overrides, f"out_dir={out}", f"figures_dir={out}",
                 f"timings_file={tmp_path / 'timings.json'}"], tmp_path)


def test_a_string_at_a_number_stops_the_stage_with_exit_2_and_one_line(tmp_path):
    res = _interfaces(tmp_path, "n0=abc")
    said = [line for line in res.stderr.splitlines() if line.strip() and not line.endswith(": started")]
    assert res.returncode == 2, res.stderr
    assert said == ["[kinwave] stage interfaces failed: ConfigError: config key 'n0' = 'abc' (str): "
                    "must be an integer in [1, inf)"], res.stderr
    assert not (tmp_path / "out").exists() and not (tmp_path / "timings.json").exists()


@pytest.mark.parametrize("override, message", [("foo=1", "Could not override 'foo'"),
                                               ("n0=[", "no viable alternative at input '['")])
def test_a_key_hydra_cannot_compose_exits_2_with_hydras_message(tmp_path, override, message):
    res = _interfaces(tmp_path, override)
    assert res.returncode == 2 and message in res.stderr, res.stderr
    assert "stage interfaces: started" not in res.stderr and not (tmp_path / "out").exists()


def test_a_bug_inside_a_stage_keeps_exit_1_and_its_traceback(tmp_path):
    (tmp_path / "stages").mkdir()
    (tmp_path / "conf").mkdir()
    (tmp_path / "conf" / "toy.yaml").write_text("x: 1\nout_dir: out\nhydra:\n  run:\n    dir: .hydra_runs\n")
    (tmp_path / "stages" / "toy.py").write_text(
        "from kinwave.pipeline.stage_wrapper import stage\n\n\n@stage('toy')\ndef main(cfg, out):\n"
        "    return {}['no such key']\n\n\nif __name__ == '__main__':\n    main()\n")
    res = _run(["stages/toy.py"], tmp_path)
    assert res.returncode == 1 and "Traceback" in res.stderr and "KeyError" in res.stderr, res.stderr
