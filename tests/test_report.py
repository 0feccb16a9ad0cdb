"""The replication report: verdicts in combined standard errors, rows read from registered stage
outputs (never typed in), and the real stage run on synthetic outputs made from conf/report.yaml."""

from __future__ import annotations

import base64
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402
from stage_config import stage_config  # noqa: E402

from kinwave.io import catalog
from kinwave.pipeline import report  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SIGMA = 2.0

finite = st.floats(-1e6, 1e6, allow_nan=False)
positive = st.floats(1e-6, 1e3)


@given(finite, positive, finite, st.one_of(st.none(), positive))
def test_verdict_is_the_distance_in_combined_errors(value, err, paper, paper_err):
    z, text = report.verdict(value, err, paper, paper_err, SIGMA)
    expected = abs(value - paper) / math.hypot(err, paper_err or 0.0)
    assert z == pytest.approx(expected, rel=1e-12)  # the same formula, up to round-off
    assert text.startswith("agrees" if expected <= SIGMA else "differs")


def test_verdict_without_any_error():
    assert report.verdict(33.0, None, 33.0, None, SIGMA) == (None, "agrees (exactly)")
    z, text = report.verdict(30.0, None, 33.0, None, SIGMA)
    assert z is None and text.startswith("differs by -3")


@pytest.mark.parametrize("value, error, text", [
    (0.6669911, 0.00035129, "0.66699 ± 0.00035"),
    (30.173, 3.68, "30.2 ± 3.7"),
    (-41.0, 2.0, "-41.0 ± 2.0"),
    (113.0, 14.0, "113 ± 14"),
    (17.5157, None, "17.52"),
])
def test_value_pm_error_to_two_significant_digits_of_the_error(value, error, text):
    assert report.format_pm(value, error) == text


@pytest.fixture()
def outputs(tmp_path):
    """A JSON and a CSV stage output, registered in the catalogue under tmp_path."""
    figs = tmp_path / "paper_figures"
    figs.mkdir()
    summary = {"m0": 0.5, "m0_sem": 0.01, "model": {"w": 0.25}, "count": {"mean": 30.0, "std": 4.0}}
    (figs / "interfaces.json").write_text(json.dumps(summary))
    with (figs / "waves.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerows([["rho0", "U", "U_err"], [10.0, -45.0, 3.0], [22.5, 100.0, 2.0]])
    for name in ("interfaces.json", "waves.csv"):
        catalog.register(figs / name, stage="s", config={"n0": 400, "seed": 3}, seed=3, root=tmp_path)
    return tmp_path


def spec(**kw):
    base = {"quantity": "q", "paper_quote": "quote", "paper_where": "p. 1", "paper_error": None}
    return {**base, **kw}


def test_rows_are_read_from_the_registered_outputs(outputs):
    m0 = report.build_row(spec(source="paper_figures/interfaces.json", value="m0", error="m0_sem",
                               divide_by="model.w", paper_value=2 / 3, config_keys=["n0", "seed"]), outputs, SIGMA)
    assert (m0.value, m0.error) == (pytest.approx(2.0), pytest.approx(0.04))
    assert m0.verdict.startswith("differs") and m0.z == pytest.approx((2.0 - 2 / 3) / 0.04)
    entry = catalog.entry_for(outputs / "paper_figures" / "interfaces.json", outputs)
    assert m0.catalog_id == entry["id"] and "n0=400, seed=3" in m0.config

    u = report.build_row(spec(source="paper_figures/waves.csv", where={"rho0": 10}, value="U", error="U_err",
                              paper_value=-41.0, paper_error=2.0, note="why"), outputs, SIGMA)
    assert u.value == -45.0 and u.z == pytest.approx(4.0 / math.hypot(3.0, 2.0))
    assert u.verdict.startswith("agrees") and u.note == ""  # the note is for differences only


def test_quoted_precision_stands_in_for_a_missing_error_bar(outputs):
    # our count.mean = 30 is read without an error key, so only the paper's quoted precision
    # weighs the difference: z = |30 - 33| / 0.5 = 6 (differs), z = |30 - 30.4| / 0.5 = 0.8 (agrees)
    row = report.build_row(spec(source="paper_figures/interfaces.json", value="count.mean",
                                paper_value=33.0, paper_precision=0.5), outputs, SIGMA)
    assert row.z == pytest.approx(3.0 / 0.5) and row.verdict.startswith("differs")
    assert "quoted to \u00b10.5" in report.table([row])[1][0][1]
    near = report.build_row(spec(source="paper_figures/interfaces.json", value="count.mean",
                                 paper_value=30.4, paper_precision=0.5), outputs, SIGMA)
    assert near.z == pytest.approx(0.4 / 0.5) and near.verdict.startswith("agrees")


def test_lookup_selects_list_elements_by_key():
    data = {"table": [{"rho0": 10.0, "U": -1.0}, {"rho0": 22.5, "U": 2.0}]}
    assert report.lookup(data, "table.[rho0=22.5].U") == 2.0
    assert report.lookup(data, "table.[rho0=10].U") == -1.0
    with pytest.raises(KeyError, match="0 elements match"):
        report.lookup(data, "table.[rho0=15].U")


def test_missing_changed_or_unmatched_sources_give_no_number(outputs):
    gone = report.build_row(spec(source="paper_figures/bagnold.json", value="x", paper_value=1.0), outputs, SIGMA)
    assert gone.value is None and gone.verdict == "missing" and "not produced yet" in gone.note
    no_key = report.build_row(spec(source="paper_figures/interfaces.json", value="m_late", paper_value=1.0),
                              outputs, SIGMA)
    assert no_key.value is None and "m_late" in no_key.note
    no_row = report.build_row(spec(source="paper_figures/waves.csv", where={"rho0": 15}, value="U",
                                   paper_value=5.0), outputs, SIGMA)
    assert no_row.value is None and "0 rows" in no_row.note
    (outputs / "paper_figures" / "interfaces.json").write_text(json.dumps({"m0": 0.1667}))
    changed = report.build_row(spec(source="paper_figures/interfaces.json", value="m0", paper_value=1.0),
                               outputs, SIGMA)
    assert changed.value is None and changed.verdict == "not used" and "changed since" in changed.note


def _set(tree: dict, dotted: str, value: float) -> None:
    """Put ``value`` at a key path of report.lookup's syntax (``[key=value]`` makes a list element)."""
    *parents, leaf = re.findall(r"\[[^\]]*\]|[^.\[\]]+", dotted)
    node: dict | list = tree
    for part, nxt in zip(parents, [*parents[1:], leaf]):
        if part.startswith("["):
            key, _, wanted = part[1:-1].partition("=")
            hits = [e for e in node if e.get(key) == float(wanted)]
            if not hits:
                node.append({key: float(wanted)})
                hits = node[-1:]
            node = hits[0]
        else:
            node = node.setdefault(part, [] if nxt.startswith("[") else {})
    node[leaf] = value


def _synthetic_outputs(root: Path, rows: list[dict], figures: list[dict], sigma_agree: float) -> list[str]:
    """Outputs holding, for row i, our value = paper + k_i sigma with k_i = 1 (agrees) or 3 (differs)
    (sigma = the combined error; rows without errors get exactly the paper's value); return the
    expected verdict words."""
    trees: dict[str, dict] = {}
    tables: dict[str, list[dict]] = {}
    expected = []
    for i, r in enumerate(rows):
        k = 1.0 if i % 2 == 0 else 3.0
        has_err = bool(r.get("error"))
        ours_err = 0.5 if has_err else 0.0
        paper_err = r.get("paper_error") if r.get("paper_error") is not None else r.get("paper_precision")
        sigma = math.hypot(ours_err, paper_err or 0.0)
        value = r["paper_value"] + (k * sigma if sigma else 0.0)
        expected.append("agrees" if not sigma or k <= sigma_agree else "differs")
        scale = 2.0 if r.get("divide_by") else 1.0
        if r["source"].endswith(".csv"):
            rec = {**r.get("where", {}), r["value"]: value * scale}
            if has_err:
                rec[r["error"]] = ours_err * scale
            tables.setdefault(r["source"], []).append(rec)
            continue
        tree = trees.setdefault(r["source"], {})
        _set(tree, r["value"], value * scale)
        if has_err:
            _set(tree, r["error"], ours_err * scale)
        if r.get("divide_by"):
            _set(tree, r["divide_by"], scale)
    for source, tree in trees.items():
        (root / source).parent.mkdir(parents=True, exist_ok=True)
        (root / source).write_text(json.dumps(tree))
    for source, recs in tables.items():
        (root / source).parent.mkdir(parents=True, exist_ok=True)
        with (root / source).open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=sorted({k for rec in recs for k in rec}))
            w.writeheader()
            w.writerows(recs)
    for fig in figures:
        (root / fig["file"]).parent.mkdir(parents=True, exist_ok=True)
        plt.imsave(root / fig["file"], np.random.default_rng(0).random((8, 8)))
    for source in [*trees, *tables, *(f["file"] for f in figures)]:
        catalog.register(root / source, stage="synthetic", config={}, seed=0, root=root)
    return expected


