"""Schema of conf/verdict.yaml: the one verdict rule of every comparison, composed as ``verdict``."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import positive


@dataclass(frozen=True)
class Verdict:
    """conf/verdict.yaml: two numbers agree when |difference| <= agreement_sigma x combined error."""

    agreement_sigma: float = positive()
