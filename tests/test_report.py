"""The replication report: verdicts in combined standard errors, rows read from registered stage
outputs (never typed in), and the real stage run on synthetic outputs made from conf/report.yaml."""

from __future__ import annotations

import base64
import copy
import csv
import html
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
from flux_result_doc import flux_density_doc  # noqa: E402
from stage_config import stage_config  # noqa: E402

from kinwave.io import catalog
from kinwave.publish import report, summary  # noqa: E402
from kinwave.render import report_page as page  # noqa: E402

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
    assert page.format_pm(value, error) == text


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
                               divide_by="model.w", paper_value=2 / 3, paper_tolerance="exact",
                               config_keys=["n0", "seed"]), outputs, SIGMA)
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
                                paper_value=33.0, paper_precision=0.5, paper_tolerance="printed digits"),
                           outputs, SIGMA)
    assert row.z == pytest.approx(3.0 / 0.5) and row.verdict.startswith("differs")
    assert "\u00b10.5: printed digits" in page.table([row])[1][0][1]
    near = report.build_row(spec(source="paper_figures/interfaces.json", value="count.mean",
                                 paper_value=30.4, paper_precision=0.5, paper_tolerance="printed digits"),
                            outputs, SIGMA)
    assert near.z == pytest.approx(0.4 / 0.5) and near.verdict.startswith("agrees")


def test_lookup_selects_list_elements_by_key():
    data = {"table": [{"rho0": 10.0, "U": -1.0}, {"rho0": 22.5, "U": 2.0}]}
    assert report.lookup(data, "table.[rho0=22.5].U") == 2.0
    assert report.lookup(data, "table.[rho0=10].U") == -1.0
    with pytest.raises(KeyError, match="0 elements match"):
        report.lookup(data, "table.[rho0=15].U")


def test_missing_changed_or_unmatched_sources_give_no_number(outputs):
    gone = report.build_row(spec(source="paper_figures/bagnold.json", value="x", paper_value=1.0), outputs, SIGMA)
    assert gone.value is None and gone.verdict == "missing" and "not produced (run its stage)" in gone.note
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


def test_no_verdict_without_an_error_or_a_stated_tolerance(outputs):
    bare = report.build_row(spec(source="paper_figures/interfaces.json", value="m0", error="m0_sem",
                                 paper_value=0.4), outputs, SIGMA)
    assert bare.verdict == "no error stated" and bare.z is None and bare.value == 0.5
    assert "(no error stated)" in page.table([bare])[1][0][1]
    exact = report.build_row(spec(source="paper_figures/interfaces.json", value="m0", error="m0_sem",
                                  paper_value=0.4, paper_tolerance="exact"), outputs, SIGMA)
    assert exact.verdict.startswith("differs") and exact.z == pytest.approx(0.1 / 0.01)
    with pytest.raises(ValueError, match="paper_tolerance"):
        report.build_row(spec(source="paper_figures/interfaces.json", value="m0", paper_value=0.4,
                              paper_precision=0.5), outputs, SIGMA)


@pytest.mark.parametrize("paper, paper_err, word", [(-41.0, 2.0, "agrees ("), (-30.0, 16.0, "agrees, weak"),
                                                     (-35.0, 16.0, "agrees ("), (-20.0, 9.0, "differs")])
def test_an_agreement_the_paper_error_alone_allows_is_weak(outputs, paper, paper_err, word):
    # ours -45 +- 3; weak where |paper| <= 2 paper_err: the paper's bar does not exclude 0
    row = report.build_row(spec(source="paper_figures/waves.csv", where={"rho0": 10}, value="U", error="U_err",
                                paper_value=paper, paper_error=paper_err), outputs, SIGMA)
    assert row.verdict.startswith(word) and report.verdict_kind(row.verdict) == (
        "weak" if "weak" in word else word.split(" ")[0])


