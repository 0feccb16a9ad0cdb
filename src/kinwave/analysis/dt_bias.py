"""The dependence of an observable on the MD time step: pooling of independent runs, the joint
weighted fit O(dt) = O_0 + C_integrator dt^p over the settings (integrator, dt) of a study, its
curvature check, and the verdict on each setting against a statistical error.

Used by the speed-against-error study of the integrators of Eqs. (1a)-(1b)
(:mod:`kinwave.studies.md_speed_vs_error`); plain functions of numbers, no MD.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


def combine(values: list[float], errors: list[float],
            weights: list[float] | None = None) -> tuple[float, float]:
    """Weighted mean sum(w v) / sum(w) of independent estimates (equal weights by default) and its
    standard error sqrt(sum(w^2 e^2)) / sum(w). Weights proportional to the sample numbers pool
    ratio estimators (j at one density) as one estimator over all the runs would."""
    v, e = np.asarray(values, dtype=np.float64), np.asarray(errors, dtype=np.float64)
    w = np.ones(len(v)) if weights is None else np.asarray(weights, dtype=np.float64)
    if len(v) < 1 or len(e) != len(v) or len(w) != len(v):
        raise ValueError(f"combine needs >= 1 value and as many errors and weights, got {len(v)}, {len(e)}, {len(w)}")
    if not (np.all(w >= 0) and w.sum() > 0):
        raise ValueError("combine needs weights >= 0 with a positive sum")
    return float(np.sum(w * v) / w.sum()), float(np.sqrt(np.sum(w * w * e * e)) / w.sum())


def scatter_chi2(values: list[float], errors: list[float], mean: float) -> tuple[float, int]:
    """sum ((v - mean) / e)^2 of independent estimates about their pooled mean, and its degrees of
    freedom n - 1: the check that the replicas of a setting scatter as their batch-means errors say
    (chi2/dof ~ 1)."""
    v, e = np.asarray(values, dtype=np.float64), np.asarray(errors, dtype=np.float64)
    return float(np.sum(((v - mean) / e) ** 2)), len(v) - 1


@dataclass(frozen=True)
class BiasFit:
    """O(dt) = limit + slope[integrator] dt^order[integrator], weighted least squares."""

    limit: float
    slope: dict[str, float]
    order: dict[str, float]
    cov: np.ndarray
    names: list[str]
    chi2_dof: float

    def bias(self, integrator: str, dt: float) -> tuple[float, float]:
        """The bias of a setting against the dt -> 0 limit and its standard error."""
        k = 1 + self.names.index(integrator)
        x = dt ** self.order[integrator]
        return self.slope[integrator] * x, float(math.sqrt(self.cov[k, k]) * x)

    @property
    def limit_err(self) -> float:
        return float(math.sqrt(self.cov[0, 0]))

    @property
    def slope_err(self) -> dict[str, float]:
        """The standard error of each integrator's slope C."""
        return {n: float(math.sqrt(self.cov[1 + i, 1 + i])) for i, n in enumerate(self.names)}


