"""The Bagnold study: :func:`run` does all of it for one config (conf/bagnold.yaml): its MD inputs
(:mod:`kinwave.continuum.inputs`), U(rho0) with errors against MD and paper, the Eq. (7) check, the zero
of U and its sensitivity (:mod:`kinwave.continuum.wave_speed`), linear stability of the calibrated and the
MD-parabola closures and solver convergence (:mod:`kinwave.continuum.stability_study`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from kinwave.continuum.calibration import FluxFit, bagnold_shape, calibrate, model_flux
from kinwave.continuum.closure import (
    FloatArray,
    bagnold_closure,
    bagnold_prefactor_estimate,
    is_bagnold_2d,
    kinetic_wave_speed,
)
from kinwave.continuum.inputs import MDFluxCurve, load_flux_curve, load_wave_velocity, require
from kinwave.continuum.stability import TubeModel, bagnold_critical_packing, dispersion_relation
from kinwave.continuum.stability_study import ClosureStability, closure_stability, convergence_study
from kinwave.continuum.wave_speed import (
    eq7_check,
    sensitivity_table,
    wave_speed_comparison,
    wave_speed_table,
    zero_and_slope,
)

@dataclass(frozen=True)
class BagnoldStudy:
    """What :func:`run` computed: ``report`` (bagnold.json) and the inputs of each figure of
    :mod:`kinwave.render.continuum_figures`, keyed by figure (``wave_speed``, ``dispersion``,
    ``stability``, ``solver``, ``flux_fit``), each a dict of the renderer's arguments."""

    report: dict[str, object]
    figures: dict[str, dict[str, object]]


def run(conf: Mapping[str, object]) -> BagnoldStudy:
    """The Bagnold continuum of the tube on one config (conf/bagnold.yaml: physics, closure, inputs,
    fit, paper_wave_velocity, paper_U_zero_rho, md_wave_densities, sensitivity, stability, solver):
    calibrate f_xy of Eq. (5) on the MD flux curve, U(rho0) of Eq. (7) against the MD and the paper,
    the Eq. (7) check, the zero of U and its sensitivity, linear stability and the FV solver's order."""
    inp, ph, cl, fc, st, sv = (conf[k] for k in ("inputs", "physics", "closure", "fit", "stability", "solver"))
    flux_path = require(inp["flux_density"], "flux_density.json (MD flux-density curve)")
    wave_path = require(inp["wave_velocity"], "wave_velocity.csv (MD wave velocities)")
    g, W, a = float(ph["g"]), float(ph["W"]), float(ph["particle_radius"])
    rho_B = 1.0 / (np.pi * a**2)  # particles per cm^2 at p = 1
    D = float(ph["shear_layer_in_diameters"]) * 2.0 * a
    tan_a, n_pow, e_dim = float(cl["tan_alpha"]), float(cl["lambda_power"]), float(cl["dim_exponent"])
    form = dict(tan_alpha=tan_a, lambda_power=n_pow, dim_exponent=e_dim, rho_B=rho_B, g=g, W=W)
    data = load_flux_curve(flux_path, str(inp["flux_key"]), str(inp["parabola_key"]), float(fc["rho_min"]),
                           int(fc["n_min"]))
    md = load_wave_velocity(wave_path)
    paper = np.asarray(conf["paper_wave_velocity"], dtype=float)

    cal = calibrate(data.rho, data.j, data.j_err, p_max=float(cl["p_max"]), p_max_upper=float(cl["p_max_upper"]),
                    delta_chi2=float(fc["delta_chi2"]), lambda_power=n_pow, dim_exponent=e_dim, rho_B=rho_B, g=g, W=W)
    fixed, free, best = cal.fixed, cal.free, cal.best
    fits = {"p_max_fixed": fixed, "p_max_free": free}
    closure = bagnold_closure(best.prefactor, best.p_max, tan_a, n_pow, e_dim)
    model = TubeModel(closure, g, W, D)
    p_lo = float(st["p_lo"])
    zeros = {name: zero_and_slope(bagnold_closure(f.prefactor, f.p_max, tan_a, n_pow, e_dim), rho_B=rho_B, g=g, W=W,
                                  p_lo=p_lo) for name, f in fits.items()}
    md_rho = [float(r) for r in conf["md_wave_densities"]]
    p_crit = bagnold_critical_packing(best.prefactor, tan_a, D, W) if is_bagnold_2d(n_pow, e_dim) else float("nan")
    stab = closure_stability(model, data, md_rho, critical_packing=p_crit, rho_B=rho_B, tan_alpha=tan_a, p_lo=p_lo,
                             n_p=int(st["n_p"]), n_k=int(st["n_k"]), tube_length=float(ph["tube_length"]),
                             grain_diameter=2.0 * a, shear_layer_factors=[float(x) for x in st["shear_layer_factors"]])
    p0_solver = float(sv["rho0"]) / rho_B
    if not p0_solver < closure.p_max:
        raise ValueError(f"solver.rho0={sv['rho0']} is above the calibrated rho_B p_max={rho_B * closure.p_max:.4g}")
    conv = convergence_study(model, p0_solver, length=float(ph["tube_length"]), cells=list(sv["cells"]),
                             amplitude=float(sv["amplitude"]), t_end=float(sv["t_end"]),
                             t_fit_from=float(sv["t_fit_from"]), n_out=int(sv["n_out"]), cfl=float(sv["cfl"]),
                             source_cfl=float(sv["source_cfl"]))
    report = {
        "constants": {"g": g, "W": W, "D": D, "particle_radius": a, "rho_B": rho_B, "tan_alpha": tan_a,
                      "lambda_power": n_pow, "dim_exponent": e_dim,
                      "prefactor_bagnold_estimate": bagnold_prefactor_estimate(float(cl["n_walls"]), float(cl["a_i"]),
                                                                               tan_a)},
        "reading_of_eq_4b": "rho is particles per area; Eq. (4b) read per unit length with inertia m rho W and "
                            "gravity m rho W g; Bagnold stresses m rho_B f v^2 per unit wall length (docs/bagnold.md)",
        "inputs": {"flux_density": str(flux_path), "wave_velocity": str(wave_path), "n_points": int(data.rho.size),
                   "md_extremum_rho": data.extremum_rho},
        "fit": cal.summary(),
        "U_table": wave_speed_comparison(fits, md, paper, **form),
        "eq7_vs_numerical_djdrho": eq7_check(paper[:, 0], closure, g=g, W=W, rho_B=rho_B),
        "U_zero": {**zeros, "paper_rho": float(conf["paper_U_zero_rho"]), "md_extremum_rho": data.extremum_rho,
                   "md_extremum_rho_err": data.extremum_rho_err, "md_extremum_rho_curve": data.extremum_rho_curve,
                   "md_extremum_rho_curve_err": data.extremum_rho_curve_err},
        "sensitivity": sensitivity_table(data.rho, data.j, data.j_err, p_max_values=list(conf["sensitivity"]["p_max"]),
                                         forms=list(conf["sensitivity"]["forms"]), tan_alpha=tan_a, rho_B=rho_B, g=g,
                                         W=W, p_lo=p_lo),
        "stability": stab.calibrated,
        "stability_md_parabola_closure": stab.md_parabola,
        "solver_convergence": conv,
    }
    return BagnoldStudy(report, _figures(data, md, paper, fits, model, stab, conv, md_rho, st, rho_B, form))