def test_an_extremum_outside_the_sampled_range_gets_no_verdict(tmp_path):
    figs = tmp_path / "paper_figures"
    figs.mkdir()
    data = {"fit": {"x": 16.0, "x_err": 0.4, "chi2_dof": 8.8}, "curve": {"rho": [15.5, 17.0, 22.0], "n": [3, 60, 80]},
            "min_samples": 50}
    (figs / "flux.json").write_text(json.dumps(data))
    catalog.register(figs / "flux.json", stage="s", config={}, seed=0, root=tmp_path)
    row_spec = spec(source="paper_figures/flux.json", value="fit.x", error="fit.x_err", paper_value=16.2,
                    paper_tolerance="t", fit_quality="fit.chi2_dof",
                    within={"values": "curve.rho", "counts": "curve.n", "min_count": "min_samples"})
    row = report.build_row(row_spec, tmp_path, SIGMA)
    # 16.0 lies below the lowest density sampled by >= 50: 17.0 (15.5 has only 3 samples)
    assert row.verdict.startswith("no verdict: extrapolated") and "17" in row.verdict and row.z is None
    assert "\u03c7\u00b2/dof = 8.8" in page.table([row])[1][0][2]
    data["curve"]["n"][0] = 60  # now 15.5 counts: 16.0 is inside, and agrees with 16.2
    (figs / "flux.json").write_text(json.dumps(data))
    catalog.register(figs / "flux.json", stage="s", config={}, seed=0, root=tmp_path)
    assert report.build_row(row_spec, tmp_path, SIGMA).verdict.startswith("agrees (")


# eq3_across_runs.json as the fine-grid stage writes it (its contract), with made-up numbers
EQ3 = {"agreement_sigma": 2.0,
       "rows": [{"rho0": 10.0, "U": -16.0, "U_err": 0.5, "dJ_drho": -17.0, "dJ_drho_err": 0.6, "z": 1.3,
                 "holds": True},
                {"rho0": 20.0, "U": 30.0, "U_err": 1.0, "dJ_drho": 90.0, "dJ_drho_err": 9.0, "z": -6.6,
                 "holds": False}],
       "n_holds": 1, "n_rows": 2,
       "transition": {"rho0_low": 19.25, "rho0_high": 20.25, "J_low": -650.0, "J_high": -420.0, "J_low_err": 5.0,
                      "J_high_err": 8.0, "bistable": True,
                      "paper_scene_branch": {"10.0": "fast", "15.0": "fast", "18.7": "fast", "22.5": "slow"}},
       "U_zero": {"value": 17.9, "error": 0.3}, "dJ_zero": {"value": 17.0, "error": 0.2}, "paper_U_zero": 15.0}


def test_summary_sentences_of_the_fine_grid_follow_its_output():
    src = {"eq3_across_runs": copy.deepcopy(EQ3)}
    runs, branches = summary.eq3_runs([], src, SIGMA), summary.transition([], src, SIGMA)
    assert "1 of 2 densities" in runs and "17.90 ± 0.30" in runs and "17.00 ± 0.20" in runs and "differs" in runs
    assert "-650.0 ± 5.0" in branches and "(bistable)" in branches and "22.5: slow" in branches
    src["eq3_across_runs"]["n_holds"] = 2
    src["eq3_across_runs"]["transition"]["bistable"] = False
    src["eq3_across_runs"]["dJ_zero"]["value"] = 17.8
    assert "2 of 2 densities" in summary.eq3_runs([], src, SIGMA) and "agrees" in summary.eq3_runs([], src, SIGMA)
    assert "no density shows both branches" in summary.transition([], src, SIGMA)
    assert summary.sentences([], {}, SIGMA, {"eq3_across_runs": "eq3.json"})["new"][2] == \
        "Eq. (3) across runs: eq3.json not produced (run its stage)."
    del src["eq3_across_runs"]["U_zero"]
    assert summary.sentences([], src, SIGMA)["new"][2] == "Eq. (3) across runs: the output lacks 'U_zero'."


def _sensitivity(s: float, s_err: float, chi2_dof: float, explains: bool = False) -> dict:
    point = {"U": -20.0, "U_err": 1.0, "v_mean": -57.0, "v_mean_err": 0.3}
    return {"factor": 2.0, "variants": {"baseline": {"10.0": point}},
            "paper_scale": {"baseline": {"fit": {"s": s, "s_err": s_err, "s_err_scaled": s_err * max(1, chi2_dof) ** 0.5,
                                                 "chi2_dof": chi2_dof, "dof": 3},
                                         "zero": 18.2, "zero_err": 0.2, "paper_zero": 14.5, "paper_zero_err": 0.9,
                                         "explains": False},
                            "gamma_half": {"explains": explains}}}