def test_report_stage_on_synthetic_outputs_of_every_declared_row(tmp_path):
    conf = OmegaConf.to_container(stage_config("report"))
    rows, figures = conf["rows"], conf["figures"]
    expected = _synthetic_outputs(tmp_path, rows, figures, conf["agreement_sigma"])
    for name in ("stages", "conf"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    out = tmp_path / "out"
    subprocess.run([sys.executable, "stages/report.py", f"out_dir={out}", f"figures_dir={out}"], cwd=tmp_path,
                   env=dict(os.environ, MPLBACKEND="Agg"), check=True, capture_output=True, timeout=120)

    got = json.loads((out / "REPORT.json").read_text())["rows"]
    assert [r["quantity"] for r in got] == [r["quantity"] for r in rows]
    assert [r["verdict"].split(" ")[0] for r in got] == expected
    assert all(r["catalog_id"] and r["value"] is not None for r in got)
    md = (out / "REPORT.md").read_text()
    page = (out / "REPORT.html").read_text()
    for r in rows:
        assert r["quantity"].replace("|", "\\|") in md
    for fig in figures:
        link = os.path.relpath(tmp_path / fig["file"], out)
        assert f"]({link})" in md and (out / link).is_file()
        assert base64.b64encode((tmp_path / fig["file"]).read_bytes()).decode() in page
    side = catalog.entry_for(out / "REPORT.md", tmp_path)
    assert side["stage"] == "report" and side["config"]["rows"] == rows


def test_generated_section_is_included_with_its_headings_one_level_down(tmp_path):
    sec = tmp_path / "kinetic_limit.md"
    sec.write_text("# Verdict\n\ntext with a # that is no heading\n\n## Detail\n")
    text = report.section(sec)
    assert text.splitlines()[0] == "## Verdict" and "### Detail" in text and "a # that" in text
    md = report.markdown("T", "intro", [], [], tmp_path, [text])
    assert md.index("## Verdict") < md.index("## Figures")
    assert "Missing (absent.md not produced yet)" in report.section(tmp_path / "absent.md")
