"""Static checks of dvc.yaml against the code and configs its stages run (nothing is run or imported).

A stage's output is stale when something it ran changed and DVC did not notice: a module its stage
script imports (directly or through other modules), or a config file Hydra composes for it. These
functions list what a stage runs and which of it its declared ``deps`` do not cover; the tests in
tests/test_dvc_deps.py assert the lists are empty for the real dvc.yaml and not for broken copies.
"""

from __future__ import annotations

import ast
import re
import shlex
from pathlib import Path
from typing import Any

import yaml

import kinwave_imports

ROOT = kinwave_imports.ROOT


def load_stages(root: Path = ROOT) -> dict[str, dict[str, Any]]:
    """The stages of ``root/dvc.yaml`` as written (a matrix stage once, its ``${item...}`` unresolved)."""
    return yaml.safe_load((root / "dvc.yaml").read_text())["stages"]


def _command(stage: dict[str, Any]) -> list[str]:
    return shlex.split(" ".join(str(stage["cmd"]).split()))


def stage_script(stage: dict[str, Any], root: Path = ROOT) -> Path:
    """The Python file a stage's command runs: ``python path.py ...`` or ``python -m module ...``."""
    argv = _command(stage)
    if len(argv) < 2 or Path(argv[0]).name not in ("python", "python3"):
        raise ValueError(f"stage command {stage['cmd']!r} does not start with `python`")
    if argv[1] == "-m":
        found = kinwave_imports.module_file(argv[2], root / "src")
        if found is None:
            raise ValueError(f"stage command runs module {argv[2]!r}, which is not under src/")
        return found
    return root / argv[1]


def config_name(stage: dict[str, Any], script: Path) -> str | None:
    """The Hydra config a stage composes: ``--config-name`` in its command, else the one the script
    names (``@stage("name")``, ``@stage("name", "config")``, ``hydra.main(config_name=...)``)."""
    argv = _command(stage)
    if "--config-name" in argv:
        return argv[argv.index("--config-name") + 1]
    for node in ast.walk(ast.parse(script.read_text())):
        if not isinstance(node, ast.Call):
            continue
        func = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
        keywords = {k.arg: k.value for k in node.keywords}
        if func == "main" and isinstance(keywords.get("config_name"), ast.Constant):
            return keywords["config_name"].value  # type: ignore[union-attr]
        if func == "stage" and node.args and isinstance(node.args[0], ast.Constant):
            second = keywords.get("config_name") or (node.args[1] if len(node.args) > 1 else None)
            return second.value if isinstance(second, ast.Constant) and second.value else node.args[0].value
    return None


def config_files(name: str, conf: Path) -> set[Path]:
    """``conf/<name>.yaml`` and every config file its ``defaults:`` list composes, transitively
    (``base/hydra``, ``md_sweep@md``, ``analysis/fields@fields``, ``{group: option}``)."""
    seen: set[Path] = set()
    todo = [conf / f"{name}.yaml"]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        if not path.is_file():
            raise FileNotFoundError(f"config {path} (composed by {name}) does not exist")
        seen.add(path)
        for entry in (yaml.safe_load(path.read_text()) or {}).get("defaults", []):
            if isinstance(entry, dict):
                (group, option), = entry.items()
                if option is None:
                    continue
                target = f"{group.split('@')[0].replace('optional ', '').replace('override ', '')}/{option}"
            else:
                target = str(entry).replace("optional ", "").split("@")[0]
                if target == "_self_":
                    continue
            # an entry of a group's file is relative to that group (Hydra's rule), unless absolute
            group_dir = path.parent.relative_to(conf)
            target = target[1:] if target.startswith("/") else (group_dir / target).as_posix()
            candidate = conf / f"{target}.yaml"
            if candidate.is_file() or not target.startswith("hydra/"):  # hydra/...: or a plugin's own
                todo.append(candidate)
    return seen


def runs(stage: dict[str, Any], root: Path = ROOT) -> set[Path]:
    """Every file whose change can change the stage's outputs by what it runs: the stage script,
    the source files of every kinwave module it loads, and every config file it composes."""
    script = stage_script(stage, root)
    src = root / "src"
    files = {script}
    files |= {kinwave_imports.module_file(m, src) for m in kinwave_imports.closure(script, src)}  # type: ignore[misc]
    name = config_name(stage, script)
    if name is not None:
        files |= config_files(name, root / "conf")
    return files


def uncovered(stage: dict[str, Any], root: Path = ROOT) -> list[str]:
    """What a stage runs that none of its declared deps (a file, or a folder holding it) covers."""
    deps = [(root / d).resolve() for d in stage.get("deps", [])]
    missing = []
    for file in sorted(runs(stage, root)):
        f = file.resolve()
        if not any(f == d or d in f.parents for d in deps):
            missing.append(str(file.relative_to(root)))
    return missing