def test_summary_sentences_of_the_scale_and_zero_follow_their_outputs():
    src = {"wave_sensitivity": _sensitivity(1.98, 0.07, 3.9)}
    text = summary.scale([], src, SIGMA)
    assert "s = 1.98 ± 0.14" in text and "sqrt(3.9)" in text and "none of the 2 variants" in text
    src = {"wave_sensitivity": _sensitivity(2.5, 0.07, 0.8, explains=True)}
    text = summary.scale([], src, SIGMA)
    assert "s = 2.500 ± 0.070" in text and "chi2/dof = 0.8" in text and "1 of the 2 variants of wave_sensitivity (gamma_half)" in text
    zero = summary.zero([], src, SIGMA)
    assert "18.20 ± 0.20" in zero and "14.50 ± 0.90" in zero and "differs (4.0 σ)" in zero


def test_summary_sentence_of_the_flux_says_whether_it_is_traffic_like():
    curve = {"rho": [10, 15, 20, 25], "j": [-400, -600, -650, -300], "j_err": [5, 5, 5, 5], "n": [60] * 4}
    src = {"flux_density": flux_density_doc(curve, min_samples=50)}
    assert "is traffic-like" in summary.flux_shape([], src, SIGMA) and "650.0 ± 5.0" in summary.flux_shape([], src, SIGMA)
    curve["j"] = [-400, -500, -600, -700]  # |j| still rising at the densest sampled rho
    assert "is not traffic-like" in summary.flux_shape([], src, SIGMA)
    curve["j"] = [-700, -600, -500, -400]  # |j| largest at the most dilute sampled rho
    assert "is not traffic-like" in summary.flux_shape([], src, SIGMA)


def test_summary_sentence_of_the_flux_extremum_reads_the_result_by_its_type():
    curve = {"rho": [10, 15, 20, 25], "j": [-400, -600, -650, -300], "j_err": [5, 5, 5, 5], "n": [60] * 4}
    src = {"flux_density": flux_density_doc(curve, extremum_rho_curve=21.99, extremum_rho_curve_err=0.13)}
    said = summary.sentences([], src, SIGMA)["not reproduced"]
    assert "largest at rho = 21.99 ± 0.13" in said[2] and "puts it at 16.50 ± 0.50 (chi2/dof = 1:" in said[2]
    del src["flux_density"]["min_samples"]
    said = summary.sentences([], src, SIGMA)
    assert said["not reproduced"][2] == "The flux extremum: flux-density result lacks 'min_samples'."
    assert said["reproduced"][2] == "The flux-density relation: flux-density result lacks 'min_samples'."


def _tube(length: float) -> dict:
    return {"md": {"length": {"value": length}}}


def test_summary_sentence_of_the_tube_length():
    rows = [{"L": L, "rho0": 22.5, "region_size": 1.0, "U": u, "U_err": 0.7} for L, u in ((15, 55.7), (120, 39.0))]
    rows += [{"L": L, "rho0": 15.0, "region_size": 1.0, "U": -11.0, "U_err": 0.4} for L in (15, 120)]
    text = summary.finite_size([], {"kinetic_limit": [{k: str(v) for k, v in r.items()} for r in rows],
                                    "paper": _tube(15.0)}, SIGMA)
    assert "55.70 ± 0.70 against 39.00 ± 0.70 at rho0 = 22.5" in text and "rho0 = 15" not in text
    assert "paper's tube (L = 15 cm)" in text and "(L = 15 against L = 120" in text
    rows[1]["U"] = 55.0
    text = summary.finite_size([], {"kinetic_limit": [{k: str(v) for k, v in r.items()} for r in rows],
                                    "paper": _tube(15.0)}, SIGMA)
    assert "agrees with L = 120 at every rho0" in text


