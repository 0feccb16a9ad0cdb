"""The Bagnold study's MD inputs: the flux-density curve j(rho) of Fig. 2 (the flux stage's
flux_density.json) and the wave velocities U(rho0) of the waves stage (wave_velocity.csv)."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kinwave.analysis.flux_result import FluxDensity
from kinwave.continuum.closure import FloatArray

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


def require(path: str | Path, what: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(
            f"bagnold: input {what} not found at '{p}'. It is produced by another stage (see dvc.yaml); "
            f"run that stage first or point inputs.* of conf/bagnold.yaml at the file."
        )
    return p
