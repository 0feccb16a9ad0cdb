"""md_run on LAMMPS over two MPI ranks (``engine.backend=lammps``) against kinwave's own engine on the
same reduced scene: the same files in the same layout, the same first frames before the flow
decorrelates, the same steady statistics, and bin_fields reading its trajectory unchanged. Bad
engine settings stop the stage with one line and exit 2 before anything is written.

The tests that run LAMMPS need ``lmp`` (with GRANULAR) and ``mpirun``; they are skipped, saying
which is missing, only where one is absent.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from md_run_helpers import ROOT, env

from kinwave.analysis import fields
from kinwave.io import catalog
from kinwave.io.config_check import ConfigError
from kinwave.md import backend, lammps
from kinwave.studies.lammps_comparison import mean_velocity, z_score

MISSING = [what for what, found in (("LAMMPS (lmp)", lammps.find_lammps()), ("mpirun", shutil.which("mpirun")))
           if found is None]
needs_mpi = pytest.mark.skipif(bool(MISSING), reason=f"{' and '.join(MISSING)} not found: {lammps.INSTALL_HINT}")


# The reduced scene of the analysis reference tests (tests/analysis_reduced.py): N = 135 discs, the
# paper's grains and dt; 1.5 s = 30,000 steps, cut at 0.75 s into two LAMMPS runs (a continuation
# is exercised). In this scene the centre-of-mass velocity settles by ~0.4 s (its overshoot at
# 0.2-0.3 s, as in the paper scene, conf/md_run.yaml): statistics from 0.5 s on.
SCENE = ["rho0=15", "tube.length=7.5", "tube.width=1.2", "duration=1.5", "checkpoint_interval=0.75",
         "progress=false", "seed=2"]
# bin_fields checks the trajectory against the scene it is told to bin (the paper's by default)
BIN_SCENE = ["scene.rho0=15", "scene.length=7.5", "scene.width=1.2"]
STEADY = 0.5
N_DISCS = 135
# Two ranks whatever the machine's cores (--oversubscribe), yielding the core while waiting for the
# other rank (a loaded test machine otherwise spins through its time slices).
LAUNCHER = "engine.mpi_launcher='mpirun --oversubscribe --mca mpi_yield_when_idle 1'"
ON_LAMMPS = ["engine.backend=lammps", "engine.mpi_ranks=2", LAUNCHER]


def _stage(root: Path, stage: str, *args: str) -> subprocess.CompletedProcess[str]:
    root.mkdir(parents=True, exist_ok=True)
    return subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], cwd=root, env=env(),
                          capture_output=True, text=True, timeout=900)


def _conf(**engine: object) -> dict:
    return {"integrator": "verlet",
            "engine": {"backend": "kinwave", "mpi_ranks": 1, "mpi_launcher": "mpirun", **engine}}


def test_the_default_engine_is_kinwave_and_records_nothing_more() -> None:
    chosen = backend.check(_conf())
    assert chosen.name == "kinwave" and chosen.parameters() == {}


@pytest.mark.parametrize(("engine", "message"), [
    ({"backend": "gromacs"}, "'engine.backend' = 'gromacs' (str): must be one of kinwave, lammps"),
    ({"mpi_ranks": 0}, "'engine.mpi_ranks' = 0: must be"),
    ({"backend": "lammps", "mpi_ranks": 2, "mpi_launcher": "/nonexistent/mpirun"},
     "'engine.mpi_launcher' = '/nonexistent/mpirun': '/nonexistent/mpirun' not found on PATH"),
])
def test_bad_engine_settings_name_the_key(engine: dict, message: str) -> None:
    if engine.get("backend") == "lammps" and lammps.find_lammps() is None:
        pytest.skip(lammps.INSTALL_HINT)
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        backend.check(_conf(**engine))


def test_missing_lammps_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KINWAVE_LMP", "/nonexistent/lmp")
    with pytest.raises(ConfigError, match="'engine.backend' = 'lammps': LAMMPS .* was not found"):
        backend.check(_conf(backend="lammps"))


def test_lammps_has_no_gear5() -> None:
    if lammps.find_lammps() is None:
        pytest.skip(lammps.INSTALL_HINT)
    with pytest.raises(ConfigError, match="'integrator' = 'gear5': .* must be verlet"):
        backend.check({**_conf(backend="lammps"), "integrator": "gear5"})


@pytest.mark.parametrize("bad", [["engine.backend=gromacs"], ["engine.backend=lammps", "engine.mpi_ranks=0"],
                                 ["engine.backend=lammps", "engine.mpi_ranks=2", "engine.mpi_launcher=/no/mpirun"]],
                         ids=["backend", "ranks", "launcher"])
def test_the_stage_stops_with_one_line_and_writes_nothing(tmp_path: Path, bad: list[str]) -> None:
    res = _stage(tmp_path, "md_run", *SCENE, *bad, f"out_dir={tmp_path / 'out'}")
    failed = [ln for ln in res.stderr.splitlines() if "failed" in ln]
    assert res.returncode == 2 and len(failed) == 1 and "config key 'engine." in failed[0], res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists() and not (tmp_path / ".kinwave" / "checkpoints").exists()


# Slow: the fixture's four stage runs (two of them MPI) took most of this file's 4.9 min at load 17
# on 2 cores.
@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The reduced scene run by kinwave and by LAMMPS on 2 ranks, each binned by bin_fields."""
    root = tmp_path_factory.mktemp("backends")
    outs = {}
    for name, extra in (("kinwave", []), ("lammps", ON_LAMMPS)):
        out = root / name
        res = _stage(root, "md_run", *SCENE, *extra, f"out_dir={out}")
        assert res.returncode == 0, res.stderr
        res = _stage(root, "bin_fields", f"trajectory={out / 'trajectory.h5'}", "fields.n_regions=5",
                     "fig1.t_end=1.0", *BIN_SCENE, f"out_dir={out / 'bf'}", f"figures_dir={out / 'bf'}")
        assert res.returncode == 0, res.stderr
        outs[name] = out
    outs["root"] = root
    return outs


