"""The Bagnold study: its MD inputs, U(rho0) with errors against MD and paper, the Eq. (7) check, the zero
of U and its sensitivity, linear stability of the calibrated and the MD-parabola closures, solver
convergence; :func:`run` does all of it for one config (conf/bagnold.yaml)."""

from __future__ import annotations

import csv
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kinwave.analysis.flux_result import FluxDensity
from kinwave.continuum.calibration import FluxFit, bagnold_shape, calibrate, fit_prefactor, model_flux
from kinwave.continuum.closure import (
    Closure,
    FloatArray,
    bagnold_closure,
    bagnold_prefactor_estimate,
    is_bagnold_2d,
    kinetic_wave_speed,
    parabola_closure,
    uniform_flux,
    uniform_velocity,
)
from kinwave.continuum.solver import integrate, kinetic_mode_initial_state, measured_omega
from kinwave.continuum.stability import (
    TubeModel,
    bagnold_critical_packing,
    dispersion_relation,
    dynamic_wave_speeds,
    kinetic_speed_zero,
    parabola_critical_density,
    small_k_diffusivity,
    stability_boundaries,
)

WAVE_VELOCITY_COLUMNS = ("rho0", "U", "U_err", "djdrho_curve", "djdrho_curve_err")


@dataclass(frozen=True)
class MDFluxCurve:
    """The MD flux-density curve j(rho) (paper Fig. 2) of the flux stage's flux_density.json, as calibrated on.

    ``rho``, ``j``, ``j_err``, ``n``: the points kept (particles/cm^2, particles/(cm s), samples behind each);
    ``parabola_J0``, ``parabola_R``: the stage's parabola fit j = J0 (rho/R)(1 - rho/R) stored under
    ``parabola_key``; the ``extremum_*`` values (parabola fit and curve itself) as stored, None where stored as null.
    """

    rho: FloatArray
    j: FloatArray
    j_err: FloatArray
    n: FloatArray
    parabola_J0: float
    parabola_R: float
    parabola_key: str
    extremum_rho: float | None
    extremum_rho_err: float | None
    extremum_rho_curve: float | None
    extremum_rho_curve_err: float | None


def load_flux_curve(path: Path, key: str, parabola_key: str, rho_min: float, n_min: int) -> MDFluxCurve:
    """The MD flux-density curve of the averaging window ``key`` of flux_density.json (points with rho >= rho_min
    and n >= n_min) and the parabola fit {J0, R} stored under parabola_key."""
    try:
        res = FluxDensity.read(path)
        cur, par = res.curve(key), res.fit(parabola_key)
    except ValueError as exc:
        raise ValueError(f"bagnold: {exc}") from None
    n = cur.n.astype(float)
    ok = (cur.rho >= rho_min) & (n >= n_min)
    return MDFluxCurve(
        rho=cur.rho[ok], j=cur.j[ok], j_err=cur.j_err[ok], n=n[ok], parabola_J0=float(par.J0),
        parabola_R=float(par.R), parabola_key=parabola_key, extremum_rho=res.extremum_rho,
        extremum_rho_err=res.extremum_rho_err, extremum_rho_curve=res.extremum_rho_curve,
        extremum_rho_curve_err=res.extremum_rho_curve_err,
    )


def load_wave_velocity(path: Path) -> dict[str, FloatArray]:
    """The columns :data:`WAVE_VELOCITY_COLUMNS` of the waves stage's wave_velocity.csv (MD wave velocity U and
    the slope dj/drho of the flux curve, Eq. (3), at each rho0) as float arrays (empty cells -> NaN)."""
    with Path(path).open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise ValueError(f"bagnold: {path} has no rows")
    missing = [c for c in WAVE_VELOCITY_COLUMNS if c not in rows[0]]
    if missing:
        raise ValueError(f"bagnold: {path} lacks columns {missing}")

    def num(s: str) -> float:
        try:
            return float(s)
        except (TypeError, ValueError):
            return float("nan")

    return {c: np.array([num(r[c]) for r in rows]) for c in WAVE_VELOCITY_COLUMNS}