def _figures(data: MDFluxCurve, md: Mapping[str, FloatArray], paper: FloatArray, fits: Mapping[str, FluxFit],
             model: TubeModel, stab: ClosureStability, conv: dict, md_rho: list[float], st: Mapping[str, object],
             rho_B: float, form: dict) -> dict[str, dict[str, object]]:
    """The curves each figure of the study draws (the arguments of kinwave.render.continuum_figures)."""
    closure, g, W = model.closure, model.g, model.W
    rho_curve = np.linspace(0.02, 0.995, 300)
    shape = bagnold_shape(form["lambda_power"], form["dim_exponent"])
    fixed, free = fits["p_max_fixed"], fits["p_max_free"]
    curves = []
    for fit, label in ((fixed, f"Eq. (7), fit A, p_max={fixed.p_max:.3g}"),
                       (free, f"Eq. (7), fit A and p_max={free.p_max:.3g}")):
        rr = rho_curve * fit.p_max * rho_B
        rows = wave_speed_table(rr, fit, **form)
        curves.append({"label": label, "rho": rr, "U": np.array([r["U"] for r in rows]),
                       "U_err": np.array([r["U_err_scaled"] for r in rows])})
    branches = [{"rho0": r, "U": float(kinetic_wave_speed(r / rho_B, closure, g, W)), "kin": kin, "rel": rel}
                for r in st["k_dispersion_rho0"] if r / rho_B < closure.p_max
                for kin, rel in [dispersion_relation(model, r / rho_B, stab.k_grid)]]
    flux_fits = [{"label": f"A={f.prefactor:.4g}, p_max={f.p_max:.4g}{' (fixed)' if not f.p_max_free else ''}, "
                           f"chi2/dof={f.chi2_dof:.3g}", "rho": f.rho, "residuals": f.residuals,
                  "rho_curve": rho_curve * f.p_max * rho_B,
                  "j_curve": model_flux(rho_curve * f.p_max * rho_B, f.prefactor, f.p_max, shape, rho_B, g, W)}
                 for f in (fixed, free)]
    return {
        "wave_speed": {"curves": curves, "paper": paper,
                       "md": {"rho0": md["rho0"], "U": md["U"], "U_err": md["U_err"], "djdrho": md["djdrho_curve"],
                              "djdrho_err": md["djdrho_curve_err"]}},
        "dispersion": {"branches": branches, "k": stab.k_grid},
        "stability": {"growth": stab.growth, "rho": stab.p_grid * rho_B, "k": stab.k_grid,
                      "boundaries": stab.calibrated["whitham_boundaries_rho"],
                      "md_rho": [r for r in md_rho if r / rho_B < closure.p_max], "k_tube": stab.k_tube,
                      "other_boundaries": [(b, "Whitham boundary, closure fitting MD parabola")
                                           for b in stab.md_parabola["whitham_boundaries_rho"]]},
        "solver": {"rows": conv["rows"]},
        "flux_fit": {"rho": data.rho, "j": data.j, "j_err": data.j_err, "fits": flux_fits},
    }
