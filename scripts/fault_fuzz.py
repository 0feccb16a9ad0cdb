"""Fault-and-fuzz harness of the MD stages (stages/md_run.py, stages/bin_fields.py).

Two parts:

- bad inputs: every case of :data:`MD_RUN_CASES`, :data:`MD_BLOW_UP_CASES`, :data:`INTERFACES_CASES`,
  :data:`BIN_FIELDS_CASES` and :data:`FLUX_DENSITY_CASES` (a config override, or a damaged or
  wrong input file), an empty multirun and a catalogue id shared by a lost copy, is tried and
  classed as *clear* (the stage fails, or for a coarse dt warns, with a message that names the key
  or the file and shows no traceback), *unclear* (it fails otherwise) or *silent* (it succeeds,
  or a warning expected is not given). ``--inputs process`` runs each case as the stage in a
  subprocess; the default, ``--inputs library``, makes the same checks in this process (the calls
  the stage makes before it writes anything; a blow-up runs the engine on the small scene), ~100x faster.
- faults: random SIGKILLs of real runs (seeded), some also damaging the newest checkpoint, each
  resumed and compared bit for bit with an uninterrupted run; a second run on a live output folder;
  mistyped reruns over a finished run; kills of bin_fields; kills of ``dvc repro``; Ctrl-C of a
  run, resumed by the command its one line names; a full disk (a small tmpfs, as root) while the
  run checkpoints and while it writes its trajectory. A fault is *survived* when nothing finished was lost and every resumed
  run is bit for bit the uninterrupted one.

    python scripts/fault_fuzz.py                       # library inputs, 20 kills, every fault
    python scripts/fault_fuzz.py --inputs process --kills 60 --seed 1

Prints the tables in Markdown and the counts as the last line (JSON). Runs the stages from a
throwaway project folder (``--work``, a temporary one by default), one at a time.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from md_run_helpers import (  # noqa: E402
    SMALL, assert_same_run, checkpoints, env, fill_disk, small_tmpfs, wait_for_checkpoints,
)

# --------------------------------------------------------------------------- bad inputs
# (overrides, what the message must name). Each override is one bad value on the small scene.
MD_RUN_CASES: list[tuple[list[str], str]] = [
    (["duration=abc"], "'duration'"), (["duration=nan"], "'duration'"), (["duration=inf"], "'duration'"),
    (["duration=1e400"], "'duration'"), (["duration=-1"], "'duration'"), (["duration=0"], "'duration'"),
    (["duration=true"], "'duration'"), (["duration=1e-3"], "'duration'"), (["duration=0.00012345"], "'duration'"),
    (["dt=0"], "'dt'"), (["dt=-5e-5"], "'dt'"), (["dt=nan"], "'dt'"), (["dt=abc"], "'dt'"),
    (["dt=3e-5"], "'sample_interval'"), (["dt=1"], "'sample_interval'"),
    (["sample_interval=0"], "'sample_interval'"), (["sample_interval=-1"], "'sample_interval'"),
    (["sample_interval=1.2345e-4"], "'sample_interval'"), (["sample_interval=abc"], "'sample_interval'"),
    (["sample_interval=false"], "'sample_interval'"),
    (["checkpoint_interval=0"], "'checkpoint_interval'"), (["checkpoint_interval=0.0123"], "'checkpoint_interval'"),
    (["checkpoint_interval=nan"], "'checkpoint_interval'"), (["checkpoint_interval=-2"], "'checkpoint_interval'"),
    (["seed=-1"], "'seed'"), (["seed=1.5"], "'seed'"), (["seed=abc"], "'seed'"), (["seed=true"], "'seed'"),
    (["seed=2.0"], "'seed'"),
    (["rho0=0"], "'rho0'"), (["rho0=-3"], "'rho0'"), (["rho0=nan"], "'rho0'"), (["rho0=100"], "'rho0'"),
    (["rho0=abc"], "'rho0'"), (["rho0=0.01"], "'rho0'"), (["rho0=true"], "'rho0'"),
    (["integrator=rk4"], "'integrator'"), (["integrator=1"], "'integrator'"), (["integrator=VERLET"], "'integrator'"),
    (["tube.width=0"], "'tube.width'"), (["tube.width=0.1"], "tube.width"), (["tube.width=abc"], "'tube.width'"),
    (["tube.length=0.3"], "tube.length"), (["tube.length=inf"], "'tube.length'"), (["tube.length=-3"], "'tube.length'"),
    (["tube.gravity=-981"], "'tube.gravity'"), (["tube.gravity=abc"], "'tube.gravity'"),
    (["tube.gravity=nan"], "'tube.gravity'"),
    (["grains.radius=0"], "'grains.radius'"), (["grains.radius=nan"], "'grains.radius'"),
    (["grains.radius=0.6"], "tube.width"),
    (["grains.mass=0"], "'grains.mass'"), (["grains.mass=-1"], "'grains.mass'"), (["grains.mass=true"], "'grains.mass'"),
    (["grains.k_n=0"], "'grains.k_n'"), (["grains.k_n=inf"], "'grains.k_n'"),
    (["grains.gamma_n=-1"], "'grains.gamma_n'"), (["grains.gamma_s=nan"], "'grains.gamma_s'"),
    (["init.velocity_scale=-1"], "'init.velocity_scale'"), (["init.velocity_scale=inf"], "'init.velocity_scale'"),
    (["init.jitter=2"], "'init.jitter'"), (["init.jitter=abc"], "'init.jitter'"),
    (["engine.skin=0"], "'engine.skin'"), (["engine.skin=1"], "'engine.skin'"),
    (["engine.max_overlap=1.5"], "'engine.max_overlap'"), (["engine.max_overlap=0"], "'engine.max_overlap'"),
    (["engine.max_step=0"], "'engine.max_step'"), (["engine.max_step=3"], "'engine.max_step'"),
    (["progress=maybe"], "'progress'"), (["progress=1"], "'progress'"),
    (["out_dir="], "'out_dir'"),
    (["tube.length=1e7"], "of memory"), (["duration=1e7"], "of disk"),
    (["durration=1"], "durration"), (["grains.colour=red"], "grains.colour"),
    (["seed=99999999999999999999"], "'seed'"), (["seed=9223372036854775808"], "'seed'"),
    (["dt=2.5e-4", "sample_interval=5e-3"], "warning: config key 'dt'"),   # runs, warned: 3.5 steps a contact
]

# Blow-ups: the cause the guard must name (the engine run on the small scene).
MD_BLOW_UP_CASES: list[tuple[list[str], str]] = [
    (["tube.gravity=1e9"], "likely cause: tube.gravity"), (["grains.gamma_n=1e9"], "likely cause: the damping grains.gamma_n"),
    (["grains.gamma_n=3e4"], "likely cause: the damping grains.gamma_n"),
    (["grains.gamma_s=1e9"], "likely cause: the damping grains.gamma_s"),
    (["dt=1e-3", "sample_interval=5e-3"], "likely cause: the time step dt = 0.001 s is too large"),
]

INTERFACES_CASES: list[tuple[list[str], str]] = [
    (["slope.t_over_tc=[]"], "'slope.t_over_tc'"), (["march.steps=[]"], "'march.steps'"),
    (["late.t=0.3"], "'late.t'"), (["late.times=[]"], "'late.times'"),
    (["contrast.t_min_log=5", "contrast.t_max_log=2"], "'contrast.t_max_log'"),
    (["seed=99999999999999999999"], "'seed'"), (["n0=0"], "'n0'"), (["slope.t_over_tc=[0.1,-1]"], "'slope.t_over_tc[1]'"),
]

# (overrides, damage of the trajectory or None, what the message must name)
BIN_FIELDS_CASES: list[tuple[list[str], str | None, str]] = [
    (["fields.n_regions=0"], None, "'fields.n_regions'"), (["fields.n_regions=1.5"], None, "'fields.n_regions'"),
    (["fields.n_regions=abc"], None, "'fields.n_regions'"), (["fields.n_regions=-4"], None, "'fields.n_regions'"),
    (["fields.sample_interval=0"], None, "'fields.sample_interval'"),
    (["fields.sample_interval=-1"], None, "'fields.sample_interval'"),
    (["fields.sample_interval=nan"], None, "'fields.sample_interval'"),
    (["fields.sample_interval=0.003"], None, "sample_interval"),
    (["fields.sample_interval=100"], None, "need at least 2"),
    (["fig1.t_end=-1"], None, "'fig1.t_end'"), (["fig1.t_start=5", "fig1.t_end=4"], None, "'fig1.t_end'"),
    (["fig1.t_end=1000"], None, "'fig1.t_end'"), (["fig1.t_start=nan"], None, "'fig1.t_start'"),
    (["fig1.t_start=0.5", "fig1.t_end=0.5001"], None, "fig1.t_start"),
    (["seed=-2"], None, "'seed'"), (["trajectory=/nonexistent/t.h5"], None, "/nonexistent/t.h5"),
    ([], "nan_velocity", "non-finite velocity"), ([], "nan_position", "non-finite position"),
    ([], "inf_velocity", "non-finite velocity"), ([], "truncated", "has changed since it was registered"), ([], "gap", "frames are missing"),
    ([], "zero_frames", "holds 0 frames"), ([], "one_frame", "holds 1 frame"),
    ([], "changed", "has changed since it was registered"), ([], "incomplete", "marked incomplete"),
    ([], "unregistered", "has no catalogue entry"), ([], "empty_file", "has changed since it was registered"),
    ([], "other_scene", "is of another scene"), ([], "box_edges", "its parameters and its box disagree"),
    ([], "no_velocity", "lacks /particles/tube/velocity/value"), ([], "no_box_edges", "lacks /particles/tube/box/edges"),
    ([], "no_position_time", "lacks /particles/tube/position/time"), ([], "frames_differ", "do not agree"),
    ([], "fields_file", "is a fields file"), ([], "damaged_index", "is damaged"),
    (["seed=99999999999999999999"], None, "'seed'"),
]

# (what is given as fields_file, what the message must name)
FLUX_DENSITY_CASES: list[tuple[str, str]] = [
    ("trajectory", "is a trajectory (md_run's output), not a fields file"), ("no_velocity", "lacks /velocity"),
    ("missing", "no such file"), ("short_count", "do not agree"),
]

# The hand-made trajectory's scene (4 discs in 1 x 3 cm), as bin_fields must be told it.
SCENE = ["scene.width=1.0", "scene.length=3.0", f"scene.rho0={4 / 3.0!r}"]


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


def _process(stage: str, args: list[str], cwd: Path) -> tuple[str | None, bool]:
    res = subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], cwd=cwd, env=env(),
                         capture_output=True, text=True, timeout=600)
    text = res.stdout + res.stderr
    said = [line for line in text.splitlines() if line.strip() and not line.endswith((": started", " outputs"))
            and "[HYDRA]" not in line]
    if res.returncode == 0:   # a success counts only for what it warned about
        warned = [line for line in said if ": warning: " in line]
        return (" ".join(warned) or None), False
    return " ".join(said) or f"exit {res.returncode}", "Traceback" in text


def make_trajectory(path: Path, damage: str | None = None) -> Path:
    """A small hand-made trajectory (4 discs, 40 frames of 5 ms), registered, then damaged."""
    from kinwave import md
    from kinwave.io import catalog
    from kinwave.md import h5md

    import h5py

    rng = np.random.default_rng(1)
    n = {"zero_frames": 0, "one_frame": 1}.get(damage or "", 40)
    times = np.arange(n) * 5e-3
    if damage == "gap":
        times[20:] += 0.25
    pos = np.stack([np.full((n, 4), 0.5), rng.uniform(0, 3, (n, 4))], axis=2)
    vel = rng.normal(0, 10, (n, 4, 2))
    if damage in ("nan_velocity", "inf_velocity"):
        vel[7, 2, 1] = np.nan if damage == "nan_velocity" else np.inf
    if damage == "nan_position":
        pos[7, 2, 0] = np.nan
    path.parent.mkdir(parents=True, exist_ok=True)
    params = {"dt": 5e-5, "W": 1.0, "L": 3.0, "rho0": 4 / 3.0, "n_particles": 4}
    w = h5md.Writer.create(path, n_particles=4, box=(1.0, 3.0), parameters=params)
    for k in range(n):
        w.append(md.State(pos[k], vel[k], time=float(times[k]), step=100 * k))
    w.close(complete=damage != "incomplete")
    stage = "md_run"
    if damage == "fields_file":   # the fields of this trajectory, where the trajectory belongs
        from kinwave.analysis import fields
        from kinwave.io import provenance

        binned = fields.from_h5md(path, n_regions=3, sample_interval=5e-3)
        path.unlink()
        fields.save(path, binned, provenance.record({}, 0, "bin_fields", path.parent))
        stage = "bin_fields"
    with h5py.File(path, "r+") as fh:   # damaged as written: registered as it is
        if damage in ("no_velocity", "no_box_edges", "no_position_time"):
            del fh[{"no_velocity": "particles/tube/velocity", "no_box_edges": "particles/tube/box/edges",
                    "no_position_time": "particles/tube/position/time"}[damage]]
        elif damage == "box_edges":
            fh["particles/tube/box/edges"][1] = 5.0
        elif damage == "frames_differ":
            fh["particles/tube/velocity/value"].resize(n - 3, axis=0)
    if damage != "unregistered":
        catalog.register(path, stage=stage, config={}, seed=0, root=path.parent)
    if damage == "damaged_index":
        index = path.parent / f"md_run{catalog.INDEX_SUFFIX}"
        index.write_text(index.read_text()[:40])
    if damage == "truncated":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    elif damage == "empty_file":
        path.write_bytes(b"")
    elif damage == "changed":
        with h5py.File(path, "r+") as fh:
            fh["particles/tube/velocity/value"][3, 1, 1] = 123.0
    return path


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
            err, tb = _process("md_run", [*SMALL, f"out_dir={work / 'proc_out'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    for overrides, expected in MD_BLOW_UP_CASES:
        case = "md_run (blow-up) " + " ".join(overrides)
        if mode == "library":
            err, tb = _library_md_run(overrides, work, blow_up=True)
        else:
            err, tb = _process("md_run", [*SMALL, "duration=1.0", "checkpoint_interval=1.0",
                                          f"out_dir={work / 'proc_out'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    # an empty sweep: the multirun itself (Hydra launches no job and would exit 0)
    err, tb = _process("md_run", ["-m", "seed=range(0)"], work)
    rows.append(_classify("md_run -m seed=range(0)", "launch no job", err, tb))
    for overrides, expected in INTERFACES_CASES:
        case = "interfaces " + " ".join(overrides)
        if mode == "library":
            err, tb = _library_interfaces(overrides)
        else:
            err, tb = _process("interfaces", [f"out_dir={work / 'if_out'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    for k, (overrides, damage, expected) in enumerate(BIN_FIELDS_CASES):
        traj = make_trajectory(work / f"traj{k}" / "t.h5", damage)
        case = "bin_fields " + (" ".join(overrides) or f"trajectory: {damage}")
        scene = [] if damage == "other_scene" else SCENE   # else the paper's scene, as conf/bin_fields.yaml
        if mode == "library":
            err, tb = _library_bin_fields([*scene, *overrides], traj)
        else:
            err, tb = _process("bin_fields", [f"trajectory={traj}", "fig1.t_end=0.1", *scene,
                                              f"out_dir={work / f'bf_out{k}'}", *overrides], work)
        rows.append(_classify(case, expected, err, tb))
    for k, (given, expected) in enumerate(FLUX_DENSITY_CASES):
        path = make_fields_file(work / f"fd{k}", given)
        if mode == "library":
            err, tb = _library_flux_density(path)
        else:
            err, tb = _process("flux_density", [f"fields_file={path}", f"out_dir={work / f'fd_out{k}'}"], work)
        rows.append(_classify(f"flux_density fields_file: {given}", expected, err, tb))
    rows.append(catalog_copies(work))
    return rows


def make_fields_file(folder: Path, kind: str) -> Path:
    """What flux_density is given as its fields file: the trajectory itself, a fields file lacking
    its velocities or with fewer count frames than times, or nothing."""
    import h5py

    from kinwave.analysis import fields
    from kinwave.io import provenance

    traj = make_trajectory(folder / "t.h5")
    if kind == "trajectory":
        return traj
    if kind == "missing":
        return folder / "none.h5"
    path = fields.save(folder / "fields.h5", fields.from_h5md(traj, n_regions=3, sample_interval=5e-3),
                       provenance.record({}, 0, "bin_fields", folder))
    with h5py.File(path, "r+") as fh:
        if kind == "no_velocity":
            del fh["velocity"]
        else:
            short = fh["count"][:-2]
            del fh["count"]
            fh["count"] = short
    return path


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
    res = subprocess.run([sys.executable, "-m", "kinwave.pipeline.cli", "catalog", "--root", str(root), "show",
                          entry["id"]], capture_output=True, text=True, env=env(), timeout=300)
    try:
        shown = {c["path"]: c["status"] for c in json.loads(res.stdout).get("copies", [])}
    except ValueError:
        shown = {}
    case, expected = "kinwave catalog show ID (two copies, one lost)", "each copy's status"
    if shown == {"data/a/t.h5": "ok", "data/b/t.h5": "missing"}:
        return Outcome(case, expected, "clear", f"copies: {shown}")
    return Outcome(case, expected, "silent", " ".join((res.stdout + res.stderr).split())[:200])


# --------------------------------------------------------------------------- faults
@dataclass
class Fault:
    kind: str
    detail: str
    survived: bool
    note: str = ""


def _run_md(root: Path, out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    root.mkdir(parents=True, exist_ok=True)
    return subprocess.run([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, *args, f"out_dir={out}"],
                          cwd=root, env=env(), capture_output=True, text=True, timeout=900)


def _start_md(root: Path, out: Path, *args: str) -> subprocess.Popen[bytes]:
    root.mkdir(parents=True, exist_ok=True)
    return subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, *args, f"out_dir={out}"],
                            cwd=root, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def _kill(proc: subprocess.Popen[bytes]) -> bool:
    """SIGKILL the process group; whether it was still running."""
    alive = proc.poll() is None
    if alive:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    return alive


def _same(ref: Path, out: Path) -> tuple[bool, str]:
    try:
        assert_same_run(ref, out)
    except (AssertionError, OSError, KeyError) as exc:
        return False, f"differs: {str(exc).splitlines()[0][:120]}"
    return True, "bit for bit"


def _digest(files: list[Path]) -> dict[str, str]:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in files if p.is_file()}


def random_kill(work: Path, ref: Path, rng: np.random.Generator, k: int, damage: bool,
                extra: tuple[str, ...] = (), most_checkpoints: int = 12) -> Fault:
    """Kill a run (``extra`` overrides on the small scene, as the reference ``ref``) once a random
    number (0 .. ``most_checkpoints``) of checkpoints exist, plus 0-0.3 s; with ``damage`` cut its
    newest checkpoint in half; resume it and compare with ``ref``."""
    root = work / f"kill{k}"
    out = root / "out"
    wanted, lag = int(rng.integers(0, most_checkpoints + 1)), float(rng.uniform(0.0, 0.3))
    proc = _start_md(root, out, *extra)
    deadline = time.monotonic() + 300
    while len(checkpoints(root, out)) < wanted and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    time.sleep(lag)
    alive = _kill(proc)
    note = f"killed {lag:.2f} s after checkpoint {wanted}" + ("" if alive else " (had already finished)")
    if damage and checkpoints(root, out):
        newest = max(checkpoints(root, out), key=lambda p: p.stat().st_mtime_ns)
        os.truncate(newest, newest.stat().st_size // 2)
        note += f", {newest.name} cut in half"
    res = _run_md(root, out, *extra)
    ok, how = _same(ref, out) if res.returncode == 0 else (False, res.stderr.strip().splitlines()[-1][:120])
    shutil.rmtree(root, ignore_errors=True)
    return Fault("SIGKILL of md_run, resumed" + (" after damage" if damage else ""), note, ok, how)


def concurrent(work: Path, ref: Path) -> Fault:
    root = work / "concurrent"
    out = root / "out"
    first = _start_md(root, out)
    deadline = time.monotonic() + 120
    while not checkpoints(root, out) and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    os.killpg(first.pid, signal.SIGSTOP)  # the first run holds its lock, however slow the second starts
    try:
        second = _run_md(root, out)
    finally:
        os.killpg(first.pid, signal.SIGCONT)
    rc = first.wait(timeout=900)
    refused = second.returncode == 2 and "is being written by" in second.stderr
    ok, how = _same(ref, out) if rc == 0 else (False, f"first run exit {rc}")
    return Fault("second md_run on a live out_dir", "same config, same out_dir", refused and ok,
                 f"second refused: {refused}; first: {how}")


def mistyped_reruns(work: Path, ref: Path) -> list[Fault]:
    root = work / "rerun"
    out = root / "out"
    shutil.copytree(ref, out)
    files = [out / n for n in ("trajectory.h5", "final_state.npz", "md_run.catalog.json")]
    before = _digest(files)
    faults = []
    for bad in (["integrator=rk4"], ["duration=-1"], ["seed=abc"], ["dt=3e-5"], ["tube.length=1e7"]):
        res = _run_md(root, out, *bad)
        kept = _digest(files) == before
        faults.append(Fault("mistyped rerun over a finished run", " ".join(bad), res.returncode != 0 and kept,
                            f"exit {res.returncode}, finished files {'unchanged' if kept else 'CHANGED'}"))
    return faults


def kill_bin_fields(work: Path, ref: Path, rng: np.random.Generator, n: int) -> list[Fault]:
    root = work / "bf"
    root.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, str(ROOT / "stages" / "bin_fields.py"), f"trajectory={ref / 'trajectory.h5'}",
           "fields.n_regions=3", "fig1.t_end=1.0", "scene.length=3.0", "scene.rho0=20", f"out_dir={root / 'out'}"]
    first = subprocess.run(cmd, cwd=root, env=env(), capture_output=True, text=True, timeout=600)
    if first.returncode != 0:
        return [Fault("SIGKILL of bin_fields", "first run", False, first.stderr.strip()[-200:])]
    outs = sorted(p for p in (root / "out").iterdir() if not p.name.startswith("."))
    before = _digest(outs)
    faults = []
    for _ in range(n):
        wait = float(rng.uniform(0.2, 3.0))
        proc = subprocess.Popen(cmd, cwd=root, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        time.sleep(wait)
        alive = _kill(proc)
        after = _digest(outs)
        # killed: every output as it was; finished: every output whole and registered again
        whole = after == before or (not alive and set(after) == set(before))
        faults.append(Fault("SIGKILL of bin_fields", f"killed {wait:.2f} s after start"
                            + ("" if alive else " (had finished)"), whole,
                            "outputs unchanged" if after == before else "outputs rewritten whole"))
        before = after
    return faults


def dvc_repro_kill(work: Path, ref: Path) -> Fault:
    dvc = Path(sys.executable).with_name("dvc")
    if not dvc.exists():
        return Fault("kill of dvc repro", "dvc not installed", False, "not run")
    repo = work / "dvc_project"
    repo.mkdir(parents=True, exist_ok=True)
    names = ["trajectory.h5", "final_state.npz", "md_run.catalog.json"]
    outs = "\n".join(f"      - data/md/paper/{n}" for n in names)
    (repo / "dvc.yaml").write_text(f"stages:\n  md_paper:\n    cmd: {sys.executable} {ROOT / 'stages' / 'md_run.py'} "
                                   f"out_dir=data/md/paper {' '.join(SMALL)}\n    outs:\n{outs}\n")
    subprocess.run([str(dvc), "init", "--no-scm", "-q"], cwd=repo, env=env(), check=True)
    out = repo / "data" / "md" / "paper"
    proc = subprocess.Popen([str(dvc), "repro", "-s", "md_paper"], cwd=repo, env=env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 180
    while len(checkpoints(repo, out)) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    _kill(proc)
    res = subprocess.run([str(dvc), "repro", "-s", "md_paper"], cwd=repo, env=env(), capture_output=True,
                         text=True, timeout=900)
    resumed = "resuming from" in res.stdout + res.stderr
    ok, how = _same(ref, out) if res.returncode == 0 else (False, (res.stdout + res.stderr)[-200:])
    return Fault("kill of dvc repro -s md_paper", "killed after 2 checkpoints", ok and resumed,
                 f"resumed: {resumed}; {how}")


def ctrl_c(work: Path, ref: Path, rng: np.random.Generator) -> Fault:
    """SIGINT (Ctrl-C) after a random number (1-3, of the run's 15) of checkpoints: one line, exit
    130, naming the command that resumes; that command, run, must end bit for bit where the
    reference ends."""
    root = work / "ctrl_c"
    out = root / "out"
    wanted = int(rng.integers(1, 4))
    root.mkdir(parents=True, exist_ok=True)
    # as at a terminal: a process started in the background (`&`) inherits SIGINT ignored
    proc = subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, f"out_dir={out}"], cwd=root,
                            env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_for_checkpoints(proc, root, out, wanted)
    if proc.poll() is not None:
        return Fault("Ctrl-C of md_run", f"after checkpoint {wanted}", False, "the run ended before the signal")
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=300)[1]
    lines = [line for line in err.splitlines() if line.strip() and not line.endswith(": started")]
    one = len(lines) == 1 and "interrupted (Ctrl-C)" in lines[0] and "is kept" in lines[0] and "Traceback" not in err
    command = lines[0].split("to resume, rerun: ", 1)[-1] if one else ""
    if proc.returncode != 130 or not one or not command.startswith("python "):
        return Fault("Ctrl-C of md_run", f"after checkpoint {wanted}", False, f"exit {proc.returncode}: {err[-200:]}")
    res = subprocess.run([sys.executable, *command.split()[1:]], cwd=root, env=env(), capture_output=True,
                         text=True, timeout=900)
    ok, how = _same(ref, out) if res.returncode == 0 else (False, res.stderr[-200:])
    shutil.rmtree(root, ignore_errors=True)
    return Fault("Ctrl-C of md_run, resumed by the command it names", f"after checkpoint {wanted}", ok,
                 f"one line, exit 130; {how}")


def disk_full(work: Path, ref: Path) -> Fault:
    """The disk of the whole run (a 24 MB tmpfs) fills while it checkpoints."""
    with small_tmpfs(work / "small_disk", "24m") as mnt:
        if mnt is None:
            return Fault("disk full", "needs root to mount a tmpfs", False, "not run")
        root = mnt / "project"
        out = root / "out"
        root.mkdir()
        log = work / "disk_full.log"
        with open(log, "wb") as sink:
            proc = subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, f"out_dir={out}"],
                                    cwd=root, env=env(), stdout=sink, stderr=subprocess.STDOUT)
        wait_for_checkpoints(proc, root, out)
        filler = fill_disk(mnt)
        rc = proc.wait(timeout=900)
        text = log.read_text()
        clean = rc == 2 and "No space left on device" in text and "Traceback" not in text
        filler.unlink()
        res = _run_md(root, out)
        ok, how = _same(ref, out) if res.returncode == 0 else (False, res.stderr[-200:])
        return Fault("disk full during md_run (24 MB tmpfs)", f"exit {rc}", clean and ok,
                     f"clean error: {clean}; resumed: {how}")


def disk_full_trajectory(work: Path, ref: Path) -> Fault:
    """The disk of out_dir (a small tmpfs, as root) fills while the run goes, its checkpoints on
    another disk: the run finishes, then cannot write its trajectory. One line, exit 2, no crash;
    once there is room, the rerun writes it from the checkpoints, bit for bit."""
    with small_tmpfs(work / "small_out_disk", "24m") as mnt:
        if mnt is None:
            return Fault("disk full writing the trajectory", "needs root to mount a tmpfs", False, "not run")
        root, out = work / "full_traj", mnt / "out"
        root.mkdir(parents=True, exist_ok=True)
        proc = subprocess.Popen([sys.executable, str(ROOT / "stages" / "md_run.py"), *SMALL, f"out_dir={out}"],
                                cwd=root, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        wait_for_checkpoints(proc, root, out)
        filler = fill_disk(mnt)
        err = proc.communicate(timeout=900)[1]
        said = [line for line in err.splitlines() if line.strip() and not line.endswith(": started")]
        clean = proc.returncode == 2 and len(said) == 1 and "No space left on device writing the trajectory" in said[0]
        filler.unlink()
        again = _run_md(root, out)
        ok, how = _same(ref, out) if again.returncode == 0 else (False, again.stderr[-200:])
        return Fault("disk full writing the trajectory (24 MB tmpfs)", f"exit {proc.returncode}", clean and ok,
                     f"one clean line: {clean}; rerun: {how}")


def faults(work: Path, n_kills: int, rng: np.random.Generator, *, bin_field_kills: int = 5,
           slow: bool = True) -> list[Fault]:
    ref = work / "reference" / "out"
    res = _run_md(work / "reference", ref)
    if res.returncode != 0:
        raise RuntimeError(f"the reference run failed: {res.stderr[-500:]}")
    found = [random_kill(work, ref, rng, k, damage=(k % 3 == 2)) for k in range(n_kills)]
    found.append(concurrent(work, ref))
    found += mistyped_reruns(work, ref)
    found += kill_bin_fields(work, ref, rng, bin_field_kills)
    found.append(ctrl_c(work, ref, rng))
    if slow:
        found.append(dvc_repro_kill(work, ref))
        found.append(disk_full(work, ref))
        found.append(disk_full_trajectory(work, ref))
    return found


# --------------------------------------------------------------------------- report
def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(c.replace("|", "/") for c in row) + " |" for row in rows]
    return "\n".join(lines)


def counts(inputs: list[Outcome], found: list[Fault]) -> dict[str, int]:
    return {"bad_inputs_tried": len(inputs),
            "clear": sum(o.verdict == "clear" for o in inputs),
            "unclear": sum(o.verdict == "unclear" for o in inputs),
            "silent": sum(o.verdict == "silent" for o in inputs),
            "faults_injected": len(found), "faults_survived": sum(f.survived for f in found)}


def main(argv: list[str] | None = None) -> dict[str, int]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inputs", choices=("library", "process"), default="library")
    ap.add_argument("--kills", type=int, default=20, help="random SIGKILLs of md_run (default 20)")
    ap.add_argument("--seed", type=int, default=0, help="seeds the kill times")
    ap.add_argument("--work", type=Path, default=None, help="folder for the throwaway runs")
    ap.add_argument("--no-faults", action="store_true", help="the bad inputs only")
    args = ap.parse_args(argv)
    work = args.work or Path(tempfile.mkdtemp(prefix="kinwave-fault-fuzz-"))
    work.mkdir(parents=True, exist_ok=True)
    clock = time.perf_counter()
    inputs = bad_inputs(work, args.inputs)
    print(f"## Bad inputs ({args.inputs})\n")
    print(_table(["input", "expected in the message", "verdict", "what happened"],
                 [[o.case, o.expected, o.verdict, o.said] for o in inputs]))
    found: list[Fault] = []
    if not args.no_faults:
        try:
            found = faults(work, args.kills, np.random.default_rng(args.seed))
        except Exception:  # noqa: BLE001 - a harness failure is reported, not hidden
            traceback.print_exc()
            raise
        print("\n## Faults\n")
        print(_table(["fault", "detail", "survived", "note"],
                     [[f.kind, f.detail, "yes" if f.survived else "NO", f.note] for f in found]))
    summary = counts(inputs, found)
    summary["wall_s"] = round(time.perf_counter() - clock, 1)
    print("\n" + json.dumps(summary))
    if args.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return summary


if __name__ == "__main__":
    main()
