"""``--help`` of a stage, from the text of its config file: nothing composed, computed or imported."""

from __future__ import annotations

from pathlib import Path


def _own_text(text: str) -> str:
    """A config file's text without its ``defaults:`` list and Hydra package header."""
    lines, skipping = [], False
    for line in text.splitlines():
        if line.startswith("# @package"):
            continue
        if line.startswith("defaults:"):
            skipping = True
            continue
        if skipping and (line.startswith("  -") or line.startswith("- ")):
            continue
        skipping = False
        lines.append(line)
    return "\n".join(lines).strip("\n")


def stage_help(name: str, conf_dir: Path, config_name: str) -> str:
    """``--help`` of a stage: its own parameters with their meaning and units, as its config file
    states them (the comments), and those of the config groups it includes; Hydra's own options are
    under ``--hydra-help``. Reads text only: nothing is composed, computed or imported."""
    import yaml

    path = conf_dir / f"{config_name}.yaml"
    text = path.read_text()
    parts = [f"stage {name}: python stages/{name}.py [key=value ...]   (-m key=a,b ...: a Hydra sweep)",
             f"Hydra's own options: --hydra-help. The parameters, from conf/{config_name}.yaml:", "",
             _own_text(text)]
    for item in (yaml.safe_load(text) or {}).get("defaults", []):
        if not isinstance(item, str) or item == "_self_" or item.startswith(("base/", "hydra/")):
            continue
        group, _, package = item.partition("@")
        group_file = conf_dir / f"{group}.yaml"
        if group_file.is_file():
            parts += ["", f"{package or group.split('/')[-1]}: (conf/{group}.yaml)",
                      "\n".join("  " + line for line in _own_text(group_file.read_text()).splitlines())]
    return "\n".join(parts) + "\n"
