"""Schema of conf/paper.yaml: every number of the paper the pipeline uses, with the paper's words
(``quote``) and where they stand (``where``); values in CGS units, as the paper's."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import at_least, non_empty, positive


@dataclass(frozen=True)
class _Quoted:
    """What every entry of conf/paper.yaml holds beside its value."""

    quote: str = non_empty()    # the paper's words, its TeX as plain text
    where: str = non_empty()    # where they stand in the paper


@dataclass(frozen=True)
class Positive(_Quoted):
    """An entry of conf/paper.yaml whose value is a number > 0."""

    value: float = positive()


@dataclass(frozen=True)
class NonNegative(_Quoted):
    """An entry of conf/paper.yaml whose value is a number >= 0."""

    value: float = at_least(0)


@dataclass(frozen=True)
class Count(_Quoted):
    """An entry of conf/paper.yaml whose value is a whole number >= 1."""

    value: int = at_least(1)


@dataclass(frozen=True)
class Name(_Quoted):
    """An entry of conf/paper.yaml whose value is a name."""

    value: str = non_empty()


@dataclass(frozen=True)
class Measured(_Quoted):
    """An entry of conf/paper.yaml holding measured points (rho0 cm^-2, U cm/s, error of U cm/s)."""

    value: list[tuple[float, float, float]]


@dataclass(frozen=True)
class Shape(_Quoted):
    """An entry of conf/paper.yaml with no number (a statement on a curve's shape)."""

    value: None


@dataclass(frozen=True)
class Md:
    """paper.md: the MD scene of Figs. 1-2 (Eqs. (1a)-(1b) and the text after them)."""

    radius: Positive        # a, cm
    width: Positive         # W, cm
    length: Positive        # L, cm (periodic)
    rho0: Positive          # rho_o, particles per cm^2
    k_n: Positive           # dyn cm^-3/2, Eq. (1a)
    gamma_n: NonNegative    # s^-1, Eq. (1a)
    gamma_s: NonNegative    # s^-1, Eq. (1b)
    dt: Positive            # s
    g: NonNegative          # cm s^-2
    integrator: Name        # the paper's fifth-order predictor-corrector


@dataclass(frozen=True)
class Fields:
    """paper.fields: the measurement of Figs. 1-2."""

    n_regions: Count        # vertical regions of equal length
    sample_interval: Positive   # s
    flux_iterations: Count  # MD steps averaged for Fig. 2


@dataclass(frozen=True)
class Waves:
    """paper.waves: Eq. (3) and the paragraph after it."""

    U_zero_rho: Positive    # particles per cm^2 where U(rho_o) changes sign
    wave_velocity: Measured # (rho_o, U, U_err), lab frame, y up


@dataclass(frozen=True)
class Continuum:
    """paper.continuum: Eqs. (4)-(7)."""

    shear_layer_in_diameters: Positive   # the shear-layer thickness in grain diameters D


@dataclass(frozen=True)
class Interfaces:
    """paper.interfaces: the interface model of Figs. 3-4 (units R, L, J0)."""

    length: Positive        # L
    j0: Positive            # J0
    r: Positive             # R, the jamming density
    rho_min: NonNegative    # densities drawn from [rho_min, rho_max], units of R
    rho_max: Positive
    fig3_n0: Count          # Fig. 3's N0
    fig3_t: Positive        # Fig. 3(b)'s time, units of R L / J0
    fig3_remaining: Count   # interfaces left at fig3_t
    fig4_n0: Count          # Fig. 4's N0
    fig4_runs: Count        # runs averaged in Fig. 4
    m0_over_w: Positive     # M(0) / W, exact
    m_late_over_w: Positive # M(t) / W at long times
    linear_rise: Shape      # M(t) - M(0) at early times


@dataclass(frozen=True)
class Paper:
    """conf/paper.yaml: J. Lee & M. Leibig, J. Phys. I France 4, 507 (1994)."""

    md: Md
    fields: Fields
    waves: Waves
    continuum: Continuum
    interfaces: Interfaces
