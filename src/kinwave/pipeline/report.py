"""The replication report: the paper's numbers beside ours, read from the stages' outputs.

Each row of the report is declared in ``conf/report.yaml``: which output file holds our value
(JSON: a dotted key path; CSV: a column of the row selected by ``where``), which key holds its
error, the paper's value and error as the paper states them (with the quote and where in the
paper), and a one-line note on any difference. Nothing is typed in: a row whose source is missing
is reported as missing, and a source that no longer matches its catalogue entry is not used.

The verdict compares ours with the paper's value in units of the combined standard error,
``z = |ours - paper| / sqrt(err_ours^2 + err_paper^2)``: "agrees" when ``z <= sigma``. Where the
paper states a value without an error bar but only to a few digits ("about 15", "M(t) ~ 2W"), the
row may give ``paper_precision``: half a unit of the last digit the paper quotes, i.e. the
half-width of the interval the quoted number stands for. It then takes the place of the paper's
error in the verdict (a uniform rounding interval of half-width h has s.d. h/sqrt(3); using h itself
is the lenient reading, and the table says that it was used).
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


@dataclass(frozen=True)
class Figure:
    """One of our figures beside the paper's caption."""

    name: str
    path: Path
    paper: str
    catalog_id: str
    present: bool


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


def build_row(spec: dict[str, Any], root: Path, sigma: float) -> Row:
    """Fill one declared row from its source file (see the module docstring)."""
    base = Row(quantity=spec["quantity"], paper_value=spec.get("paper_value"),
               paper_error=spec.get("paper_error"), paper_quote=spec.get("paper_quote", ""),
               paper_precision=spec.get("paper_precision"),
               paper_where=spec.get("paper_where", ""), error_kind=spec.get("error_kind", "standard error"),
               source=spec["source"])
    source = root / spec["source"]
    if not source.is_file():
        return replace(base, verdict="missing", note=f"{spec['source']} not produced yet")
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
    except (KeyError, TypeError, ValueError) as exc:
        return replace(base, verdict="missing", note=f"{spec['source']}: {exc}", catalog_id=cat_id, config=config)
    z, text = (None, "no paper value") if base.paper_value is None else verdict(
        value, error, float(base.paper_value),
        base.paper_error if base.paper_error is not None else base.paper_precision, sigma)
    note = spec.get("note", "") if text.startswith("differs") or base.paper_value is None else ""
    return replace(base, value=value, error=error, z=z, verdict=text, note=note,
                    catalog_id=cat_id, config=config)


def build_figure(spec: dict[str, Any], root: Path) -> Figure:
    path = root / spec["file"]
    entry = catalog.entry_for(path, root)
    cat_id = entry["id"] if entry else ""
    return Figure(spec["name"], path, spec.get("paper", ""), cat_id, path.is_file())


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
        return f"\u2248 {float(row.paper_value):g} (quoted to \u00b1{row.paper_precision:g})"
    return format_pm(float(row.paper_value), row.paper_error)


def table(rows: list[Row]) -> tuple[list[str], list[list[str]]]:
    """The report's table: header and one list of cells per row (shared by Markdown and HTML)."""
    header = ["quantity", "paper (quote, where)", "ours", "verdict", "config and catalogue id", "note"]
    body = []
    for r in rows:
        ours = format_pm(r.value, r.error) + (f" ({r.error_kind})" if r.error is not None else "")
        paper = f"{_paper_cell(r)}: “{r.paper_quote}” ({r.paper_where})"
        prov = f"{r.config}; id {r.catalog_id}" if r.catalog_id else r.source
        body.append([r.quantity, paper, ours, r.verdict, prov, r.note])
    return header, body


def section(path: Path) -> str:
    """A generated section file (Markdown written by a stage) for inclusion in the report: its
    headings one level down, so that its title sits under the report's; a missing file says so."""
    if not path.is_file():
        return f"## {path.name}\n\nMissing ({path.name} not produced yet).\n"
    return re.sub(r"^(#+) ", r"#\1 ", path.read_text(), flags=re.MULTILINE)


def markdown(title: str, intro: str, rows: list[Row], figures: list[Figure], out_dir: Path,
             sections: list[str] = ()) -> str:
    header, body = table(rows)
    esc = [[c.replace("|", "\\|") for c in cells] for cells in body]
    lines = [f"# {title}", "", intro, "", "| " + " | ".join(header) + " |",
             "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(cells) + " |" for cells in esc]
    for text in sections:
        lines += ["", text.rstrip("\n")]
    lines += ["", "## Figures", ""]
    for f in figures:
        lines.append(f"### {f.name}")
        lines.append("")
        lines.append(f"Paper: {f.paper}")
        lines.append("")
        if f.present:
            lines.append(f"![{f.name}]({_relative(f.path, out_dir)})")
            lines.append("")
            lines.append(f"Ours: `{_relative(f.path, out_dir)}`, catalogue id {f.catalog_id or '(none)'}.")
        else:
            lines.append(f"Ours: missing ({f.path.name} not produced yet).")
        lines.append("")
    return "\n".join(lines)


def html_page(title: str, intro: str, rows: list[Row], figures: list[Figure]) -> str:
    """The same content as :func:`markdown`, as one self-contained page (figures inline, base64)."""
    header, body = table(rows)
    e = html.escape
    parts = [
        "<!DOCTYPE html>", "<html><head><meta charset='utf-8'>", f"<title>{e(title)}</title>",
        "<style>body{font-family:sans-serif;max-width:78em;margin:2em auto;padding:0 1em}"
        "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:.3em .5em;vertical-align:top}"
        "th{background:#eee}img{max-width:100%}.differs{color:#a00}.agrees{color:#060}</style>",
        "</head><body>", f"<h1>{e(title)}</h1>", f"<p>{e(intro)}</p>", "<table>",
        "<tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr>",
    ]
    for cells in body:
        cls = cells[3].split(" ")[0]
        parts.append("<tr>" + "".join(
            f"<td class='{e(cls)}'>{e(c)}</td>" if i == 3 else f"<td>{e(c)}</td>" for i, c in enumerate(cells)) + "</tr>")
    parts += ["</table>", "<h2>Figures</h2>"]
    for f in figures:
        parts += [f"<h3>{e(f.name)}</h3>", f"<p>Paper: {e(f.paper)}</p>"]
        if f.present:
            data = base64.b64encode(f.path.read_bytes()).decode()
            parts += [f"<img alt='{e(f.name)}' src='data:image/png;base64,{data}'>",
                      f"<p>Ours: {e(f.path.name)}, catalogue id {e(f.catalog_id or '(none)')}.</p>"]
        else:
            parts.append(f"<p>Ours: missing ({e(f.path.name)} not produced yet).</p>")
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
