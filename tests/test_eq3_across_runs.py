"""Eq. (3) across runs (kinwave.analysis.homogeneous_flux, kinwave.studies.eq3_across_runs) on a
synthetic J(rho0) with a known kink and known slopes, and synthetic runs built from it.

The synthetic flux of homogeneous states: a high-flux branch J = -30 rho + 0.8 rho^2 (slope 0 at
rho = 18.75) up to a kink at rho_k = 19.5, then a low-flux branch of slope +40 starting 250 above the
high branch at the kink (a jump): J(rho) = J_hi(rho_k) + 250 + 40 (rho - rho_k). The grid is the
stage's (steps of 1.25 and 0.5 over the rise); the noise of J is 1 per point, seeded, small enough
that the kink is found; without noise the fit is exact, so a 5 % error in a slope fails by far.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinwave.analysis import homogeneous_flux as hf
from kinwave.studies import eq3_across_runs as st

GRID = np.array([10.0, 11.25, 12.5, 13.75, 15.0, 16.25, 17.5, 18.75, 19.25, 19.75, 20.0, 20.25, 20.75,
                 21.25, 21.75, 22.25, 22.5, 23.75, 25.0])
KINK, JUMP, HIGH_SLOPE = 19.5, 250.0, 40.0
FIT = {"degree": 2, "max_breaks": 2, "min_points": 3}


def j_true(rho: np.ndarray) -> np.ndarray:
    hi = -30.0 * rho + 0.8 * rho**2
    lo = -30.0 * KINK + 0.8 * KINK**2 + JUMP + HIGH_SLOPE * (rho - KINK)
    return np.where(rho < KINK, hi, lo)


def slope_true(rho: np.ndarray) -> np.ndarray:
    return np.where(rho < KINK, -30.0 + 1.6 * rho, HIGH_SLOPE)


def test_the_fit_finds_the_kink_and_recovers_both_branches_slopes():
    err = np.full(len(GRID), 1.0)
    J = j_true(GRID) + np.random.default_rng(4).normal(0.0, 1.0, len(GRID))
    fit = hf.segment_fit(GRID, J, err, **FIT)
    assert fit.breaks == [(19.25, 19.75)]  # the kink at 19.5, and no spurious cut
    for i, rho in enumerate(GRID):
        s = hf.slope_at(fit, i)
        # 4 sigma: 19 slopes, none may miss (a 5 % slope error is caught exactly by the noiseless test)
        assert abs(s.value - slope_true(rho)) <= 4 * s.error + 1e-9, (rho, s.value, slope_true(rho), s.error)


def test_without_noise_the_fit_is_exact_and_the_zero_of_the_slope_is_the_extremum():
    err = np.full(len(GRID), 1.0)
    fit = hf.segment_fit(GRID, j_true(GRID), err, **FIT)
    np.testing.assert_allclose([hf.slope_at(fit, i).value for i in range(len(GRID))], slope_true(GRID), atol=1e-9)
    zero, zero_err, how = hf.slope_zero(fit)
    assert how == "root" and zero == pytest.approx(18.75, abs=1e-9) and zero_err > 0


def test_z_includes_the_systematics_and_the_covariance():
    s = hf.Slope(value=10.0, error=3.0, self_weight=0.5, systematic=4.0)
    z, sigma = hf.z_score(22.0, 5.0, 6.0, s, cov_UJ=2.0)
    # sigma^2 = 5^2 + 3^2 - 2 x 0.5 x 2 + 6^2 + 4^2 = 84
    assert sigma == pytest.approx(math.sqrt(84.0)) and z == pytest.approx(12.0 / math.sqrt(84.0))
    assert hf.z_score(22.0, 5.0, 0.0, s, cov_UJ=0.0)[0] == pytest.approx(12.0 / math.sqrt(25 + 9 + 16))


def test_the_zero_of_U_is_interpolated_with_its_error():
    zero, err = hf.linear_zero([10.0, 15.0, 20.0], [-10.0, -5.0, 5.0], [1.0, 1.0, 1.0])
    assert zero == pytest.approx(17.5)
    assert err == pytest.approx(5.0 / 100.0 * math.hypot(5.0, 5.0))
    assert hf.linear_zero([1.0, 2.0], [1.0, 2.0], [1.0, 1.0]) is None


def test_the_zero_is_the_first_rise_and_its_error_the_linear_propagation():
    # y = 4 (x - 3.25) between x = 3 and 4, after a fall through zero between x = 1 and 2 that is skipped;
    # the error against the finite-difference derivative of the zero in each bracketing y
    x, y, e = [1.0, 2.0, 3.0, 4.0], [2.0, -3.0, -1.0, 3.0], [0.0, 0.0, 0.3, 0.4]
    zero, err = hf.linear_zero(x, y, e)
    assert zero == pytest.approx(3.25, rel=1e-15)
    h = 1e-6  # central differences: truncation O(h^2), rounding ~1e-16 / h ~ 1e-10 relative
    d = [(hf.linear_zero(x, [*y[:k], y[k] + h, *y[k + 1:]], e)[0]
          - hf.linear_zero(x, [*y[:k], y[k] - h, *y[k + 1:]], e)[0]) / (2 * h) for k in (2, 3)]
    assert err == pytest.approx(math.hypot(d[0] * 0.3, d[1] * 0.4), rel=1e-6)
    # keyed by density, in any order, as the shape-against-scale study passes U
    from kinwave.studies.shape_vs_scale import zero_crossing
    assert zero_crossing({"4.0": (3.0, 0.4), "3.0": (-1.0, 0.3), "2.0": (-3.0, 0.0)}) == (zero, err)
    assert all(math.isnan(v) for v in zero_crossing({"1.0": (2.0, 0.1), "2.0": (-3.0, 0.1)}))


def synthetic_run(rho0: float, seed: int, *, L: float = 60.0, W: float = 1.0, start: str = "lattice",
                  sets: tuple[str, ...] = ("grid",), flux: float | None = None) -> dict:
    """A run record as kinwave.studies.eq3_across_runs.measure_run writes it, with U = dJ/drho
    (the true slope) plus noise, and J = rho vbar on the synthetic branch (or ``flux``)."""
    rng = np.random.default_rng([seed, int(rho0 * 100)])
    n = int(round(rho0 * W * L))
    dens = n / (W * L)
    j = float(j_true(np.array([dens]))[0]) if flux is None else flux
    v = j / dens + rng.normal(0.0, 0.02, 5)
    u = float(slope_true(np.array([dens]))[0]) + rng.normal(0.0, 0.2, 5)
    return {"L": L, "W": W, "rho0": rho0, "seed": seed, "start": start, "duration": 30.0, "sets": list(sets),
            "N": n, "v_series": [j / dens] * 10, "series_interval": 0.5, "v_last_half": j / dens,
            "steady_state_time": 0.5, "U_blocks": u.tolist(), "v_blocks": v.tolist(),
            "U_by_max_lag": {"0.1": float(u.mean()) + 0.3, "0.4": float(u.mean()) - 0.3}}


def test_density_row_measures_J_from_vbar_and_U_systematic_from_the_track_lengths():
    runs = [synthetic_run(20.25, s) for s in range(2)]
    row = st.density_row(runs)
    units_v = np.concatenate([r["v_blocks"] for r in runs])
    assert row["J"] == pytest.approx(row["rho"] * units_v.mean(), rel=1e-12)
    assert row["v_mean"] == pytest.approx(units_v.mean(), rel=1e-12)
    assert row["U_sys"] == pytest.approx(0.3, rel=1e-9)  # half the range of the track-length U
    # the synthetic noise is Gaussian with the stated error: 5 sigma fails a true value ~1 time in 1.7e6
    assert row["J"] == pytest.approx(float(j_true(np.array([row["rho"]]))[0]), abs=5 * row["J_err"])


def test_the_grid_verdict_holds_where_U_is_the_slope_and_fails_for_a_five_percent_error_in_vbar():
    runs = [synthetic_run(r, s) for r in GRID for s in range(2)]
    rows, fit = st.grid_rows(runs, fit_cfg=FIT, agreement_sigma=2.0)
    assert fit.breaks == [(19.25, 19.75)]
    assert sum(r["holds"] for r in rows) >= len(rows) - 1  # |z| <= 2: ~1 in 20 may fail by chance
    # vbar 5 % too fast on one branch: J and its slope are 5 % off there (the slope by 2 cm/s on the
    # low-flux branch, >= 4 of its sigma), and the verdict must see it
    bad = [{**r, "v_blocks": [v * 1.05 for v in r["v_blocks"]]} if r["rho0"] > KINK else r for r in runs]
    rows_bad, _ = st.grid_rows(bad, fit_cfg=FIT, agreement_sigma=2.0)
    assert sum(not r["holds"] for r in rows_bad if r["rho0"] > 20.0) >= 5


def test_runs_are_classified_by_branch_and_the_paper_scene_reported():
    runs = [synthetic_run(r, s) for r in GRID for s in range(2)]
    rows, fit = st.grid_rows(runs, fit_cfg=FIT, agreement_sigma=2.0)
    hi_21 = float(-30.0 * 21 + 0.8 * 21**2)  # the high-flux branch continued to 21
    extra = [synthetic_run(21.0, 0, L=15.0, sets=("transition",), flux=hi_21),
             synthetic_run(21.0, 1, L=15.0, start="random", sets=("transition",)),
             synthetic_run(15.0, 0, L=15.0, sets=("paper_scene",))]
    classified = st.classify_runs(extra, fit)
    assert [c["branch"] for c in classified] == ["high-flux", "low-flux", "high-flux"]
    t = st.transition(rows, fit, classified, [15.0, 21.0], 15.0)
    assert (t["rho0_low"], t["rho0_high"]) == (19.25, 19.75)
    assert t["bistable"] and t["bistable_at"] == [{"L": 15.0, "rho0": 21.0}]
    assert t["paper_scene_branch"] == {"15": "high-flux", "21": "both (1 of 2 runs high-flux)"}


def test_tasks_share_a_run_between_sets_at_the_longest_duration():
    sets = {"grid": {"lengths": [60.0], "rho0s": [20.0], "seeds": 2, "starts": ["lattice"], "duration": 30.0},
            "transition": {"lengths": [15.0, 60.0], "rho0s": [20.0], "seeds": {15.0: 1, 60.0: 1},
                           "starts": ["lattice", "random"], "duration": 15.0}}
    t = st.tasks(sets)
    shared = [x for x in t if (x.length, x.seed, x.start) == (60.0, 0, "lattice")]
    assert len(t) == 5 and len(shared) == 1 and shared[0].duration == 30.0
    assert shared[0].sets == ("grid", "transition")
    assert t[0].length * t[0].duration == max(x.length * x.duration for x in t)  # longest first


def test_the_stage_writes_the_output_contract_from_a_runs_file(tmp_path):
    """The stage on synthetic runs (runs_file: no MD): the JSON keys the report reads, the CSV, the
    Markdown and the figure, each in the catalogue."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    from kinwave.io import catalog

    root = Path(__file__).resolve().parents[1]
    sets = {"grid": {"lengths": [60.0], "rho0s": GRID.tolist(), "seeds": 2, "starts": ["lattice"], "duration": 30.0},
            "transition": {"lengths": [15.0], "rho0s": [20.25], "seeds": {15.0: 3}, "starts": ["lattice", "random"],
                           "duration": 15.0},
            "paper_scene": {"lengths": [15.0], "rho0s": [10.0, 15.0, 18.7, 22.5], "seeds": 3,
                            "starts": ["lattice", "random"], "duration": 15.0}}
    runs = [{**synthetic_run(t.rho0, t.seed, L=t.length, start=t.start, sets=t.sets), "duration": t.duration}
            for t in st.tasks(sets)]
    (tmp_path / "runs.json").write_text(json.dumps({"runs": runs}))
    out = tmp_path / "out"
    args = [f"runs_file={tmp_path / 'runs.json'}", "run_sets.transition.lengths=[15.0]",
            "run_sets.transition.rho0s=[20.25]", f"out_dir={out}", f"figures_dir={out}"]
    proc = subprocess.run([sys.executable, str(root / "stages" / "eq3_across_runs.py"), *args], cwd=root,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    res = json.loads((out / "eq3_across_runs.json").read_text())
    assert res["agreement_sigma"] == 2.0 and res["n_rows"] == len(GRID) == len(res["rows"])
    assert res["n_holds"] == sum(r["holds"] for r in res["rows"])
    for key in ("rho0", "U", "U_err", "dJ_drho", "dJ_drho_err", "z", "holds"):
        assert all(key in r for r in res["rows"]), key
    t = res["transition"]
    for key in ("rho0_low", "rho0_high", "J_low", "J_high", "J_low_err", "J_high_err", "bistable", "paper_scene_branch"):
        assert key in t, key
    assert (t["rho0_low"], t["rho0_high"]) == (19.25, 19.75)
    assert set(t["paper_scene_branch"]) == {"10", "15", "18.7", "22.5"}
    assert set(res["U_zero"]) >= {"value", "error"} and set(res["dJ_zero"]) >= {"value", "error"}
    assert res["paper_U_zero"] == 15.0
    for name in ("eq3_across_runs.json", "eq3_across_runs.csv", "eq3_across_runs.md", "eq3_across_runs.png"):
        assert catalog.entry_for(out / name, out) is not None, name
    # a runs file of other runs is refused before anything is written
    bad = tmp_path / "bad"
    proc = subprocess.run([sys.executable, str(root / "stages" / "eq3_across_runs.py"), *args[:-2],
                           "run_sets.grid.seeds=1", f"out_dir={bad}", f"figures_dir={bad}"], cwd=root,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2 and "runs_file" in proc.stderr and not (bad / "eq3_across_runs.json").exists()
