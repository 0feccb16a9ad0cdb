"""The verdict rule, stated once in the config and applied through the public functions.

Guards the configured threshold (the report's agreement sigma: the config says ~95 % two-sided,
a true agreement called "differs" about 1 time in 20), the combined error of a z (both sides'
errors, in the report and in the kinetic-limit matrix) and a row near the threshold.
"""

from __future__ import annotations

import json
import math

import pytest
from scipy.stats import norm
from stage_config import stage_config

from kinwave.io import catalog
from kinwave.publish import report
from kinwave.studies import hydrodynamic_limit as hl


def configured_sigma() -> float:
    """The report's agreement threshold as the composed report config gives it (its own key, or
    the shared verdict node's)."""
    cfg = stage_config("report")
    node = cfg.get("verdict") or cfg
    return float(node["agreement_sigma"])


def test_the_agreement_threshold_is_the_stated_two_sided_95_percent() -> None:
    # conf: "~95 % two-sided for Gaussian errors: a true agreement is called "differs" 1 time in 20";
    # 2 sigma gives 4.6 %; 3 sigma would give 0.27 %, 1.5 sigma 13 %
    false_alarm = 2 * norm.sf(configured_sigma())
    assert 0.04 < false_alarm < 0.06


@pytest.fixture()
def one_output(tmp_path):
    (tmp_path / "out.json").write_text(json.dumps({"near": 12.5, "edge": 10.0, "err": 3.0}))
    catalog.register(tmp_path / "out.json", stage="s", config={}, seed=0, root=tmp_path)
    return tmp_path


def _row(root, value_key: str) -> report.Row:
    spec = {"quantity": value_key, "source": "out.json", "value": value_key, "error": "err",
            "paper_value": 0.0, "paper_error": 4.0, "paper_quote": "q", "paper_where": "w"}
    return report.build_row(spec, root, configured_sigma())


def test_a_report_row_is_weighed_by_both_errors_at_the_configured_threshold(one_output) -> None:
    # ours 10 +- 3 against the paper's 0 +- 4: z = 10 / hypot(3, 4) = 2 exactly (one side's error
    # alone: 3.3 or 2.5); 12.5 +- 3: z = 2.5, beyond 2 sigma but within 3
    edge, near = _row(one_output, "edge"), _row(one_output, "near")
    assert edge.z == pytest.approx(2.0, rel=1e-12) and edge.verdict.startswith("agrees")
    assert near.z == pytest.approx(2.5, rel=1e-12) and near.verdict.startswith("differs")


def _matrix_row(u: float, u_err: float, s: float, s_err: float) -> dict:
    row = {"L": 15.0, "W": 1.0, "region_size": 1.0, "rho0": 10.0, "N": 150, "v_mean": -50.0, "v_mean_err": 1.0,
           "U": u, "U_err": u_err}
    for e in hl.ESTIMATORS:
        if e != "background":
            row[f"djdrho_{e}"], row[f"djdrho_{e}_err"] = s, s_err
    return row


def test_the_kinetic_limit_z_is_weighed_by_both_errors() -> None:
    # U = 11 +- 3 against dj/drho = 1 +- 4: z = 10 / hypot(3, 4) = 2 for every estimator measured
    rows = [_matrix_row(11.0, 3.0, 1.0, 4.0)]
    hl.add_background(rows)   # one rho0: no background slope (NaN), the other z as stated
    for e in ("conditional", "eiv", "iv"):
        assert rows[0][f"z_{e}"] == pytest.approx(2.0, rel=1e-12), e
        assert rows[0][f"U_over_{e}"] == pytest.approx(11.0)
    assert math.isnan(rows[0]["z_background"])
