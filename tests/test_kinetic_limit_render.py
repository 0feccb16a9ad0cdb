"""The kinetic-limit report is rendered from the study's result alone: the committed report section
and table are what kinwave.render.kinetic_limit_figures writes from the stage's recorded result
(data/kinetic_limit/kinetic_limit.json, brought by `dvc checkout`), and the verdict in words that
record keeps is the render's."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from kinwave.render import kinetic_limit_figures as kf

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / "data" / "kinetic_limit" / "kinetic_limit.json"


def _nan(x: Any) -> Any:
    """The record read back as the study returned it: JSON stores NaN as null."""
    if isinstance(x, dict):
        return {k: _nan(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_nan(v) for v in x]
    return math.nan if x is None else x


@pytest.fixture(scope="module")
def recorded() -> tuple[dict[str, Any], list[str]]:
    if not RECORD.is_file():
        pytest.skip(f"{RECORD.relative_to(ROOT)} is not checked out (dvc checkout)")
    stored = json.loads(RECORD.read_text())
    words = stored.pop("conclusions")
    # a run's not_steady is None when it reached the steady state: a message or nothing, not a number
    return {**_nan(stored), "runs": stored["runs"]}, words


def test_the_recorded_verdict_in_words_is_the_renders(recorded) -> None:
    result, words = recorded
    assert kf.conclusions(result) == words


def test_the_committed_report_section_and_table_are_rendered_from_the_record(recorded) -> None:
    result, _ = recorded
    assert kf.markdown(result) == (ROOT / "paper_figures" / "kinetic_limit.md").read_text()
    assert kf.table_csv(result["rows"]) == (ROOT / "paper_figures" / "kinetic_limit.csv").read_text()
