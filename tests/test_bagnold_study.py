"""The Bagnold study's inputs (flux and waves stage outputs), U(rho0) against MD and paper, the Eq. (7) check and
the stability of the calibrated and the MD-parabola closures."""

from __future__ import annotations

import numpy as np
import pytest
from flux_result_doc import FIT, write
from stage_config import stage_config
from test_bagnold_stage import TRUE_A, TRUE_PMAX, write_inputs

from kinwave.continuum.calibration import bagnold_shape, fit_prefactor
from kinwave.continuum.closure import bagnold_closure, kinetic_wave_speed, uniform_flux
from kinwave.continuum.stability import TubeModel, bagnold_critical_packing, dispersion_relation
from kinwave.continuum.inputs import WAVE_VELOCITY_COLUMNS, MDFluxCurve, load_flux_curve, load_wave_velocity
from kinwave.continuum.stability_study import closure_stability
from kinwave.continuum.study import run
from kinwave.continuum.wave_speed import eq7_check, wave_speed_comparison, wave_speed_table

G, W, D = 981.0, 1.0, 0.2
RHO_B = 1.0 / (np.pi * 0.1**2)
FORM = dict(tan_alpha=0.32, lambda_power=2.0, dim_exponent=0.5, rho_B=RHO_B, g=G, W=W)


def write_flux_json(path, **extra):
    return write(path, {"rho": [0.5, 2.0, 5.0, 10.0, 20.0], "j": [-10.0, -200.0, -500.0, -800.0, -900.0],
                        "j_err": [1.0, 2.0, 3.0, 4.0, 5.0], "n": [500, 500, 20, 500, 500]},
                 extremum_rho=16.5, extremum_rho_err=None, extremum_rho_curve=21.7, extremum_rho_curve_err=None,
                 **extra)


def test_load_flux_curve_keeps_well_sampled_points_above_rho_min(tmp_path):
    cur = load_flux_curve(write_flux_json(tmp_path / "f.json"), "long", "fit_long", rho_min=1.0, n_min=50)
    assert cur.rho.tolist() == [2.0, 10.0, 20.0] and cur.j.tolist() == [-200.0, -800.0, -900.0]
    assert cur.j_err.tolist() == [2.0, 4.0, 5.0] and cur.n.tolist() == [500.0] * 3
    assert (cur.parabola_J0, cur.parabola_R, cur.parabola_key) == (-1600.0, 33.0, "fit_long")
    assert (cur.extremum_rho, cur.extremum_rho_curve) == (16.5, 21.7)
    assert cur.extremum_rho_err is None and cur.extremum_rho_curve_err is None


def test_load_flux_curve_names_what_is_missing(tmp_path):
    path = write_flux_json(tmp_path / "f.json")
    with pytest.raises(ValueError, match="bagnold: .*no key 'short'"):
        load_flux_curve(path, "short", "fit_long", 1.0, 50)
    with pytest.raises(ValueError, match="lacks the parabola fit 'fit_other' with J0 and R"):
        load_flux_curve(path, "long", "fit_other", 1.0, 50)
    with pytest.raises(ValueError, match="lacks the parabola fit 'fit_paper_window'"):  # null: too few points
        load_flux_curve(path, "long", "fit_paper_window", 1.0, 50)
    with pytest.raises(ValueError, match="g.json: fit_long lacks 'R', 'R_err'"):
        load_flux_curve(write_flux_json(tmp_path / "g.json", fit_long={k: v for k, v in FIT.items()
                                                                        if not k.startswith("R")}),
                        "long", "fit_long", 1.0, 50)


