"""The one wrapper every Hydra stage in ``stages/`` runs under: config, outputs, timing, registration.

A stage is a function of its resolved config and an :class:`Outputs` collector::

    @stage_wrapper.stage("flux_density")
    def main(cfg: DictConfig, out: Outputs) -> None:
        curve = ...                                   # one library call
        out.json(Path(cfg.figures_dir) / "flux_density.json", curve)
        out.figure(Path(cfg.figures_dir) / "fig2_flux_density.png", md_figures.fig2(curve))

What the wrapper guarantees, so that no stage has to:

- every output is written to a temporary file beside its final path and renamed onto it only when
  the stage function has returned: a stage that fails leaves every earlier result as it was and no
  half-written file behind;
- before the first byte is written to a folder, the run holds a lock on it (a second run on the
  same output folder stops at once, naming the folder and the holder);
- after the renames, every output is registered in the catalogue (:mod:`kinwave.io.catalog`), and
  then what the stage asked to be done after its success is done (:meth:`Outputs.on_success`, e.g.
  removing the checkpoints of a finished run);
- a stage that fails on its input or its surroundings (a ValueError such as a config value out of
  range, one of kinwave's own errors, an OSError such as a full disk) ends with exit code 2 and
  one line naming the error, no traceback (``KINWAVE_TRACEBACK=1`` shows it); anything else is
  a bug and keeps its traceback;
- the stage's wall time and the run's provenance that varies from run to run (time, host, commit)
  go to an untracked record under ``.kinwave/`` (:func:`run_record_path`), never into the outputs.

Importing this module registers the OmegaConf resolver ``kw_run_name`` used in ``conf/`` to give
every Hydra job (and every multirun job) its own output directory:
``out_dir: data/runs/<stage>/${kw_run_name:${hydra:job.override_dirname}}``.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import json
import os
import re
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

from omegaconf import DictConfig, OmegaConf

from kinwave.io import catalog, provenance, safe_write

RECORD_DIR = ".kinwave"


def run_name(override_dirname: str) -> str:
    """A directory name for one Hydra job: its overrides, or ``default`` when there are none."""
    name = re.sub(r"[^A-Za-z0-9_.,=+-]", "_", override_dirname or "")
    return name or "default"


if not OmegaConf.has_resolver("kw_run_name"):
    OmegaConf.register_new_resolver("kw_run_name", run_name)


def config_dict(cfg: DictConfig) -> dict[str, Any]:
    """The fully resolved config of a stage as a plain dict (what goes into the catalogue)."""
    return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]


def project_root() -> Path:
    """The directory stages run from: the repository root (Hydra is configured not to chdir)."""
    return Path(os.getcwd())


def provenance_record(cfg: DictConfig, *, stage: str, seed: int | None) -> dict[str, Any]:
    """The provenance record an HDF5 output stores as attributes."""
    return provenance.record(config_dict(cfg), seed, stage, project_root())


def register_all(paths: list[str | Path], *, stage: str, cfg: DictConfig, seed: int | None) -> list[dict[str, Any]]:
    """Register every finished output of a stage in the catalogue (stages not yet on :func:`stage`)."""
    conf = config_dict(cfg)
    return [catalog.register(p, stage=stage, config=conf, seed=seed, root=project_root()) for p in paths]


def run_record_path(stage: str, root: Path | None = None) -> Path:
    """The untracked record of a stage's last run: ``.kinwave/runs/<stage>.json``."""
    return (root or project_root()) / RECORD_DIR / "runs" / f"{stage}.json"


class OutputLockedError(RuntimeError):
    """Another run holds the lock on an output folder."""


@contextmanager
def folder_lock(folder: Path, root: Path) -> Iterator[None]:
    """Hold an exclusive, non-blocking lock on ``folder`` (a lock file under ``.kinwave/locks``, so
    that nothing is added to the folder itself, which DVC may track)."""
    key = hashlib.sha256(str(folder.resolve()).encode()).hexdigest()[:16]
    lock_path = root / RECORD_DIR / "locks" / f"{key}.lock"
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    fh: TextIO = lock_path.open("a+")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            raise OutputLockedError(f"output folder {folder} is being written by {holder}; wait for it to "
                                    f"finish or stop it (lock file {lock_path})") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} ({' '.join(sys.argv[:1])})")
        fh.flush()
        yield
    finally:
        fh.close()


