"""The one wrapper every Hydra stage in ``stages/`` runs under: config, outputs, timing, registration.

A stage is a function of its resolved config and an :class:`Outputs` collector::

    @stage_wrapper.stage("flux_density")
    def main(cfg: DictConfig, out: Outputs) -> None:
        curve = ...                                   # one library call
        out.json(Path(cfg.figures_dir) / "flux_density.json", curve)
        out.figure(Path(cfg.figures_dir) / "fig2_flux_density.png", md_figures.fig2(curve))

A stage script imports the library inside ``main`` (only the wrapper at its top), so that
``--help``, which prints the stage's parameters from its config file, answers at once.

What the wrapper guarantees, so that no stage has to:

- the resolved config is checked against the typed schema of its config file
  (:mod:`kinwave.pipeline.schemas`) before the stage function runs and before any file is touched:
  a string or NaN where a number belongs, a key the stage does not have, stops it naming the key;
  so does an output folder (``out_dir``, ``figures_dir``) it cannot write in;
- every output is written to a temporary file beside its final path and renamed onto it only when
  the stage function has returned: a stage that fails leaves every earlier result as it was and no
  half-written file behind (under ``dvc repro`` and ``dvc exp run`` too, for the outputs git tracks:
  dvc.yaml declares them ``persist: true``, so DVC does not delete them before the command; a folder
  DVC keeps in place is declared with :meth:`Outputs.folder`, which holds only the last run's files);
- before the first byte is written to a folder, the run holds a lock on it (a second run on the
  same output folder stops at once, naming the folder and the holder);
- after the renames, every output is registered in the catalogue (:mod:`kinwave.io.catalog`: one
  index per stage and output folder, holding only what config, seed, code and data determine);
- then what the stage asked to be done after its success is done (:meth:`Outputs.on_success`, e.g.
  removing the checkpoints of a finished run);
- a stage that fails on its input or its surroundings (a ValueError such as a config value out of
  range, one of kinwave's own errors, an OSError such as a full disk) ends with exit code 2 and
  one line naming the error, no traceback (``KINWAVE_TRACEBACK=1`` shows it); so does a command
  line Hydra cannot compose (an unknown key, an override it cannot parse), with Hydra's message;
  anything else is a bug and keeps its traceback (exit 1); Ctrl-C ends it with one line too (exit
  130): where it stopped and, for a stage that keeps checkpoints, what is kept and the command that
  resumes;
- the stage's wall time and the run's provenance that varies from run to run (time, host, commit)
  go to an untracked record under ``.kinwave/`` (:func:`write_run_record`), never into the outputs.

Importing this module registers the OmegaConf resolvers used in ``conf/``: ``kw_run_name`` gives
every Hydra job (and every multirun job) its own output directory
(``out_dir: data/runs/<stage>/${kw_run_name:${hydra:job.override_dirname}}``), ``kw_path_key`` names
a job's untracked side files, ``kw_csv`` turns a grid of conf/sweep.yaml into a Hydra sweep.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import json
import os
import re
import shlex
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

from omegaconf import DictConfig, OmegaConf

from kinwave.io import catalog, config_schema, provenance, safe_write
from kinwave.pipeline import config_refs, schemas

RECORD_DIR = ".kinwave"


def run_name(override_dirname: str) -> str:
    """A directory name for one Hydra job: its overrides, or ``default`` when there are none."""
    name = re.sub(r"[^A-Za-z0-9_.,=+-]", "_", override_dirname or "")
    return name or "default"


def sweep_values(values: Any) -> str:
    """A list of a config (``[10.0, 15.0]``) as the values of a Hydra sweep override (``10.0,15.0``):
    the grids of conf/sweep.yaml in ``hydra.sweeper.params``."""
    return ",".join(str(v) for v in values)


def path_key(path: str) -> str:
    """16 hex digits naming a folder by its path (for untracked side files of a job, whatever its length)."""
    return hashlib.sha256(str(path).encode()).hexdigest()[:16]


if not OmegaConf.has_resolver("kw_run_name"):
    OmegaConf.register_new_resolver("kw_run_name", run_name)
if not OmegaConf.has_resolver("kw_path_key"):
    OmegaConf.register_new_resolver("kw_path_key", path_key)
if not OmegaConf.has_resolver("kw_csv"):
    OmegaConf.register_new_resolver("kw_csv", sweep_values)


def config_dict(cfg: DictConfig) -> dict[str, Any]:
    """The fully resolved config of a stage as a plain dict, its ``ref:`` values replaced by what
    they name (kinwave.pipeline.config_refs): what the stage function and the catalogue see."""
    return config_refs.resolve(OmegaConf.to_container(cfg, resolve=True))  # type: ignore[arg-type]


def project_root() -> Path:
    """The directory stages run from: the repository root (Hydra is configured not to chdir)."""
    return Path(os.getcwd())


def provenance_record(cfg: DictConfig, *, stage: str, seed: int | None) -> dict[str, Any]:
    """The provenance record an HDF5 output stores as attributes."""
    return provenance.record(config_dict(cfg), seed, stage, project_root())


def run_record_path(stage: str, root: Path | None = None) -> Path:
    """The untracked record of a stage's last run: ``.kinwave/runs/<stage>.json``."""
    return (root or project_root()) / RECORD_DIR / "runs" / f"{stage}.json"


