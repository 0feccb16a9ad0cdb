"""The replication report as a page: the table of :class:`kinwave.publish.report.Row` (shared by
Markdown and HTML), the generated sections, the figures beside the paper's captions, as Markdown
(REPORT.md) and as one self-contained HTML page (REPORT.html, figures inline)."""

from __future__ import annotations

import base64
import html
import math
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from kinwave.publish.report import Figure, Row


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
