"""Reference test of the `interfaces` stage on a reduced scene, and its Hydra multirun."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

from kinwave.io import catalog

ROOT = Path(__file__).resolve().parents[1]
REDUCED = [
    "n0=600", "fig3.n0=60", "contrast.runs_paper=2", "contrast.runs_many=6", "contrast.n_linear=11",
    "contrast.n_log=12", "slope.runs=6", "count.n0=100", "count.seeds=30", "march.n0=300",
    "march.steps=[10,100]", "march.repeats=1", "workers=1",
]
OUTPUTS = ["fig3_interfaces.png", "fig4_contrast.png", "interfaces_speed_vs_error.png", "interfaces.json",
           "interfaces.h5", "contrast_theory.json"]
DATA = ("interfaces.h5", "contrast_theory.json")  # in out_dir; the rest in figures_dir


def _run(args: list[str]) -> None:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "stages/interfaces.py", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]


@pytest.mark.slow
def test_stage_writes_registered_outputs(tmp_path):
    _run([*REDUCED, f"out_dir={tmp_path}/data", f"figures_dir={tmp_path}/figs"])
    paths = {name: tmp_path / ("data" if name in DATA else "figs") / name for name in OUTPUTS}
    for path in paths.values():
        entry = catalog.entry_for(path, tmp_path)
        assert entry["stage"] == "interfaces" and entry["seed"] == 0
        assert entry["sha256"] == catalog.sha256_of(path)
        assert entry["config"]["n0"] == 600 and entry["config"]["count"]["seeds"] == 30
    summary = json.loads(paths["interfaces.json"].read_text())
    assert summary["m0_theory"] == pytest.approx(0.5 / 3)
    # 6 runs of 600 regions: M(0) has s.e. 2W/sqrt(15 * 600 * 6) ~ 7e-4; 5 s.e.
    assert abs(summary["m0"] - 0.5 / 3) < 5 * 0.5 / (15 * 600 * 6) ** 0.5
    assert summary["n_at_0486"]["seeds"] == 30 and 2 <= summary["n_at_0486"]["mean"] < 100
    assert len(summary["marching"]["marching"]) == 2 and summary["paper"]["n_at_0486"]["value"] == 33
    assert 1.0 < summary["m_late_over_w"] < 2.0  # between the initial 2/3 and the bound 2W
    with h5py.File(paths["interfaces.h5"], "r") as fh:
        assert fh.attrs["stage"] == "interfaces" and json.loads(fh.attrs["config"])["n0"] == 600
        assert fh["contrast_many/contrast"].shape == (6, 13 + 2)  # t = 0, 12 log times, 2 extra late times
        assert fh["contrast_many/time"].attrs["unit"] == "R L / J0"
        assert fh["count_at_t/count"].shape == (30,)
        times = fh["contrast_many/time"][()].tolist()
    theory = json.loads(paths["contrast_theory.json"].read_text())  # Fig. 4's analytic curve, at the same times
    assert theory["t"] == times and len(theory["M1_minus_M0"]) == len(times)
    assert theory["M1_minus_M0"][0] == pytest.approx(0.0, abs=1e-12)  # M_1(0) = E[M(0)] = 2W/3


@pytest.mark.slow
def test_multirun_writes_one_output_dir_per_job(tmp_path):
    out = f"out_dir='{tmp_path}/" + "${kw_run_name:${hydra:job.override_dirname}}'"  # quoted: an interpolation
    # two jobs (tests/test_sweeps.py runs 2 x 2 grids through each launcher)
    _run(["-m", "n0=300,400", "seed=1", *[a for a in REDUCED if not a.startswith("n0=")], out])
    dirs = sorted(p.name for p in tmp_path.iterdir())
    assert len(dirs) == 2 and all(d.endswith(",seed=1,slope.runs=6,workers=1") for d in dirs), dirs
    jsons = [json.loads((tmp_path / d / "interfaces.json").read_text()) for d in dirs]
    assert [(j["model"]["n0"], j["model"]["seed"]) for j in jsons] == [(300, 1), (400, 1)]
    assert len({j["m0"] for j in jsons}) == 2  # nothing overwritten: two different runs