def _lookup(data: Any, dotted: str) -> bool:
    for part in dotted.split("."):
        if not isinstance(data, dict) or part not in data:
            return False
        data = data[part]
    return True


def missing_params(stage: dict[str, Any], root: Path = ROOT) -> list[str]:
    """Declared ``params`` whose file or key does not exist (DVC would refuse the stage)."""
    missing = []
    for entry in stage.get("params", []):
        items = entry.items() if isinstance(entry, dict) else [("params.yaml", [entry])]
        for file, keys in items:
            path = root / file
            if not path.is_file():
                missing.append(f"{file} (no such file)")
                continue
            data = yaml.safe_load(path.read_text()) or {}
            missing += [f"{file}:{k}" for k in keys or [] if not _lookup(data, k)]
    return missing


def _paths(entries: list[Any]) -> list[str]:
    return [e if isinstance(e, str) else next(iter(e)) for e in entries or []]


def produced_by(stages: dict[str, dict[str, Any]]) -> dict[str, str]:
    """Each declared output path (``outs``, ``metrics``, ``plots``) -> the stage that writes it."""
    return {p: name for name, s in stages.items()
            for p in _paths(s.get("outs", [])) + _paths(s.get("metrics", [])) + _paths(s.get("plots", []))}


def _matrix_free(path: str) -> str:
    """A path with each ``${item...}`` replaced by a wildcard-free marker, to compare across a matrix."""
    return re.sub(r"\$\{item\.[^}]+\}", "*", path)


def order_problems(stages: dict[str, dict[str, Any]]) -> list[str]:
    """Stages listed before a stage whose output they read (dvc.yaml should read in data-flow order)."""
    position = {name: i for i, name in enumerate(stages)}
    outputs = {_matrix_free(p): n for p, n in produced_by(stages).items()}
    problems = []
    for name, s in stages.items():
        for dep in _paths(s.get("deps", [])):
            dep_m = _matrix_free(dep)
            for out, producer in outputs.items():
                inside = dep_m == out or dep_m.startswith(out.rstrip("/") + "/") or out.startswith(dep_m.rstrip("/") + "/")
                if inside and producer != name and position[producer] > position[name]:
                    problems.append(f"{name} reads {dep}, written by the later stage {producer}")
    return problems


def _strings(node: Any) -> list[str]:
    if isinstance(node, dict):
        return [s for v in node.values() for s in _strings(v)]
    if isinstance(node, list):
        return [s for v in node for s in _strings(v)]
    return [node] if isinstance(node, str) else []


def _within(path: str, other: str) -> bool:
    """``path`` is ``other``, lies inside it, or holds it (a folder or a glob's stem)."""
    a, b = path.rstrip("/"), other.rstrip("/")
    return a == b or a.startswith(b + "/") or b.startswith(a + "/")


def data_inputs(stage: dict[str, Any], root: Path = ROOT) -> set[str]:
    """Paths the stage is told to read: every ``key=value`` of its command and every string of the
    config files it composes, cut before a ``${`` or a glob (``data/md/sweep/rho0=${rho0}/...``
    -> ``data/md/sweep/rho0=``, trimmed to its folder)."""
    script = stage_script(stage, root)
    values = [a.split("=", 1)[1] for a in _command(stage)[2:] if "=" in a]
    name = config_name(stage, script)
    for file in config_files(name, root / "conf") if name else ():
        values += _strings(yaml.safe_load(file.read_text()) or {})
    out = set()
    for v in values:
        cut = re.split(r"\$\{|\*", v)[0]
        cut = cut if cut == v else cut.rsplit("/", 1)[0]
        if "/" in cut and not cut.startswith(("/", ".")) and not any(ch.isspace() for ch in cut):
            out.add(cut)
    return out


def unread_data(name: str, stages: dict[str, dict[str, Any]], root: Path = ROOT) -> list[str]:
    """Data a stage reads that another stage writes, but that none of its deps covers: DVC would
    not rerun it when that data changes."""
    stage = stages[name]
    own = [_matrix_free(p) for p, n in produced_by(stages).items() if n == name]
    others = [_matrix_free(p) for p, n in produced_by(stages).items() if n != name]
    deps = [_matrix_free(d) for d in _paths(stage.get("deps", []))]
    missing = []
    for path in sorted(data_inputs(stage, root)):
        if any(_within(path, o) for o in own) and not any(_within(path, o) for o in others):
            continue  # its own output folder
        if any(_within(path, o) for o in others) and not any(
                path == d or path.startswith(d.rstrip("/") + "/") or d.startswith(path.rstrip("/") + "/")
                for d in deps):
            missing.append(path)
    return missing
