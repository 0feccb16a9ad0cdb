"""Provenance of an output, in two parts: what the inputs determine, and what varies run to run.

:func:`record` is what outputs store (HDF5 attributes, the catalogue index): the stage, its config
without the keys that only say *where* outputs go, the seed, the SHA-256 of every input file the
config names, and the versions of kinwave and of the tools the numbers depend on. The same config,
seed, code and data give the same record, in any folder, on any machine with the same environment
(the pinned one of ``requirements.lock``), so the outputs' bytes do not change from run to run.

:func:`run_facts` is what varies: the time, the host, the repository's commit and whether sources
had uncommitted changes. It goes only to the untracked run record of the stage wrapper
(``.kinwave/runs/``), which the catalogue reads back and shows beside an entry.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from kinwave import __version__

# What the pipeline itself rewrites while it runs: not sources, so not counted as uncommitted changes.
_OUTPUTS = (":(exclude)dvc.lock", ":(exclude)paper_figures")

# Config keys that say where outputs go or how a run reports progress, not what it computes (the
# same list conf/base/hydra.yaml keeps out of a job's directory name), at any depth of the config;
# a key ending in ``_dir`` is an output folder too.
NOT_STORED = frozenset({"out_dir", "figures_dir", "timings_file", "progress"})

# The tools whose versions can change a number (or how a file is written), recorded in every entry.
TOOLS = ("numpy", "numba", "scipy", "h5py", "pandas", "dvc")


def stored_key(key: str) -> bool:
    """Whether a config key belongs in the stored config (output folders and progress do not)."""
    return key not in NOT_STORED and not key.endswith("_dir")


def stored_config(config: dict[str, Any], root: str | Path = ".") -> tuple[dict[str, Any], dict[str, str]]:
    """``(config, inputs)``: the config without its output locations, and the SHA-256 of each file
    it names, keyed by the dotted config key.

    A string value naming an existing file is an input: it is kept relative to ``root`` when it lies
    inside it (so that two clones store the same text) and its content hash goes into ``inputs``.
    """
    root_p = Path(root).resolve()
    inputs: dict[str, str] = {}

    def walk(node: Any, prefix: str) -> Any:
        if isinstance(node, dict):
            return {k: walk(v, f"{prefix}{k}.") for k, v in node.items() if stored_key(str(k))}
        if isinstance(node, list):
            return [walk(v, f"{prefix}{i}.") for i, v in enumerate(node)]
        if isinstance(node, str) and node and _is_file(root_p, node):
            path = (root_p / node).resolve()
            inputs[prefix[:-1]] = sha256_of(path)
            try:
                return path.relative_to(root_p).as_posix()
            except ValueError:
                return node
        return node

    return walk(config, ""), inputs


def _is_file(root: Path, value: str) -> bool:
    try:
        return (root / value).is_file()
    except (OSError, ValueError):  # a string too long or with a NUL is not a path
        return False


def sha256_of(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def environment() -> dict[str, str]:
    """The versions of Python and of :data:`TOOLS` in this environment ("absent" if not installed)."""
    versions = {"python": platform.python_version()}
    for tool in TOOLS:
        try:
            versions[tool] = metadata.version(tool)
        except metadata.PackageNotFoundError:
            versions[tool] = "absent"
    return versions


def record(config: dict[str, Any], seed: int | None, stage: str, root: str | Path = ".") -> dict[str, Any]:
    """Everything the inputs determine about where an output came from (see the module docstring)."""
    conf, inputs = stored_config(config, root)
    return {
        "stage": stage,
        "config": conf,
        "seed": seed,
        "inputs": inputs,
        "kinwave_version": __version__,
        "environment": environment(),
    }


def git_commit(root: str | Path = ".") -> dict[str, Any]:
    """The commit of the work tree at ``root`` and whether tracked sources (everything but the
    pipeline's own outputs, ``dvc.lock`` and ``paper_figures/``) differ from it."""
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", ".", *_OUTPUTS],
            cwd=root, capture_output=True, text=True, check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return {"commit": "unknown", "dirty": None}
    return {"commit": sha, "dirty": bool(dirty)}


def now_utc() -> str:
    """The current time, ISO 8601 in UTC, to the second."""
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


def run_facts(root: str | Path = ".") -> dict[str, Any]:
    """What varies from run to run (for the untracked run record only): time, host, commit."""
    return {"finished": now_utc(), "host": platform.node(), "git": git_commit(root)}


def to_hdf5_attrs(h5obj: Any, rec: dict[str, Any]) -> None:
    """Store a :func:`record` as attributes of an open HDF5 file or group.

    ``stage``, ``seed`` (-1 for none) and ``kinwave_version`` as they are; ``config`` and ``inputs``
    as JSON strings with sorted keys. Nothing that varies from run to run, and not the tool
    versions either: they are in the file's catalogue entry, so that a large data file keeps its
    bytes (and its DVC hash) on a machine whose Python differs by a patch release.
    """
    h5obj.attrs["stage"] = rec["stage"]
    h5obj.attrs["config"] = json.dumps(rec["config"], sort_keys=True)
    h5obj.attrs["seed"] = -1 if rec["seed"] is None else int(rec["seed"])
    h5obj.attrs["kinwave_version"] = rec["kinwave_version"]
    if "inputs" in rec:
        h5obj.attrs["inputs"] = json.dumps(rec["inputs"], sort_keys=True)
