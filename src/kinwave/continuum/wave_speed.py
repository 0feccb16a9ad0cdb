"""The kinetic wave speed U(rho0) of Eq. (7) for a calibrated closure, with its error from the fit,
against the MD and the paper; the Eq. (7) check against dj/drho of Eq. (6); the zero of U and its
sensitivity to the closure's form and p_max."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from kinwave.continuum.calibration import FluxFit, bagnold_shape, fit_prefactor
from kinwave.continuum.closure import Closure, FloatArray, bagnold_closure, kinetic_wave_speed, uniform_flux, uniform_velocity
from kinwave.continuum.stability import TubeModel, kinetic_speed_zero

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
