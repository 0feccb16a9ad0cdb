"""The kinetic_limit stage on a tiny matrix (L = 15, two region sizes, three rho0, one seed of 5 s),
and the bookkeeping of kinwave.studies.hydrodynamic_limit."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from kinwave.io import catalog
from kinwave.studies import hydrodynamic_limit as hl
from kinwave.studies import shape_vs_scale

ROOT = Path(__file__).resolve().parents[1]
TINY = ["lengths=[15.0]", "region_sizes=[1.0,3.0]", "rho0s=[10.0,18.75,22.5]", "seeds_per_length={15.0: 1}",
        "md.duration=5.0", "steady.min_remaining=4.0", "workers=1"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("kinetic_limit")
    proc = subprocess.run([sys.executable, str(ROOT / "stages" / "kinetic_limit.py"), *TINY, f"out_dir={out}",
                           f"figures_dir={out}"], cwd=ROOT, env=dict(os.environ, MPLBACKEND="Agg"),
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out, json.loads((out / "kinetic_limit.json").read_text())


def test_outputs_one_row_per_length_size_and_density(tiny):
    out, res = tiny
    for name in ("kinetic_limit.json", "kinetic_limit.csv", "kinetic_limit.md", "kinetic_limit.png",
                 "kinetic_limit_appendix.png"):
        assert (out / name).is_file() and catalog.entry_for(out / name, out) is not None
    rows = list(csv.DictReader((out / "kinetic_limit.csv").open()))
    assert sorted((float(r["region_size"]), float(r["rho0"])) for r in rows) == \
        sorted((d, r) for d in (1.0, 3.0) for r in (10.0, 18.75, 22.5))
    for r in rows:
        for key in ("U", "U_err", "v_mean", "djdrho_conditional", "djdrho_background", "z_conditional", "seeds"):
            assert r[key] != "", key
        # left out only where the config's reliability thresholds say so (0.3 both)
        assert r["djdrho_eiv"] != "" or float(r["lambda_noise"]) < 0.3
        assert r["djdrho_iv"] != "" or float(r["iv_correlation"]) < 0.3
    assert {int(r["N"]) for r in rows} == {150, 281, 338}  # 18.75 x 15 = 281.25: N = 281
    text = (out / "kinetic_limit.md").read_text()
    assert text.startswith("# Does Eq. (3)") and "## Verdict" in text and "## Shape against scale" in text


def test_noise_below_variance_sub_poissonian_when_dense_and_correction_away_from_the_flow(tiny):
    for r in tiny[1]["rows"]:
        assert 0 < r["noise_var"] < r["var_rho"]
        # dilution pulls the regression slope towards vbar; the correction undoes it, never the reverse
        assert abs(r["djdrho_eiv"] - r["v_mean"]) > abs(r["djdrho_ols"] - r["v_mean"])
        assert r["v_mean"] < 0  # downward flow
        if r["rho0"] >= 18.75:
            # packing fraction >= 0.59: discs exclude each other, so a region's count fluctuates less
            # than independent placement's binomial count (tiny run: noise / binomial 0.2-0.6; at
            # rho0 = 10 the grains cluster and 3-cm regions reach 1.2)
            assert r["noise_var"] < r["binomial_var"], r
    # the mean velocity is the tube's, the same whatever the region size
    by_rho = {}
    for r in tiny[1]["rows"]:
        by_rho.setdefault(r["rho0"], set()).add(round(r["v_mean"], 9))
    assert all(len(v) == 1 for v in by_rho.values())


def test_tasks_and_regions_validate_their_input():
    t = hl.tasks([15.0, 30.0], [10.0, 25.0], {15.0: 2, 30.0: 1}, base_seed=7)
    assert t[0] == (30.0, 25.0, 7) and len(t) == 6 and {s for _, _, s in t} == {7, 8}
    with pytest.raises(ValueError, match="seeds_per_length"):
        hl.tasks([15.0], [10.0], {15.0: 0}, base_seed=0)
    assert hl.n_regions_for(15.0, 2.0) == 8 and hl.n_regions_for(120.0, 0.5) == 240
    with pytest.raises(ValueError, match="region size"):
        hl.n_regions_for(15.0, 6.0)
    with pytest.raises(ValueError, match="workers"):
        hl.run_matrix({}, [], workers=0, measure={})


def test_scale_fit_and_ratio():
    # ours exactly half the paper's: s = 2 with chi2 = 0; the paper's r = 113/41 = 2.76 +- 0.17
    paper = [(-41.0, 2.0), (113.0, 4.0)]
    fit = shape_vs_scale.scale_fit(paper, [(-20.5, 0.5), (56.5, 1.0)])
    assert fit["s"] == pytest.approx(2.0, abs=1e-6) and fit["chi2"] == pytest.approx(0.0, abs=1e-9)
    # Delta chi2 = 1 error of s for two points with effective variances err_p^2 + s^2 err_o^2
    w = np.array([1 / (4 + 4 * 0.25), 1 / (16 + 4 * 1.0)])
    o = np.array([-20.5, 56.5])
    assert fit["s_err"] == pytest.approx(1 / np.sqrt(np.sum(w * o**2)), rel=0.05)
    r, e = shape_vs_scale.ratio((113.0, 4.0), (-41.0, 2.0))
    assert r == pytest.approx(2.756, abs=1e-3) and e == pytest.approx(0.166, abs=1e-3)
    n = shape_vs_scale.n_for_paper_density(18.7, 0.75, 25.0, 15.0)
    assert (n["N_printed"], n["N_exact"]) == (280, 281)
