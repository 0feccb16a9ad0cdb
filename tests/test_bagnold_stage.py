"""Reference test of the `bagnold` stage on a reduced scene with synthetic MD inputs of the real schema."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from flux_result_doc import write as write_flux

from kinwave.continuum.closure import bagnold_closure, uniform_flux
from kinwave.io import catalog

ROOT = Path(__file__).resolve().parents[1]
RHO_B = 1.0 / (np.pi * 0.1**2)
TRUE_A, TRUE_PMAX = 0.03, 0.88


def write_inputs(d: Path) -> tuple[Path, Path]:
    """flux_density.json / wave_velocity.csv with the schema of the flux and waves stages (synthetic values)."""
    rng = np.random.default_rng(2)
    rho = np.arange(1.0, 27.0, 0.5)
    j = uniform_flux(rho / RHO_B, bagnold_closure(TRUE_A, TRUE_PMAX, 0.32), 981.0, 1.0, RHO_B)
    err = np.full(rho.size, 0.02 * np.abs(j).max())
    flux = d / "flux_density.json"
    write_flux(flux, {"rho": rho.tolist(), "j": (j + err * rng.standard_normal(rho.size)).tolist(),
                      "j_err": err.tolist(), "n": [100] * rho.size}, extremum_rho=15.0)
    wave = d / "wave_velocity.csv"
    cols = "rho0,U,U_err,djdrho_curve,djdrho_curve_err,djdrho_fit,djdrho_fit_err,U_paper,U_paper_err,agrees".split(",")
    with wave.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r, u, e in ((10.0, -41.0, 2.0), (15.0, 5.0, 9.0), (22.5, 113.0, 4.0)):
            w.writerow([r, u, e, u, e, u, e, u, e, True])
    return flux, wave


def run_stage(tmp: Path, flux: Path, wave: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg")
    args = [sys.executable, str(ROOT / "stages" / "bagnold.py"), f"inputs.flux_density={flux}",
            f"inputs.wave_velocity={wave}", f"out_dir={tmp}/out", f"figures_dir={tmp}/out",
            "solver.cells=[16,32]", "stability.n_p=30", "stability.n_k=20",
            "sensitivity.p_max=[0.84,0.9069]"]
    return subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)


def test_stage_writes_all_outputs_with_recovered_calibration(tmp_path):
    flux, wave = write_inputs(tmp_path)
    proc = run_stage(tmp_path, flux, wave)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = tmp_path / "out"
    for name in ("bagnold.json", "bagnold_tables.md", "bagnold_flux_fit.png", "bagnold_wave_speed.png", "bagnold_dispersion.png", "bagnold_stability.png",
                 "bagnold_solver_speed_vs_error.png"):
        assert (out / name).is_file() and catalog.entry_for(out / name, out) is not None
    rep = json.loads((out / "bagnold.json").read_text())
    free = rep["fit"]["p_max_free"]
    # synthetic truth recovered within 4 sigma of the fit's own error
    assert abs(free["prefactor"] - TRUE_A) < 4 * free["prefactor_err"]
    assert abs(free["p_max"] - TRUE_PMAX) < 4 * free["p_max_err"]
    assert rep["fit"]["p_max_demanded"]  # p_max = 0.84 is 20 sigma off the truth
    # Eq. (7) equals the numerical dj/drho of the calibrated uniform flux (central difference, h = 1e-4 p)
    assert rep["eq7_vs_numerical_djdrho"]["max_rel_diff"] < 1e-6
    # zero of U for Bagnold 2D is at p = 4 p_max / 9
    assert rep["U_zero"]["p_max_free"]["p_zero"] == pytest.approx(4 * free["p_max"] / 9, rel=1e-9)
    assert [r["rho0"] for r in rep["U_table"]["p_max_free"]] == [10.0, 15.0, 18.7, 22.5]
    assert len(rep["sensitivity"]) == 2 * 4


def test_stage_fails_clearly_when_an_input_is_missing(tmp_path):
    flux, wave = write_inputs(tmp_path)
    proc = run_stage(tmp_path, tmp_path / "nope.json", wave)
    assert proc.returncode != 0
    assert "flux_density.json (MD flux-density curve) not found" in proc.stderr
    assert not (tmp_path / "out" / "bagnold.json").exists()