def propagate(func: Callable[[FloatArray], float], theta: FloatArray, cov: FloatArray, rel_step: float = 1e-6) -> float:
    """1-sigma error of func(theta) from the parameter covariance, by a central-difference gradient."""
    theta = np.asarray(theta, dtype=float)
    grad = np.empty(theta.size)
    for i in range(theta.size):
        h = rel_step * max(abs(theta[i]), 1e-12)
        up, dn = theta.copy(), theta.copy()
        up[i] += h
        dn[i] -= h
        grad[i] = (func(up) - func(dn)) / (2.0 * h)
    return float(np.sqrt(grad @ np.asarray(cov) @ grad))


def wave_speed_table(
    rho0: Sequence[float], fit: FluxFit, *, tan_alpha: float, lambda_power: float, dim_exponent: float,
    rho_B: float, g: float, W: float,
) -> list[dict[str, float]]:
    """U(rho0) of Eq. (7) for the calibrated closure, with its 1-sigma error from the fit (``U_err``) and that
    error inflated by the fit's sqrt(chi2/dof) (``U_err_scaled``, the honest one when the closure misfits)."""
    theta, cov = np.array([fit.prefactor, fit.p_max]), fit.covariance
    rows = []
    for r in rho0:
        p = r / rho_B

        def u_of(th: FloatArray, p: float = p) -> float:
            if not p < th[1]:
                return float("nan")
            return float(kinetic_wave_speed(p, bagnold_closure(th[0], th[1], tan_alpha, lambda_power, dim_exponent), g, W))

        u = u_of(theta)
        err = propagate(u_of, theta, cov) if np.isfinite(u) else float("nan")
        rows.append({"rho0": float(r), "p0": p, "U": u, "U_err": err, "U_err_scaled": err * fit.error_scale})
    return rows


def _observed_at(rho0: FloatArray, u: FloatArray, u_err: FloatArray, r: float) -> tuple[float, float]:
    """(U, U_err) of the first row whose rho0 is close to r, (NaN, NaN) if none."""
    hit = np.nonzero(np.isclose(rho0, r))[0]
    return (float(u[hit[0]]), float(u_err[hit[0]])) if hit.size else (np.nan, np.nan)


def wave_speed_comparison(
    fits: Mapping[str, FluxFit], md: Mapping[str, FloatArray], paper: FloatArray, *, tan_alpha: float,
    lambda_power: float, dim_exponent: float, rho_B: float, g: float, W: float,
) -> dict[str, list[dict[str, float]]]:
    """U(rho0) of Eq. (7) for each calibration in ``fits`` (:func:`wave_speed_table`) at the paper's densities
    and the MD's (``md`` columns rho0, U, U_err; NaN rho0 skipped, rounded to 1e-6), each row with the observed
    ``U_md``, ``U_md_err``, ``U_paper``, ``U_paper_err`` (NaN where that source has no value at rho0).
    ``paper`` rows are (rho0, U, U_err)."""
    paper = np.asarray(paper, dtype=float)
    table_rho = sorted(set(paper[:, 0].tolist()) | set(np.round(md["rho0"][np.isfinite(md["rho0"])], 6).tolist()))
    tab = {name: wave_speed_table(table_rho, fit, tan_alpha=tan_alpha, lambda_power=lambda_power,
                                  dim_exponent=dim_exponent, rho_B=rho_B, g=g, W=W)
           for name, fit in fits.items()}
    for i, r in enumerate(table_rho):
        observed = {"md": _observed_at(md["rho0"], md["U"], md["U_err"], r),
                    "paper": _observed_at(paper[:, 0], paper[:, 1], paper[:, 2], r)}
        for rows in tab.values():
            for src, (u, u_err) in observed.items():
                rows[i][f"U_{src}"], rows[i][f"U_{src}_err"] = u, u_err
    return tab


def eq7_check(rho0: FloatArray, closure: Closure, *, g: float, W: float, rho_B: float,
              rel_step: float = 1e-4) -> dict[str, object]:
    """Eq. (7) U(rho0) against dj/drho of the uniform flux Eq. (6) by a central difference of step
    ``rel_step`` p0, and the uniform velocity v0 (its sign fixes the convention: v0 < 0 downward)."""
    rho0 = np.asarray(rho0, dtype=float)
    p = rho0 / rho_B
    h = rel_step * p
    dj = (uniform_flux(p + h, closure, g, W, rho_B) - uniform_flux(p - h, closure, g, W, rho_B)) / (2 * h * rho_B)
    u7 = kinetic_wave_speed(p, closure, g, W)
    return {"rho0": rho0, "U_eq7": u7, "djdrho_numerical": dj,
            "max_rel_diff": float(np.max(np.abs(u7 - dj) / np.abs(dj))), "v0": uniform_velocity(p, closure, g, W)}


