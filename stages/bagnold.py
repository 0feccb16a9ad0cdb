"""Stage `bagnold`: calibrate the Bagnold continuum (Eqs. (4)-(7)) on the MD flux curve, predict U(rho0),
analyse its linear stability and check the dispersion relation with the finite-volume solver. Thin Hydra
entry point: read the config, call ``kinwave.continuum.closure*``, write the outputs atomically, register them.

Outputs (in figures_dir): bagnold.json, bagnold_tables.md, bagnold_flux_fit.png, bagnold_wave_speed.png, bagnold_dispersion.png,
bagnold_stability.png, bagnold_solver_speed_vs_error.png.
"""

from __future__ import annotations

from pathlib import Path

import hydra
import numpy as np
from omegaconf import DictConfig

from kinwave.continuum.calibration import bagnold_shape, calibrate, model_flux
from kinwave.continuum.closure import bagnold_closure, bagnold_prefactor_estimate, is_bagnold_2d, kinetic_wave_speed
from kinwave.continuum.stability import TubeModel, bagnold_critical_packing, dispersion_relation
from kinwave.continuum.study import (
    closure_stability,
    convergence_study,
    eq7_check,
    load_flux_curve,
    load_wave_velocity,
    markdown_tables,
    sensitivity_table,
    wave_speed_comparison,
    wave_speed_table,
    zero_and_slope,
)
from kinwave.io.safe_write import write_json, write_text
from kinwave.pipeline import stage_wrapper
from kinwave.render.continuum_figures import (
    dispersion_figure,
    flux_fit_figure,
    solver_figure,
    stability_figure,
    wave_speed_figure,
)


