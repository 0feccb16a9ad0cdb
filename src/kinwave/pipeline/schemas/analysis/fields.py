"""Schema of conf/analysis/fields.yaml: the field binning of the paper (kinwave.analysis.fields)."""

from __future__ import annotations

from dataclasses import dataclass

from kinwave.io.config_schema import at_least, positive


@dataclass(frozen=True)
class Fields:
    """The paper's regions and sampling (conf/analysis/fields.yaml)."""

    n_regions: int = at_least(1)          # equal vertical regions of the tube
    sample_interval: float = positive()   # s between field samples, a whole multiple of the frames