def write_run_record(stage: str, root: Path, entries: list[dict[str, Any]], *, started: str | None = None,
                     wall_s: float | None = None, measured: dict[str, Any] | None = None) -> Path:
    """Write what varies from run to run (time, host, commit, wall time, command line) beside the
    outputs it made, never into them: ``.kinwave/runs/<stage>.json`` holds the stage's last run and
    ``.kinwave/runs/<stage>/<hash of its output paths>.json`` the last run of each output set (one
    per job of a sweep), which the catalogue joins to its entries by path and SHA-256. ``measured``
    holds the stage's own run-dependent values (timings, :meth:`Outputs.measured`)."""
    outputs = [{"path": e["path"], "sha256": e["sha256"], "id": e["id"]} for e in entries]
    record = {"stage": stage, "started": started, **provenance.run_facts(root),
              "wall_s": None if wall_s is None else round(wall_s, 3), "argv": sys.argv[1:],
              "measured": safe_write.nan_to_none(measured or {}), "outputs": outputs}
    text = json.dumps(record, indent=2) + "\n"
    key = hashlib.sha256("\0".join(sorted(o["path"] for o in outputs)).encode()).hexdigest()[:16]
    latest = run_record_path(stage, root)
    for path in (latest.with_suffix("") / f"{key}.json", latest):
        path.parent.mkdir(parents=True, exist_ok=True)
        safe_write.write_text(path, text)
    return latest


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
        self.run_values: dict[str, Any] = {}
        self._after: list[Callable[[], None]] = []
        self._folders: list[Path] = []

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

    def measured(self, key: str, value: Any) -> None:
        """Keep a value that varies from run to run (a timing, a speed) out of the outputs: it goes
        to the untracked run record, and ``catalog.search`` shows it as column ``run.<key>``."""
        self.run_values[key] = value

    def json(self, final: str | os.PathLike[str], obj: Any) -> Path:
        """``obj`` as indented JSON (NaN written as null)."""
        safe_write.write_json(self.path(final), obj)
        return Path(final)

    def text(self, final: str | os.PathLike[str], text: str) -> Path:
        """A text file (a Markdown table, a CSV)."""
        safe_write.write_text(self.path(final), text)
        return Path(final)

    def figure(self, final: str | os.PathLike[str], fig: Any, dpi: int = 150,
               formats: tuple[str, ...] = ()) -> Path:
        """A matplotlib Figure as PNG at ``dpi`` (and closed), and beside it in each vector format of
        ``formats`` (e.g. ``("pdf",)``: ``final`` with that suffix; no creation date, so the same
        figure gives the same bytes)."""
        for fmt in formats:
            fig.savefig(self.path(Path(final).with_suffix(f".{fmt}")), format=fmt,
                        metadata={"CreationDate": None} if fmt == "pdf" else None)
        safe_write.save_figure(fig, self.path(final), dpi=dpi)
        return Path(final)

    def folder(self, final: str | os.PathLike[str]) -> Path:
        """Declare ``final`` a folder that holds this run's outputs and nothing else (one DVC tracks
        whole and keeps in place between runs, ``persist: true``): at the commit, every file in it
        that this run did not write is removed, its catalogue index rewritten from scratch, so that
        what it holds never depends on an earlier run. Returns ``final``."""
        self._folders.append(Path(final))
        return Path(final)

    def on_success(self, fn: Callable[[], None]) -> None:
        """Call ``fn`` once every output is renamed and registered (never if the stage fails)."""
        self._after.append(fn)

    def commit(self) -> list[dict[str, Any]]:
        """Rename every staged file onto its final path, then register them all in the catalogue
        (one index per output folder); returns their catalogue entries."""
        for tmp, final in self._staged:
            if not tmp.is_file():
                raise RuntimeError(f"stage {self.stage}: nothing was written for {final}")
        for tmp, final in self._staged:
            os.replace(tmp, final)
        written = {final.resolve() for _, final in self._staged}
        for folder in self._folders:
            for stale in folder.rglob("*"):
                if stale.is_file() and stale.resolve() not in written:
                    stale.unlink()
        entries = catalog.register_run([final for _, final in self._staged], stage=self.stage,
                                       config=config_dict(self.cfg), seed=self.cfg.get("seed"), root=self.root)
        for fn in self._after:
            fn()
        return entries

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


