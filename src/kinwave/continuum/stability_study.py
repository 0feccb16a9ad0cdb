"""Linear stability of the Bagnold tube at the MD's densities (Whitham boundaries, dispersion relation,
docs/bagnold.md section 3), for the calibrated closure and the one reproducing the MD parabola, and
the finite-volume solver's convergence on the kinetic mode."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kinwave.continuum.closure import FloatArray, kinetic_wave_speed, parabola_closure
from kinwave.continuum.inputs import MDFluxCurve
from kinwave.continuum.solver import integrate, kinetic_mode_initial_state, measured_omega
from kinwave.continuum.stability import (
    TubeModel,
    dispersion_relation,
    dynamic_wave_speeds,
    parabola_critical_density,
    small_k_diffusivity,
    stability_boundaries,
)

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
