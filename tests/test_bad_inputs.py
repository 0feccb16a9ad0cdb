"""Bad inputs of every class refused in one line that names the key or the file and what is wrong
(or, for a coarse time step, warned about): the interface model's lists and bounds, seeds, an empty
multirun, the cause of a blow-up, the files bin_fields and flux_density read, and a catalogue id
whose copies differ. One test per class, each case of the class a parameter."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from kinwave import md
from kinwave.analysis import field_inputs, fields
from kinwave.io import catalog, provenance
from kinwave.io.config_check import SEED_MAX, ConfigError
from kinwave.md import h5md, run_config, step_limits
from kinwave.pipeline import stage_wrapper
from kinwave.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[1]


def _conf(name: str, overrides: list[str]) -> dict:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return stage_wrapper.config_dict(compose(config_name=name, overrides=["out_dir=/nonexistent-out", *overrides]))


@pytest.mark.parametrize(("overrides", "said"), [
    (["slope.t_over_tc=[]"], "config key 'slope.t_over_tc' = []: must be a non-empty list"),
    (["march.steps=[]"], "config key 'march.steps' = []: must be a non-empty list"),
    (["late.times=[]"], "config key 'late.times' = []: must be a non-empty list"),
    (["late.t=0.3"], "config key 'late.t' = 0.3: must be one of late.times = [0.1, 0.5, 2.0]"),
    (["contrast.t_min_log=5", "contrast.t_max_log=2"],
     "config key 'contrast.t_max_log' = 2: must be greater than contrast.t_min_log = 5"),
])
def test_interfaces_lists_and_bounds_are_refused_naming_the_key(overrides, said):
    conf = _conf("interfaces", overrides)
    with pytest.raises(ConfigError) as exc:
        stage_wrapper.check_config(conf, "interfaces")
    assert str(exc.value).startswith(said)
    stage_wrapper.check_config(_conf("interfaces", []), "interfaces")  # the committed config passes


@pytest.mark.parametrize("stage", ["md_run", "interfaces", "bin_fields"])
def test_a_seed_beyond_64_bits_is_refused_at_composition(stage, tmp_path):
    with pytest.raises(ConfigError, match=rf"config key 'seed' = {SEED_MAX + 1}: must be an integer in "
                                          rf"\[0, {SEED_MAX}\]"):
        stage_wrapper.check_config(_conf(stage, [f"seed={SEED_MAX + 1}"]), stage)
    stage_wrapper.check_config(_conf(stage, [f"seed={SEED_MAX}"]), stage)
    with h5py.File(tmp_path / "seed.h5", "w") as fh:
        fh.attrs["seed"] = SEED_MAX   # the largest seed is what a provenance attribute holds


def test_a_seed_beyond_64_bits_is_refused_by_md_run_checks():
    conf = _conf("md_run", ["tube.length=3.0", "rho0=20"])
    with pytest.raises(ConfigError, match="'seed'"):
        run_config.check({**conf, "seed": SEED_MAX + 1})


def test_a_multirun_of_no_job_exits_2_naming_the_sweep(tmp_path):
    res = subprocess.run([sys.executable, str(ROOT / "stages" / "md_run.py"), "-m", "seed=range(0)"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, res.stderr
    assert "[kinwave] stage md_run failed: the multirun would launch no job: 'seed=range(0)' sweeps no value" \
        in res.stderr
    assert "Traceback" not in res.stderr


def test_a_coarse_dt_is_warned_about_and_the_paper_dt_is_not():
    conf = _conf("md_run", [])
    with warnings.catch_warnings():
        warnings.simplefilter("error", step_limits.ResolutionWarning)
        run_config.check(conf)                     # the paper's dt: 17 steps a contact at 172 cm/s
    with pytest.warns(step_limits.ResolutionWarning,
                      match=r"config key 'dt' = 0\.00025: a contact lasts 3\.5 steps .* dt <= 8\.7e-05 s gives 10"):
        run_config.check({**conf, "dt": 2.5e-4, "sample_interval": 5e-3})


# the closed forms against the undamped contact integrated by scipy (kinwave.md.collision, rtol 1e-12):
# docs/md.md's undamped Hertz time of a disc-disc contact at 200 cm/s is 0.843 ms. rel=1e-6: the
# ODE's contact end is located by its event search to ~1e-9 s of 8e-4 s; rel=1e-3: the docs print 3 digits
@pytest.mark.parametrize("wall", [False, True])
def test_the_step_limits_closed_forms(wall):
    from kinwave.md import collision

    undamped = md.Grains(gamma_n=0.0, gamma_s=0.0)
    exact = collision.contact_ode(undamped, 200.0, wall)
    assert step_limits.hertz_contact_time(undamped, 200.0, wall) == pytest.approx(exact.duration, rel=1e-6)
    assert step_limits.hertz_max_overlap(undamped, 200.0, wall) == pytest.approx(exact.max_overlap, rel=1e-6)
    assert step_limits.hertz_contact_time(undamped, 200.0) == pytest.approx(0.843e-3, rel=1e-3)


@pytest.mark.parametrize(("tube", "grains", "dt", "cause"), [
    (md.Tube(width=1.0, length=3.0, gravity=1e9), md.Grains(), 5e-5, "tube.gravity = 1e+09"),
    (md.Tube(width=1.0, length=3.0), md.Grains(gamma_n=1e9), 5e-5, "the damping grains.gamma_n = 1e+09"),
    (md.Tube(width=1.0, length=3.0), md.Grains(gamma_s=2e4), 5e-5, "the damping grains.gamma_s = 20000"),
    (md.Tube(width=1.0, length=3.0), md.Grains(), 1e-3, "the time step dt = 0.001 s is too large"),
])
def test_a_blow_up_is_blamed_on_its_cause(tube, grains, dt, cause):
    state = md.initial_state(tube, grains, 20.0, velocity_scale=5.0, rng=np.random.default_rng(3))
    with pytest.raises(md.BlowUpError, match="likely cause: " + cause.replace("+", r"\+")):
        md.run(state, tube, grains, dt=dt, n_steps=2000, sample_every=100)


# --------------------------------------------------------------------------- the files of bin_fields

W, L, N, FRAMES = 1.0, 3.0, 4, 40
SCENE = {"width": W, "length": L, "rho0": N / (W * L)}


def _trajectory(path: Path) -> Path:
    rng = np.random.default_rng(1)
    params = {"dt": 5e-5, "W": W, "L": L, "rho0": N / (W * L), "n_particles": N}
    w = h5md.Writer.create(path, n_particles=N, box=(W, L), parameters=params)
    for k in range(FRAMES):
        w.append(md.State(np.stack([np.full(N, 0.5), rng.uniform(0, L, N)], axis=1), rng.normal(0, 10, (N, 2)),
                          time=k * 5e-3, step=100 * k))
    w.close(complete=True)
    return path


def _prov(root: Path) -> dict:
    return provenance.record({}, 0, "bin_fields", root)


def _damage(path: Path, kind: str) -> None:
    with h5py.File(path, "r+") as fh:
        if kind.startswith("del "):
            del fh[kind[4:]]
        elif kind == "short velocity":
            fh["particles/tube/velocity/value"].resize(FRAMES - 3, axis=0)
        elif kind == "box":
            fh["particles/tube/box/edges"][1] = 5.0
        elif kind == "discs":
            fh["parameters"].attrs["n_particles"] = 60


@pytest.mark.parametrize(("kind", "said"), [
    ("other scene", "is of another scene: L = 3 (config scene.length = 15); rho0 = 1.33333 (config scene.rho0 "
                    "= 25); to bin it, pass scene.length=3 scene.rho0=1.33333"),
    ("box", "its parameters and its box disagree (L = 3 but the box edge is 5)"),
    ("discs", "holds 4 discs, its parameters say n_particles = 60"),
    ("del particles/tube/velocity", "lacks /particles/tube/velocity/value: not a whole md_run trajectory"),
    ("del particles/tube/box/edges", "lacks /particles/tube/box/edges"),
    ("del particles/tube/position/time", "lacks /particles/tube/position/time"),
    ("short velocity", "positions (40, 4, 2), velocities (37, 4, 2) and times (40,) do not agree"),
    ("fields file", "is a fields file (bin_fields' output), not a trajectory"),
])
def test_a_trajectory_that_is_not_what_binning_needs_is_named(tmp_path, kind, said):
    path = _trajectory(tmp_path / "t.h5")
    scene = SCENE
    if kind == "other scene":
        scene = {"width": 1.0, "length": 15.0, "rho0": 25.0}
    elif kind == "fields file":
        f = fields.from_h5md(path, n_regions=3, sample_interval=5e-3, scene=SCENE)
        fields.save(path := tmp_path / "fields.h5", f, _prov(tmp_path))
    else:
        _damage(path, kind)
    with pytest.raises(field_inputs.TrajectoryError) as exc:
        fields.from_h5md(path, n_regions=3, sample_interval=5e-3, scene=scene)
    message = str(exc.value)
    assert str(path) in message and said in message and "\n" not in message


@pytest.mark.parametrize(("kind", "said"), [
    ("trajectory", "is a trajectory (md_run's output), not a fields file"),
    ("del velocity", "lacks /velocity: not written by bin_fields"),
    ("short count", "time (40,), count (38, 3) and velocity (40, 3) do not agree with its 3 regions"),
    ("missing", "no such file"),
])
def test_a_fields_file_that_is_not_one_is_named(tmp_path, kind, said):
    traj = _trajectory(tmp_path / "t.h5")
    path = fields.save(tmp_path / "fields.h5", fields.from_h5md(traj, n_regions=3, sample_interval=5e-3),
                       _prov(tmp_path))
    if kind == "trajectory":
        path = traj
    elif kind == "missing":
        path = tmp_path / "none.h5"
    else:
        with h5py.File(path, "r+") as fh:
            if kind == "del velocity":
                del fh["velocity"]
            else:
                data = fh["count"][:-2]
                del fh["count"]
                fh["count"] = data
    with pytest.raises(field_inputs.FieldsFileError) as exc:
        fields.load(path)
    assert str(path) in str(exc.value) and said in str(exc.value)


def test_a_damaged_md_run_index_is_reported_as_damaged(tmp_path):
    path = _trajectory(tmp_path / "t.h5")
    catalog.register(path, stage="md_run", config={}, seed=0, root=tmp_path)
    index = tmp_path / "md_run.catalog.json"
    index.write_text(index.read_text()[:40])
    with pytest.raises(field_inputs.TrajectoryError,
                       match=rf"trajectory {path}: catalogue index {index} is damaged \(not readable JSON"):
        fields.from_h5md(path, n_regions=3, sample_interval=5e-3, require_catalogued=True)


def test_catalog_show_gives_each_copy_its_status(tmp_path, capsys):
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")   # the catalogue's root is a repository
    a = _trajectory(tmp_path / "data" / "a" / "t.h5")
    entry = catalog.register(a, stage="md_run", config={}, seed=0, root=tmp_path)
    shutil.copytree(tmp_path / "data" / "a", tmp_path / "data" / "b")
    (tmp_path / "data" / "b" / "t.h5").unlink()   # the second copy has lost its file
    assert cli_main(["catalog", "--root", str(tmp_path), "show", entry["id"]]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["status"] == "ok"
    assert sorted((c["path"], c["status"]) for c in shown["copies"]) == [("data/a/t.h5", "ok"),
                                                                         ("data/b/t.h5", "missing")]
