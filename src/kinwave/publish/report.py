"""The replication report: the paper's numbers beside ours, read from the stages' outputs.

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
"""

from __future__ import annotations

import base64
import csv
import html
import json
import math
import os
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


def format_pm(value: float | None, error: float | None) -> str:
    """``value ± error`` with the error to two significant digits and the value to match."""
    if value is None:
        return "—"
    if error is None or error == 0.0 or not math.isfinite(error):
        return f"{value:.4g}"
    digits = max(0, 1 - int(math.floor(math.log10(abs(error)))))
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def _paper_cell(row: Row) -> str:
    if row.paper_value is None:
        return "(no value)"
    if row.paper_error is None and row.paper_precision is not None:
        return f"{float(row.paper_value):g} (\u00b1{row.paper_precision:g}: {row.paper_tolerance})"
    if row.paper_error is None:
        return f"{float(row.paper_value):.4g}" + (f" ({row.paper_tolerance})" if row.paper_tolerance else
                                                  " (no error stated)")
    return format_pm(float(row.paper_value), row.paper_error)


def table(rows: list[Row]) -> tuple[list[str], list[list[str]]]:
    """The report's table: header and one list of cells per row (shared by Markdown and HTML)."""
    header = ["quantity", "paper (quote, where)", "ours", "verdict", "config and catalogue id", "note"]
    body = []
    for r in rows:
        ours = format_pm(r.value, r.error) + (f" ({r.error_kind})" if r.error is not None else "")
        if r.fit_quality is not None:
            ours += f"; fit \u03c7\u00b2/dof = {r.fit_quality:.3g}"
        paper = f"{_paper_cell(r)}: “{r.paper_quote}” ({r.paper_where})"
        prov = f"{r.config}; id {r.catalog_id}" if r.catalog_id else r.source
        body.append([r.quantity, paper, ours, r.verdict, prov, r.note])
    return header, body


def section(path: Path) -> str:
    """A generated section file (Markdown written by a stage) for inclusion in the report: its
    headings one level down, so that its title sits under the report's; a missing file says so."""
    if not path.is_file():
        return f"## {path.name}\n\nMissing ({path.name} not produced (run its stage)).\n"
    return re.sub(r"^(#+) ", r"#\1 ", path.read_text(), flags=re.MULTILINE)


def _figure_md(f: Figure, out_dir: Path) -> list[str]:
    lines = [f"### {f.name}", "", f"Paper: {f.paper}", ""]
    if f.present:
        lines += [f"![{f.name}]({_relative(f.path, out_dir)})", "",
                  f"Ours: `{_relative(f.path, out_dir)}`, catalogue id {f.catalog_id or '(none)'}."]
    else:
        lines.append(f"Ours: missing ({f.path.name} not produced (run its stage)).")
    return lines + [""]