def test_load_wave_velocity_reads_columns_with_empty_cells_as_nan(tmp_path):
    path = tmp_path / "w.csv"
    path.write_text(",".join(WAVE_VELOCITY_COLUMNS) + ",agrees\n10,-20.6,1.1,-21,2,True\n18.7,,,3.2,0.5,False\n")
    md = load_wave_velocity(path)
    assert list(md) == list(WAVE_VELOCITY_COLUMNS)
    assert md["rho0"].tolist() == [10.0, 18.7] and md["U"][0] == -20.6 and np.isnan(md["U"][1])
    assert np.isnan(md["U_err"][1]) and md["djdrho_curve"].tolist() == [-21.0, 3.2]
    (tmp_path / "empty.csv").write_text(",".join(WAVE_VELOCITY_COLUMNS) + "\n")
    with pytest.raises(ValueError, match="has no rows"):
        load_wave_velocity(tmp_path / "empty.csv")
    (tmp_path / "short.csv").write_text("rho0,U\n10,-20\n")
    with pytest.raises(ValueError, match=r"lacks columns \['U_err', 'djdrho_curve', 'djdrho_curve_err'\]"):
        load_wave_velocity(tmp_path / "short.csv")


def synthetic_fit():
    rho = np.arange(2.0, 26.0, 2.0)
    j = uniform_flux(rho / RHO_B, bagnold_closure(0.03, 0.88, 0.32), G, W, RHO_B)
    return fit_prefactor(rho, j * (1 + 0.01 * np.sin(rho)), np.full(rho.size, 5.0), p_max=0.88, shape=bagnold_shape(),
                         rho_B=RHO_B, g=G, W=W)


def test_wave_speed_comparison_joins_the_paper_and_md_densities_with_observed_values():
    fit = synthetic_fit()
    md = {"rho0": np.array([10.0, 22.5000001, 25.0, np.nan]), "U": np.array([-20.6, 54.1, 71.3, 1.0]),
          "U_err": np.array([1.1, 1.0, 1.8, 1.0])}
    paper = np.array([[10.0, -41.0, 2.0], [15.0, 5.0, 9.0], [22.5, 113.0, 4.0]])
    tab = wave_speed_comparison({"a": fit, "b": fit}, md, paper, **FORM)
    assert list(tab) == ["a", "b"] and tab["a"] == tab["b"]
    rows = tab["a"]
    assert [r["rho0"] for r in rows] == [10.0, 15.0, 22.5, 25.0]  # NaN skipped, MD rho0 rounded to 1e-6
    expected = wave_speed_table([10.0, 15.0, 22.5, 25.0], fit, **FORM)
    assert [r["U"] for r in rows] == [r["U"] for r in expected]
    assert [(r["U_md"], r["U_md_err"]) for r in rows if r["rho0"] != 15.0] == [(-20.6, 1.1), (54.1, 1.0), (71.3, 1.8)]
    paper_rows = [(r["U_paper"], r["U_paper_err"]) for r in rows if r["rho0"] != 25.0]
    assert paper_rows == [(-41.0, 2.0), (5.0, 9.0), (113.0, 4.0)]
    assert np.isnan(rows[1]["U_md"]) and np.isnan(rows[3]["U_paper_err"])


def test_eq7_check_agrees_with_the_numerical_slope_of_eq6():
    cl = bagnold_closure(0.03, 0.88, 0.32)
    rho0 = np.array([10.0, 15.0, 18.7, 22.5])
    chk = eq7_check(rho0, cl, g=G, W=W, rho_B=RHO_B)
    assert chk["rho0"].tolist() == rho0.tolist()
    assert chk["U_eq7"] == pytest.approx(kinetic_wave_speed(rho0 / RHO_B, cl, G, W), rel=1e-15)
    # central difference with h = 1e-4 p: truncation ~ (1e-4)^2 relative
    assert chk["max_rel_diff"] < 1e-6 and chk["djdrho_numerical"] == pytest.approx(chk["U_eq7"], rel=1e-6)
    assert np.all(chk["v0"] < 0.0)  # downward flow


