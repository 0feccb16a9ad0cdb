"""Pooling seeds, the comparison row and the collapse statistic on synthetic inputs."""

import json

import numpy as np
import pytest
from flux_result_doc import result

from kinwave.analysis import flux, pooling


def _curve(j0, R, rho, err, n=100):
    rho = np.asarray(rho, float)
    return {"rho": rho.tolist(), "j": (j0 * rho / R * (1 - rho / R)).tolist(),
            "j_err": [err] * len(rho), "n": [n] * len(rho)}


def test_pool_curves_is_inverse_variance_mean():
    a = {"rho": [1.0, 2.0], "j": [-1.0, -2.0], "j_err": [1.0, 1.0], "n": [10, 10]}
    b = {"rho": [2.0, 3.0], "j": [-4.0, -3.0], "j_err": [2.0, None], "n": [5, 5]}
    c = pooling.pool_curves([a, b])
    np.testing.assert_array_equal(c.rho, [1.0, 2.0, 3.0])
    assert c.j[1] == pytest.approx((-2.0 * 1 + -4.0 * 0.25) / 1.25)
    assert c.j_err[1] == pytest.approx(1 / np.sqrt(1.25))
    assert np.isnan(c.j[2]) and c.n[2] == 0  # the only value had no error bar


def test_comparison_row_uses_lab_frame_signs():
    rho = np.arange(2.0, 29.0)
    scene = flux.FluxCurve.from_dict(_curve(-4000.0, 30.0, rho, 5.0))
    fit = flux.fit_parabola(scene, min_samples=1)
    runs = [{"U_blocks": [-80.0 + d for d in (-1, 0, 1)], "U": -80.0, "steady_state_time": 1.0,
             "U_by_max_lag": {"0.1": -78.0, "0.4": -80.0},
             "flux": _curve(-4000.0, 30.0, rho, 5.0)} for _ in range(2)]
    row = pooling.comparison_row(10.0, runs, scene, fit, (-41.0, 2.0), half_width=3.0, min_samples=1,
                                    n_sigma=2.0)
    # dj/drho of J0 (rho/R)(1 - rho/R) at 10 with J0 = -4000, R = 30: (J0/R)(1 - 2/3) = -44.4 < 0
    assert row["djdrho_fit"] == pytest.approx(-4000 / 30 / 3, rel=1e-6)
    assert row["djdrho_curve"] == pytest.approx(-4000 / 30 / 3, rel=1e-6)
    assert row["U"] == pytest.approx(-80.0) and not row["agrees"] and not row["agrees_kinetic"]
    assert row["U_err"] == pytest.approx(np.std([-81, -80, -79] * 2, ddof=1) / np.sqrt(6))
    assert row["U_lag_spread"] == pytest.approx(2.0)


def test_collapse_detects_different_curves():
    rho = np.arange(5.0, 20.0)
    same = {1.0: flux.FluxCurve.from_dict(_curve(-4000, 30, rho, 5.0)),
            2.0: flux.FluxCurve.from_dict(_curve(-4000, 30, rho, 5.0))}
    assert pooling.collapse(same, min_samples=1)["chi2"] == pytest.approx(0.0)
    other = dict(same)
    other[2.0] = flux.FluxCurve.from_dict(_curve(-3000, 30, rho, 5.0))
    res = pooling.collapse(other, min_samples=1)
    assert res["chi2_dof"] > 100
    # same shape, J0 differing by 1000 about a mean of 3500
    assert res["max_relative_spread"] == pytest.approx(1000 / 3500, rel=1e-9)


def test_pooled_modes_constancy():
    runs = [{"modes": [1, 2], "mode_U_blocks": [[10.0, 10.5], [10.2, 9.9], [9.8, 10.1]]}]
    res = pooling.pooled_modes(runs)
    # by hand: mode 1 = (10, 10.2, 9.8), mean 10, s.e.^2 0.04/3 (weight 75); mode 2 =
    # (10.5, 9.9, 10.1), mean 61/6, s.e.^2 (0.28/3)/3 = 7/225 (weight 225/7): the weighted mean
    # and its chi2 over 1 degree of freedom
    w1, w2, m1, m2 = 75.0, 225.0 / 7.0, 10.0, 61.0 / 6.0
    const = (w1 * m1 + w2 * m2) / (w1 + w2)
    assert res["mode_U"] == pytest.approx([m1, m2], rel=1e-12)
    assert res["U_const"] == pytest.approx(const, rel=1e-12)
    assert res["chi2_dof_const"] == pytest.approx(w1 * (m1 - const) ** 2 + w2 * (m2 - const) ** 2, rel=1e-9)


def test_wave_table_puts_the_papers_values_beside_the_sweep(tmp_path):
    rho = np.arange(2.0, 29.0)
    scene = result(_curve(-4000.0, 30.0, rho, 5.0), min_samples=1, md_parameters={"L": 15.0})

    def run(rho0, seed):
        return {"rho0": rho0, "seed": seed, "U_blocks": [-80.0, -79.0], "U": -79.5, "steady_state_time": 1.0,
                "U_by_max_lag": {"0.1": -78.0}, "flux": _curve(-4000.0, 30.0, rho, 5.0),
                "modes": [1, 2], "mode_U_blocks": [[-80.0, -81.0], [-79.0, -80.0]]}

    for rho0 in (10.0, 12.0):
        for seed in (0, 1):
            d = tmp_path / f"rho0={rho0}" / f"seed={seed}"
            d.mkdir(parents=True)
            (d / "wave.json").write_text(json.dumps(run(rho0, seed)))
    runs = pooling.load_runs(str(tmp_path / "*" / "*" / "wave.json"))
    assert sorted(runs) == [10.0, 12.0] and all(len(v) == 2 for v in runs.values())
    t = pooling.wave_table(runs, scene, [[10.0, -41.0, 2.0], [22.5, 113.0, 4.0]], half_width=3.0, min_samples=1,
                           n_sigma=2.0)
    assert list(t.frame.columns[:len(pooling.COLUMNS)]) == pooling.COLUMNS
    assert t.frame.U_paper.tolist()[0] == -41.0 and np.isnan(t.frame.U_paper.tolist()[1])  # no paper value at 12
    assert len(t.dispersion_frame) == 2 * 2 and t.dispersion_frame.wavelength.tolist()[:2] == [15.0, 7.5]
    assert t.collapse["chi2"] == pytest.approx(0.0)  # the same j(rho) at both rho0
    with pytest.raises(ValueError, match="runs_glob"):
        pooling.load_runs(str(tmp_path / "none" / "*.json"))
