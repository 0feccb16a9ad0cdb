"""Calibration of the Bagnold closure against the MD flux-density curve j(rho) (paper Fig. 2).

The continuum flux of the uniform solution, Eq. (6), for f_xy = A * shape(p; p_max) is

    j(rho) = rho_B p v0(p) = -A^(-1/2) rho_B p sqrt(p g W / shape(p; p_max)),  p = rho / rho_B,

linear in beta = A^(-1/2) at fixed p_max (closed-form weighted least squares). With p_max free the
fit is nonlinear (scipy least_squares on (ln A, p_max)); for Bagnold's 2D law, shape = lambda^2,
j = -rho_B sqrt(g W / A) p (sqrt(p_max) - sqrt(p)) is linear in (sqrt(p_max / A), sqrt(1 / A)),
which :func:`fit_bagnold_linear` uses as an independent check of the nonlinear fit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import least_squares

from kinwave.continuum.closure import FloatArray, is_bagnold_2d, linear_concentration

Shape = Callable[[FloatArray, float], FloatArray]


def bagnold_shape(lambda_power: float = 2.0, dim_exponent: float = 0.5) -> Shape:
    """shape(p; p_max) = lambda(p; p_max)^lambda_power (f_xy = A * shape)."""
    return lambda p, p_max: linear_concentration(p, p_max, dim_exponent) ** lambda_power


@dataclass(frozen=True)
class FluxFit:
    """Result of a flux-curve fit. Errors are 1-sigma from the weighted fit (not scaled by chi2)."""

    prefactor: float
    prefactor_err: float
    p_max: float
    p_max_err: float  # 0 when p_max was held fixed
    p_max_free: bool
    chi2: float
    dof: int
    n_used: int
    n_excluded: int  # points at p >= p_max (model undefined) left out
    rho: FloatArray
    residuals: FloatArray  # (j_data - j_model) / j_err at the used points
    covariance: FloatArray  # 2x2 in (A, p_max); row/column of p_max zero when it was held fixed

    @property
    def chi2_dof(self) -> float:
        return self.chi2 / self.dof if self.dof > 0 else float("nan")

    @property
    def error_scale(self) -> float:
        """sqrt(max(1, chi2/dof)): factor by which errors are inflated when the model misfits the data."""
        return float(np.sqrt(max(1.0, self.chi2_dof))) if self.dof > 0 else 1.0

    def summary(self) -> dict[str, object]:
        d = asdict(self)
        d["chi2_dof"] = self.chi2_dof
        d["error_scale"] = self.error_scale
        return d


def model_flux(rho: FloatArray, prefactor: float, p_max: float, shape: Shape, rho_B: float, g: float, W: float) -> FloatArray:
    """Continuum uniform flux j(rho) for f_xy = prefactor * shape(p; p_max); particles / (cm s)."""
    p = np.asarray(rho, dtype=float) / rho_B
    return -rho_B * p * np.sqrt(p * g * W / (prefactor * shape(p, p_max)))


def _clean(rho: FloatArray, j: FloatArray, j_err: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    rho, j, j_err = (np.asarray(a, dtype=float) for a in (rho, j, j_err))
    if not rho.shape == j.shape == j_err.shape or rho.ndim != 1:
        raise ValueError("rho, j and j_err must be 1D arrays of equal length")
    ok = np.isfinite(rho) & np.isfinite(j) & np.isfinite(j_err) & (j_err > 0.0) & (rho > 0.0)
    return rho[ok], j[ok], j_err[ok]


def fit_prefactor(
    rho: FloatArray, j: FloatArray, j_err: FloatArray, *, p_max: float, shape: Shape, rho_B: float, g: float, W: float
) -> FluxFit:
    """Fit A at fixed p_max: closed-form weighted linear least squares in beta = A^(-1/2)."""
    rho, j, j_err = _clean(rho, j, j_err)
    inside = rho / rho_B < p_max
    n_excl = int(np.count_nonzero(~inside))
    rho, j, j_err = rho[inside], j[inside], j_err[inside]
    if rho.size < 2:
        raise ValueError(f"need >= 2 usable flux points with rho < rho_B p_max = {rho_B * p_max:.4g}; got {rho.size}")
    h = model_flux(rho, 1.0, p_max, shape, rho_B, g, W)  # j = beta * h
    w = 1.0 / j_err**2
    beta = float(np.sum(w * h * j) / np.sum(w * h * h))
    if not beta > 0.0:
        raise ValueError("the flux data have the wrong sign for a downward flow (need j < 0)")
    beta_err = float(1.0 / np.sqrt(np.sum(w * h * h)))
    res = (j - beta * h) / j_err
    return FluxFit(
        prefactor=beta**-2, prefactor_err=2.0 * beta_err / beta**3, p_max=p_max, p_max_err=0.0, p_max_free=False,
        chi2=float(np.sum(res**2)), dof=int(rho.size - 1), n_used=int(rho.size), n_excluded=n_excl,
        rho=rho, residuals=res, covariance=np.diag([(2.0 * beta_err / beta**3) ** 2, 0.0]),
    )


def fit_prefactor_and_p_max(
    rho: FloatArray, j: FloatArray, j_err: FloatArray, *, p_max_start: float, shape: Shape, rho_B: float, g: float,
    W: float, p_max_upper: float = 1.0,
) -> FluxFit:
    """Fit (A, p_max), p_max constrained to (max data p, p_max_upper]; covariance from the Jacobian."""
    rho, j, j_err = _clean(rho, j, j_err)
    if rho.size < 3:
        raise ValueError(f"need >= 3 usable flux points for a 2-parameter fit; got {rho.size}")
    p_top = float(rho.max() / rho_B)
    if not p_top < p_max_upper:
        raise ValueError(f"data reach p = {p_top:.4g} >= p_max_upper = {p_max_upper}: no admissible p_max")
    lo = p_top * (1.0 + 1e-9)
    start = fit_prefactor(rho, j, j_err, p_max=min(max(p_max_start, lo * 1.01), p_max_upper), shape=shape,
                          rho_B=rho_B, g=g, W=W)

    def resid(theta: FloatArray) -> FloatArray:
        return (j - model_flux(rho, float(np.exp(theta[0])), float(theta[1]), shape, rho_B, g, W)) / j_err

    sol = least_squares(resid, x0=[np.log(start.prefactor), start.p_max], bounds=([-np.inf, lo], [np.inf, p_max_upper]),
                        x_scale="jac", xtol=1e-13, ftol=1e-13, gtol=1e-13)
    jac = sol.jac
    a = float(np.exp(sol.x[0]))
    to_a = np.diag([a, 1.0])  # d(A, p_max) / d(ln A, p_max)
    cov = to_a @ np.linalg.pinv(jac.T @ jac) @ to_a
    res = resid(sol.x)
    return FluxFit(
        prefactor=a, prefactor_err=float(np.sqrt(cov[0, 0])), p_max=float(sol.x[1]),
        p_max_err=float(np.sqrt(cov[1, 1])), p_max_free=True, chi2=float(np.sum(res**2)), dof=int(rho.size - 2),
        n_used=int(rho.size), n_excluded=0, rho=rho, residuals=res, covariance=cov,
    )


def fit_bagnold_linear(rho: FloatArray, j: FloatArray, j_err: FloatArray, *, rho_B: float, g: float, W: float) -> tuple[float, float]:
    """(A, p_max) of Bagnold's 2D law from the linear fit j = -a p + b p^(3/2), a = rho_B sqrt(gW/A) sqrt(p_max),
    b = rho_B sqrt(gW/A): A = g W (rho_B / b)^2, p_max = (a / b)^2. Unconstrained (p_max may be < max data p)."""
    rho, j, j_err = _clean(rho, j, j_err)
    p = rho / rho_B
    design = np.column_stack([-p, p**1.5]) / j_err[:, None]
    (a, b), *_ = np.linalg.lstsq(design, j / j_err, rcond=None)
    return float(g * W * (rho_B / b) ** 2), float((a / b) ** 2)


def p_max_demanded(fixed: FluxFit, free: FluxFit, delta_chi2: float) -> bool:
    """Whether freeing p_max lowers chi2 by more than ``delta_chi2`` (one extra parameter)."""
    return bool(fixed.chi2 - free.chi2 > delta_chi2)


@dataclass(frozen=True)
class Calibration:
    """Both fits of f_xy = A lambda^n (Eq. (6) against the MD flux curve) and the test that picks one.

    ``free_common`` is the p_max-free fit on the points of ``fixed`` (the likelihood-ratio test compares
    both on the same points); ``linear_check`` is (A, p_max) of :func:`fit_bagnold_linear`, (None, None)
    unless the form is Bagnold's 2D law; ``p_top`` is the largest packing fraction fitted.
    """

    fixed: FluxFit
    free: FluxFit
    free_common: FluxFit
    linear_check: tuple[float, float] | tuple[None, None]
    demanded: bool  # freeing p_max is demanded: points above the fixed p_max, or chi2 drop > delta_chi2
    delta_chi2: float
    n_beyond_hexagonal: int  # points at p >= p_max_upper (soft discs overlap), left out of every fit
    p_top: float
    p_max_upper: float

    @property
    def best(self) -> FluxFit:
        """The fit used for predictions: p_max free if demanded, else fixed."""
        return self.free if self.demanded else self.fixed

    def summary(self) -> dict[str, object]:
        """Both fits, the closed-form check and the decision, as plain values (the report's ``fit`` block)."""
        lin_a, lin_pm = self.linear_check
        return {"p_max_fixed": self.fixed.summary(), "p_max_free": self.free.summary(),
                "linear_closed_form_check": {"prefactor": lin_a, "p_max": lin_pm},
                "p_max_demanded": self.demanded, "delta_chi2_threshold": self.delta_chi2,
                "delta_chi2_common_points": self.fixed.chi2 - self.free_common.chi2,
                "n_points_beyond_hexagonal_packing": self.n_beyond_hexagonal,
                "p_max_free_at_lower_bound": bool(self.free.p_max <= self.p_top * (1 + 1e-6)),
                "p_max_free_at_upper_bound": bool(self.free.p_max >= self.p_max_upper * (1 - 1e-6)),
                "used_for_predictions": "p_max_free" if self.demanded else "p_max_fixed"}


def calibrate(
    rho: FloatArray, j: FloatArray, j_err: FloatArray, *, p_max: float, p_max_upper: float, delta_chi2: float,
    lambda_power: float, dim_exponent: float, rho_B: float, g: float, W: float,
) -> Calibration:
    """Calibrate f_xy = A lambda(p; p_max)^lambda_power on the MD flux curve j(rho) through Eq. (6).

    Points with p >= p_max_upper (beyond the hexagonal packing) are dropped; A is fitted at the fixed
    ``p_max`` and (A, p_max) with p_max in (largest data p, p_max_upper]; freeing p_max is demanded if the
    fixed fit had to exclude points or if it lowers chi2 by more than ``delta_chi2`` on the common points.
    """
    shape = bagnold_shape(lambda_power, dim_exponent)
    common = dict(shape=shape, rho_B=rho_B, g=g, W=W)
    rho, j, j_err = (np.asarray(a, dtype=float) for a in (rho, j, j_err))
    below_hex = rho / rho_B < p_max_upper
    rho_d, j_d, e_d = rho[below_hex], j[below_hex], j_err[below_hex]
    fixed = fit_prefactor(rho_d, j_d, e_d, p_max=p_max, **common)
    free_kw = dict(p_max_start=p_max, p_max_upper=p_max_upper, **common)
    free = fit_prefactor_and_p_max(rho_d, j_d, e_d, **free_kw)
    used = np.isin(rho_d, fixed.rho)
    free_common = fit_prefactor_and_p_max(rho_d[used], j_d[used], e_d[used], **free_kw)
    linear = (fit_bagnold_linear(rho_d, j_d, e_d, rho_B=rho_B, g=g, W=W) if is_bagnold_2d(lambda_power, dim_exponent)
              else (None, None))
    return Calibration(
        fixed=fixed, free=free, free_common=free_common, linear_check=linear,
        demanded=fixed.n_excluded > 0 or p_max_demanded(fixed, free_common, delta_chi2), delta_chi2=delta_chi2,
        n_beyond_hexagonal=int(np.count_nonzero(~below_hex)), p_top=float(rho_d.max() / rho_B),
        p_max_upper=p_max_upper,
    )
