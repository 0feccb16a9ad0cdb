"""Table, figure and report section of the kinetic-limit study (kinwave.studies.hydrodynamic_limit,
kinwave.studies.shape_vs_scale): formatting only, every number comes from the study's result."""

from __future__ import annotations

import io
import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

COLUMNS = ("L", "region_size_nominal", "region_size", "rho0", "N", "seeds", "U", "U_err", "v_mean", "v_mean_err",
           "djdrho_conditional", "djdrho_conditional_err", "djdrho_eiv", "djdrho_eiv_err",
           "djdrho_iv", "djdrho_iv_err", "djdrho_background", "djdrho_background_err",
           "z_conditional", "z_eiv", "z_iv", "z_background", "U_over_conditional", "U_over_eiv",
           "var_rho", "noise_var", "binomial_var", "lambda_noise", "lambda_measured", "lambda_measured_ols", "iv_lag", "iv_correlation",
           "mode1_U", "mode1_U_err", "mode1_ratio", "mode1_ratio_err", "mode1_lambda", "mode1_ratio_corrected",
           "mode1_ratio_corrected_err", "steady_state_time_max")
LABELS = {"conditional": "conditional <v|ρ> (paper)", "eiv": "errors in variables", "iv": "instrument ρ(t+τ)",
          "background": "homogeneous J(ρ0) = ρ0 v̄"}


def table_csv(rows: list[dict[str, Any]]) -> str:
    """One CSV row per (L, Delta, rho0) with the columns of :data:`COLUMNS`."""
    buf = io.StringIO()
    buf.write(",".join(COLUMNS) + "\n")
    for r in rows:
        buf.write(",".join("" if r.get(c) is None or (isinstance(r.get(c), float) and not np.isfinite(r[c]))
                           else f"{r[c]:.6g}" if isinstance(r[c], float) else str(r[c]) for c in COLUMNS) + "\n")
    return buf.getvalue()


ESTIMATORS = ("conditional", "eiv", "iv", "background")
_LENGTH_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


_Z_TICKS = (-40, -10, -2, 0, 2, 10, 40)


def _z_panel(ax: Any, n_sigma: float, title: str, *, labelled: bool) -> None:
    """The band |z| <= n_sigma where U = dj/drho counts as holding (named in the legend once, when
    ``labelled``), a zero line, a title, and z on a scale linear within the band, logarithmic beyond."""
    ax.axhspan(-n_sigma, n_sigma, color="0.85", zorder=0,
               label=f"|z| ≤ {n_sigma:g}: U = dj/dρ holds" if labelled else None)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_title(title, fontsize=9)
    ax.set_yscale("symlog", linthresh=n_sigma)
    ax.set_yticks(_Z_TICKS, [f"{t:g}" for t in _Z_TICKS])


def figure(result: dict[str, Any]) -> Figure:
    """The headline: does U = dj/drho (Eq. (3)) hold? z = (U - dj/drho)/sigma against rho0 in
    regions of about 1 cm, one panel per estimator of dj/drho, one line per tube length L."""
    rows = [r for r in result["rows"] if abs(r["region_size"] - 1.0) < 0.2]
    lengths = sorted({r["L"] for r in rows})
    n = result["verdict"]["agreement_sigma"]
    fig = Figure(figsize=(12.0, 3.6), layout="constrained")
    axes = fig.subplots(1, len(ESTIMATORS), sharex=True, squeeze=False)[0]
    for ax, e in zip(axes, ESTIMATORS):
        _z_panel(ax, n, LABELS[e], labelled=e == ESTIMATORS[0])
        for L, colour in zip(lengths, _LENGTH_COLOURS):
            sel = sorted((r for r in rows if r["L"] == L), key=lambda r: r["rho0"])
            ax.plot([r["rho0"] for r in sel], [r[f"z_{e}"] for r in sel], "-o", ms=3, color=colour,
                    label=f"L = {L:g} cm" if e == ESTIMATORS[0] else None)
        ax.set_xlabel("mean density ρ0 (cm⁻²)")
    axes[0].set_ylabel("z = (U − dj/dρ) / σ")
    fig.suptitle("Eq. (3), U = dj/dρ, in regions of ≈ 1 cm: z by estimator of dj/dρ (grey: holds)", fontsize=10)
    fig.legend(loc="outside right center", fontsize=8)
    return fig