def test_closure_stability_of_calibrated_and_md_parabola_closures():
    a, tan_alpha = 0.01, 0.32
    model = TubeModel(bagnold_closure(a, 0.88, tan_alpha), G, W, D)
    curve = MDFluxCurve(rho=np.array([]), j=np.array([]), j_err=np.array([]), n=np.array([]), parabola_J0=-1600.0,
                        parabola_R=33.0, parabola_key="fit_long", extremum_rho=None, extremum_rho_err=None,
                        extremum_rho_curve=None, extremum_rho_curve_err=None)
    p_c = bagnold_critical_packing(a, tan_alpha, D, W)
    res = closure_stability(model, curve, [10.0, 25.0, 40.0], critical_packing=p_c, rho_B=RHO_B, tan_alpha=tan_alpha,
                            p_lo=0.005, n_p=7, n_k=5, tube_length=15.0, grain_diameter=0.2,
                            shear_layer_factors=[1.0, 2.0])
    assert res.p_grid == pytest.approx(np.linspace(0.005, 0.995 * 0.88, 7), rel=1e-15)
    assert res.k_tube == pytest.approx(2 * np.pi / 15.0, rel=1e-15)
    assert res.k_grid[0] == pytest.approx(res.k_tube / 10.0, rel=1e-15) and res.k_grid[-1] == pytest.approx(np.pi / 0.1)
    assert res.growth.shape == (7, 5)
    assert res.growth[3] == pytest.approx(dispersion_relation(model, res.p_grid[3], res.k_grid)[0].imag, rel=1e-15)
    cal, emp = res.calibrated, res.md_parabola
    # closed forms against the numerically located Whitham boundaries (Brent xtol 1e-12 in p)
    assert cal["critical_rho_closed_form"] == p_c * RHO_B
    assert cal["whitham_boundaries_rho"] == pytest.approx([p_c * RHO_B], rel=1e-8)
    rho_c = 33.0**2 * np.sqrt(D * G / tan_alpha) / 1600.0
    assert emp["critical_rho_closed_form"] == pytest.approx(rho_c, rel=1e-15)
    assert emp["whitham_boundaries_rho"] == pytest.approx([rho_c], rel=1e-6)
    assert emp["parabola"] == {"J0": -1600.0, "R": 33.0, "key": "fit_long"}
    assert "critical_packing_closed_form" not in emp
    # rho0 = 40 is beyond both closures' p_max; the D scan covers each factor
    assert all(st["md_densities"][2]["note"].startswith("above p_max") for st in (cal, emp))
    assert [s["D"] for s in cal["shear_layer_scan"]] == [D, 2 * D]


def test_run_on_synthetic_md_inputs_recovers_the_calibration_and_times_nothing(tmp_path):
    """kinwave.continuum.study.run on the stage's config with synthetic inputs of the real schema."""
    flux, wave = write_inputs(tmp_path)
    cfg = stage_config("bagnold", [f"inputs.flux_density={flux}", f"inputs.wave_velocity={wave}",
                                   "solver.cells=[16,32,64]", "stability.n_p=30", "stability.n_k=20",
                                   "sensitivity.p_max=[0.84]"])
    res = run(cfg)
    free = res.report["fit"]["p_max_free"]
    # synthetic truth recovered within 4 sigma of the fit's own error
    assert abs(free["prefactor"] - TRUE_A) < 4 * free["prefactor_err"]
    assert abs(free["p_max"] - TRUE_PMAX) < 4 * free["p_max_err"]
    # the paper's four (rho0, U) from conf/paper.yaml stand beside Eq. (7)
    rows = res.report["U_table"]["p_max_free"]
    assert [(r["rho0"], r["U_paper"]) for r in rows] == [(10.0, -41.0), (15.0, 5.0), (18.7, 12.0), (22.5, 113.0)]
    conv = res.report["solver_convergence"]["rows"]
    # cost = cell updates (2 RK stages x steps x cells): what the inputs determine, no wall time
    assert all(r["cell_updates"] == 2 * r["steps"] * r["cells"] and not any("wall" in k for k in r) for r in conv)
    assert set(res.figures) == {"wave_speed", "dispersion", "stability", "solver", "flux_fit"}
