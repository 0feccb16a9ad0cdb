"""Each stage's headline numbers (kinwave.pipeline.stage_metrics): picked from the stage's own summary
by path, flat and numeric, declared as that stage's ``metrics:`` in dvc.yaml, and resolvable on the
summaries the stages last wrote (the committed files in paper_figures/)."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest
import yaml
from dvc_pipeline import ROOT, load_stages, stage_script
from omegaconf import OmegaConf

from kinwave.pipeline import stage_metrics
from kinwave.pipeline.stage_wrapper import run_stage

STAGES = load_stages()
FIGS = ROOT / "paper_figures"


def _committed_summary(stage: str):
    """What the stage passes to stage_metrics.write, rebuilt from the files it wrote beside it."""
    if stage == "wave_velocity_table":
        rows = pd.read_csv(FIGS / "wave_velocity.csv").to_dict("records")
        return {"rows": stage_metrics.keyed(rows, "rho0"),
                "collapse": json.loads((FIGS / "flux_collapse.json").read_text())}
    if stage == "kinetic_limit":  # its summary is DVC data (`dvc checkout` brings it)
        data = ROOT / "data" / "kinetic_limit" / "kinetic_limit.json"
        if not data.is_file():
            pytest.skip(f"{data.relative_to(ROOT)} is not checked out")
        return json.loads(data.read_text())
    return json.loads((FIGS / f"{stage}.json").read_text())


def test_paths_pick_numbers_and_a_star_every_key():
    summary = {"fit": {"R": 34.5, "R_err": float("nan")}, "rows": {"rho0=10.0": {"U": -21.9}, "rho0=15.0": {"U": 3}}}
    assert stage_metrics.HEADLINES.get("toy") is None
    stage_metrics.HEADLINES["toy"] = ("fit/R", "fit/R_err", "rows/*/U")
    try:
        assert stage_metrics.headline("toy", summary) == {
            "fit.R": 34.5, "fit.R_err": None, "rows.rho0=10.0.U": -21.9, "rows.rho0=15.0.U": 3}
        assert stage_metrics.headline("toy", {"fit": {}, "rows": {}}) == {"fit.R": None, "fit.R_err": None}
        with pytest.raises(ValueError, match=r"fit/R.*no fit\.R"):
            stage_metrics.headline("toy", {"fit": {}, "rows": {}}, complete=True)
        with pytest.raises(ValueError, match=r"rows\.rho0=1\.U is 'fast', not a number"):
            stage_metrics.headline("toy", {"fit": {"R": 1.0, "R_err": 1.0}, "rows": {"rho0=1": {"U": "fast"}}})
    finally:
        del stage_metrics.HEADLINES["toy"]


def test_keyed_names_rows_by_their_value():
    assert stage_metrics.keyed([{"rho0": 10.0, "U": 1}, {"rho0": 22.5, "U": 2}], "rho0") == {
        "rho0=10.0": {"rho0": 10.0, "U": 1}, "rho0=22.5": {"rho0": 22.5, "U": 2}}


@pytest.mark.parametrize("stage", sorted(stage_metrics.HEADLINES))
def test_headline_resolves_on_the_stages_last_summary(stage):
    metrics = stage_metrics.headline(stage, _committed_summary(stage), complete=True)
    assert 3 <= len(metrics) <= 20  # a handful, not every leaf
    assert all(v is None or (isinstance(v, (int, float)) and math.isfinite(v)) for v in metrics.values())
    assert any(v is not None for v in metrics.values())


@pytest.mark.parametrize("stage", sorted(STAGES))
def test_a_stage_declares_the_metrics_file_it_writes(stage):
    declared = [next(iter(e)) if isinstance(e, dict) else e for e in STAGES[stage].get("metrics", [])]
    outs = [next(iter(e)) if isinstance(e, dict) else e for e in STAGES[stage].get("outs", [])]
    writes = f'stage_metrics.write(out, figs, "{stage}",' in stage_script(STAGES[stage]).read_text()
    if stage in stage_metrics.HEADLINES:
        path = stage_metrics.path("paper_figures", stage)
        assert declared == [path.as_posix()]
        assert path.with_name(f"{stage}.catalog.json").as_posix() in outs  # its catalogue index
        assert writes
    else:
        assert declared == [] and not writes


def test_no_top_level_metrics_a_clone_lacks():
    # a top-level `metrics:` file that no stage writes (the stage times) is absent in a fresh clone,
    # and every `dvc metrics` call there would open with "DVC failed to load some metrics"
    assert "metrics" not in yaml.safe_load((ROOT / "dvc.yaml").read_text())


def test_write_goes_through_the_stage_outputs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    stage_metrics.HEADLINES["toy"] = ("a/b",)
    try:
        def fn(cfg, out):
            stage_metrics.write(out, "figs", "toy", {"a": {"b": 2.5}})
            assert not (tmp_path / "figs" / "metrics" / "toy.json").exists()  # only after success

        run_stage("toy", fn, OmegaConf.create({"seed": 0}))
    finally:
        del stage_metrics.HEADLINES["toy"]
    assert json.loads((tmp_path / "figs" / "metrics" / "toy.json").read_text()) == {"a.b": 2.5}
    assert (tmp_path / "figs" / "metrics" / "toy.catalog.json").is_file()
