"""The report's numbers as one flat file for ``dvc metrics`` (metrics.json): every declared row's
value, error and distance from the paper, and the numbers measured against a closed form of ours."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from kinwave.publish.report import lookup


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
