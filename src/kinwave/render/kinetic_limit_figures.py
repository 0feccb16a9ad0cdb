"""Table, figure and report section of the kinetic-limit study (kinwave.studies.hydrodynamic_limit,
kinwave.studies.shape_vs_scale): formatting only, every number comes from the study's result."""

from __future__ import annotations

import io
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


def figure(result: dict[str, Any]) -> Figure:
    """z = (U - dj/drho)/sigma (top) and U/(dj/drho) (bottom) against L, one column per rho0, one
    colour per nominal region size (the nearest whole number of regions in L: 1.875 cm for 2 cm at
    L = 15); solid: conditional, dashed: errors in variables, dotted: instrument."""
    rows = result["rows"]
    rho0s = sorted({r["rho0"] for r in rows})
    sizes = sorted({r["region_size_nominal"] for r in rows})
    fig = Figure(figsize=(3.0 * len(rho0s), 6.4), layout="constrained")
    axes = fig.subplots(2, len(rho0s), sharex=True, squeeze=False)
    colours = {s: c for s, c in zip(sizes, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple",
                                              "tab:brown"))}
    styles = {"conditional": "-", "eiv": "--", "iv": ":"}
    for col, rho0 in enumerate(rho0s):
        for size in sizes:
            sel = sorted((r for r in rows if r["rho0"] == rho0 and r["region_size_nominal"] == size),
                         key=lambda r: r["L"])
            x = [r["L"] for r in sel]
            for e, ls in styles.items():
                axes[0, col].plot(x, [r[f"z_{e}"] for r in sel], ls, marker="o", ms=3, color=colours[size],
                                  label=f"Δ = {size:g} cm, {e}" if col == 0 else None)
                axes[1, col].plot(x, [r[f"U_over_{e}"] for r in sel], ls, marker="o", ms=3, color=colours[size])
        bg = sorted((r for r in rows if r["rho0"] == rho0 and r["region_size_nominal"] == sizes[0]),
                    key=lambda r: r["L"])
        axes[0, col].plot([r["L"] for r in bg], [r["z_background"] for r in bg], "k-.", marker="s", ms=3,
                          label="J(ρ0) = ρ0 v̄ of the runs" if col == 0 else None)
        axes[1, col].plot([r["L"] for r in bg], [r["U_over_background"] for r in bg], "k-.", marker="s", ms=3)
        n = result["verdict"]["agreement_sigma"]
        axes[0, col].axhspan(-n, n, color="0.85", zorder=0)
        axes[1, col].axhline(1.0, color="0.5", lw=0.8)
        axes[0, col].set_title(f"ρ0 = {rho0:g} cm⁻²")
        axes[1, col].set_xlabel("tube length L (cm)")
        axes[1, col].set_ylim(-1, 4)
        for ax in axes[:, col]:
            ax.set_xscale("log", base=2)
            ax.set_xticks(sorted({r["L"] for r in rows}), [f"{L:g}" for L in sorted({r["L"] for r in rows})])
    axes[0, 0].set_ylabel("z = (U − dj/dρ) / σ")
    axes[1, 0].set_ylabel("U / (dj/dρ)")
    fig.legend(loc="outside lower center", ncol=5, fontsize=7)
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


def markdown(result: dict[str, Any]) -> str:
    """The generated report section: verdict, shape against scale, the matrix at a glance."""
    v = result["verdict"]
    n = v["agreement_sigma"]
    lines = ["# Does Eq. (3), U = dj/dρ, hold in the MD, and at what scale?", "",
             "Generated by stage `kinetic_limit` (kinwave.studies.hydrodynamic_limit, docs/kinetic_limit.md); "
             f"U = dj/dρ counted as holding where |z| ≤ {n:g}. Full table: `kinetic_limit.csv`; figure: "
             "`kinetic_limit.png`.", ""]
    lines += result.get("conclusions", [])
    lines += ["", "![z and U/(dj/dρ) against L and Δ](kinetic_limit.png)", "", "## The matrix", "",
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
    return "\n".join(lines) + "\n"
