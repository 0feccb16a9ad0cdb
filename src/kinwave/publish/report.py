"""The replication report's rows: the paper's numbers beside ours, read from the stages' outputs.

Each row of the report is declared in ``conf/report.yaml``: which output file holds our value
(JSON: a dotted key path; CSV: a column of the row selected by ``where``), which key holds its
error, the paper's value and error as the paper states them (with the quote and where in the
paper), and a one-line note on any difference. Nothing is typed in: a row whose source is missing
is reported as missing, and a source that no longer matches its catalogue entry is not used.

The verdict compares ours with the paper's value in units of the combined standard error,
``z = |ours - paper| / sqrt(err_ours^2 + err_paper^2)``: "agrees" when ``z <= sigma`` (the one
rule of conf/verdict.yaml). A verdict is given only where both sides have an error bar, or where
the row states the paper's tolerance and its reason (``paper_tolerance``: an exact closed form; a
single realisation, whose spread is that of one of our runs; ``paper_precision``, half a unit of the
last digit of a number printed without "about"). Otherwise the row shows both numbers and says
"no error stated". An agreement is "weak" where the paper's own error bar does not exclude zero
at the same threshold (|paper| <= sigma x err_paper): it does not even fix the sign. A value
outside the range the row's ``within`` names (e.g. a fit's extremum beyond the sampled
densities) gets no verdict: it is an extrapolation.

The report as a page is :mod:`kinwave.render.report_page`; its numbers for ``dvc metrics``,
:mod:`kinwave.publish.metrics`.
"""

from __future__ import annotations

import csv
import json
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from kinwave.io import catalog


@dataclass(frozen=True)
class Row:
    """One compared number: our value and error, the paper's, the verdict and provenance."""

    quantity: str
    paper_value: float | None
    paper_error: float | None
    paper_quote: str
    paper_precision: float | None
    paper_where: str
    value: float | None = None
    error: float | None = None
    error_kind: str = "standard error"
    z: float | None = None
    verdict: str = "missing"
    note: str = ""
    source: str = ""
    catalog_id: str = ""
    config: str = ""
    paper_tolerance: str = ""
    fit_quality: float | None = None


VERDICT_KINDS = ("agrees", "weak", "differs", "no error stated", "extrapolated", "missing")


def verdict_kind(text: str) -> str:
    """Which of :data:`VERDICT_KINDS` a verdict text is ("missing" for anything that gave no number)."""
    for kind in ("agrees, weak", "agrees", "differs", "no error stated", "no verdict: extrapolated"):
        if text.startswith(kind):
            return {"agrees, weak": "weak", "no verdict: extrapolated": "extrapolated"}.get(kind, kind)
    return "missing"


@dataclass(frozen=True)
class Figure:
    """One of our figures beside the paper's caption."""

    name: str
    path: Path
    paper: str
    catalog_id: str
    present: bool
    headline: bool = False


def lookup(obj: Any, dotted: str) -> Any:
    """The value at a dotted key path in nested dicts (``"n_at_0486.mean"``); a part ``[key=value]``
    selects the one element of a list of dicts whose ``key`` equals ``value`` (numerically where
    both are numbers): ``"U_table.p_max_free.[rho0=22.5].U"``.
    """
    node = obj
    for part in re.findall(r"\[[^\]]*\]|[^.\[\]]+", dotted):
        if part.startswith("[") and isinstance(node, list):
            key, _, wanted = part[1:-1].partition("=")
            hits = [e for e in node if isinstance(e, dict) and key in e and _same(e[key], wanted)]
            if len(hits) != 1:
                raise KeyError(f"no key {dotted!r} ({len(hits)} elements match {part})")
            node = hits[0]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            raise KeyError(f"no key {dotted!r} (missing {part!r})")
    return node


def _same(value: Any, wanted: str) -> bool:
    try:
        return float(value) == float(wanted)
    except (TypeError, ValueError):
        return str(value) == wanted


def _csv_row(path: Path, where: dict[str, Any]) -> dict[str, Any]:
    """The one CSV row whose columns equal ``where`` (numbers compared as numbers)."""
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))

    def matches(row: dict[str, str]) -> bool:
        for key, wanted in where.items():
            got = row.get(key)
            if got is None:
                return False
            try:
                if float(got) != float(wanted):
                    return False
            except ValueError:
                if got != str(wanted):
                    return False
        return True

    hits = [r for r in rows if matches(r)]
    if len(hits) != 1:
        raise KeyError(f"{len(hits)} rows of {path} match {where} (need exactly one)")
    return {k: _number(v) for k, v in hits[0].items()}