def zero_and_slope(closure: Closure, *, rho_B: float, g: float, W: float, p_lo: float) -> dict[str, float | None]:
    """Density rho* where U(rho0) of Eq. (7) vanishes and dU/drho0 there, or None if U has no zero."""
    model = TubeModel(closure, g, W, 1.0)  # D does not enter U
    p_hi = closure.p_max * (1.0 - 1e-6)
    pz = kinetic_speed_zero(model, p_lo, p_hi)
    if pz is None:
        return {"rho_zero": None, "p_zero": None, "dU_drho": None}
    h = 1e-5 * min(pz - p_lo, p_hi - pz, pz)
    du_dp = float((kinetic_wave_speed(pz + h, closure, g, W) - kinetic_wave_speed(pz - h, closure, g, W)) / (2 * h))
    return {"rho_zero": pz * rho_B, "p_zero": pz, "dU_drho": du_dp / rho_B}


def sensitivity_table(
    rho: FloatArray, j: FloatArray, j_err: FloatArray, *, p_max_values: Sequence[float], forms: Sequence[dict],
    tan_alpha: float, rho_B: float, g: float, W: float, p_lo: float,
) -> list[dict[str, object]]:
    """Zero of U(rho0) and its slope for each closure form and p_max, the prefactor refitted to the MD flux."""
    rows: list[dict[str, object]] = []
    for form in forms:
        n, e = float(form["lambda_power"]), float(form["dim_exponent"])
        for pm in p_max_values:
            fit = fit_prefactor(rho, j, j_err, p_max=pm, shape=bagnold_shape(n, e), rho_B=rho_B, g=g, W=W)
            zs = zero_and_slope(bagnold_closure(fit.prefactor, pm, tan_alpha, n, e), rho_B=rho_B, g=g, W=W, p_lo=p_lo)
            rows.append({"form": str(form["name"]), "p_max": float(pm), "prefactor": fit.prefactor,
                         "chi2_dof": fit.chi2_dof, "n_used": fit.n_used, **zs})
    return rows


def stability_at_densities(
    model: TubeModel, rho0: Sequence[float], *, rho_B: float, p_lo: float, k_tube: float,
    shear_layer_factors: Sequence[float],
) -> dict[str, object]:
    """Whitham boundaries of ``model`` and, at each density rho0 (where the MD shows density waves), U, the
    dynamic speeds, the small-k diffusivity, stability, and the growth rate at the tube's longest wave; plus the
    boundaries when the shear-layer thickness D is scaled by each factor (c = D f_xx / W is the only place D enters)."""
    cl, g, w = model.closure, model.g, model.W
    p_hi = 0.995 * cl.p_max
    bounds = stability_boundaries(model, p_lo, p_hi)
    rows: list[dict[str, object]] = []
    for r in rho0:
        p = float(r) / rho_B
        if not p < cl.p_max:
            rows.append({"rho0": float(r), "p0": p, "note": "above p_max of the closure: model undefined"})
            continue
        lo, hi = dynamic_wave_speeds(model, p)
        nu = float(small_k_diffusivity(model, p))
        rows.append({"rho0": float(r), "p0": p, "U": float(kinetic_wave_speed(p, cl, g, w)), "lam_lo": float(lo),
                     "lam_hi": float(hi), "nu_small_k": nu, "continuum_unstable": nu < 0.0,
                     "growth_rate_at_k_tube": float(dispersion_relation(model, p, np.array([k_tube]))[0][0].imag)})
    scan = []
    for fac in shear_layer_factors:
        m_fac = TubeModel(cl, g, w, model.D * fac)
        scan.append({"D_factor": fac, "D": model.D * fac,
                     "whitham_boundaries_rho": [b * rho_B for b in stability_boundaries(m_fac, p_lo, p_hi)],
                     "unstable_at_md_densities": [bool(small_k_diffusivity(m_fac, float(r) / rho_B) < 0.0)
                                                  for r in rho0 if float(r) / rho_B < cl.p_max]})
    return {"whitham_boundaries_p": bounds, "whitham_boundaries_rho": [b * rho_B for b in bounds], "k_tube": k_tube,
            "md_densities": rows, "shear_layer_scan": scan}


