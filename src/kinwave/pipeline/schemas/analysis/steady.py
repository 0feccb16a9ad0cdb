"""Schema of conf/analysis/steady.yaml: the steady-state criterion (kinwave.analysis.steady)."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import at_least, in_range, positive


@dataclass(frozen=True)
class Steady:
    """Geweke-type test of the centre-of-mass velocity (conf/analysis/steady.yaml)."""

    min_remaining: float = positive()     # s of steady data required after t_s
    step: float = positive()              # s, grid of candidate starts t_s
    probe: float = positive()             # s compared at the start of what is kept
    last_fraction: float = in_range(0, 1, lo_open=True, hi_open=True)   # of the record, the reference part
    n_batches: int = at_least(3)          # batch means of the reference part (the trend test fits a line)
    z_max: float = positive()             # |z| threshold of the test