def _require(path: str, what: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(
            f"bagnold: input {what} not found at '{p}'. It is produced by another stage (see dvc.yaml); "
            f"run that stage first or point inputs.* of conf/bagnold.yaml at the file."
        )
    return p


@hydra.main(config_path="../conf", config_name="bagnold", version_base="1.3")
def main(cfg: DictConfig) -> None:
    flux_path = _require(cfg.inputs.flux_density, "flux_density.json (MD flux-density curve)")
    wave_path = _require(cfg.inputs.wave_velocity, "wave_velocity.csv (MD wave velocities)")
    ph, cl, fc = cfg.physics, cfg.closure, cfg.fit
    g, W, a = float(ph.g), float(ph.W), float(ph.particle_radius)
    rho_B = 1.0 / (np.pi * a**2)  # particles per cm^2 at p = 1
    D = float(ph.shear_layer_in_diameters) * 2.0 * a
    tan_a, n_pow, e_dim = float(cl.tan_alpha), float(cl.lambda_power), float(cl.dim_exponent)
    form = dict(tan_alpha=tan_a, lambda_power=n_pow, dim_exponent=e_dim, rho_B=rho_B, g=g, W=W)
    data = load_flux_curve(flux_path, str(cfg.inputs.flux_key), str(cfg.inputs.parabola_key), float(fc.rho_min),
                           int(fc.n_min))
    md = load_wave_velocity(wave_path)
    paper = np.asarray(cfg.paper.wave_velocity, dtype=float)

    cal = calibrate(data.rho, data.j, data.j_err, p_max=float(cl.p_max), p_max_upper=float(cl.p_max_upper),
                    delta_chi2=float(fc.delta_chi2), lambda_power=n_pow, dim_exponent=e_dim, rho_B=rho_B, g=g, W=W)
    fixed, free, best = cal.fixed, cal.free, cal.best
    fits = {"p_max_fixed": fixed, "p_max_free": free}
    closure = bagnold_closure(best.prefactor, best.p_max, tan_a, n_pow, e_dim)
    model = TubeModel(closure, g, W, D)
    tab = wave_speed_comparison(fits, md, paper, **form)
    eq7 = eq7_check(paper[:, 0], closure, g=g, W=W, rho_B=rho_B)

    p_lo = float(cfg.stability.p_lo)
    zeros = {name: zero_and_slope(bagnold_closure(f.prefactor, f.p_max, tan_a, n_pow, e_dim), rho_B=rho_B, g=g, W=W, p_lo=p_lo)
             for name, f in fits.items()}
    sens = sensitivity_table(data.rho, data.j, data.j_err, p_max_values=list(cfg.sensitivity.p_max),
                             forms=list(cfg.sensitivity.forms), tan_alpha=tan_a, rho_B=rho_B, g=g, W=W, p_lo=p_lo)

    st = cfg.stability
    md_rho = [float(r) for r in cfg.paper.md_wave_densities]
    p_crit = bagnold_critical_packing(best.prefactor, tan_a, D, W) if is_bagnold_2d(n_pow, e_dim) else float("nan")
    stab = closure_stability(model, data, md_rho, critical_packing=p_crit, rho_B=rho_B, tan_alpha=tan_a, p_lo=p_lo,
                             n_p=int(st.n_p), n_k=int(st.n_k), tube_length=float(ph.tube_length),
                             grain_diameter=2.0 * a,
                             shear_layer_factors=[float(x) for x in st.shear_layer_factors])

    # --- solver --------------------------------------------------------------------------------
    sv = cfg.solver
    p0_solver = float(sv.rho0) / rho_B
    if not p0_solver < closure.p_max:
        raise ValueError(f"solver.rho0={sv.rho0} is above the calibrated rho_B p_max={rho_B * closure.p_max:.4g}")
    conv = convergence_study(model, p0_solver, length=float(ph.tube_length), cells=list(sv.cells),
                             amplitude=float(sv.amplitude), t_end=float(sv.t_end), t_fit_from=float(sv.t_fit_from),
                             n_out=int(sv.n_out), cfl=float(sv.cfl), source_cfl=float(sv.source_cfl),
                             repeats=int(sv.timing_repeats))

    # --- outputs -------------------------------------------------------------------------------
    figs = Path(cfg.figures_dir)
    rho_curve = np.linspace(0.02, 0.995, 300)
    shape = bagnold_shape(n_pow, e_dim)
    curves = []
    for fit, label in ((fixed, f"Eq. (7), fit A, p_max={fixed.p_max:.3g}"),
                       (free, f"Eq. (7), fit A and p_max={free.p_max:.3g}")):
        rr = rho_curve * fit.p_max * rho_B
        rows = wave_speed_table(rr, fit, **form)
        curves.append({"label": label, "rho": rr, "U": np.array([r["U"] for r in rows]),
                       "U_err": np.array([r["U_err_scaled"] for r in rows])})
    md_plot = {"rho0": md["rho0"], "U": md["U"], "U_err": md["U_err"], "djdrho": md["djdrho_curve"],
               "djdrho_err": md["djdrho_curve_err"]}
    out = [
        wave_speed_figure(figs / "bagnold_wave_speed.png", curves, md_plot, paper),
        dispersion_figure(figs / "bagnold_dispersion.png", stab.k_grid, [
            {"rho0": r, "U": float(kinetic_wave_speed(r / rho_B, closure, g, W)), "kin": kin, "rel": rel}
            for r in st.k_dispersion_rho0 if r / rho_B < closure.p_max
            for kin, rel in [dispersion_relation(model, r / rho_B, stab.k_grid)]]),
        stability_figure(figs / "bagnold_stability.png", stab.p_grid * rho_B, stab.k_grid, stab.growth,
                         stab.calibrated["whitham_boundaries_rho"], [r for r in md_rho if r / rho_B < closure.p_max],
                         stab.k_tube, [(b, "Whitham boundary, closure fitting MD parabola")
                                       for b in stab.md_parabola["whitham_boundaries_rho"]]),
        solver_figure(figs / "bagnold_solver_speed_vs_error.png", conv["rows"]),
        flux_fit_figure(figs / "bagnold_flux_fit.png", data.rho, data.j, data.j_err, [
            {"label": f"A={f.prefactor:.4g}, p_max={f.p_max:.4g}{' (fixed)' if not f.p_max_free else ''}, "
                      f"chi2/dof={f.chi2_dof:.3g}", "rho": f.rho, "residuals": f.residuals,
             "rho_curve": rho_curve * f.p_max * rho_B,
             "j_curve": model_flux(rho_curve * f.p_max * rho_B, f.prefactor, f.p_max, shape, rho_B, g, W)}
            for f in (fixed, free)]),
    ]
    start_prefactor = bagnold_prefactor_estimate(float(cl.n_walls), float(cl.a_i), tan_a)
    report = {
        "constants": {"g": g, "W": W, "D": D, "particle_radius": a, "rho_B": rho_B, "tan_alpha": tan_a,
                      "lambda_power": n_pow, "dim_exponent": e_dim, "prefactor_bagnold_estimate": start_prefactor},
        "reading_of_eq_4b": "rho is particles per area; Eq. (4b) read per unit length with inertia m rho W and "
                            "gravity m rho W g; Bagnold stresses m rho_B f v^2 per unit wall length (docs/bagnold.md)",
        "inputs": {"flux_density": str(flux_path), "wave_velocity": str(wave_path), "n_points": int(data.rho.size),
                   "md_extremum_rho": data.extremum_rho},
        "fit": cal.summary(),
        "U_table": tab,
        "eq7_vs_numerical_djdrho": eq7,
        "U_zero": {**zeros, "paper_rho": float(cfg.paper.U_zero_rho), "md_extremum_rho": data.extremum_rho,
                   "md_extremum_rho_err": data.extremum_rho_err, "md_extremum_rho_curve": data.extremum_rho_curve,
                   "md_extremum_rho_curve_err": data.extremum_rho_curve_err},
        "sensitivity": sens,
        "stability": stab.calibrated,
        "stability_md_parabola_closure": stab.md_parabola,
        "solver_convergence": conv,
    }
    out.append(write_json(figs / "bagnold.json", report))
    out.append(write_text(figs / "bagnold_tables.md", markdown_tables(report)))
    stage_wrapper.register_all(out, stage="bagnold", cfg=cfg, seed=cfg.seed)


if __name__ == "__main__":
    main()
