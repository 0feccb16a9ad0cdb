"""Schema of conf/analysis/waves.yaml: the wave-velocity measurement (kinwave.analysis.waves)."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import at_least, in_range, positive


@dataclass(frozen=True)
class Waves:
    """Peak tracking and Fourier phases of the density pattern (conf/analysis/waves.yaml)."""

    n_blocks: int = at_least(1)           # independent blocks per run
    max_lag: float = positive()           # s, longest lag of the peak tracking
    min_correlation: float = in_range(0, 1)   # of C(0, 0): tracking stops below it
    modes: list[int] = at_least(1)        # Fourier modes m, wavelengths L/m
    mode_max_lag: float = positive()      # s, lags of the phase fit