@dataclass(frozen=True)
class ClosureStability:
    """Linear stability of the calibrated closure and of the closure reproducing the MD flux parabola.

    ``growth``: Im w of the kinetic branch (1/s) of the calibrated closure on ``p_grid`` x ``k_grid``;
    ``calibrated`` and ``md_parabola``: :func:`stability_at_densities` of each closure with its closed-form
    Whitham boundary (``critical_rho_closed_form``; ``critical_packing_closed_form`` for the calibrated one).
    """

    p_grid: FloatArray
    k_grid: FloatArray
    k_tube: float
    growth: FloatArray
    calibrated: dict[str, object]
    md_parabola: dict[str, object]


def closure_stability(
    model: TubeModel, flux_curve: MDFluxCurve, rho0: Sequence[float], *, critical_packing: float, rho_B: float,
    tan_alpha: float, p_lo: float, n_p: int, n_k: int, tube_length: float, grain_diameter: float,
    shear_layer_factors: Sequence[float],
) -> ClosureStability:
    """Whitham stability (dispersion relation, docs/bagnold.md section 3) of ``model`` and of the closure that
    reproduces the MD parabola fit exactly (Eq. (6) inverted, :func:`kinwave.continuum.closure.parabola_closure`, same
    g, W, D and tan(alpha)): what stability says beyond j(rho).

    The growth-rate diagram spans p0 in [p_lo, 0.995 p_max] (``n_p`` points) and k log-spaced from
    2 pi / (10 L) to 2 pi / grain_diameter (``n_k`` points); ``rho0`` are the densities where the MD shows
    waves; ``critical_packing`` is the closed-form boundary of ``model`` (NaN where none is known).
    """
    cl = model.closure
    p_grid = np.linspace(p_lo, 0.995 * cl.p_max, n_p)
    k_tube = 2.0 * np.pi / tube_length
    k_grid = np.geomspace(k_tube / 10.0, 2.0 * np.pi / grain_diameter, n_k)
    growth = np.array([dispersion_relation(model, p, k_grid)[0].imag for p in p_grid])
    kw = dict(rho_B=rho_B, p_lo=p_lo, k_tube=k_tube, shear_layer_factors=shear_layer_factors)
    calibrated = {**stability_at_densities(model, rho0, **kw), "critical_packing_closed_form": critical_packing,
                  "critical_rho_closed_form": critical_packing * rho_B}
    j0, r = flux_curve.parabola_J0, flux_curve.parabola_R
    emp_model = TubeModel(parabola_closure(j0, r, rho_B, model.g, model.W, tan_alpha), model.g, model.W, model.D)
    md_parabola = {**stability_at_densities(emp_model, rho0, **kw),
                   "critical_rho_closed_form": parabola_critical_density(j0, r, model.D, model.g, tan_alpha),
                   "parabola": {"J0": j0, "R": r, "key": flux_curve.parabola_key}}
    return ClosureStability(p_grid=p_grid, k_grid=k_grid, k_tube=k_tube, growth=growth, calibrated=calibrated,
                            md_parabola=md_parabola)