def _number(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


def verdict(value: float, error: float | None, paper: float, paper_error: float | None,
            sigma: float) -> tuple[float | None, str]:
    """``(z, text)``: the distance in combined errors (sigma) and "agrees"/"differs" by it."""
    combined = math.hypot(error or 0.0, paper_error or 0.0)
    diff = value - paper
    if combined == 0.0:
        return None, "agrees (exactly)" if diff == 0.0 else f"differs by {diff:+.4g} (no error to weigh it)"
    z = abs(diff) / combined
    word = "agrees" if z <= sigma else "differs"
    return z, f"{word} ({z:.1f} \u03c3)"


def _provenance(source: Path, root: Path, keys: list[str]) -> tuple[str, str, str | None]:
    """``(catalogue id, config summary, problem)`` of a source file from its catalogue entry."""
    entry = catalog.entry_for(source, root)
    if entry is None:
        return "", "", f"{source} has no catalogue entry"
    state = catalog.status(entry, root).state
    if state != "ok":
        return entry["id"], "", f"{source} {state} since catalogue entry {entry['id']} was registered"
    cfg = entry.get("config", {})
    parts = [f"stage {entry.get('stage', '?')}"]
    for key in keys:
        try:
            parts.append(f"{key}={lookup(cfg, key)}")
        except KeyError:
            parts.append(f"{key}=?")
    return entry["id"], ", ".join(parts), None


def _sampled_range(data: Any, within: dict[str, Any]) -> tuple[float, float]:
    """The smallest and largest of ``within["values"]`` whose ``within["counts"]`` reach
    ``within["min_count"]`` (a key path, or a number)."""
    values = [float(v) for v in lookup(data, within["values"])]
    counts = [float(c) for c in lookup(data, within["counts"])]
    least = within["min_count"]
    least = float(lookup(data, least)) if isinstance(least, str) else float(least)
    kept = [v for v, c in zip(values, counts) if c >= least]
    if not kept:
        raise ValueError(f"no {within['values']} with {within['counts']} >= {least}")
    return min(kept), max(kept)


def judge(value: float, error: float | None, paper: float, paper_error: float | None, tolerance: str,
          sigma: float) -> tuple[float | None, str]:
    """``(z, text)`` of one row by the rule of the module docstring: "no error stated" unless both
    sides have an error or the row states the paper's tolerance; "agrees, weak" where the paper's
    error bar does not exclude zero."""
    if paper_error is None and not tolerance:
        return None, "no error stated"
    z, text = verdict(value, error, paper, paper_error, sigma)
    if text.startswith("agrees") and z is not None and paper_error and abs(paper) <= sigma * paper_error:
        text = f"agrees, weak ({z:.1f} \u03c3; the paper's \u00b1{paper_error:g} does not exclude 0)"
    return z, text


def build_row(spec: dict[str, Any], root: Path, sigma: float) -> Row:
    """Fill one declared row from its source file (see the module docstring)."""
    precision = spec.get("paper_precision")
    tolerance = spec.get("paper_tolerance", "")
    if precision is not None and not tolerance:
        raise ValueError(f"row {spec['quantity']!r}: paper_precision needs paper_tolerance, the reason for it")
    base = Row(quantity=spec["quantity"], paper_value=spec.get("paper_value"),
               paper_error=spec.get("paper_error"), paper_quote=spec.get("paper_quote", ""),
               paper_precision=precision, paper_tolerance=tolerance,
               paper_where=spec.get("paper_where", ""), error_kind=spec.get("error_kind", "standard error"),
               source=spec["source"])
    source = root / spec["source"]
    if not source.is_file():
        return replace(base, verdict="missing", note=f"{spec['source']} not produced (run its stage)")
    cat_id, config, problem = _provenance(source, root, list(spec.get("config_keys", [])))
    if problem:
        return replace(base, verdict="not used", note=problem, catalog_id=cat_id)
    try:
        data = _csv_row(source, spec.get("where", {})) if source.suffix == ".csv" else json.loads(source.read_text())
        value = float(lookup(data, spec["value"]))
        error = float(lookup(data, spec["error"])) if spec.get("error") else None
        if spec.get("divide_by"):
            scale = float(lookup(data, spec["divide_by"]))
            value, error = value / scale, None if error is None else error / scale
        if spec.get("paper_value_key"):
            base = replace(base, paper_value=float(lookup(data, spec["paper_value_key"])),
                           paper_error=float(lookup(data, spec["paper_error_key"])))
        quality = float(lookup(data, spec["fit_quality"])) if spec.get("fit_quality") else None
        sampled = _sampled_range(data, spec["within"]) if spec.get("within") else None
    except (KeyError, TypeError, ValueError) as exc:
        return replace(base, verdict="missing", note=f"{spec['source']}: {exc}", catalog_id=cat_id, config=config)
    if sampled is not None and not sampled[0] <= value <= sampled[1]:
        z, text = None, (f"no verdict: extrapolated (the fit puts it at {value:.4g}, outside the sampled "
                         f"{sampled[0]:.4g}\u2013{sampled[1]:.4g})")
    elif base.paper_value is None:
        z, text = None, "no paper value"
    else:
        z, text = judge(value, error, float(base.paper_value),
                        base.paper_error if base.paper_error is not None else precision, tolerance, sigma)
    note = "" if text.startswith("agrees (") else spec.get("note", "")
    return replace(base, value=value, error=error, z=z, verdict=text, note=note, fit_quality=quality,
                   catalog_id=cat_id, config=config)


def build_figure(spec: dict[str, Any], root: Path) -> Figure:
    path = root / spec["file"]
    entry = catalog.entry_for(path, root)
    cat_id = entry["id"] if entry else ""
    return Figure(spec["name"], path, spec.get("paper", ""), cat_id, path.is_file(), bool(spec.get("headline")))
