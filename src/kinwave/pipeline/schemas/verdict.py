"""Schema of conf/verdict.yaml: the one verdict rule of every comparison (composed as ``verdict@verdict``)."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import positive


@dataclass(frozen=True)
class Verdict:
    """Two numbers agree when |difference| <= agreement_sigma x its combined standard error."""

    agreement_sigma: float = positive()
