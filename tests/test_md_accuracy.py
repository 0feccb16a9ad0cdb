"""kinwave.md.energy and kinwave.studies.md_speed_vs_error against closed forms (the measures of stage md_speed_vs_error)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from kinwave import md
from kinwave.analysis import dt_bias
from kinwave.analysis import flux as kflux
from kinwave.md import State, energy, forces
from kinwave.studies.md_speed_vs_error import bias, chaos, cost, setting
from kinwave.studies.md_speed_vs_error import observables as sobs

TUBE, GRAINS = md.Tube(), md.Grains()
A, M = GRAINS.radius, GRAINS.mass


def _terms(x, v, tube=TUBE, grains=GRAINS):
    return energy.energy_terms(np.asarray(x, float), np.asarray(v, float), tube.width, tube.length, grains.radius,
                            grains.mass, grains.k_n, grains.gamma_n, grains.gamma_s)


def test_energy_terms_of_one_pair_against_eqs_1a_1b() -> None:
    # discs overlapping by delta along a direction n at 30 degrees, relative velocity (3, -4):
    # elastic (2/5) k delta^{5/2}; damping power -m_e (gamma_n v_n^2 + gamma_s v_s^2), m_e = m/2
    delta, ang = 0.01, np.pi / 6
    n = np.array([np.cos(ang), np.sin(ang)])
    x = np.array([[0.5, 7.0], [0.5, 7.0]])
    x[1] -= (2 * A - delta) * n
    v = np.array([[3.0, -4.0], [0.0, 0.0]])
    kin, el, pw = _terms(x, v)
    vn = v[0] @ n
    vs = v[0] @ np.array([n[1], -n[0]])
    assert kin == pytest.approx(0.5 * M * 25.0, rel=1e-14)
    assert el == pytest.approx(0.4 * GRAINS.k_n * delta**2.5, rel=1e-9)  # delta from |r|: rounding 1e-15/1e-2
    assert pw == pytest.approx(-0.5 * M * (GRAINS.gamma_n * vn**2 + GRAINS.gamma_s * vs**2), rel=1e-9)


def test_energy_terms_of_walls_and_across_the_seam_agree_with_the_engine_helpers() -> None:
    rng = np.random.default_rng(4)
    s = md.initial_state(TUBE, GRAINS, 25.0, velocity_scale=20.0, rng=rng)
    x = s.positions.copy()
    x[:, 0] = np.clip(x[:, 0] + rng.normal(0, 0.01, len(x)), 0.05, 0.95)  # some wall overlaps
    x[0, 1], x[1, 1], x[1, 0] = 0.0, TUBE.length - 0.15, x[0, 0]          # a pair across the seam
    kin, el, pw = _terms(x, s.velocities)
    assert kin == pytest.approx(forces.kinetic_energy(s.velocities, M), rel=1e-13)
    assert el == pytest.approx(forces.elastic_energy(x, TUBE.width, TUBE.length, A, GRAINS.k_n), rel=1e-9)
    assert pw < 0  # damping only dissipates


def test_energy_balance_of_a_damped_wall_bounce_closes_with_dt() -> None:
    # one disc thrown at the left wall under gravity: the balance residual (relative to the
    # dissipated energy) is the integration + quadrature error and falls as dt shrinks
    def residual(dt: float) -> float:
        rec = energy.EnergyRecorder(TUBE, GRAINS)
        md.run(State(np.array([[A + 0.02, 7.0]]), np.array([[-50.0, -10.0]])), TUBE, GRAINS, dt=dt,
               n_steps=int(round(0.01 / dt)), sample_every=1, on_sample=rec)
        bal = energy.energy_balance(rec.arrays(), M, TUBE.gravity)
        assert bal.damping_work < 0 and bal.gravity_work > 0
        return bal.relative_error

    coarse, fine = residual(1e-5), residual(2.5e-6)
    assert fine < coarse / 2  # at least first order (the damping force switches on inside a step)
    assert fine < 1e-3


def test_recorder_unwraps_the_seam() -> None:
    rec = energy.EnergyRecorder(dataclasses.replace(TUBE, gravity=0.0), GRAINS)
    for y in (0.2, 0.05, 14.9, 14.75):  # moving down by 0.15 each time, through y = 0
        rec(State(np.array([[0.5, y]]), np.zeros((1, 2))))
    np.testing.assert_allclose(rec.arrays()["drop"], [0.0, -0.15, -0.3, -0.45], atol=1e-12)


def test_rms_deviation_uses_the_minimum_image() -> None:
    a = np.array([[0.5, 0.01], [0.3, 7.0]])
    b = np.array([[0.5, 14.99], [0.3, 7.0]])
    assert chaos.rms_deviation(a, b, 15.0) == pytest.approx(np.sqrt(0.02**2 / 2), rel=1e-9)


def test_divergence_rate_and_horizon() -> None:
    t = np.linspace(0, 0.2, 101)
    sep = 1e-12 * np.exp(80.0 * t)
    sep[t > 0.15] = 1e-3  # saturated: past the ceiling, ignored
    assert chaos.divergence_rate(t, sep, ceiling=1e-4) == pytest.approx(80.0, rel=1e-9)
    assert chaos.horizon(80.0, 2.0) == pytest.approx(np.log(2) / 80.0)
    with pytest.raises(ValueError, match="rate > 0"):
        chaos.horizon(-1.0, 2.0)


def test_log_slope_gives_the_order() -> None:
    dt = np.array([1e-5, 2e-5, 4e-5])
    assert chaos.log_slope(dt, 3.0 * dt**2) == pytest.approx(2.0)


def test_fit_dt_bias_recovers_limit_and_slopes_of_exact_data() -> None:
    names = ["verlet"] * 4 + ["gear5"] * 3
    dts = [1e-5, 2e-5, 4e-5, 8e-5, 2e-5, 4e-5, 6e-5]
    values = [-13.0 + (-2000.0 if n == "verlet" else 500.0) * d for n, d in zip(names, dts)]
    fit = dt_bias.fit_dt_bias(names, dts, values, [0.1] * 7, {"verlet": 1.0, "gear5": 1.0})
    assert fit.limit == pytest.approx(-13.0, abs=1e-9)
    assert fit.slope["verlet"] == pytest.approx(-2000.0, rel=1e-6)
    b, e = fit.bias("gear5", 4e-5)
    assert b == pytest.approx(0.02, rel=1e-6) and e > 0
    assert fit.chi2_dof == pytest.approx(0.0, abs=1e-12)


def test_fit_dt_bias_error_has_unit_pulls() -> None:
    # noisy data with known sigma: the fitted limit's pull (fit - truth)/error has sd ~ 1;
    # 400 realisations: the sd of the sample sd is 1/sqrt(800) = 0.035, so 0.8..1.2 is > 5 sigma
    rng = np.random.default_rng(0)
    names = ["verlet"] * 4 + ["gear5"] * 3
    dts = [1e-5, 2e-5, 4e-5, 8e-5, 2e-5, 4e-5, 6e-5]
    pulls = []
    for _ in range(400):
        vals = [-13.0 - 2000.0 * d + rng.normal(0, 0.2) for d in dts]
        fit = dt_bias.fit_dt_bias(names, dts, vals, [0.2] * 7, {"verlet": 1.0, "gear5": 1.0})
        pulls.append((fit.limit + 13.0) / np.sqrt(fit.cov[0, 0] / max(1.0, fit.chi2_dof)))
    assert 0.8 < np.std(pulls) < 1.2


def test_fit_dt_bias_refuses_too_few_settings() -> None:
    with pytest.raises(ValueError, match="needs >= 4 settings"):
        dt_bias.fit_dt_bias(["verlet", "gear5", "verlet"], [1e-5, 1e-5, 2e-5], [1, 2, 3], [1, 1, 1],
                        {"verlet": 1.0, "gear5": 1.0})


def test_recommend_takes_the_cheapest_accepted_setting() -> None:
    rows = [{"key": "a", "cost": 1.0, "worst": 0.1}, {"key": "b", "cost": 0.2, "worst": 0.4},
            {"key": "c", "cost": 0.1, "worst": 0.6}]
    assert dt_bias.recommend(rows, fraction=0.5)["key"] == "b"
    assert dt_bias.recommend(rows, fraction=0.05) is None
    # a setting the accept check (the stage's stability margin) refuses gives way to the next cheapest
    assert dt_bias.recommend(rows, fraction=0.5, accept=lambda r: r["key"] != "b")["key"] == "a"
    assert dt_bias.recommend(rows, fraction=0.5, accept=lambda r: False) is None


def test_stability_limit_reports_the_first_blow_up() -> None:
    s = md.initial_state(TUBE, GRAINS, 25.0, velocity_scale=50.0, rng=np.random.default_rng(0))
    res = cost.stability_limit(s, TUBE, GRAINS, integrator="verlet", dts=[2e-3, 5e-5], duration=0.01,
                              max_overlap=0.9)
    assert res["largest_stable_dt"] == 5e-5 and res["first_unstable_dt"] == 2e-3
    assert "time step dt = 0.002 s" in res["blow_up_message"]


def test_replicas_grow_in_proportion_to_dt_and_are_at_least_one() -> None:
    assert [sobs.replicas(dt, 2.5e-5) for dt in (1.25e-5, 2.5e-5, 5e-5, 7.5e-5, 1e-4, 1.5e-4, 2.5e-4)] == \
        [1, 1, 2, 3, 4, 6, 10]
    assert sobs.replicas(1e-6, 2.5e-5) == 1
    with pytest.raises(ValueError, match="replica_dt > 0"):
        sobs.replicas(5e-5, 0.0)


def test_combine_is_the_weighted_mean_with_its_propagated_error() -> None:
    v, e = dt_bias.combine([1.0, 2.0, 6.0], [0.3, 0.4, 1.2])
    assert v == pytest.approx(3.0) and e == pytest.approx(np.sqrt(0.09 + 0.16 + 1.44) / 3)
    # weights = sample numbers: the pooled ratio estimator (total sum / total number) of two runs
    v, e = dt_bias.combine([1.0, 3.0], [1.0, 1.0], [1.0, 3.0])
    assert v == pytest.approx((1 * 1 + 3 * 3) / 4) and e == pytest.approx(np.sqrt(1 + 9) / 4)
    with pytest.raises(ValueError, match="positive sum"):
        dt_bias.combine([1.0], [1.0], [0.0])


def test_combine_error_has_unit_pulls_and_scatter_chi2_has_unit_mean() -> None:
    # 4 runs of errors 0.1..0.4 around 5: pulls of the pooled mean have sd 1, chi2/dof mean 1
    rng = np.random.default_rng(1)
    e = np.array([0.1, 0.2, 0.3, 0.4])
    pulls, chi = [], []
    for _ in range(2000):
        x = 5.0 + rng.normal(0, e)
        m, err = dt_bias.combine(list(x), list(e))
        pulls.append((m - 5.0) / err)
        c, dof = dt_bias.scatter_chi2(list(x), list(e), m)
        chi.append(c / dof)
    assert 0.93 < np.std(pulls) < 1.07  # sd of the sample sd: 1/sqrt(4000) = 0.016
    assert dof == 3
    # about its plain (not inverse-variance) mean the chi2 exceeds n - 1 slightly for unequal errors:
    # E = sum(1 - 2/n) + sum_k e_k^2 / (n^2) * sum_j 1/e_j^2 (closed form)
    expect = (len(e) * (1 - 2 / len(e)) + np.sum(e**2) * np.sum(1 / e**2) / len(e) ** 2) / 3
    assert np.mean(chi) == pytest.approx(expect, rel=0.06)


def test_scatter_chi2_closed_form() -> None:
    assert dt_bias.scatter_chi2([1.0, 3.0], [1.0, 2.0], 2.0) == (pytest.approx(1.0 + 0.25), 1)


def test_fit_dt_bias_slope_error_of_a_straight_line() -> None:
    # one integrator, exact data (chi2 = 0, covariance unscaled): Var C = sigma^2 / sum (dt - mean)^2
    dts = np.array([1e-5, 2e-5, 4e-5, 8e-5])
    fit = dt_bias.fit_dt_bias(["verlet"] * 4, list(dts), list(-13.0 - 2000.0 * dts), [0.2] * 4, {"verlet": 1.0})
    assert fit.slope_err["verlet"] == pytest.approx(0.2 / np.sqrt(np.sum((dts - dts.mean()) ** 2)), rel=1e-9)
    assert fit.limit_err == pytest.approx(0.2 * np.sqrt(np.sum(dts**2) / (4 * np.sum((dts - dts.mean()) ** 2))),
                                          rel=1e-9)
    assert fit.bias("verlet", 4e-5)[1] == pytest.approx(fit.slope_err["verlet"] * 4e-5)


def _curve(rho, j, j_err, n):
    rho, j, j_err, n = (np.asarray(x, dtype=float) for x in (rho, j, j_err, n))
    return kflux.FluxCurve(rho=rho, j=j, j_err=j_err, n=n.astype(int), v=j / rho, v_err=j_err / rho, n_blocks=10)


def test_common_densities_need_presence_everywhere_and_enough_samples_per_run_on_average() -> None:
    a = _curve([20, 21, 22], [1, 1, 1], [1, 1, 1], [900, 2000, 5000])
    b = _curve([20, 21, 22], [1, 1, 1], [1, 1, 1], [1200, 2000, 5000])
    c = _curve([21, 22], [1, 1], [1, np.nan], [2000, 5000])
    # rho = 20: 1050 per run on average over the replicas a, b (one run alone has 900) -> kept
    np.testing.assert_array_equal(sobs.common_densities([[a, b], [b]], 1000), [20, 21, 22])
    np.testing.assert_array_equal(sobs.common_densities([[a], [b]], 1000), [21, 22])
    # missing in one run (20) or with no error estimate in one run (22) -> dropped
    np.testing.assert_array_equal(sobs.common_densities([[a, b], [b, c]], 1000), [21])


def _obs(v, v_err, j, j_err, n=2000):
    return sobs.Observables(v, v_err, _curve([25.0], [j], [j_err], [n]), 29.0)


def test_bias_table_pools_replicas_and_scales_sigma_stat_by_effective_duration() -> None:
    # exact lines in dt: v = -13 - 2000 dt, j(25) = -330 - 50000 dt; the reference (1 run) has
    # errors 0.2 / 5 per 29 s run; a setting with 4 runs of the same error pools to half of it
    order = {"verlet": 1.0, "gear5": 1.0}
    settings = [("verlet", 1.25e-5), ("verlet", 5e-5), ("verlet", 1e-4), ("gear5", 2.5e-5), ("gear5", 5e-5)]
    reps = {1.25e-5: 1, 5e-5: 2, 1e-4: 4, 2.5e-5: 1}
    obs = {setting.key(s): [_obs(-13.0 - 2000.0 * s[1], 0.2, -330.0 - 50000.0 * s[1], 5.0)] * reps[s[1]]
           for s in settings}
    t = bias.bias_table(settings, obs, reference=settings[0], min_samples=1000, order=order,
                       run_length=29.0, production_length=29.0)
    assert t["compared_densities"] == [25.0]
    f = t["fits"]["mean_velocity"]
    assert f["limit"] == pytest.approx(-13.0) and f["slope"]["verlet"] == pytest.approx(-2000.0)
    assert f["sigma_stat"] == pytest.approx(0.2) and f["sigma_stat_all_runs"] == pytest.approx(0.2)
    assert f["replica_chi2_dof"] == pytest.approx(0.0) and f["replica_dof"] == 1 + 3 + 1
    row = t["settings"]["verlet@0.0001"]
    assert row["replicas"] == 4 and row["effective_duration_s"] == 116.0 and row["stat_scale"] == 2.0
    assert row["value"]["mean_velocity"]["err"] == pytest.approx(0.1)
    assert row["bias"]["mean_velocity"]["own_sigma_stat"] == pytest.approx(0.2)
    b, e = row["bias"]["j(rho=25)"]["bias"], row["bias"]["j(rho=25)"]["bias_err"]
    assert b == pytest.approx(-5.0) and row["bias_over_stat"]["j(rho=25)"] == pytest.approx((5.0 + 2 * e) / 5.0)
    assert row["bias"]["j(rho=25)"]["point_over_stat"] == pytest.approx(1.0)
    assert row["worst"] == max(row["bias_over_stat"].values())
    # sigma_stat of a longer reference: its pooled error times sqrt(its runs x run / production)
    t2 = bias.bias_table(settings, obs, reference=settings[0], min_samples=1000, order=order,
                        run_length=29.0, production_length=14.5)
    assert t2["fits"]["mean_velocity"]["sigma_stat"] == pytest.approx(0.2 * np.sqrt(2))


def test_verdict_and_unresolved_cheaper_settings() -> None:
    rows = [{"key": "ref", "cost": 1.0, "worst": 0.3, "worst_point_over_stat": 0.1},
            {"key": "a", "cost": 0.5, "worst": 0.7, "worst_point_over_stat": 0.3},   # error bar fails it
            {"key": "b", "cost": 0.2, "worst": 1.1, "worst_point_over_stat": 0.6},   # point estimate fails it
            {"key": "c", "cost": 0.1, "worst": 0.9, "worst_point_over_stat": 0.45}]
    assert [dt_bias.verdict(r, fraction=0.5) for r in rows] == ["accepted", "unresolved", "biased", "unresolved"]
    assert dt_bias.unresolved_cheaper(rows, rows[0], fraction=0.5) == ["c", "a"]
    assert dt_bias.unresolved_cheaper(rows, rows[1], fraction=0.5) == ["c"]
    assert dt_bias.unresolved_cheaper(rows, None, fraction=0.5) == ["c", "a"]


def test_line_check_finds_a_dt_squared_term_and_leaves_a_line_alone() -> None:
    names = ["verlet"] * 5 + ["gear5"] * 3
    dts = [1e-5, 2e-5, 4e-5, 8e-5, 1.6e-4, 2e-5, 4e-5, 6e-5]
    order = {"verlet": 1.0, "gear5": 1.0}
    # exact O_0 + C dt + D dt^2 for verlet, a line for gear5: D and C recovered, chi2 = 0
    curved = [-13.0 - 3000.0 * d + (2.0e7 * d * d if n == "verlet" else 0.0) for n, d in zip(names, dts)]
    c = dt_bias.line_check(names, dts, curved, [0.1] * 8, order, "verlet")
    assert c["D"] == pytest.approx(2.0e7, rel=1e-6) and c["slope"] == pytest.approx(-3000.0, rel=1e-6)
    assert c["z"] > 0 and c["chi2_dof"] == pytest.approx(0.0, abs=1e-12)
    # D's error: that of the extended linear model, sqrt of the inverse normal matrix
    x = np.array([[1.0, d if n == "verlet" else 0.0, d if n == "gear5" else 0.0, d * d if n == "verlet" else 0.0]
                  for n, d in zip(names, dts)])
    assert c["D_err"] == pytest.approx(0.1 * np.sqrt(np.linalg.inv(x.T @ x)[3, 3]), rel=1e-9)
    # a straight line: no curvature
    line = [-13.0 - 3000.0 * d for d in dts]
    assert dt_bias.line_check(names, dts, line, [0.1] * 8, order, "verlet")["D"] == pytest.approx(0.0, abs=1e-3)
