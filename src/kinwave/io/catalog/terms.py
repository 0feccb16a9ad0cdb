"""The query language: conditions ``KEY OP VALUE`` on dotted keys, and how values compare."""

from __future__ import annotations

import math
import re
from typing import Any

from kinwave.io.catalog.errors import CatalogError

_TERM = re.compile(r"^\s*([^\s<>=!]+)\s*(<=|>=|==|!=|=|<|>|\s+in\s+)\s*(.*?)\s*$")
OPERATORS = ("=", "==", "!=", "<", "<=", ">", ">=", "in")


def value_of(text: str) -> Any:
    """A query value: a number, true/false, null, or the text itself."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("null", "none"):
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_term(term: str) -> tuple[str, str, Any]:
    """``'n0>1000'`` -> ``('n0', '>', 1000)``; ``'seed in 0,1,2'`` -> ``('seed', 'in', [0, 1, 2])``."""
    m = _TERM.match(term)
    if not m or not m.group(3):
        raise CatalogError(f"cannot read the condition {term!r}: write KEY OP VALUE with OP one of "
                           f"{' '.join(OPERATORS)} (e.g. 'n0>1000', 'seed in 0,1,2', stage=interfaces)")
    key, op, text = m.group(1), m.group(2).strip(), m.group(3)
    if op == "in":
        items = text.strip("[]() ").split(",")
        return key, op, [value_of(t.strip()) for t in items if t.strip()]
    if op in ("<", "<=", ">", ">=") and not _is_number(value_of(text)):
        raise CatalogError(f"condition {term!r}: {op} needs a number, got {text!r}")
    return key, "=" if op == "==" else op, value_of(text)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def compare(have: Any, op: str, want: Any) -> bool:
    """Whether ``have OP want``; numbers compare as numbers, anything else as text."""
    if op == "in":
        return any(compare(have, "=", w) for w in want)
    if _is_number(have) and _is_number(want):
        if isinstance(have, float) and math.isnan(have):
            return False
        a, b = float(have), float(want)
        return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]
    if op == "=":
        return have == want or (have is not None and want is not None and str(have) == str(want))
    if op == "!=":
        return not compare(have, "=", want)
    return False  # an order comparison with a value that is not a number


def flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    """Scalars of a nested dict under dotted keys (lists and empty dicts are left out)."""
    out: dict[str, Any] = {}
    if isinstance(node, dict):
        for k, v in node.items():
            out.update(flatten(v, f"{prefix}{k}."))
    elif not isinstance(node, list) and prefix:
        out[prefix[:-1]] = node
    return out


def scalar(v: Any) -> Any:
    """A DataFrame cell as a plain Python value (numpy scalars, pandas NA as None)."""
    if hasattr(v, "item"):
        v = v.item()
    try:
        import pandas as pd

        if pd.isna(v):
            return None
    except (TypeError, ValueError):
        pass
    return v