def _datasets(path: Path) -> dict[str, tuple]:
    found = {}
    with h5py.File(path) as fh:
        fh.visititems(lambda name, obj: found.setdefault(name, (obj.shape, obj.dtype, obj.chunks))
                      if isinstance(obj, h5py.Dataset) else None)
    return found


@needs_mpi
@pytest.mark.slow
def test_the_lammps_run_writes_what_kinwave_writes(runs: dict[str, Path]) -> None:
    k, m = (runs[n] / "trajectory.h5" for n in ("kinwave", "lammps"))
    assert _datasets(k) == _datasets(m)
    with h5py.File(k) as a, h5py.File(m) as b:
        assert b.attrs["complete"]
        for key in ("position/step", "position/time", "velocity/step", "velocity/time"):
            np.testing.assert_array_equal(a[f"particles/tube/{key}"][...], b[f"particles/tube/{key}"][...])
        np.testing.assert_array_equal(a["particles/tube/box/edges"][...], b["particles/tube/box/edges"][...])
        pa, pb = dict(a["parameters"].attrs), dict(b["parameters"].attrs)
    assert (pb.pop("backend"), pb.pop("mpi_ranks")) == ("lammps", 2)
    assert pa.pop("config_fingerprint") != pb.pop("config_fingerprint")
    assert pa == pb
    with np.load(runs["kinwave"] / "final_state.npz") as a, np.load(runs["lammps"] / "final_state.npz") as b:
        assert set(a.files) == set(b.files)
        assert (int(a["step"]), float(a["time"])) == (int(b["step"]), float(b["time"])) == (30000, 1.5)
        assert b["positions"].shape == (N_DISCS, 2) and b["positions"].dtype == np.float64
        assert (b["positions"][:, 1] >= 0).all() and (b["positions"][:, 1] < 7.5).all()
    for out in (runs["kinwave"], runs["lammps"]):
        for name in ("trajectory.h5", "final_state.npz"):
            entry = catalog.entry_for(out / name, runs["root"])
            assert entry is not None and catalog.status(entry, runs["root"]).state == "ok"
    assert not list((runs["root"] / ".kinwave" / "checkpoints").rglob("*.npz"))  # cleared once finished


@needs_mpi
@pytest.mark.slow
def test_the_first_frame_after_the_start_is_the_same_motion(runs: dict[str, Path]) -> None:
    """Frame 0 is the same seeded start, to the bit. 5 ms (100 steps) in, the same discs in the same
    order have made the same moves: the engines differ by O(dt) in the damping velocity of their
    integrators (docs/lammps.md), which the first collisions amplify; measured here 4.5e-4 cm against
    a largest displacement of 0.055 cm (0.8 %). The bound, 5 %, is what that leaves room for: a
    disc order mixed up would be off by ~1 cm, gravity missing by g t^2 / 2 = 0.012 cm (22 %)."""
    with h5py.File(runs["kinwave"] / "trajectory.h5") as a, h5py.File(runs["lammps"] / "trajectory.h5") as b:
        xa, xb = (f["particles/tube/position/value"][:2] for f in (a, b))
    np.testing.assert_array_equal(xa[0], xb[0])
    moved = np.abs(xa[1] - xa[0]).max()
    assert moved > 1e-2
    assert np.abs(xa[1] - xb[1]).max() < 5e-2 * moved


@needs_mpi
@pytest.mark.slow
def test_steady_mean_velocity_agrees_with_kinwave(runs: dict[str, Path]) -> None:
    """As scripts/compare_lammps.py, on one seed of the reduced scene: the mean v_y of all discs over
    the steady part (from 0.5 s; this scene falls at ~-60 cm/s, steady from ~0.1 s), batch-means
    errors from 5 blocks of 0.2 s. Bound |z| < 4: with errors from 5 blocks each, z is about
    Student-t with ~8 degrees of freedom, P(|t| > 4) = 0.4 %. Measured (seed 2): -62.1 +- 1.6 vs
    -60.4 +- 0.4 cm/s, z = -1.05; with LAMMPS's shear damping halved (x_gammat / 2) z = 20.9.
    j(rho) density by density is not compared at this length: its 5-block errors are not
    trustworthy (blocks of 0.2 s against the pattern's ~0.4 s coherence time; the two engines'
    errors of the same mean differ 3.6x), which the 30 s x 8 seeds cross-check of
    scripts/compare_lammps.py is for."""
    f = {n: fields.load(runs[n] / "bf" / "fields.h5").window(STEADY) for n in ("kinwave", "lammps")}
    (vk, ek), (vl, el) = (mean_velocity(f[n], n_blocks=5) for n in ("kinwave", "lammps"))
    assert vk < -10.0 and vl < -10.0  # a flow, not discs at rest
    assert abs(z_score(vk, ek, vl, el)) < 4, (vk, ek, vl, el)


@needs_mpi
@pytest.mark.slow
def test_bin_fields_reads_the_lammps_trajectory(runs: dict[str, Path]) -> None:
    f = fields.load(runs["lammps"] / "bf" / "fields.h5")
    assert f.counts.shape == (301, 5) and (f.counts.sum(axis=1) == N_DISCS).all()
    assert f.parameters["backend"] == "lammps" and f.parameters["mpi_ranks"] == 2
    assert (runs["lammps"] / "bf" / "fig1_fields.png").is_file()
