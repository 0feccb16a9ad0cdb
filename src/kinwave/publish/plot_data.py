"""Small tables for ``dvc plots``, derived from what the stages already wrote: the flux-density
curve with its Eq. (7) parabola (Fig. 2), the contrast M(t) with its first-generation analytic
curve (Fig. 4), and the MD integrators' cost against error (the speed-against-error Pareto). Each
theory curve is the one the stage that computed it wrote (flux_density: eq7_fit.json; interfaces:
contrast_theory.json); nothing is fitted or evaluated here.

Each function returns a list of rows (dicts with the same keys); :func:`csv_text` writes them.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import h5py
import numpy as np

from kinwave.analysis.flux_result import FluxDensity

if TYPE_CHECKING:
    from kinwave.studies.md_speed_vs_error.result import SpeedVsError


def csv_text(rows: list[dict[str, Any]]) -> str:
    """``rows`` as CSV text, columns in the order of the first row."""
    if not rows:
        raise ValueError("no rows to write")
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def flux_curve(result: FluxDensity, fit: Mapping[str, list[float]]) -> list[dict[str, float]]:
    """Fig. 2: the long-window j(rho) of the flux stage's result (points with at least
    ``min_samples`` samples, the ones the fit uses) beside the Eq. (7) parabola fitted to them,
    as the stage evaluated it at those densities (``fit``: its eq7_fit.json, ``rho`` and ``j_fit``)."""
    curve = result.long
    keep = curve.n >= result.min_samples
    rho = curve.rho[keep]
    if rho.tolist() != list(fit["rho"]):
        raise ValueError("the Eq. (7) curve is not at the densities of the flux-density result "
                         "(eq7_fit.json and flux_density.json from different runs of stage flux_density)")
    return [{"rho": float(r), "j": float(j), "j_err": float(e), "j_fit": float(f)}
            for r, j, e, f in zip(rho, curve.j[keep], curve.j_err[keep], fit["j_fit"])]


def contrast_curve(interfaces_h5: Path, theory: Mapping[str, list[float]]) -> list[dict[str, float]]:
    """Fig. 4: the mean over runs of M(t) - M(0) with its standard error, at the times of the
    interface stage's many-run ensemble (``contrast_many`` of its HDF5 file), beside the analytic
    first-generation contrast M_1(t) - M(0) of the paper's short-time result as that stage
    evaluated it at those times (``theory``: its contrast_theory.json, ``t`` and ``M1_minus_M0``)."""
    with h5py.File(interfaces_h5, "r") as fh:
        times = fh["contrast_many/time"][()]
        contrast = fh["contrast_many/contrast"][()]
    if times.tolist() != list(theory["t"]):
        raise ValueError("the analytic contrast is not at the times of the many-run ensemble "
                         "(contrast_theory.json and interfaces.h5 from different runs of stage interfaces)")
    analytic = theory["M1_minus_M0"]
    rise = contrast - contrast[:, :1]
    sem = rise.std(axis=0, ddof=1) / np.sqrt(rise.shape[0])
    return [{"t": float(t), "M_minus_M0": float(v), "M_minus_M0_err": float(e), "analytic": float(a)}
            for t, v, e, a in zip(times, rise.mean(axis=0), sem, analytic)]


def md_pareto(study: SpeedVsError) -> dict[str, list[dict[str, Any]]]:
    """The MD speed-against-error study by integrator: for every setting whose observables were
    fitted, its work per simulated second (particle-steps N/dt: what the inputs fix; the measured
    seconds vary from run to run and stay in the untracked timings), its worst fitted |bias| over the
    statistical error of the production run, and its verdict, ordered by dt."""
    n = study.scene["N"]
    by_integrator: dict[str, list[dict[str, Any]]] = {}
    for setting in study.bias_rows.values():
        by_integrator.setdefault(setting["integrator"], []).append({
            "dt": setting["dt"], "particle_steps_per_simulated_s": n / setting["dt"],
            "worst_bias_over_stat": setting["worst"], "verdict": setting["verdict"]})
    return {name: sorted(rows, key=lambda r: r["dt"]) for name, rows in sorted(by_integrator.items())}