class Outputs:
    """The outputs of one stage run: staged beside their final paths, renamed and registered at the end.

    Each writer returns the final path; the file appears there only when the stage has succeeded.
    """

    def __init__(self, stage: str, cfg: DictConfig, root: Path) -> None:
        self.stage = stage
        self.cfg = cfg
        self.root = root
        self._staged: list[tuple[Path, Path]] = []   # (temporary, final)
        self._locks: dict[Path, Any] = {}
        self._after: list[Callable[[], None]] = []

    def _lock(self, folder: Path) -> None:
        folder = folder.resolve()
        if folder not in self._locks:
            ctx = folder_lock(folder, self.root)
            ctx.__enter__()
            self._locks[folder] = ctx

    def path(self, final: str | os.PathLike[str]) -> Path:
        """A temporary path to write ``final``'s content to (a library writer's target)."""
        final_p = Path(final)
        if any(f == final_p for _, f in self._staged):
            raise ValueError(f"stage {self.stage} writes {final_p} twice")
        final_p.parent.mkdir(parents=True, exist_ok=True)
        self._lock(final_p.parent)
        for stale in final_p.parent.glob(f".{final_p.name}.tmp-*"):  # left by a killed run: we hold the lock
            stale.unlink()
        tmp = final_p.with_name(f".{final_p.name}.tmp-{os.getpid()}{final_p.suffix}")
        self._staged.append((tmp, final_p))
        return tmp

    def json(self, final: str | os.PathLike[str], obj: Any) -> Path:
        """``obj`` as indented JSON (NaN written as null)."""
        safe_write.write_json(self.path(final), obj)
        return Path(final)

    def text(self, final: str | os.PathLike[str], text: str) -> Path:
        """A text file (a Markdown table, a CSV)."""
        safe_write.write_text(self.path(final), text)
        return Path(final)

    def figure(self, final: str | os.PathLike[str], fig: Any, dpi: int = 150) -> Path:
        """A matplotlib Figure as PNG at ``dpi`` (and closed)."""
        safe_write.save_figure(fig, self.path(final), dpi=dpi)
        return Path(final)

    def on_success(self, fn: Callable[[], None]) -> None:
        """Call ``fn`` once every output is renamed and registered (never if the stage fails)."""
        self._after.append(fn)

    def commit(self) -> list[Path]:
        """Rename every staged file onto its final path, then register them all in the catalogue."""
        for tmp, final in self._staged:
            if not tmp.is_file():
                raise RuntimeError(f"stage {self.stage}: nothing was written for {final}")
        for tmp, final in self._staged:
            os.replace(tmp, final)
        finals = [final for _, final in self._staged]
        conf = config_dict(self.cfg)
        seed = self.cfg.get("seed")
        for final in finals:
            catalog.register(final, stage=self.stage, config=conf, seed=seed, root=self.root)
        for fn in self._after:
            fn()
        return finals

    def discard(self) -> None:
        """Remove every staged file (the stage failed): the final paths keep what they held."""
        for tmp, _ in self._staged:
            tmp.unlink(missing_ok=True)

    def release(self) -> None:
        for ctx in self._locks.values():
            ctx.__exit__(None, None, None)
        self._locks.clear()


def _log(message: str) -> None:
    print(f"[kinwave] {message}", file=sys.stderr, flush=True)


def _reported(exc: BaseException) -> bool:
    """Whether ``exc`` is a failure of the input or the surroundings, reported without traceback."""
    if isinstance(exc, (ValueError, OSError, OutputLockedError)):
        return True
    return isinstance(exc, RuntimeError) and type(exc).__module__.startswith("kinwave.")


def run_stage(name: str, fn: Callable[[DictConfig, Outputs], None], cfg: DictConfig) -> list[Path]:
    """Run one stage function under the guarantees of this module (used by :func:`stage`)."""
    root = project_root()
    out = Outputs(name, cfg, root)
    start, clock = provenance.now_utc(), time.perf_counter()
    _log(f"stage {name}: started")
    try:
        fn(cfg, out)
        finals = out.commit()
    except BaseException as exc:
        out.discard()
        if _reported(exc) and not os.environ.get("KINWAVE_TRACEBACK"):
            _log(f"stage {name} failed: {type(exc).__name__}: {exc}")
            raise SystemExit(2) from None
        raise
    finally:
        out.release()
    wall = time.perf_counter() - clock
    record = {"stage": name, "started": start, "wall_s": round(wall, 3), "host": os.uname().nodename,
              "git": provenance.git_commit(root), "argv": sys.argv[1:],
              "outputs": [str(p) for p in finals]}
    record_path = run_record_path(name, root)
    record_path.parent.mkdir(parents=True, exist_ok=True)
    safe_write.write_text(record_path, json.dumps(record, indent=2) + "\n")
    _log(f"stage {name}: done in {wall:.1f} s, {len(finals)} outputs")
    return finals


def stage(name: str, config_name: str | None = None) -> Callable[[Callable[[DictConfig, Outputs], None]],
                                                                 Callable[[], None]]:
    """Make ``fn(cfg, out)`` a Hydra app reading ``conf/<config_name>.yaml`` (default: ``name``)
    from the repository of the stage script, run under :func:`run_stage`."""

    def decorate(fn: Callable[[DictConfig, Outputs], None]) -> Callable[[], None]:
        import hydra

        conf_dir = Path(sys.modules[fn.__module__].__file__).resolve().parents[1] / "conf"  # type: ignore[arg-type]

        def task(cfg: DictConfig) -> None:
            run_stage(name, fn, cfg)

        # Hydra names the job (hydra.job.name, the .hydra_runs/ folder) after the task's module.
        task.__module__ = f"stages.{name}"
        main = hydra.main(config_path=str(conf_dir), config_name=config_name or name, version_base="1.3")(task)
        return functools.wraps(fn)(main)

    return decorate
