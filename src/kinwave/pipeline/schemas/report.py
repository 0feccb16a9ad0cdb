"""Schema of conf/report.yaml: the replication report's rows (the paper's number beside ours), its
figures and sections (kinwave.publish.report reads them; keys it does without are omittable)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kinwave.io.config_schema import at_least, non_empty, omittable, positive
from kinwave.pipeline.schemas.base import Base
from kinwave.pipeline.schemas.paper import Paper
from kinwave.pipeline.schemas.verdict import Verdict


@dataclass(frozen=True)
class Within:
    """A row's sampled range: the ``values`` (key path) whose ``counts`` reach ``min_count``."""

    values: str = non_empty()
    counts: str = non_empty()
    min_count: float | str = omittable()   # a number, or the key path of one


@dataclass(frozen=True)
class Row:
    """One row of the report: what is compared, where our value is, the paper's value and words."""

    quantity: str = non_empty()          # what is compared, in the paper's terms
    source: str = non_empty()            # the stage output (JSON or CSV) holding our value
    value: str = non_empty()             # its key path (JSON) or column (CSV)
    error: str = non_empty(omittable=True)
    error_kind: str = omittable()
    divide_by: str = non_empty(omittable=True)   # key path: value and error in its units
    where: dict[str, float | str] = omittable()  # CSV: the columns selecting the row
    paper_value: float | None = omittable()
    paper_error: float | None = at_least(0, omittable=True)
    paper_precision: float = positive(omittable=True)   # half a unit of the paper's last digit
    paper_tolerance: str = non_empty(omittable=True)    # why a verdict stands without the paper's error bar
    paper_value_key: str = non_empty(omittable=True)    # the paper's value read from the source (derived)
    paper_error_key: str = non_empty(omittable=True)    # ... and its error
    fit_quality: str = non_empty(omittable=True)        # key path of the chi2/dof shown with our value
    within: Within = omittable()                         # no verdict outside the sampled range
    paper_quote: str = omittable()
    paper_where: str = omittable()
    config_keys: list[str] = non_empty(omittable=True)   # config entries shown beside the catalogue id
    note: str = omittable()              # shown when the verdict is "differs"


@dataclass(frozen=True)
class Figure:
    """A figure of the report: ours beside the paper's caption."""

    name: str = non_empty()
    file: str = non_empty()
    paper: str = omittable()             # the paper's caption, or why the paper has none
    headline: bool = omittable()         # shown with the summary instead of among the figures


@dataclass(frozen=True)
class Summary:
    """report.summary: the outputs the summary's sentences are generated from, by name."""

    sources: dict[str, str]


@dataclass(frozen=True)
class Config(Base):
    """conf/report.yaml as stage report receives it."""

    paper: Paper
    seed: int = at_least(0)
    title: str = non_empty()
    intro: str = non_empty()
    verdict: Verdict                     # the one verdict rule (conf/verdict.yaml)
    summary: Summary
    rows: list[Row]
    figures: list[Figure]
    accuracy: dict[str, Any]             # free-form notes
    sections: list[str] = non_empty(omittable=True)   # generated Markdown files included after the table
