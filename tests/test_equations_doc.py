"""docs/equations.md cannot go stale: every function and test it names exists."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = (ROOT / "docs" / "equations.md").read_text()


def test_every_named_function_exists() -> None:
    refs = re.findall(r"`(kinwave(?:\.\w+)+):(\w+)`", DOC)
    assert len(refs) > 20, "the table names the functions of every equation"
    missing = [f"{mod}:{name}" for mod, name in refs if not hasattr(importlib.import_module(mod), name)]
    assert not missing, f"docs/equations.md names functions that do not exist: {missing}"


def test_every_named_test_exists() -> None:
    refs = re.findall(r"`(test_\w+\.py)(?:::(\w+))?`", DOC)
    assert len(refs) > 20
    missing = []
    for file, name in refs:
        path = ROOT / "tests" / file
        if not path.is_file():
            missing.append(file)
            continue
        if name:
            defined = {n.name for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.FunctionDef)}
            if name not in defined:
                missing.append(f"{file}::{name}")
    assert not missing, f"docs/equations.md names tests that do not exist: {missing}"


def test_every_named_doc_exists() -> None:
    docs = set(re.findall(r"`(docs/[\w.]+\.md)`", DOC))
    assert docs and all((ROOT / d).is_file() for d in docs), sorted(d for d in docs if not (ROOT / d).is_file())