def markdown(title: str, intro: str, rows: list[Row], figures: list[Figure], out_dir: Path,
             sections: list[str] = (), summary: str = "") -> str:
    """The report: the summary (with the headline figures), the intro and the table, the generated
    sections, the other figures."""
    header, body = table(rows)
    esc = [[c.replace("|", "\\|") for c in cells] for cells in body]
    lines = [f"# {title}", ""]
    if summary:
        lines += [summary.rstrip("\n"), ""]
        for f in figures:
            if f.headline:
                lines += _figure_md(f, out_dir)
    lines += ["## The paper's numbers beside ours", "", intro, "", "| " + " | ".join(header) + " |",
              "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(cells) + " |" for cells in esc]
    for text in sections:
        lines += ["", text.rstrip("\n")]
    lines += ["", "## Figures", ""]
    for f in figures:
        if not f.headline:
            lines += _figure_md(f, out_dir)
    return "\n".join(lines)


def _figure_html(f: Figure) -> list[str]:
    e = html.escape
    parts = [f"<h3>{e(f.name)}</h3>", f"<p>Paper: {e(f.paper)}</p>"]
    if f.present:
        data = base64.b64encode(f.path.read_bytes()).decode()
        parts += [f"<img alt='{e(f.name)}' src='data:image/png;base64,{data}'>",
                  f"<p>Ours: {e(f.path.name)}, catalogue id {e(f.catalog_id or '(none)')}.</p>"]
    else:
        parts.append(f"<p>Ours: missing ({e(f.path.name)} not produced (run its stage)).</p>")
    return parts


def html_page(title: str, intro: str, rows: list[Row], figures: list[Figure],
              summary: tuple[str, dict[str, list[str]]] | None = None) -> str:
    """The same content as :func:`markdown` but the generated sections, as one self-contained page
    (figures inline, base64); ``summary``: the tally and the sentences by head."""
    header, body = table(rows)
    e = html.escape
    parts = [
        "<!DOCTYPE html>", "<html><head><meta charset='utf-8'>", f"<title>{e(title)}</title>",
        "<style>body{font-family:sans-serif;max-width:78em;margin:2em auto;padding:0 1em}"
        "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:.3em .5em;vertical-align:top}"
        "th{background:#eee}img{max-width:100%}.differs{color:#a00}.agrees{color:#060}</style>",
        "</head><body>", f"<h1>{e(title)}</h1>",
    ]
    if summary is not None:
        count, said = summary
        parts += ["<h2>Summary</h2>", f"<p>{e(count)}</p>"]
        for head, items in said.items():
            parts += [f"<p><b>{e(head.capitalize())}.</b></p>", "<ul>"] + [f"<li>{e(t)}</li>" for t in items] + ["</ul>"]
        for f in figures:
            if f.headline:
                parts += _figure_html(f)
    parts += ["<h2>The paper's numbers beside ours</h2>", f"<p>{e(intro)}</p>", "<table>",
              "<tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr>"]
    for cells in body:
        cls = cells[3].split(" ")[0].rstrip(",")
        parts.append("<tr>" + "".join(
            f"<td class='{e(cls)}'>{e(c)}</td>" if i == 3 else f"<td>{e(c)}</td>" for i, c in enumerate(cells)) + "</tr>")
    parts += ["</table>", "<h2>Figures</h2>"]
    for f in figures:
        if not f.headline:
            parts += _figure_html(f)
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _relative(path: Path, base: Path) -> str:
    """``path`` relative to the directory ``base`` (the report's own), for links that move with it."""
    return os.path.relpath(path.resolve(), base.resolve())


def metric_name(spec: dict[str, Any]) -> str:
    """A row's name in the metrics file: the source's stem and the key path of its value, the CSV
    row it selects and the scale it is divided by (``wave_velocity.U[rho0=22.5]``,
    ``interfaces.m0/model.w``), so that it says where the number comes from."""
    name = f"{Path(spec['source']).stem}.{spec['value']}"
    where = spec.get("where") or {}
    if where:
        name += "[" + ",".join(f"{k}={v}" for k, v in where.items()) + "]"
    if spec.get("divide_by"):
        name += f"/{spec['divide_by']}"
    return name


def metrics(specs: list[dict[str, Any]], rows: list[dict[str, Any]]) -> dict[str, float | None]:
    """The report as one flat dict for ``dvc metrics``: for every declared row (``specs``, as in
    conf/report.yaml) our value, its error (``_err``) and its distance from the paper in combined
    errors (``_z``), read from the report's rows (REPORT.json ``rows``, matched by quantity)."""
    by_quantity = {r["quantity"]: r for r in rows}
    out: dict[str, float | None] = {}
    for spec in specs:
        if spec["quantity"] not in by_quantity:
            raise KeyError(f"the report has no row {spec['quantity']!r}: run the report stage first")
        row, name = by_quantity[spec["quantity"]], metric_name(spec)
        if name in out:
            raise ValueError(f"two report rows have the metric name {name!r}")
        out.update({name: row["value"], f"{name}_err": row["error"], f"{name}_z": row["z"]})
    return out


def key_metrics(entries: list[dict[str, Any]], root: Path) -> dict[str, float]:
    """Numbers that are not report rows but belong in the metrics file: each entry names a JSON
    ``source``, the key paths of a ``value``, its ``error`` and a ``reference`` (e.g. a closed form)
    to compare it with; gives the value, ``_err``, ``_reference`` and the signed ``_z`` =
    (value - reference) / error."""
    out: dict[str, float] = {}
    for entry in entries:
        data = json.loads((root / entry["source"]).read_text())
        name = f"{Path(entry['source']).stem}.{entry['value']}"
        value, error = float(lookup(data, entry["value"])), float(lookup(data, entry["error"]))
        reference = float(lookup(data, entry["reference"]))
        if not error > 0.0:
            raise ValueError(f"{entry['source']}: {entry['error']} = {error}, must be > 0 to weigh {name}")
        out.update({name: value, f"{name}_err": error, f"{name}_reference": reference,
                    f"{name}_z": (value - reference) / error})
    return out
