"""The tables of the Bagnold study (Eqs. (4)-(7); kinwave.continuum.study.run) as Markdown text."""

from __future__ import annotations

import numpy as np


def _fmt(x: object, spec: str = ".3g") -> str:
    return "—" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, spec)


def markdown_tables(report: dict) -> str:
    """Human-readable tables of the stage report: fit, U(rho0), zero of U, sensitivity, stability, solver."""
    fit = report["fit"]
    lines = ["# Bagnold continuum (Eqs. (4)-(7)) against the MD", "",
             "## Calibration of f_xy = A lambda(p)^2 on the MD flux curve", "",
             "| fit | A | p_max | chi2/dof | points |", "|---|---|---|---|---|"]
    for name in ("p_max_fixed", "p_max_free"):
        f = fit[name]
        lines.append(f"| {name} | {f['prefactor']:.4g} ± {f['prefactor_err']:.2g} | {f['p_max']:.4g} ± {f['p_max_err']:.2g} "
                     f"| {f['chi2_dof']:.3g} | {f['n_used']} (+{f['n_excluded']} excluded) |")
    lines += ["", "Errors are the fits' own 1-sigma; where chi2/dof >> 1 the closure does not describe the MD curve and "
              "the U errors below are inflated by sqrt(chi2/dof) (still only a lower bound on the model error).", ""]
    lines += ["", f"p_max demanded by the data (Δχ² > {fit['delta_chi2_threshold']}): **{fit['p_max_demanded']}**; "
              f"predictions below use `{fit['used_for_predictions']}`.", "",
              "## U(rho0): Eq. (7) vs MD vs paper (cm/s)", "",
              "| rho0 | U Eq.(7), p_max fixed | U Eq.(7), p_max free | U MD | U paper |", "|---|---|---|---|---|"]
    for a, b in zip(report["U_table"]["p_max_fixed"], report["U_table"]["p_max_free"]):
        lines.append(f"| {a['rho0']:g} | {_fmt(a['U'], '.1f')} ± {_fmt(a['U_err_scaled'], '.1f')} | {_fmt(b['U'], '.1f')} ± "
                     f"{_fmt(b['U_err_scaled'], '.1f')} | {_fmt(a['U_md'], '.1f')} ± {_fmt(a['U_md_err'], '.1f')} | "
                     f"{_fmt(a['U_paper'], '.1f')} ± {_fmt(a['U_paper_err'], '.1f')} |")
    z = report["U_zero"]
    lines += ["", "## Zero of U(rho0)", "",
              f"continuum (p_max fixed): rho* = {_fmt(z['p_max_fixed']['rho_zero'], '.2f')}, "
              f"dU/drho = {_fmt(z['p_max_fixed']['dU_drho'], '.2f')} cm^3/s; "
              f"continuum (p_max free): rho* = {_fmt(z['p_max_free']['rho_zero'], '.2f')}, "
              f"dU/drho = {_fmt(z['p_max_free']['dU_drho'], '.2f')}; MD flux extremum (parabola fit): "
              f"{_fmt(z['md_extremum_rho'], '.2f')} ± {_fmt(z['md_extremum_rho_err'], '.2f')}, (curve itself): "
              f"{_fmt(z['md_extremum_rho_curve'], '.2f')} ± {_fmt(z['md_extremum_rho_curve_err'], '.2f')}; "
              f"paper: ≈ {z['paper_rho']:g}.", "",
              "## Sensitivity of the zero of U to p_max and the form of f_xy (A refitted each time)", "",
              "| form | p_max | rho* | dU/drho at rho* | chi2/dof of flux fit |", "|---|---|---|---|---|"]
    for r in report["sensitivity"]:
        lines.append(f"| {r['form']} | {r['p_max']:.4g} | {_fmt(r['rho_zero'], '.2f')} | {_fmt(r['dU_drho'], '.2f')} | "
                     f"{_fmt(r['chi2_dof'], '.3g')} |")
    lines += _stability_lines("Bagnold closure (calibrated)", report["stability"])
    lines += _stability_lines("closure reproducing the MD parabola fit (Eq. (6) inverted)",
                              report["stability_md_parabola_closure"])
    c = report["solver_convergence"]
    lines += ["", f"## FV solver vs dispersion relation (p0 = {c['p0']:.4g}, k = {c['k']:.4g}; exact w = "
              f"{c['omega_exact_re']:.5g} + {c['omega_exact_im']:.5g} i)", "",
              "| N | steps | cell updates | rel. error of w | phase-speed error (cm/s) | growth-rate error (1/s) |",
              "|---|---|---|---|---|---|"]
    for r in c["rows"]:
        lines.append(f"| {r['cells']} | {r['steps']} | {r['cell_updates']} | {r['rel_error']:.2e} | "
                     f"{r['phase_speed_error_signed']:+.2e} | {r['growth_rate_error_signed']:+.2e} |")
    for key, name in (("observed_orders", "complex error"), ("observed_orders_phase_speed", "phase-speed error"),
                      ("observed_orders_growth_rate", "growth-rate error")):
        lines.append(f"- observed orders ({name}): " + ", ".join(f"{o:.2f}" for o in c[key]))
    for name, fit in c["error_model_a_N-2_plus_b_N-3"].items():
        if fit is not None:
            lines.append(f"- {name} error (N >= 64) = a N^-2 + b N^-3 with a = {fit['a']:.3g}, b = {fit['b']:.3g}; "
                         f"max residual / max error = {fit['max_abs_residual_over_max_abs_error']:.2g}")
    lines += ["", c["note"], ""]
    return "\n".join(lines)


def _stability_lines(title: str, st: dict) -> list[str]:
    lines = ["", f"## Linear stability (Whitham), {title}", "",
             "Whitham boundaries (rho): " + (", ".join(f"{b:.2f}" for b in st["whitham_boundaries_rho"]) or "none")
             + f" (closed form: rho_c = {_fmt(st.get('critical_rho_closed_form'), '.2f')}); "
             "uniform flow stable below, unstable above", "",
             "| rho0 | U | lam_lo | lam_hi | continuum unstable | Im w at k=2pi/L (1/s) | MD shows waves |",
             "|---|---|---|---|---|---|---|"]
    for r in st["md_densities"]:
        if "U" not in r:
            lines.append(f"| {r['rho0']:g} | {r['note']} | | | | | yes |")
            continue
        lines.append(f"| {r['rho0']:g} | {r['U']:.1f} | {r['lam_lo']:.1f} | {r['lam_hi']:.1f} | {r['continuum_unstable']} | "
                     f"{r['growth_rate_at_k_tube']:.3g} | yes |")
    lines += ["", "Shear-layer thickness D (equivalently D / tan alpha) scan of the Whitham boundaries:", "",
              "| D (cm) | boundaries (rho) | unstable at MD densities |", "|---|---|---|"]
    for r in st["shear_layer_scan"]:
        lines.append(f"| {r['D']:.3g} | {', '.join(f'{b:.2f}' for b in r['whitham_boundaries_rho']) or 'none'} | "
                     f"{r['unstable_at_md_densities']} |")
    return lines
