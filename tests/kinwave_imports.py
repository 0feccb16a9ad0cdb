"""Static import graph of the ``kinwave`` package (read with :mod:`ast`, nothing is imported).

Used by the tests of the package layering and of the pipeline's dependencies: which ``kinwave``
modules a file imports when it runs (imports under ``if TYPE_CHECKING:`` are type-only and do not
run), and the transitive closure of those imports from a stage script.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PACKAGE = "kinwave"


def module_file(name: str, src: Path = SRC) -> Path | None:
    """The source file of module ``name`` (a package's ``__init__.py``), or None if there is none."""
    base = src.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _runtime_nodes(tree: ast.AST) -> Iterable[ast.AST]:
    """Every node of ``tree`` except the bodies of ``if TYPE_CHECKING:`` blocks (their ``else`` runs)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend(node.orelse)
            continue
        stack.extend(ast.iter_child_nodes(node))


def _package_of(path: Path, src: Path) -> str | None:
    """The dotted package a module file belongs to (for relative imports), or None outside ``src``."""
    try:
        rel = path.resolve().relative_to(src.resolve())
    except ValueError:
        return None
    parts = list(rel.with_suffix("").parts)
    return ".".join(parts if parts[-1] == "__init__" and parts.pop() is not None else parts[:-1])


def imported_modules(path: Path, src: Path = SRC) -> set[str]:
    """The ``kinwave`` modules that running ``path`` imports directly: ``import kinwave.x``,
    ``from kinwave.x import y`` (``kinwave.x``, and ``kinwave.x.y`` when ``y`` is a module), relative
    imports, and every parent package each of them loads first."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = _package_of(path, src)
    found: set[str] = set()
    for node in _runtime_nodes(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if package is None:
                    continue
                base_parts = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(base_parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names if module_file(f"{base}.{a.name}", src))
    ours = {m for m in found if m == PACKAGE or m.startswith(PACKAGE + ".")}
    with_parents = set()
    for m in ours:
        parts = m.split(".")
        with_parents.update(".".join(parts[:i]) for i in range(1, len(parts) + 1))
    return {m for m in with_parents if module_file(m, src)}


def closure(path: Path, src: Path = SRC) -> set[str]:
    """Every ``kinwave`` module that running ``path`` loads, directly or through other modules."""
    seen: set[str] = set()
    todo = sorted(imported_modules(path, src))
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        file = module_file(name, src)
        assert file is not None
        todo.extend(sorted(imported_modules(file, src) - seen))
    return seen


def subpackage(name: str, src: Path = SRC) -> str | None:
    """The part of the package a module belongs to (``kinwave.md.engine`` -> ``md``), None for a
    top-level module (``kinwave``, ``kinwave.numba_cache``)."""
    parts = name.split(".")
    if len(parts) < 2:
        return None
    top = module_file(".".join(parts[:2]), src)
    return parts[1] if top is not None and top.name == "__init__.py" else None


def package_modules(src: Path = SRC) -> dict[str, Path]:
    """Every module of the package by dotted name."""
    out = {}
    for file in sorted((src / PACKAGE).rglob("*.py")):
        parts = list(file.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = file
    return out
