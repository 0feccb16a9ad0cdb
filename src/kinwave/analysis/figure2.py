"""The paper's Fig. 2 measured on one run's fields: the flux-density relation j(rho) = rho <v(rho)>
after the steady state (text before Fig. 2), over the whole steady record and over the paper's
window of 10^4 MD steps, each with the parabolic fit of Eq. (7), the extremum of the curve itself,
and a check that the batch-means errors have reached their plateau. The result is a
:class:`kinwave.analysis.flux_result.FluxDensity`, which owns its file format."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from kinwave.analysis import flux, steady
from kinwave.analysis.flux_result import Eq7Fit, FluxDensity

if TYPE_CHECKING:
    from kinwave.analysis.fields import Fields


def eq7_curve(result: FluxDensity) -> dict[str, list[float]]:
    """The Eq. (7) parabola fitted to the long window, at the densities the fit uses (at least
    ``min_samples`` samples): the theory curve drawn beside Fig. 2's points (``rho``, ``j_fit``)."""
    fit = flux.fit_parabola(result.long, min_samples=result.min_samples)
    rho = result.long.rho[result.long.n >= result.min_samples]
    return {"rho": rho.tolist(), "j_fit": fit.j(rho).tolist()}


def measure(f: Fields, conf: Mapping[str, Any], paper_extremum: Mapping[str, Any]) -> FluxDensity:
    """Fig. 2 of ``f`` with the options of conf/flux_density.yaml in ``conf`` (steady, flux,
    paper_window, extremum, blocking_check); ``paper_extremum``: the paper's density of zero wave
    velocity (conf/paper.yaml waves.U_zero_rho: value, quote, where)."""
    state, long = steady.steady_part(f, **conf["steady"])
    dt = float(f.parameters["dt"])
    pw, fl = conf["paper_window"], conf["flux"]
    paper_end = state.time + pw["iterations"] * dt
    if paper_end > f.times[-1]:
        raise ValueError(f"paper_window.iterations={pw['iterations']} x dt={dt} s runs past the "
                         f"end of the record ({f.times[-1]} s)")
    paper = f.window(state.time, paper_end)
    curve_long = flux.flux_density(long, n_blocks=fl["n_blocks"])
    curve_paper = flux.flux_density(paper, n_blocks=pw["n_blocks"])
    fit_long = flux.fit_parabola(curve_long, min_samples=fl["min_samples"])
    try:
        fit_paper = Eq7Fit.from_json(flux.fit_parabola(curve_paper, min_samples=fl["min_samples"]).as_dict())
    except ValueError:  # too few well-sampled points in 10^4 steps: reported as null
        fit_paper = None
    best = int(np.argmax(curve_long.n))
    ext, ext_err = flux.curve_extremum(curve_long, **conf["extremum"])
    return FluxDensity(
        long=curve_long,
        paper_window=curve_paper,
        fit_long=Eq7Fit.from_json(fit_long.as_dict()),
        fit_paper_window=fit_paper,
        extremum_rho=fit_long.extremum_rho,
        extremum_rho_err=fit_long.extremum_rho_err,
        extremum_rho_curve=ext,
        extremum_rho_curve_err=ext_err,
        paper_extremum_rho=paper_extremum["value"],
        paper_extremum_rho_source=f"{paper_extremum['where']}: '{paper_extremum['quote']}'",
        steady_state_time=state.time,
        steady_state=state.as_dict(),
        averaging_window={
            "long": {"t_start": state.time, "t_end": float(long.times[-1]), "samples": len(long.times),
                     "n_blocks": fl["n_blocks"]},
            "paper_window": {"t_start": state.time, "t_end": paper_end, "iterations": pw["iterations"],
                             "dt": dt, "samples": len(paper.times), "n_blocks": pw["n_blocks"]},
            "sample_interval": f.sample_interval,
        },
        blocking_check={
            "rho": float(curve_long.rho[best]),
            "j_err_by_n_blocks": {str(b): float(flux.flux_density(long, n_blocks=b).j_err[best])
                                  for b in conf["blocking_check"]},
        },
        min_samples=fl["min_samples"],
        md_parameters=f.parameters,
    )
