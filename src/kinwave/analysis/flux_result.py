"""The result of the paper's Fig. 2 (:func:`kinwave.analysis.figure2.measure`) and its file format,
flux_density.json: written by stage flux_density, read by every stage that uses the flux-density
relation (the wave-velocity table, the Bagnold calibration, the scale hypotheses, the plot data),
each through :meth:`FluxDensity.read`, the one parser of that file."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from kinwave.analysis import flux

CURVES = ("long", "paper_window")            # the two averaging windows, as named in the file
FITS = {"long": "fit_long", "paper_window": "fit_paper_window"}  # the Eq. (7) fit of each


@dataclass(frozen=True)
class Eq7Fit:
    """The Eq. (7) parabola j = J0 (rho/R)(1 - rho/R) fitted to one curve, as stored
    (:meth:`kinwave.analysis.flux.ParabolaFit.as_dict`): J0 and R with errors, chi2/dof, dof, the
    error scale sqrt(max(1, chi2/dof)), the extremum rho* = R/2 with its error."""

    J0: float
    J0_err: float
    R: float
    R_err: float
    chi2_dof: float
    dof: int
    error_scale: float
    extremum_rho: float
    extremum_rho_err: float

    def to_json(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_json(cls, doc: Mapping[str, Any], where: str = "fit") -> Eq7Fit:
        return cls(**_take(doc, [f.name for f in fields(cls)], where))


@dataclass(frozen=True)
class FluxDensity:
    """What :func:`measure` found (flux_density.json): the two curves and their Eq. (7) fits (the
    paper window's None where 10^4 steps sample too few points), the extremum of the long curve by
    its fit and by a local quadratic, the paper's extremum and its source, the steady state, the
    averaging windows, the batch-means plateau check, the sample threshold of the fits and the MD
    parameters of the run."""

    long: flux.FluxCurve
    paper_window: flux.FluxCurve
    fit_long: Eq7Fit
    fit_paper_window: Eq7Fit | None
    extremum_rho: float
    extremum_rho_err: float
    extremum_rho_curve: float
    extremum_rho_curve_err: float
    paper_extremum_rho: float
    paper_extremum_rho_source: str
    steady_state_time: float
    steady_state: dict[str, Any]
    averaging_window: dict[str, Any]
    blocking_check: dict[str, Any]
    min_samples: int
    md_parameters: dict[str, Any]

    def curve(self, key: str) -> flux.FluxCurve:
        """The curve of the averaging window ``key`` (one of :data:`CURVES`)."""
        if key not in CURVES:
            raise ValueError(f"the flux-density result has no key {key!r} (curves: {', '.join(CURVES)})")
        return getattr(self, key)

    def fit(self, key: str) -> Eq7Fit:
        """The Eq. (7) fit stored under ``key`` (a value of :data:`FITS`)."""
        found = getattr(self, key) if key in FITS.values() else None
        if found is None:
            raise ValueError(f"the flux-density result lacks the parabola fit {key!r} with J0 and R "
                             f"(fits: {', '.join(FITS.values())}; fit_paper_window is null when 10^4 steps "
                             "sample too few points)")
        return found

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            out[f.name] = value.as_dict() if isinstance(value, flux.FluxCurve) else \
                value.to_json() if isinstance(value, Eq7Fit) else value
        return out

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> FluxDensity:
        """The result of :meth:`to_json`; a missing key is a ValueError naming it."""
        names = [f.name for f in fields(cls)]
        got = _take(doc, names, "flux-density result")
        for key in CURVES:
            got[key] = flux.FluxCurve.from_dict(_take(got[key], ["rho", "j", "j_err", "n"], key))
        for key in FITS.values():
            got[key] = None if got[key] is None else Eq7Fit.from_json(got[key], key)
        return cls(**got)

    @classmethod
    def read(cls, path: str | Path) -> FluxDensity:
        """flux_density.json at ``path`` (stage flux_density's output)."""
        try:
            return cls.from_json(json.loads(Path(path).read_text()))
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None


def _take(doc: Mapping[str, Any], keys: list[str], where: str) -> dict[str, Any]:
    if not isinstance(doc, Mapping):
        raise ValueError(f"{where} is not a JSON object")
    missing = [k for k in keys if k not in doc]
    if missing:
        raise ValueError(f"{where} lacks {', '.join(repr(k) for k in missing)}")
    return {k: doc[k] for k in keys}
