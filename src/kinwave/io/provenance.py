"""Provenance of an output: git commit, time, and the tool versions that made it."""

from __future__ import annotations

import datetime as _dt
import subprocess
from pathlib import Path
from typing import Any

from kinwave import __version__

# What the pipeline itself rewrites while it runs: not sources, so not counted as uncommitted changes.
_OUTPUTS = (":(exclude)dvc.lock", ":(exclude)paper_figures")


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


def record(config: dict[str, Any], seed: int | None, stage: str, root: str | Path = ".") -> dict[str, Any]:
    """Everything needed to say where an output came from."""
    return {
        "stage": stage,
        "config": config,
        "seed": seed,
        "git": git_commit(root),
        "created": now_utc(),
        "kinwave_version": __version__,
    }


def to_hdf5_attrs(h5obj: Any, rec: dict[str, Any]) -> None:
    """Store a provenance record as attributes of an open HDF5 file or group.

    Scalars are stored as they are; the resolved config as a JSON string under ``config``.
    """
    import json

    h5obj.attrs["stage"] = rec["stage"]
    h5obj.attrs["config"] = json.dumps(rec["config"], sort_keys=True)
    h5obj.attrs["seed"] = -1 if rec["seed"] is None else int(rec["seed"])
    h5obj.attrs["git_commit"] = rec["git"]["commit"]
    h5obj.attrs["git_dirty"] = str(rec["git"]["dirty"])
    h5obj.attrs["created"] = rec["created"]
    h5obj.attrs["kinwave_version"] = rec["kinwave_version"]