@contextmanager
def _one_line_warnings(name: str) -> Iterator[None]:
    """Show each warning of kinwave's own (a coarse time step, a replaced catalogue file) as one
    line, as the failures are; any other warning as Python shows it."""
    original = warnings.showwarning

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int,
             file: TextIO | None = None, line: str | None = None) -> None:
        if category.__module__.startswith("kinwave."):
            _log(f"stage {name}: warning: {message}")
        else:
            original(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = original


def _reported(exc: BaseException) -> bool:
    """Whether ``exc`` is a failure of the input or the surroundings, reported without traceback."""
    if isinstance(exc, (ValueError, OSError, OutputLockedError)):
        return True
    return isinstance(exc, RuntimeError) and type(exc).__module__.startswith("kinwave.")


def interrupted_line(name: str, exc: KeyboardInterrupt) -> str:
    """The one line of a stage stopped by Ctrl-C: where (the exception's message, if any) and, when
    a rerun resumes (``exc.resumable``), the command that does it: this process's own."""
    where = f" {exc}" if str(exc) else ""
    if not getattr(exc, "resumable", False):
        return f"stage {name} interrupted (Ctrl-C){where}; nothing was written"
    command = shlex.join(["python", *sys.argv])
    return f"stage {name} interrupted (Ctrl-C){where}; to resume, rerun: {command}"


def check_config(conf: dict[str, Any], config_name: str) -> None:
    """ConfigError unless the resolved ``conf`` is what the schema of ``conf/<config_name>.yaml``
    (kinwave.pipeline.schemas) describes; no check for a config this package has no schema of."""
    schema = schemas.schema_for(config_name)
    if schema is not None:
        config_schema.validate(conf, schema)


def run_stage(name: str, fn: Callable[[DictConfig, Outputs], None], cfg: DictConfig,
              config_name: str | None = None) -> list[Path]:
    """Run one stage function under the guarantees of this module (used by :func:`stage`): the
    config, composed from ``conf/<config_name>.yaml`` (default: ``name``), is resolved and checked
    against its schema before the function runs and before any file is touched."""
    root = project_root()
    out = Outputs(name, cfg, root)
    start, clock = provenance.now_utc(), time.perf_counter()
    _log(f"stage {name}: started")
    try:
        conf = config_dict(cfg)  # the ``ref:`` values resolved
        check_config(conf, config_name or name)
        for key in ("out_dir", "figures_dir"):
            if isinstance(conf.get(key), str):
                safe_write.check_writable(conf[key])
        cfg = out.cfg = OmegaConf.create(conf)
        with _one_line_warnings(name):
            fn(cfg, out)
        entries = out.commit()
    except BaseException as exc:
        out.discard()
        if isinstance(exc, KeyboardInterrupt) and not os.environ.get("KINWAVE_TRACEBACK"):
            _log(interrupted_line(name, exc))
            raise SystemExit(130) from None
        if _reported(exc) and not os.environ.get("KINWAVE_TRACEBACK"):
            _log(f"stage {name} failed: {type(exc).__name__}: {exc}")
            raise SystemExit(2) from None
        raise
    finally:
        out.release()
    wall = time.perf_counter() - clock
    write_run_record(name, root, entries, started=start, wall_s=wall, measured=out.run_values)
    _log(f"stage {name}: done in {wall:.1f} s, {len(entries)} outputs")
    return [root / e["path"] for e in entries]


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


def stage(name: str, config_name: str | None = None) -> Callable[[Callable[[DictConfig, Outputs], None]],
                                                                 Callable[[], None]]:
    """Make ``fn(cfg, out)`` a Hydra app reading ``conf/<config_name>.yaml`` (default: ``name``)
    from the repository of the stage script, run under :func:`run_stage`."""

    def decorate(fn: Callable[[DictConfig, Outputs], None]) -> Callable[[], None]:
        import hydra
        from hydra.core.hydra_config import HydraConfig

        conf_dir = Path(sys.modules[fn.__module__].__file__).resolve().parents[1] / "conf"  # type: ignore[arg-type]
        entered: list[bool] = []

        def task(cfg: DictConfig) -> None:
            entered.append(True)
            run_stage(name, fn, cfg, HydraConfig.get().job.config_name)  # --config-name may name another

        # Hydra names the job (hydra.job.name, the .hydra_runs/ folder) after the task's module.
        task.__module__ = f"stages.{name}"
        hydra_main = hydra.main(config_path=str(conf_dir), config_name=config_name or name, version_base="1.3")(task)

        @functools.wraps(fn)
        def main() -> None:
            if any(arg in ("--help", "-h") for arg in sys.argv[1:]):
                sys.stdout.write(stage_help(name, conf_dir, config_name or name))
                return
            try:
                hydra_main()
            except SystemExit as exc:
                # Hydra ends with 1 when it cannot compose the config (an unknown key, an override it
                # cannot parse), having printed why: that is bad input, the project's exit 2. Once
                # the stage has been entered, 1 is what Hydra makes of a bug (with its traceback).
                if exc.code == 1 and not entered:
                    raise SystemExit(2) from None
                raise

        return main

    return decorate
