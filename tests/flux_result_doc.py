"""A complete flux-density result (flux_density.json, kinwave.analysis.flux_result.FluxDensity) built
around a given long-window curve, for tests of the stages that read it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from kinwave.analysis.flux_result import FluxDensity

FIT = {"J0": -1600.0, "J0_err": 10.0, "R": 33.0, "R_err": 1.0, "chi2_dof": 1.0, "dof": 3, "error_scale": 1.0,
       "extremum_rho": 16.5, "extremum_rho_err": 0.5}


def flux_density_doc(long: dict[str, list], **overrides: Any) -> dict[str, Any]:
    """flux_density.json with curve ``long`` (also as the paper window's), the fit :data:`FIT` and
    placeholder values elsewhere; ``overrides`` replace top-level keys."""
    doc = {"long": long, "paper_window": long, "fit_long": FIT, "fit_paper_window": None,
           "extremum_rho": FIT["extremum_rho"], "extremum_rho_err": FIT["extremum_rho_err"],
           "extremum_rho_curve": 21.7, "extremum_rho_curve_err": 0.2, "paper_extremum_rho": 15.0,
           "paper_extremum_rho_source": "paragraph after Eq. (3)", "steady_state_time": 0.5,
           "steady_state": {}, "averaging_window": {"paper_window": {"iterations": 10000}}, "blocking_check": {},
           "min_samples": 50, "md_parameters": {"L": 15.0}}
    return {**doc, **overrides}


def write(path: Path, long: dict[str, list], **overrides: Any) -> Path:
    path.write_text(json.dumps(flux_density_doc(long, **overrides)))
    return path


def result(long: dict[str, list], **overrides: Any) -> FluxDensity:
    return FluxDensity.from_json(flux_density_doc(long, **overrides))
