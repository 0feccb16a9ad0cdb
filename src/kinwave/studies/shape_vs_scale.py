"""Shape against scale: is our U(rho0) the paper's up to one factor? (Lee & Leibig 1994, paragraph
after Eq. (3): "(10.0, -41 +- 2), (15.0, 5 +- 9), (18.7, 12 +- 11) and (22.5, 113.0 +- 4)").

- r = U(22.5) / |U(10)|, free of units: a slip in the time or length unit of U changes U but not r;
- the one-parameter fit U_paper = s U_ours over the paper's points, chi2 = sum (U_p - s U_o)^2 /
  (err_p^2 + s^2 err_o^2) (errors of both sides), minimised in s, s's error from chi2(s) = min + 1,
  with and without rho0 = 15 (where the paper's U crosses zero and ours does not).

What each bookkeeping hypothesis predicts, for the report: a time-unit slip in the wave measurement
(fields 10 ms apart read as 5 ms) or a length-unit slip (2-cm regions read as 1 cm) multiplies U only:
r, the zero of U and U / (dj/drho) of the paper's own j(rho) change; a clock running at half its
label (every time in the paper twice the true one) multiplies U, v and j alike: r, the zero and
U / (dj/drho) are unchanged. The paper prints no v or j, so only r and the zero crossing can be
set against it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy import optimize

from kinwave.analysis.homogeneous_flux import linear_zero


def ratio(u_high: tuple[float, float], u_low: tuple[float, float]) -> tuple[float, float]:
    """r = U_high / |U_low| and its error (independent errors, linear propagation)."""
    if u_low[0] == 0:
        raise ValueError("U at the low density is 0: the ratio r is undefined")
    r = u_high[0] / abs(u_low[0])
    return r, abs(r) * math.hypot(u_high[1] / u_high[0], u_low[1] / u_low[0])


def scale_fit(paper: list[tuple[float, float]], ours: list[tuple[float, float]]) -> dict[str, float]:
    """The factor s of U_paper = s U_ours (effective-variance chi2) with its error and chi2/dof."""
    if len(paper) != len(ours) or len(paper) < 2:
        raise ValueError(f"scale_fit needs >= 2 matched points, got {len(paper)} paper and {len(ours)} ours")
    p, pe = np.array(paper).T
    o, oe = np.array(ours).T

    def chi2(s: float) -> float:
        return float(np.sum((p - s * o) ** 2 / (pe**2 + s**2 * oe**2)))

    best = optimize.minimize_scalar(chi2, bounds=(0.01, 100.0), method="bounded", options={"xatol": 1e-10})
    s, c = float(best.x), float(best.fun)
    up = optimize.brentq(lambda x: chi2(x) - c - 1, s, 100.0)
    lo = optimize.brentq(lambda x: chi2(x) - c - 1, 0.01, s)
    dof = len(p) - 1
    return {"s": s, "s_err": (up - lo) / 2, "chi2": c, "dof": dof, "chi2_dof": c / dof}


def zero_crossing(us: Mapping[str, tuple[float, float]]) -> tuple[float, float]:
    """rho0 where U(rho0) (``us``: (U, error) keyed by rho0) first rises through zero, linear between
    the two densities around it, and its error from those two U's errors
    (:func:`kinwave.analysis.homogeneous_flux.linear_zero`); (NaN, NaN) when U does not rise through zero."""
    pts = sorted((float(k), v) for k, v in us.items())
    found = linear_zero([r for r, _ in pts], [v[0] for _, v in pts], [v[1] for _, v in pts])
    return found if found is not None else (float("nan"), float("nan"))


def compare(ours: Mapping[str, tuple[float, float]], paper: Mapping[str, tuple[float, float]],
            label: str) -> dict[str, Any]:
    """r and the scale fits of one set of our U (keyed like the paper's rho0, '10.0', ...)."""
    keys = [k for k in paper if k in ours]
    out: dict[str, Any] = {"label": label, "rho0": keys, "U": {k: list(ours[k]) for k in keys},
                           "zero": zero_crossing({k: ours[k] for k in keys})[0]}
    if "10.0" in ours and "22.5" in ours:
        out["r"], out["r_err"] = ratio(ours["22.5"], ours["10.0"])
    if len(keys) >= 2:
        out["fit"] = scale_fit([paper[k] for k in keys], [ours[k] for k in keys])
    rest = [k for k in keys if k != "15.0"]
    if len(rest) >= 2 and len(rest) < len(keys):
        out["fit_without_15"] = scale_fit([paper[k] for k in rest], [ours[k] for k in rest])
    return out


def study(sweep_rows: list[Mapping[str, Any]], sensitivity: Mapping[str, Any], matrix_rows: list[Mapping[str, Any]],
          paper: Mapping[str, tuple[float, float]]) -> dict[str, Any]:
    """Section 1 of the kinetic-limit report: the paper's r beside ours (sweep with Verlet, the
    sensitivity study's Verlet and Gear-5, this matrix at L = 15, Delta = 1) and the scale fits."""
    pr = ratio(tuple(paper["22.5"]), tuple(paper["10.0"]))
    sweep = {f"{float(r['rho0']):.1f}": (float(r["U"]), float(r["U_err"])) for r in sweep_rows
             if f"{float(r['rho0']):.1f}" in paper}
    variants = {name: {k: (v["U"], v["U_err"]) for k, v in sensitivity["variants"][name].items()}
                for name in ("baseline", "gear5")}
    # the matrix runs 18.75 (0.75 x 25) where the paper writes 18.7: compared under the paper's key
    mat = {("18.7" if abs(r["rho0"] - 18.75) < 1e-9 else f"{r['rho0']:.1f}"): (r["U"], r["U_err"])
           for r in matrix_rows if r["L"] == 15.0 and abs(r["region_size"] - 1.0) < 1e-9}
    sets = [compare(sweep, paper, "sweep, Verlet, 4 seeds x 15 s, rho0 = 18.7 (N = 280)"),
            compare(variants["baseline"], paper, "sensitivity study, Verlet, 2 seeds x 16 s"),
            compare(variants["gear5"], paper, "sensitivity study, Gear-5, 2 seeds x 16 s"),
            compare({k: v for k, v in mat.items() if k in paper}, paper,
                    "this matrix, L = 15, Delta = 1, Verlet, rho0 = 18.75 (N = 281)")]
    for s in sets:
        if "r" in s:
            s["z_r"] = (s["r"] - pr[0]) / math.hypot(s["r_err"], pr[1])
    both = [s for s in (sweep, mat) if "18.7" in s]
    return {"paper_r": pr[0], "paper_r_err": pr[1], "paper_U": {k: list(v) for k, v in paper.items()},
            "paper_zero": zero_crossing(paper)[0],
            "sets": sets, "n_18_7": n_for_paper_density(18.7, 0.75, 25.0, 15.0),
            "U_18_7_sweep_minus_matrix": (both[0]["18.7"][0] - both[1]["18.7"][0],
                                          math.hypot(both[0]["18.7"][1], both[1]["18.7"][1])) if len(both) == 2 else None}


def n_for_paper_density(rho0_printed: float, fraction: float, rho_scene: float, area: float) -> dict[str, Any]:
    """Which N the paper's 18.7 stands for: ``fraction`` x ``rho_scene`` (0.75 x 25 = 18.75) against
    the printed value, each as N = round(rho0 W L) discs in a tube of ``area`` W L."""
    exact = fraction * rho_scene
    n_printed, n_exact = int(round(rho0_printed * area)), int(round(exact * area))
    return {"printed": rho0_printed, "fraction_of_scene": fraction, "exact": exact,
            "N_printed": n_printed, "N_exact": n_exact, "rho_printed_N": n_printed / area,
            "rho_exact_N": n_exact / area}