def test_summary_sentence_of_the_tube_length_takes_the_papers_length_from_its_numbers():
    rows = [{"L": L, "rho0": 22.5, "region_size": 1.0, "U": u, "U_err": 0.7} for L, u in
            ((15, 55.7), (60, 48.0), (120, 39.0))]
    src = {"kinetic_limit": [{k: str(v) for k, v in r.items()} for r in rows]}
    text = summary.sentences([], src, SIGMA, paper=_tube(60.0))["new"][0]
    assert "paper's tube (L = 60 cm)" in text and "48.00 ± 0.70 against 39.00 ± 0.70" in text
    assert summary.sentences([], src, SIGMA)["new"][0] == "The finite-size effect: the output lacks 'md'."


def test_tally_says_one_gets_no_verdict():
    rows = [report.Row("q", 1.0, 1.0, "", None, "", verdict=v) for v in
            ("agrees (0.5 σ)", "no verdict: extrapolated (the fit puts it at 30)")]
    assert summary.tally(rows) == "Of the 2 numbers of the paper compared below, 1 agree, 1 gets no verdict " \
                                  "(an extrapolation)."
    assert "2 get no verdict" in summary.tally(rows[1:] * 2)


def test_tally_counts_each_kind_of_verdict():
    rows = [report.Row("q", 1.0, 1.0, "", None, "", verdict=v) for v in
            ("agrees (0.5 σ)", "agrees, weak (1.7 σ; ...)", "differs (8.0 σ)", "differs (3.0 σ)", "no error stated")]
    text = summary.tally(rows)
    assert text.startswith("Of the 5 numbers") and "1 agree," in text and "1 agree only weakly" in text
    assert "2 differ" in text and "1 have no error stated" in text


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
    expected first word of each verdict: "no" (no error stated) where the paper has neither an
    error bar nor a stated tolerance, "agrees," (weak) where the paper's error does not exclude 0."""
    trees: dict[str, dict] = {}
    tables: dict[str, list[dict]] = {}
    expected = []
    for i, r in enumerate(rows):
        k = 1.0 if i % 2 == 0 else 3.0
        has_err = bool(r.get("error"))
        ours_err = 0.5 if has_err else 0.0
        paper, paper_err = r.get("paper_value"), r.get("paper_error")
        if r.get("paper_value_key"):
            paper, paper_err = 10.0, 1.0
        judged = paper_err is not None or bool(r.get("paper_tolerance"))
        paper_err = paper_err if paper_err is not None else r.get("paper_precision")
        sigma = math.hypot(ours_err, paper_err or 0.0) if judged else 0.0
        value = paper + (k * sigma if sigma else 0.0)
        word = "agrees" if not sigma or k <= sigma_agree else "differs"
        if word == "agrees" and paper_err and abs(paper) <= sigma_agree * paper_err:
            word = "agrees,"
        expected.append(word if judged else "no")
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
        if r.get("paper_value_key"):
            _set(tree, r["paper_value_key"], paper)
            _set(tree, r["paper_error_key"], paper_err)
        if r.get("fit_quality"):
            _set(tree, r["fit_quality"], 1.5)
        if r.get("within"):
            w = r["within"]
            _set(tree, w["values"], [value - 1.0, value + 1.0])
            _set(tree, w["counts"], [10, 10])
            if isinstance(w["min_count"], str):
                _set(tree, w["min_count"], 5)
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
    expected = _synthetic_outputs(tmp_path, rows, figures, conf["verdict"]["agreement_sigma"])
    (tmp_path / "paper_figures" / "eq3_across_runs.json").write_text(json.dumps(EQ3))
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
    said = json.loads((out / "REPORT.json").read_text())["summary"]
    assert md.index("## Summary") < md.index(said["tally"]) < md.index("| quantity |")
    eq3 = summary.eq3_runs([], {"eq3_across_runs": EQ3}, 2.0)
    assert eq3 in said["new"] and eq3 in md and html.escape(eq3) in page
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
    text = page.section(sec)
    assert text.splitlines()[0] == "## Verdict" and "### Detail" in text and "a # that" in text
    md = page.markdown("T", "intro", [], [], tmp_path, [text])
    assert md.index("## Verdict") < md.index("## Figures")
    assert "Missing (absent.md not produced (run its stage))" in page.section(tmp_path / "absent.md")