def appendix_figure(result: dict[str, Any]) -> Figure:
    """Appendix: z = (U - dj/drho)/sigma against the tube length L, one row of panels per estimator
    of dj/drho, one column per rho0, one line per region size Delta (nominal: the nearest whole
    number of regions in L, 1.875 cm for 2 cm at L = 15). The homogeneous J(rho0) = rho0 v_mean of
    the runs does not depend on Delta: one line."""
    rows = result["rows"]
    rho0s = sorted({r["rho0"] for r in rows})
    sizes = sorted({r["region_size_nominal"] for r in rows})
    lengths = sorted({r["L"] for r in rows})
    n = result["verdict"]["agreement_sigma"]
    fig = Figure(figsize=(2.6 * len(rho0s) + 1.6, 2.3 * len(ESTIMATORS) + 0.6), layout="constrained")
    axes = fig.subplots(len(ESTIMATORS), len(rho0s), sharex=True, squeeze=False)
    for i, e in enumerate(ESTIMATORS):
        for col, rho0 in enumerate(rho0s):
            ax = axes[i, col]
            _z_panel(ax, n, f"ρ0 = {rho0:g} cm⁻²" if i == 0 else "", labelled=i == 0 and col == 0)
            for size, colour in zip(sizes if e != "background" else sizes[:1], _LENGTH_COLOURS):
                sel = sorted((r for r in rows if r["rho0"] == rho0 and r["region_size_nominal"] == size),
                             key=lambda r: r["L"])
                ax.plot([r["L"] for r in sel], [r[f"z_{e}"] for r in sel], "-o", ms=3,
                        color="k" if e == "background" else colour,
                        label=(f"Δ = {size:g} cm" if e != "background" else "J(ρ0) = ρ0 v̄, any Δ")
                        if col == 0 and (i == 0 or e == "background") else None)
            ax.set_xscale("log", base=2)
            ax.set_xticks(lengths, [f"{L:g}" for L in lengths])
        axes[i, 0].set_ylabel(f"{LABELS[e]}\nz = (U − dj/dρ) / σ", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("tube length L (cm)")
    fig.suptitle("Appendix: z of U = dj/dρ against the tube length L for every region size Δ. Rows: the estimator "
                 "of dj/dρ: conditional ⟨v|ρ⟩, the paper's; errors in variables, the regression slope corrected\nfor "
                 "the counting noise; instrument, the slope against ρ(t+τ) of the same region; homogeneous "
                 f"J(ρ0) = ρ0 v̄ across the runs (v̄: mean flow velocity). Grey: |z| ≤ {n:g}.", fontsize=9)
    fig.legend(loc="outside right center", fontsize=8)
    return fig


def _pm(v: float, e: float, d: int = 1) -> str:
    return "n/a" if v is None or not np.isfinite(v) else f"{v:.{d}f} ± {e:.{d}f}"


def _pmz(r: dict[str, Any], estimator: str) -> str:
    """'value ± error (z)' of one estimator in a row, 'n/a' where it is left out."""
    v, e, z = r[f"djdrho_{estimator}"], r[f"djdrho_{estimator}_err"], r[f"z_{estimator}"]
    return _pm(v, e) + (f" ({z:+.1f})" if np.isfinite(z) else "")


def _fit(f: dict[str, Any] | None) -> str:
    """'s ± err | chi2/dof (dof)' of a scale fit, two cells."""
    return "n/a | n/a" if f is None else f"{_pm(f['s'], f['s_err'], 2)} | {f['chi2_dof']:.1f} ({f['dof']} dof)"


def _shape_lines(shape: dict[str, Any]) -> list[str]:
    lines = ["## Shape against scale", "",
             f"Unit-free ratio r = U(22.5)/|U(10)|: paper **{_pm(shape['paper_r'], shape['paper_r_err'], 2)}**. "
             "Fit U_paper = s·U_ours over the paper's points (errors of both sides), with and without ρ0 = 15.", "",
             "| our U from | r | s (all points) | χ²/dof | s (without 15) | χ²/dof |", "|---|---|---|---|---|---|"]
    for s in shape["sets"]:
        lines.append(f"| {s['label']} | {_pm(s.get('r', np.nan), s.get('r_err', np.nan), 2)} "
                     f"| {_fit(s.get('fit'))} | {_fit(s.get('fit_without_15'))} |")
    return lines


def _median_abs_z(rows: list[dict[str, Any]], estimator: str) -> float:
    zs = [abs(r[f"z_{estimator}"]) for r in rows if np.isfinite(r[f"z_{estimator}"])]
    return float(np.median(zs)) if zs else float("nan")


def conclusions(result: dict[str, Any]) -> list[str]:
    """The verdict in words, every number read from ``result`` (rows, collapse, verdict, shape):
    Markdown lines for the report section."""
    v, rows, shape = result["verdict"], result["rows"], result["shape"]
    n = v["agreement_sigma"]
    agree = v["agreement"]
    lengths = sorted({r["L"] for r in rows})
    lines = ["## Verdict", "",
             f"One rule for every cell and every estimator: U = dj/dρ where |z| ≤ {n:g} (conf/verdict.yaml). "
             "Eq. (3) itself, U against the slope of the homogeneous flux J(ρ0) across runs on a fine grid, is "
             "tested by stage `eq3_across_runs` (`eq3_across_runs.md`); the same-run slopes below cannot test it "
             "independently: by continuity they are power-weighted phase speeds of the run's own pattern "
             "(docs/kinetic_limit.md).", ""]
    lines.append(
        f"- **Eq. (3) measured as the paper does** (conditional <v | ρ> in regions of ≈ 1 cm): U = dj/dρ "
        f"in {agree['conditional']['delta_1'][0]} of {agree['conditional']['delta_1'][1]} "
        f"(L, ρ0) at Δ ≈ 1 cm and {agree['conditional']['all'][0]} of {agree['conditional']['all'][1]} rows "
        f"over all Δ; median |z| {agree['conditional']['median_abs_z']:.1f}.")
    for e, name in (("eiv", "errors in variables (split-half noise variance), a same-run check"),
                    ("iv", "the instrument ρ(t + τ) of the same region, a same-run check (error with its lag systematic)"),
                    ("background", "the homogeneous flux J(ρ0) = ρ0 v̄, 3-point slope over this coarse grid")):
        by_l = ", ".join(f"{_median_abs_z([r for r in rows if r['L'] == L], e):.1f}" for L in lengths)
        lines.append(f"- **{name}**: |z| ≤ {n:g} in {agree[e]['all'][0]} of {agree[e]['all'][1]} rows "
                     f"({agree[e]['delta_1'][0]} of {agree[e]['delta_1'][1]} at Δ ≈ 1 cm); median |z| "
                     f"by L = {', '.join(f'{L:g}' for L in lengths)} cm: {by_l}.")
    spreads = [r["iv_lag_spread"] for r in rows if np.isfinite(r.get("iv_lag_spread", float("nan")))]
    if spreads:
        lags = rows[0]["iv_scan_lags"]
        lines.append(f"- **The instrument's lag**: over τ = {lags[0]}–{lags[-1]} frames its slope spreads by "
                     f"{np.median(spreads):.1f} cm/s (median over rows; {min(spreads):.1f}–{max(spreads):.1f}), "
                     "half of which is in its error bar.")
    one_cm = [r for r in rows if abs(r["region_size"] - 1.0) < 0.2]
    pooled = {(p["rho0"], p["estimator"]): p for p in v["pooled_over_L"]}
    for rho0 in sorted({r["rho0"] for r in one_cm}):
        g = sorted((r for r in one_cm if r["rho0"] == rho0), key=lambda r: r["L"])
        tubes = ", ".join(f"{r['L']:g}" for r in g)
        parts = []
        for e, short in (("eiv", "errors in variables"), ("iv", "instrument"), ("background", "3-point J(ρ0)")):
            p = pooled[(rho0, e)]
            if p["lengths"]:
                parts.append(f"{short} {p['difference']:+.1f} ± {p['error']:.1f} cm/s (z {p['z']:+.1f}, "
                             f"{'holds' if p['holds'] else 'fails'}; χ² {p['chi2']:.1f} for {p['dof']} dof across L)")
        lines.append(f"- ρ0 = {rho0:g}, Δ ≈ 1 cm: U = " + ", ".join(f"{r['U']:.1f} ± {r['U_err']:.1f}" for r in g)
                     + f" at L = {tubes}; z of errors in variables / instrument = "
                     + ", ".join(" / ".join(f"{r[f'z_{e}']:+.1f}" if np.isfinite(r[f"z_{e}"]) else "n/a"
                                            for e in ("eiv", "iv")) for r in g)
                     + "; U − dj/dρ pooled over L: " + "; ".join(parts) + ".")
    bias = v["paper_scale_bias"]
    if bias:
        between = [f"{b['rho0']:g}" for b in bias if min(b["v_mean"], b["U"]) < b["conditional"] < max(b["v_mean"], b["U"])]
        lines.append("- **What a 1-cm region measures (L = 15)**: the conditional slope lies between v̄ and U at ρ0 = "
                     + (", ".join(between) or "none") + "; dilution (s_OLS − v̄)/(U − v̄) = " + ", ".join(
                         f"{b['lambda_measured_ols']:.2f} (ρ0 = {b['rho0']:g})" for b in bias)
                     + "; the counting noise predicts 1 − σ²_noise/Var ρ = " + ", ".join(
                         f"{b['lambda_noise']:.2f}" for b in bias)
                     + ". Bias of the paper's estimator, conditional − errors-in-variables dj/dρ: " + ", ".join(
                         f"{b['conditional'] - b['eiv']:+.1f} ± {math.hypot(b['conditional_err'], b['eiv_err']):.1f}"
                         if np.isfinite(b["eiv"]) else "n/a" for b in bias) + " cm/s.")
    col = [c for c in result["collapse"] if np.isfinite(c["chi2_dof_conditional"])]
    if col:
        lines.append(f"- **One j(ρ)?** χ²/dof of one cubic through every ρ0's j(ρ): conditional "
                     f"{min(c['chi2_dof_conditional'] for c in col):.1f}–{max(c['chi2_dof_conditional'] for c in col):.1f}, "
                     f"calibrated for the noise {min(c['chi2_dof_calibrated'] for c in col):.1f}–"
                     f"{max(c['chi2_dof_calibrated'] for c in col):.1f} (over L and Δ).")
    sets = {s["label"].split(",")[0] + "," + s["label"].split(",")[1]: s for s in shape["sets"]}
    parts = [f"{k.strip()}: r = {s['r']:.2f} ± {s['r_err']:.2f} ({s['z_r']:+.1f} σ from the paper)"
             for k, s in sets.items() if "r" in s]
    lines.append(f"- **Shape against scale**: the paper's r = U(22.5)/|U(10)| = {shape['paper_r']:.2f} ± "
                 f"{shape['paper_r_err']:.2f}; ours " + "; ".join(parts) + ". " + " ".join(
                     f"{s['label'].split(',')[0]}: s = {s['fit']['s']:.2f} ± {s['fit']['s_err']:.2f}, "
                     f"χ²/dof = {s['fit']['chi2_dof']:.1f}" + (
                         f" (without ρ0 = 15: {s['fit_without_15']['chi2_dof']:.1f})" if "fit_without_15" in s else "")
                     + "." for s in shape["sets"] if "fit" in s and s["fit"]["dof"] >= 2))
    nn = shape["n_18_7"]
    diff = shape.get("U_18_7_sweep_minus_matrix")
    lines.append(f"- **18.7 or 18.75?** The paper's four densities are 0.4, 0.6, 0.75, 0.9 × 25, so its 18.7 is "
                 f"{nn['exact']:g} printed to three digits. N = round(ρ0 W L): {nn['N_printed']} discs for 18.7 "
                 f"(ρ = {nn['rho_printed_N']:.3f}), {nn['N_exact']} for 18.75 (ρ = {nn['rho_exact_N']:.3f}); the "
                 "sweep ran 18.7 (N = 280), this matrix 18.75 (N = 281)"
                 + (f": their U differ by {diff[0]:+.1f} ± {diff[1]:.1f} cm/s." if diff else "."))
    lines.append("- **A time-unit or length-unit slip** in the paper's U (fields 10 ms apart read as 5 ms, 2-cm "
                 "regions read as 1 cm) multiplies U alone; **a clock running at half its label** multiplies U, v "
                 "and j. Both leave r and the zero of U(ρ0) unchanged, so both are tested by r above and neither "
                 f"can move the zero of U from ours (sweep: ρ0 = {shape['sets'][0]['zero']:.1f}) to the paper's "
                 f"({shape['paper_zero']:.1f}, interpolated as ours); the paper prints no v or j to tell them apart.")
    return lines


def markdown(result: dict[str, Any]) -> str:
    """The generated report section: verdict, shape against scale, the matrix at a glance."""
    v = result["verdict"]
    n = v["agreement_sigma"]
    lines = ["# Does Eq. (3), U = dj/dρ, hold in the MD, and at what scale?", "",
             "Generated by stage `kinetic_limit` (kinwave.studies.hydrodynamic_limit, docs/kinetic_limit.md); "
             f"U = dj/dρ counted as holding where |z| ≤ {n:g}. Full table: `kinetic_limit.csv`; figure: "
             "`kinetic_limit.png`.", ""]
    lines += conclusions(result)
    lines += ["", "![z of U = dj/dρ against ρ0, regions of ≈ 1 cm, by estimator and tube length](kinetic_limit.png)",
              "", "## The matrix", "",
             "| estimator of dj/dρ at ρ0 | holds (all L, Δ, ρ0) | holds at Δ ≈ 1 cm | by L (holds / rows) | median \\|z\\| |",
             "|---|---|---|---|---|"]
    for e, a in v["agreement"].items():
        by_l = ", ".join(f"L={float(k):g}: {x[0]}/{x[1]}" for k, x in a["by_length"].items())
        lines.append(f"| {LABELS[e]} | {a['all'][0]}/{a['all'][1]} | {a['delta_1'][0]}/{a['delta_1'][1]} "
                     f"| {by_l} | {a['median_abs_z']:.1f} |")
    lines += ["", "### Against the tube length, regions of ≈ 1 cm: U and the dj/dρ no noise biases, cm/s (z in brackets)", "",
              "| ρ0 | L | U | errors in variables | instrument | conditional | v̄ |", "|---|---|---|---|---|---|---|"]
    for r in sorted((r for r in result["rows"] if abs(r["region_size"] - 1.0) < 0.2), key=lambda r: (r["rho0"], r["L"])):
        lines.append(f"| {r['rho0']:g} | {r['L']:g} | {_pm(r['U'], r['U_err'])} | {_pmz(r, 'eiv')} "
                     f"| {_pmz(r, 'iv')} | {_pmz(r, 'conditional')} | {r['v_mean']:.1f} |")
    lines += ["", "### The paper's scale (L = 15 cm, 1-cm regions): U against each dj/dρ, cm/s", "",
              "| ρ0 | U | v̄ | conditional (paper's method) | errors in variables | instrument | J(ρ0) = ρ0 v̄ "
              "| dilution (s − v̄)/(U − v̄), s conditional / OLS | predicted 1 − σ²_noise/Var ρ |",
              "|---|---|---|---|---|---|---|---|---|"]
    for b in v["paper_scale_bias"]:
        lines.append(f"| {b['rho0']:g} | {_pm(b['U'], b['U_err'])} | {b['v_mean']:.1f} "
                     f"| {_pm(b['conditional'], b['conditional_err'])} | {_pm(b['eiv'], b['eiv_err'])} "
                     f"| {_pm(b['iv'], b['iv_err'])} | {_pm(b['background'], b['background_err'])} "
                     f"| {b['lambda_measured']:.2f} / {b['lambda_measured_ols']:.2f} | {b['lambda_noise']:.2f} |")
    lines += ["", "### Counting noise against the measured variance of a region's density (range over ρ0)", "",
              "| L | Δ (cm) | split-half noise / Var ρ | binomial (independent placement) / Var ρ |", "|---|---|---|---|"]
    for x in v["noise"]:
        lines.append(f"| {x['L']:g} | {x['region_size']:.3g} | {min(x['split_half_over_var']):.2f}–"
                     f"{max(x['split_half_over_var']):.2f} | {min(x['binomial_over_var']):.2f}–{max(x['binomial_over_var']):.2f} |")
    lines += ["", "### Collapse of j(ρ) across ρ0 (one cubic through every ρ0's points within its ±3 cm⁻²)", "",
              "| L | Δ (cm) | χ²/dof conditional | χ²/dof calibrated | dof |", "|---|---|---|---|---|"]
    for c in result["collapse"]:
        lines.append(f"| {c['L']:g} | {c['region_size']:.3g} | {c['chi2_dof_conditional']:.1f} "
                     f"| {c['chi2_dof_calibrated']:.1f} | {c['dof']} |")
    lines += [""] + _shape_lines(result["shape"])
    lines += ["", "### Appendix: z against L for every region size", "",
              "![z against L, every estimator and region size](kinetic_limit_appendix.png)"]
    return "\n".join(lines) + "\n"
