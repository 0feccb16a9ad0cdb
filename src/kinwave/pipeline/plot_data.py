"""Small tables for ``dvc plots``, derived from what the stages already wrote: the flux-density
curve with its Eq. (7) parabola (Fig. 2), the contrast M(t) with its first-generation analytic
curve (Fig. 4), and the MD integrators' cost against error (the speed-against-error Pareto).

Each function returns a list of rows (dicts with the same keys); :func:`csv_text` writes them.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import TYPE_CHECKING, Any

import h5py
import numpy as np

from kinwave.analysis import flux, pooling
from kinwave.interfaces import theory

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


def flux_curve(flux_density: dict[str, Any]) -> list[dict[str, float]]:
    """Fig. 2: the long-window j(rho) (points with at least ``min_samples`` samples, the ones the
    fit uses) and the parabola of Eq. (7) fitted to them, from the flux stage's JSON."""
    curve = pooling.curve_from_dict(flux_density["long"])
    min_samples = int(flux_density["min_samples"])
    fit = flux.fit_parabola(curve, min_samples=min_samples)
    keep = curve.n >= min_samples
    rho = curve.rho[keep]
    return [{"rho": float(r), "j": float(j), "j_err": float(e), "j_fit": float(f)}
            for r, j, e, f in zip(rho, curve.j[keep], curve.j_err[keep], fit.j(rho))]


def contrast_curve(interfaces_h5: Path, summary: dict[str, Any]) -> list[dict[str, float]]:
    """Fig. 4: the mean over runs of M(t) - M(0) with its standard error, and the analytic
    first-generation contrast M_1(t) - M(0) of the paper's short-time result, at the times of the
    interface stage's many-run ensemble (``contrast_many`` of its HDF5 file; the model from its
    JSON summary)."""
    with h5py.File(interfaces_h5, "r") as fh:
        times = fh["contrast_many/time"][()]
        contrast = fh["contrast_many/contrast"][()]
    m = summary["model"]
    rise = contrast - contrast[:, :1]
    analytic = theory.contrast_first_generation(times, int(m["n0"]), float(m["w"]), length=float(m["length"]),
                                                j0=float(m["j0"]), r=float(m["r"])) \
        - theory.contrast_initial(float(m["w"]), int(m["n0"]))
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