def convergence_study(
    model: TubeModel, p0: float, *, length: float, cells: Sequence[int], amplitude: float, t_end: float,
    t_fit_from: float, n_out: int, cfl: float, source_cfl: float,
) -> dict[str, object]:
    """Run the FV solver on the kinetic mode k = 2 pi / length for each grid; compare w with Eq. (dispersion).

    Error = |w_measured - w_exact| / |w_exact| (complex); cost = the number of cell updates
    (steps x cells x 2 RK stages), which the inputs determine (a wall time would vary run to run).
    """
    k = 2.0 * np.pi / length
    w_exact = complex(dispersion_relation(model, p0, k)[0])
    times = np.linspace(0.0, t_end, n_out)
    rows = []
    for n in cells:
        p_init, q_init = kinetic_mode_initial_state(model, p0, int(n), length, amplitude, w_exact)
        run = integrate(model, p_init, q_init, length, times, cfl=cfl, source_cfl=source_cfl)
        w = measured_omega(run, t_fit_from)
        rows.append({
            "cells": int(n), "steps": run.n_steps, "cell_updates": 2 * run.n_steps * int(n),
            "omega_re": w.real, "omega_im": w.imag,
            "phase_speed": w.real / k, "growth_rate": w.imag,
            "rel_error": abs(w - w_exact) / abs(w_exact),
            "phase_speed_error": abs(w.real - w_exact.real) / k, "growth_rate_error": abs(w.imag - w_exact.imag),
            "phase_speed_error_signed": (w.real - w_exact.real) / k, "growth_rate_error_signed": w.imag - w_exact.imag,
        })
    ns = np.array([r["cells"] for r in rows], dtype=float)

    def orders(key: str) -> list[float]:
        e = np.array([r[key] for r in rows])
        return (np.log(e[:-1] / e[1:]) / np.log(ns[1:] / ns[:-1])).tolist()

    def two_term_fit(key: str) -> dict[str, float] | None:
        """Signed errors of the grids with N >= 64 fitted by a N^-2 + b N^-3 (a second-order scheme's expansion)."""
        sel = ns >= 64
        if np.count_nonzero(sel) < 3:
            return None
        e = np.array([r[key] for r in rows])[sel]
        basis = np.column_stack([ns[sel] ** -2.0, ns[sel] ** -3.0])
        coef, *_ = np.linalg.lstsq(basis, e, rcond=None)
        return {"a": float(coef[0]), "b": float(coef[1]),
                "max_abs_residual_over_max_abs_error": float(np.abs(basis @ coef - e).max() / np.abs(e).max())}

    return {"p0": p0, "k": k, "omega_exact_re": w_exact.real, "omega_exact_im": w_exact.imag,
            "phase_speed_exact": w_exact.real / k, "growth_rate_exact": w_exact.imag, "rows": rows,
            "error_model_a_N-2_plus_b_N-3": {"phase_speed": two_term_fit("phase_speed_error_signed"),
                                              "growth_rate": two_term_fit("growth_rate_error_signed")},
            "observed_orders": orders("rel_error"), "observed_orders_phase_speed": orders("phase_speed_error"),
            "observed_orders_growth_rate": orders("growth_rate_error"),
            "note": "local orders log(e_N/e_2N)/log 2. The growth-rate error changes sign under refinement: its N^-2 "
                    "coefficient is small and an N^-3 term dominates on coarse grids (the two-term fit above; halving "
                    "the CFL number does not change it, so it is spatial), which makes its local orders and those of "
                    "the complex error erratic near the sign change; the phase-speed error shows order 2 cleanly"}


@dataclass(frozen=True)
class BagnoldStudy:
    """What :func:`run` computed: ``report`` (bagnold.json) and the inputs of each figure of
    :mod:`kinwave.render.continuum_figures`, keyed by figure (``wave_speed``, ``dispersion``,
    ``stability``, ``solver``, ``flux_fit``), each a dict of the renderer's arguments."""

    report: dict[str, object]
    figures: dict[str, dict[str, object]]


def _require(path: str | Path, what: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(
            f"bagnold: input {what} not found at '{p}'. It is produced by another stage (see dvc.yaml); "
            f"run that stage first or point inputs.* of conf/bagnold.yaml at the file."
        )
    return p


def run(conf: Mapping[str, object]) -> BagnoldStudy:
    """The Bagnold continuum of the tube on one config (conf/bagnold.yaml: physics, closure, inputs,
    fit, paper_wave_velocity, paper_U_zero_rho, md_wave_densities, sensitivity, stability, solver):
    calibrate f_xy of Eq. (5) on the MD flux curve, U(rho0) of Eq. (7) against the MD and the paper,
    the Eq. (7) check, the zero of U and its sensitivity, linear stability and the FV solver's order."""
    inp, ph, cl, fc, st, sv = (conf[k] for k in ("inputs", "physics", "closure", "fit", "stability", "solver"))
    flux_path = _require(inp["flux_density"], "flux_density.json (MD flux-density curve)")
    wave_path = _require(inp["wave_velocity"], "wave_velocity.csv (MD wave velocities)")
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