def _design(integrators: list[str], dts: list[float], values: list[float], errors: list[float],
            order: dict[str, float], extra: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    names = sorted(set(integrators))
    y, e = np.asarray(values, dtype=np.float64), np.asarray(errors, dtype=np.float64)
    if len(y) < len(names) + 2 + extra:
        raise ValueError(f"fit_dt_bias needs >= {len(names) + 2 + extra} settings, got {len(y)}")
    if not np.all(e > 0):
        raise ValueError("fit_dt_bias needs errors > 0")
    design = np.zeros((len(y), 1 + len(names) + extra))
    design[:, 0] = 1.0
    for r, (name, dt) in enumerate(zip(integrators, dts)):
        design[r, 1 + names.index(name)] = dt ** order[name]
    return design, y, e, names


def _wls(design: np.ndarray, y: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Weighted least squares: coefficients, covariance (scaled by chi2/dof when > 1), chi2/dof."""
    w = design / e[:, None]
    coef, *_ = np.linalg.lstsq(w, y / e, rcond=None)
    cov = np.linalg.inv(w.T @ w)
    chi2_dof = float(np.sum((w @ coef - y / e) ** 2)) / (len(y) - design.shape[1])
    return coef, cov * max(1.0, chi2_dof), chi2_dof


def fit_dt_bias(integrators: list[str], dts: list[float], values: list[float], errors: list[float],
                order: dict[str, float]) -> BiasFit:
    """Joint fit of one observable over all settings: a common dt -> 0 limit (both integrators
    solve the same equations) and a slope per integrator for the given orders. The covariance is
    scaled by chi2/dof when that exceeds 1."""
    design, y, e, names = _design(integrators, dts, values, errors, order, 0)
    coef, cov, chi2_dof = _wls(design, y, e)
    return BiasFit(float(coef[0]), {n: float(coef[1 + i]) for i, n in enumerate(names)},
                   dict(order), cov, names, chi2_dof)


def line_check(integrators: list[str], dts: list[float], values: list[float], errors: list[float],
               order: dict[str, float], integrator: str) -> dict[str, float]:
    """The fit of :func:`fit_dt_bias` with one more term D dt^(2 p) for ``integrator``: D, its
    error, z = D / error (|z| >~ 2: the data question the straight line over the fitted range), the
    chi2/dof, and that integrator's slope C under this model (what the straight line's C becomes
    if the curvature is real). A diagnostic: the recommendation uses the straight line."""
    design, y, e, names = _design(integrators, dts, values, errors, order, 1)
    for r, (name, dt) in enumerate(zip(integrators, dts)):
        if name == integrator:
            design[r, -1] = dt ** (2 * order[name])
    coef, cov, chi2_dof = _wls(design, y, e)
    k = 1 + names.index(integrator)
    return {"integrator": integrator, "D": float(coef[-1]), "D_err": float(math.sqrt(cov[-1, -1])),
            "z": float(coef[-1] / math.sqrt(cov[-1, -1])), "chi2_dof": chi2_dof,
            "slope": float(coef[k]), "slope_err": float(math.sqrt(cov[k, k]))}


def recommend(rows: list[dict[str, object]], *, fraction: float,
              accept: Callable[[dict[str, object]], bool] | None = None) -> dict[str, object] | None:
    """The cheapest row (by ``cost``) whose ``worst`` bias bound over the
    observables, in units of their statistical error, is below ``fraction`` and which ``accept``
    (e.g. a stability check; tried cheapest first) admits; None if none is."""
    ok = sorted((r for r in rows if float(r["worst"]) < fraction),  # type: ignore[arg-type]
                key=lambda r: float(r["cost"]))  # type: ignore[arg-type]
    return next((r for r in ok if accept is None or accept(r)), None)


def verdict(row: dict[str, object], *, fraction: float) -> str:
    """"accepted" (bound ``worst`` below ``fraction``), "biased" (the point estimate alone,
    ``worst_point_over_stat``, is not below it: more data would not help) or "unresolved" (only
    the error bar fails it: more data could)."""
    if float(row["worst"]) < fraction:  # type: ignore[arg-type]
        return "accepted"
    return "biased" if float(row["worst_point_over_stat"]) >= fraction else "unresolved"  # type: ignore[arg-type]


def unresolved_cheaper(rows: list[dict[str, object]], chosen: dict[str, object] | None, *,
                       fraction: float) -> list[str]:
    """Keys of the rows cheaper than ``chosen`` (all rows if None) that are "unresolved"
    (:func:`verdict`), cheapest first: the recommendation is resolution-limited when there are any."""
    cheaper = [r for r in rows if chosen is None or float(r["cost"]) < float(chosen["cost"])]  # type: ignore[arg-type]
    return [str(r["key"]) for r in sorted(cheaper, key=lambda r: float(r["cost"]))  # type: ignore[arg-type]
            if verdict(r, fraction=fraction) == "unresolved"]
