"""The bad inputs, each tried and classed: in this process (the calls a stage makes before it
writes anything) or as the stage in a subprocess."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from tests.fault_fuzz.cases import (BIN_FIELDS_CASES, FLUX_DENSITY_CASES, INTERFACES_CASES, MD_BLOW_UP_CASES,
                                    MD_RUN_CASES, SCENE)
from tests.fault_fuzz.files import make_fields_file, make_trajectory
from tests.md_run_helpers import ROOT, SMALL, env


@dataclass
class Outcome:
    case: str
    expected: str
    verdict: str   # "clear" | "unclear" | "silent"
    said: str


def _classify(case: str, expected: str, error: str | None, traceback_shown: bool) -> Outcome:
    if error is None:
        return Outcome(case, expected, "silent", "exit 0")
    line = " ".join(error.split())[:200]
    clear = expected in error and not traceback_shown
    return Outcome(case, expected, "clear" if clear else "unclear", line)


_BASE: dict[str, object] = {}


def _compose(name: str, base: list[str], overrides: list[str]):
    """The config Hydra composes for ``base + overrides``: composed once per config, the overrides
    then parsed by Hydra's own override grammar and set (a key the config lacks goes through Hydra's
    full composition, which rejects it)."""
    from hydra import compose
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from omegaconf import OmegaConf

    if name not in _BASE:
        _BASE[name] = compose(config_name=name, overrides=base)
    cfg = _BASE[name].copy()
    parser = OverridesParser.create()
    for text in overrides:
        o = parser.parse_override(text)
        if OmegaConf.select(cfg, o.key_or_group, default="\0missing") == "\0missing":
            return compose(config_name=name, overrides=[*base, *overrides])
        OmegaConf.update(cfg, o.key_or_group, o.value(), force_add=False)
    return cfg


def _library_md_run(overrides: list[str], work: Path, blow_up: bool = False) -> tuple[str | None, bool]:
    """The checks stage md_run makes before it writes (a coarse dt's warning counts as what it
    says), and with ``blow_up`` the first simulated second of the small scene, as the stage runs it."""
    import warnings

    from kinwave.md import resumable, run_config
    from kinwave.md.scene import Scene
    from kinwave.pipeline import stage_wrapper

    out = work / "lib_out"
    try:
        cfg = _compose("md_run", [*SMALL, f"out_dir={out}"], overrides)
        conf = stage_wrapper.config_dict(cfg)
        stage_wrapper.check_config(conf, "md_run")   # the schema, as the stage wrapper checks it first
        folder = resumable.work_dir(work, out, resumable.fingerprint(conf))
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            run_config.check(conf, out_dir=conf["out_dir"], work_dir=folder)
        if blow_up:
            Scene.from_config({**conf, "duration": 1.0}).run(conf["rho0"], conf["seed"], integrator=conf["integrator"])
    except Exception as exc:  # noqa: BLE001 - every failure is classed
        clean = isinstance(exc, ValueError) or type(exc).__module__.startswith(("kinwave.", "hydra"))
        return f"{type(exc).__name__}: {exc}", not clean
    said = [f"warning: {w.message}" for w in seen if type(w.message).__module__.startswith("kinwave.")]
    return (" ".join(said) or None), False


def _library_interfaces(overrides: list[str]) -> tuple[str | None, bool]:
    from kinwave.pipeline import stage_wrapper

    try:
        cfg = _compose("interfaces", ["out_dir=/nonexistent-out"], overrides)
        stage_wrapper.check_config(stage_wrapper.config_dict(cfg), "interfaces")
    except Exception as exc:  # noqa: BLE001
        clean = isinstance(exc, ValueError) or "hydra" in type(exc).__module__
        return f"{type(exc).__name__}: {exc}", not clean
    return None, False


def _library_flux_density(fields_file: Path) -> tuple[str | None, bool]:
    from kinwave.analysis import fields

    try:
        fields.load(fields_file)
    except Exception as exc:  # noqa: BLE001
        return f"{type(exc).__name__}: {exc}", not isinstance(exc, ValueError)
    return None, False


def _library_bin_fields(overrides: list[str], trajectory: Path) -> tuple[str | None, bool]:
    from kinwave.analysis import field_inputs, fields
    from kinwave.pipeline import stage_wrapper

    try:
        cfg = _compose("bin_fields", ["fig1.t_end=0.1", "out_dir=/nonexistent-out"],
                       [f"trajectory={trajectory}", *overrides])
        conf = stage_wrapper.config_dict(cfg)   # resolved, as the stage wrapper hands it to stages/bin_fields.py
        stage_wrapper.check_config(conf, "bin_fields")
        field_inputs.check_config(conf)
        f = fields.from_h5md(conf["trajectory"], **conf["fields"], require_catalogued=True, scene=conf["scene"])
        field_inputs.check_window(conf["trajectory"], f.times, conf["fig1"]["t_start"], conf["fig1"]["t_end"])
    except Exception as exc:  # noqa: BLE001
        clean = isinstance(exc, ValueError) or type(exc).__module__.startswith(("kinwave.", "hydra"))
        return f"{type(exc).__name__}: {exc}", not clean
    return None, False


def stage_process(stage: str, args: list[str], cwd: Path) -> tuple[str | None, bool]:
    """Stage ``stage`` run with ``args`` in a subprocess from ``cwd``: what it said (its failure, or
    the warnings of a success; None for a silent success) and whether it showed a traceback."""
    res = subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], cwd=cwd, env=env(),
                         capture_output=True, text=True, timeout=600)
    text = res.stdout + res.stderr
    said = [line for line in text.splitlines() if line.strip() and not line.endswith((": started", " outputs"))
            and "[HYDRA]" not in line]
    if res.returncode == 0:   # a success counts only for what it warned about
        warned = [line for line in said if ": warning: " in line]
        return (" ".join(warned) or None), False
    return " ".join(said) or f"exit {res.returncode}", "Traceback" in text


def bad_inputs(work: Path, mode: str) -> list[Outcome]:
    """Every bad-input case, classed (``mode``: "library" or "process")."""
    from hydra import initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return _bad_inputs(work, mode)


def _bad_inputs(work: Path, mode: str) -> list[Outcome]:
    rows = []
    for overrides, expected in MD_RUN_CASES:
        case = "md_run " + " ".join(overrides)
        if mode == "library":
            err, tb = _library_md_run(overrides, work)
        else:
            err, tb = stage_process("md_run", [*SMALL, f"out_dir={work / 'proc_out'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    for overrides, expected in MD_BLOW_UP_CASES:
        case = "md_run (blow-up) " + " ".join(overrides)
        if mode == "library":
            err, tb = _library_md_run(overrides, work, blow_up=True)
        else:
            err, tb = stage_process("md_run", [*SMALL, "duration=1.0", "checkpoint_interval=1.0",
                                          f"out_dir={work / 'proc_out'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    # an empty sweep: the multirun itself (Hydra launches no job and would exit 0)
    err, tb = stage_process("md_run", ["-m", "seed=range(0)"], work)
    rows.append(_classify("md_run -m seed=range(0)", "launch no job", err, tb))
    for overrides, expected in INTERFACES_CASES:
        case = "interfaces " + " ".join(overrides)
        if mode == "library":
            err, tb = _library_interfaces(overrides)
        else:
            err, tb = stage_process("interfaces", [f"out_dir={work / 'if_out'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    for k, (overrides, damage, expected) in enumerate(BIN_FIELDS_CASES):
        traj = make_trajectory(work / f"traj{k}" / "t.h5", damage)
        case = "bin_fields " + (" ".join(overrides) or f"trajectory: {damage}")
        scene = [] if damage == "other_scene" else SCENE   # else the paper's scene, as conf/bin_fields.yaml
        if mode == "library":
            err, tb = _library_bin_fields([*scene, *overrides], traj)
        else:
            err, tb = stage_process("bin_fields", [f"trajectory={traj}", "fig1.t_end=0.1", *scene,
                                              f"out_dir={work / f'bf_out{k}'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    for k, (given, expected) in enumerate(FLUX_DENSITY_CASES):
        path = make_fields_file(work / f"fd{k}", given)
        if mode == "library":
            err, tb = _library_flux_density(path)
        else:
            err, tb = stage_process("flux_density", [f"fields_file={path}", f"out_dir={work / f'fd_out{k}'}"], work)
        rows.append(_classify(f"flux_density fields_file: {given}", expected, err, tb))
    rows.append(catalog_copies(work))
    return rows


def catalog_copies(work: Path) -> Outcome:
    """Two copies of one output share a catalogue id and one has lost its file: ``kinwave catalog
    show ID`` must show each copy's status, not one copy's "ok"."""
    from kinwave.io import catalog

    root = work / "copies"
    (root / "data" / "a").mkdir(parents=True, exist_ok=True)
    (root / "dvc.yaml").write_text("stages: {}\n")
    traj = make_trajectory(root / "data" / "a" / "t.h5", "unregistered")
    entry = catalog.register(traj, stage="md_run", config={}, seed=0, root=root)
    shutil.copytree(root / "data" / "a", root / "data" / "b")
    (root / "data" / "b" / "t.h5").unlink()
    res = subprocess.run([sys.executable, "-m", "kinwave.cli", "catalog", "--root", str(root), "show",
                          entry["id"]], capture_output=True, text=True, env=env(), timeout=300)
    try:
        shown = {c["path"]: c["status"] for c in json.loads(res.stdout).get("copies", [])}
    except ValueError:
        shown = {}
    case, expected = "kinwave catalog show ID (two copies, one lost)", "each copy's status"
    if shown == {"data/a/t.h5": "ok", "data/b/t.h5": "missing"}:
        return Outcome(case, expected, "clear", f"copies: {shown}")
    return Outcome(case, expected, "silent", " ".join((res.stdout + res.stderr).split())[:200])
