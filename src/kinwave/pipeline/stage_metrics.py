"""Each stage's headline numbers as a small flat metrics file, ``<figures_dir>/metrics/<stage>.json``,
declared under the stage's ``metrics:`` in dvc.yaml, so that ``dvc exp show`` and ``dvc metrics diff``
show what an experiment on one stage changed as soon as that stage has run.

A stage's headline is a handful of the numbers its own summary already holds (the JSON it writes,
or the rows of its table), picked by path: ``fit_long/R`` is ``summary["fit_long"]["R"]``, and a ``*``
stands for every key at its level (``rows/*/U``: the U of every row, whatever the grid). The metric's
name is its path with ``.`` for ``/``; its value is the number as the stage's JSON holds it (the
summary is read as JSON reads it back: string keys, NaN as null).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from kinwave.io import safe_write

FOLDER = "metrics"

# The headline of each stage that writes one: a few numbers a reader compares between experiments
# (a measured value and its error, the paper's reference where the summary holds it), not every leaf.
HEADLINES: dict[str, tuple[str, ...]] = {
    "flux_density": (
        "extremum_rho", "extremum_rho_err", "extremum_rho_curve", "fit_long/R", "fit_long/J0",
        "fit_paper_window/extremum_rho",
    ),
    "wave_velocity_table": ("rows/*/U", "rows/*/z_paper", "collapse/chi2_dof"),
    "wave_sensitivity": (
        "paper_scale/baseline/fit/s", "paper_scale/baseline/zero", "paper_scale/baseline/zero_err",
        "paper_scale/baseline/zero_z",
    ),
    "md_speed_vs_error": (
        "stability/verlet/largest_stable_dt", "stability/gear5/largest_stable_dt",
        "recommendation/paper_scene/dt", "recommendation/paper_scene/worst_bias_over_stat",
    ),
    "bagnold": (
        "fit/p_max_free/prefactor", "fit/p_max_free/p_max", "fit/p_max_free/chi2_dof",
        "U_zero/p_max_free/rho_zero",
    ),
    "interfaces": ("m0", "m0_sem", "m_late_over_w", "slope", "slope_sem", "n_at_0486/mean"),
    "kinetic_limit": ("verdict/agreement/*/median_abs_z",),   # median |U - dj/drho| / error per estimator
    "eq3_across_runs": (
        "U_zero/value", "U_zero/error", "dJ_zero/value", "zero_difference/value", "transition/rho0_low",
        "transition/rho0_high",
    ),
}


def _as_json(obj: Any) -> Any:
    """``obj`` as its JSON file holds it: string keys, tuples as lists, NaN and numpy as JSON's."""
    return json.loads(json.dumps(safe_write.nan_to_none(obj)))


def _pick(node: Any, parts: list[str], name: list[str], path: str, complete: bool) -> Iterable[tuple[str, Any]]:
    if not parts:
        if node is not None and (isinstance(node, bool) or not isinstance(node, (int, float))):
            raise ValueError(f"headline metric {path}: {'.'.join(name)} is {node!r}, not a number")
        yield ".".join(name), node
        return
    head, rest = parts[0], parts[1:]
    if head != "*" and not (isinstance(node, Mapping) and head in node):
        if complete:
            raise ValueError(f"headline metric {path}: the summary has no {'.'.join(name + [head])}")
        # a reduced scene's summary may lack a part (e.g. no paper scene among its settings): null,
        # as JSON holds a number not measured (tests/test_stage_metrics.py checks with complete=True
        # that the full pipeline's committed summaries hold every path)
        yield ".".join(name + parts), None
        return
    if not isinstance(node, Mapping):
        raise ValueError(f"headline metric {path}: {'.'.join(name)} is {node!r}, not a table of values")
    for key in (node if head == "*" else [head]):
        yield from _pick(node[key], rest, name + [key], path, complete)


def headline(stage: str, summary: Any, *, complete: bool = False) -> dict[str, float | None]:
    """The flat ``{name: number}`` of ``stage``'s headline paths in ``summary``: null where the
    summary lacks a path (a reduced scene; with ``complete``, ValueError), ValueError naming the path
    where it holds something else than a number or null."""
    data = _as_json(summary)
    return {name: value for path in HEADLINES[stage] for name, value in _pick(data, path.split("/"), [], path, complete)}


def keyed(rows: Iterable[Mapping[str, Any]], key: str) -> dict[str, Mapping[str, Any]]:
    """Table rows by their value of ``key`` (``{"rho0=10.0": row}``), so a headline names a row by
    what it is rather than by its position."""
    return {f"{key}={row[key]}": row for row in rows}


def path(figures_dir: str | os.PathLike[str], stage: str) -> Path:
    """Where ``stage`` writes its headline numbers (dvc.yaml names the same path under ``metrics:``)."""
    return Path(figures_dir) / FOLDER / f"{stage}.json"


def write(out: Any, figures_dir: str | os.PathLike[str], stage: str, summary: Any) -> Path:
    """Stage ``stage``'s headline of ``summary`` through the stage's :class:`Outputs` ``out``
    (written and registered with its other outputs, only if the stage succeeds)."""
    return out.json(path(figures_dir, stage), headline(stage, summary))
