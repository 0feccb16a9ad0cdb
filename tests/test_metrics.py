"""The metrics file and the plot tables (kinwave.publish.metrics, kinwave.publish.plot_data)
and the `metrics` stage that writes them, on the committed outputs in paper_figures/ and a small
synthetic interfaces.h5 (the real one lives in DVC's cache)."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from flux_result_doc import result
from omegaconf import OmegaConf

from kinwave.analysis import figure2
from kinwave.analysis.flux_result import FluxDensity
from kinwave.interfaces import theory
from kinwave.pipeline import config_refs
from kinwave.publish import metrics, plot_data
from kinwave.studies.md_speed_vs_error.result import SpeedVsError

ROOT = Path(__file__).resolve().parents[1]
FIGS = ROOT / "paper_figures"


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_metric_names_say_where_the_number_comes_from():
    assert metrics.metric_name({"source": "paper_figures/wave_velocity.csv", "value": "U",
                               "where": {"rho0": 22.5}}) == "wave_velocity.U[rho0=22.5]"
    assert metrics.metric_name({"source": "paper_figures/interfaces.json", "value": "m0",
                               "divide_by": "model.w"}) == "interfaces.m0/model.w"


def test_metrics_take_value_error_and_z_of_each_report_row():
    specs = [{"quantity": "a", "source": "x/s.json", "value": "v"},
             {"quantity": "b", "source": "x/t.csv", "value": "U", "where": {"rho0": 10.0}}]
    rows = [{"quantity": "b", "value": 2.0, "error": 0.5, "z": 1.5},
            {"quantity": "a", "value": 1.0, "error": None, "z": None}]
    assert metrics.metrics(specs, rows) == {"s.v": 1.0, "s.v_err": None, "s.v_z": None,
                                           "t.U[rho0=10.0]": 2.0, "t.U[rho0=10.0]_err": 0.5,
                                           "t.U[rho0=10.0]_z": 1.5}
    with pytest.raises(KeyError, match="no row 'c'"):
        metrics.metrics(specs + [{"quantity": "c", "source": "s.json", "value": "w"}], rows)
    with pytest.raises(ValueError, match="metric name 's.v'"):
        metrics.metrics(specs + [{"quantity": "b", "source": "y/s.json", "value": "v"}], rows)


def test_key_metrics_compare_a_value_with_its_reference(tmp_path):
    (tmp_path / "i.json").write_text(json.dumps({"slope": 56.0, "slope_sem": 0.5, "slope_theory": 55.5}))
    entry = {"source": "i.json", "value": "slope", "error": "slope_sem", "reference": "slope_theory"}
    assert metrics.key_metrics([entry], tmp_path) == {"i.slope": 56.0, "i.slope_err": 0.5,
                                                     "i.slope_reference": 55.5, "i.slope_z": 1.0}
    (tmp_path / "i.json").write_text(json.dumps({"slope": 56.0, "slope_sem": 0.0, "slope_theory": 55.5}))
    with pytest.raises(ValueError, match="slope_sem = 0.0"):
        metrics.key_metrics([entry], tmp_path)


def test_flux_curve_carries_the_parabola_the_flux_stage_fitted():
    # an exact parabola j = a rho + b rho^2: the fit (Eq. (7)) returns it to round-off
    rho = np.arange(1.0, 30.0)
    a, b = -120.0, 3.5
    res = result({"rho": rho.tolist(), "j": (a * rho + b * rho**2).tolist(), "j_err": [2.0] * rho.size,
                  "n": [10 if r < 3 else 500 for r in rho]}, min_samples=50)
    fit = figure2.eq7_curve(res)
    assert fit["rho"] == rho[2:].tolist()  # points the fit does not use are left out
    assert fit["j_fit"] == pytest.approx((a * rho[2:] + b * rho[2:] ** 2).tolist(), rel=1e-9)  # lstsq round-off
    rows = plot_data.flux_curve(res, fit)
    assert [(r["rho"], r["j"], r["j_fit"]) for r in rows] == list(zip(fit["rho"], res.long.j[2:], fit["j_fit"]))
    with pytest.raises(ValueError, match="not at the densities"):
        plot_data.flux_curve(res, {"rho": fit["rho"][1:], "j_fit": fit["j_fit"][1:]})


def test_contrast_curve_is_the_ensemble_mean_and_the_analytic_first_generation(tmp_path):
    times = np.array([0.0, 1e-4, 2e-4])
    contrast = np.array([[0.10, 0.12, 0.13], [0.20, 0.21, 0.25]])
    with h5py.File(tmp_path / "i.h5", "w") as fh:
        fh["contrast_many/time"] = times
        fh["contrast_many/contrast"] = contrast
    analytic = (theory.contrast_first_generation(times, 1000, 0.25) - 2 * 0.25 / 3).tolist()  # as stage interfaces writes it
    rows = plot_data.contrast_curve(tmp_path / "i.h5", {"t": times.tolist(), "M1_minus_M0": analytic})
    assert [r["M_minus_M0"] for r in rows] == pytest.approx([0.0, 0.015, 0.04])
    assert rows[1]["M_minus_M0_err"] == pytest.approx(np.std([0.02, 0.01], ddof=1) / np.sqrt(2))
    assert [r["analytic"] for r in rows] == analytic and [r["t"] for r in rows] == times.tolist()
    with pytest.raises(ValueError, match="not at the times of the many-run ensemble"):
        plot_data.contrast_curve(tmp_path / "i.h5", {"t": [0.0, 1e-4, 3e-4], "M1_minus_M0": analytic})


def test_md_pareto_splits_settings_by_integrator_in_dt_order():
    """The work per simulated second is N/dt (what the inputs fix; measured seconds stay untracked)."""
    sections = {f.name: {} for f in dataclasses.fields(SpeedVsError)}
    study = SpeedVsError(**sections | {"scene": {"N": 375}, "observables": {"bias": {"settings": {
        "v@2": {"integrator": "v", "dt": 2.0, "worst": 0.4, "verdict": "accepted"},
        "v@1": {"integrator": "v", "dt": 1.0, "worst": 0.2, "verdict": "accepted"},
        "g@1": {"integrator": "g", "dt": 1.0, "worst": 0.9, "verdict": "biased"}}}}})
    out = plot_data.md_pareto(study)
    assert list(out) == ["g", "v"]
    assert [(r["dt"], r["particle_steps_per_simulated_s"], r["worst_bias_over_stat"]) for r in out["v"]] == \
        [(1.0, 375.0, 0.2), (2.0, 187.5, 0.4)]
    assert _rows(plot_data.csv_text(out["g"])) == [{"dt": "1.0", "particle_steps_per_simulated_s": "375.0",
                                                    "worst_bias_over_stat": "0.9", "verdict": "biased"}]


def test_metrics_stage_writes_the_report_numbers_and_the_plot_tables(tmp_path):
    with h5py.File(tmp_path / "interfaces.h5", "w") as fh:
        fh["contrast_many/time"] = np.array([0.0, 1e-3])
        fh["contrast_many/contrast"] = np.array([[0.3, 0.31], [0.35, 0.37]])
    figs = tmp_path / "figs"
    (tmp_path / "eq7_fit.json").write_text(json.dumps(figure2.eq7_curve(FluxDensity.read(FIGS / "flux_density.json"))))
    (tmp_path / "contrast_theory.json").write_text(json.dumps({"t": [0.0, 1e-3], "M1_minus_M0": [0.0, 0.01]}))
    args = [f"inputs.{k}={v}" for k, v in {
        "report": FIGS / "REPORT.json", "report_rows": ROOT / "conf" / "report.yaml",
        "interfaces": FIGS / "interfaces.json", "interfaces_h5": tmp_path / "interfaces.h5",
        "contrast_theory": tmp_path / "contrast_theory.json",
        "flux_density": FIGS / "flux_density.json", "eq7_fit": tmp_path / "eq7_fit.json",
        "md_speed_vs_error": FIGS / "md_speed_vs_error.json"}.items()]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run([sys.executable, str(ROOT / "stages" / "metrics.py"), *args, f"figures_dir={figs}",
                           f"out_dir={tmp_path / 'out'}"], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    values = json.loads((figs / "metrics.json").read_text())
    assert all(isinstance(v, (int, float)) or v is None for v in values.values())  # flat
    rows = {r["quantity"]: r for r in json.loads((FIGS / "REPORT.json").read_text())["rows"]}
    paper = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "paper.yaml"))
    declared = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "report.yaml"))
    specs = config_refs.resolve({"rows": declared["rows"], "paper": paper})["rows"]   # as the metrics stage reads them
    assert len(values) == 3 * len(specs) + 4  # value, _err, _z per row; the initial slope's four
    u = next(s for s in specs if s.get("where") == {"rho0": 22.5} and s["value"] == "U")
    assert values["wave_velocity.U[rho0=22.5]"] == rows[u["quantity"]]["value"]
    assert values["wave_velocity.U[rho0=22.5]_z"] == rows[u["quantity"]]["z"]
    summary = json.loads((FIGS / "interfaces.json").read_text())
    assert values["interfaces.slope"] == summary["slope"]
    for name in ("flux_density", "contrast", "md_pareto_verlet", "md_pareto_gear5"):
        assert _rows((figs / "plots" / f"{name}.csv").read_text()), name
