"""References between config values that DVC leaves alone: ``ref:<dotted.path>``.

A stage config names a number it takes from elsewhere, the paper's (conf/paper.yaml) or the sweep's
(conf/sweep.yaml), as a plain string, e.g. ``dt: ref:paper.md.dt.value`` or ``rho0: ref:sweep.rho0.1``,
not as an OmegaConf interpolation. The reason is ``dvc exp run -S 'conf/<stage>.yaml:key=value'``:
DVC loads the one file it edits, resolves every interpolation in it and writes the values back, so
an interpolation to another file makes it fail and one within the file is lost. A ``ref:`` string is
a plain value to DVC, and ``-S key=2000`` simply replaces it. Inside a longer string (a caption, a
report row's title) a reference is written ``{ref:<dotted.path>}`` and replaced by the value's text.

:func:`resolve` replaces each reference by the value it names, looked up from the nearest enclosing
node that holds the path's first key (so ``md_run.yaml`` composed as the node ``md`` of another
stage's config finds its own ``md.paper``); path parts that are integers index lists. A reference
to a reference is followed; a cycle or a missing path is an error that names the key and the path.
"""

from __future__ import annotations

import re
from typing import Any

PREFIX = "ref:"
EMBEDDED = re.compile(r"\{ref:([\w.-]+)\}")


class ConfigRefError(ValueError):
    """A ``ref:`` that names nothing, or a cycle of references."""

    def __str__(self) -> str:
        return str(self.args[0])


def _step(node: Any, part: str) -> Any:
    if isinstance(node, dict) and part in node:
        return node[part]
    if isinstance(node, list) and part.lstrip("-").isdigit() and -len(node) <= int(part) < len(node):
        return node[int(part)]
    raise KeyError(part)


def _lookup(chain: list[Any], path: str, where: str,
            slot: tuple[int, str] | None) -> tuple[Any, list[Any], tuple[int, str]]:
    """The value ``path`` names from the nearest enclosing node of ``chain`` that holds its first
    key (skipping the referring ``slot`` itself), with the chain and slot of that value."""
    parts = path.split(".")
    for depth in range(len(chain) - 1, -1, -1):
        node = chain[depth]
        if slot == (id(node), parts[0]):
            continue  # ``rho0: ref:rho0`` in a nested node names the enclosing rho0, not itself
        try:
            value = _step(node, parts[0])
        except KeyError:
            continue
        target_chain, container = chain[:depth + 1], node
        try:
            for part in parts[1:]:
                target_chain, container = target_chain + [value], value
                value = _step(value, part)
        except KeyError as exc:
            raise ConfigRefError(f"config key {where}: ref:{path} names nothing ('{exc.args[0]}' is missing)") from None
        return value, target_chain, (id(container), parts[-1])
    raise ConfigRefError(f"config key {where}: ref:{path} names nothing (no enclosing node holds '{parts[0]}')")


def resolve(config: dict[str, Any]) -> dict[str, Any]:
    """``config`` (plain containers) with every ``ref:`` string replaced by the value it names."""

    def walk(node: Any, chain: list[Any], where: str, seen: tuple[tuple[int, str], ...],
             slot: tuple[int, str] | None = None) -> Any:
        if isinstance(node, str) and node.startswith(PREFIX):
            path = node[len(PREFIX):].strip()
            value, target_chain, target = _lookup(chain, path, where, slot)
            if target in seen or target == slot:
                raise ConfigRefError(f"config key {where}: ref:{path} refers to itself")
            return walk(value, target_chain, where, seen + ((slot,) if slot else ()), target)
        if isinstance(node, str) and "{" + PREFIX in node:
            return EMBEDDED.sub(lambda m: str(walk(PREFIX + m.group(1), chain, where, seen, slot)), node)
        if isinstance(node, dict):
            return {k: walk(v, chain + [node], f"{where}.{k}" if where else str(k), seen, (id(node), k))
                    for k, v in node.items()}
        if isinstance(node, list):
            return [walk(v, chain + [node], f"{where}[{i}]", seen, (id(node), str(i))) for i, v in enumerate(node)]
        return node

    return walk(config, [], "", ())
