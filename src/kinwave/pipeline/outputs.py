"""The outputs of one stage run: staged beside their final paths, renamed and registered at the end.

Every output is written to a temporary file beside its final path and renamed onto it only when
the stage function has returned, so a stage that fails leaves every earlier result as it was and no
half-written file behind. Before the first byte is written to a folder, the run holds its lock
(kinwave.io.kinwave_dir.folder_lock). After the renames, every output is registered in the
catalogue (kinwave.io.catalog), then what the stage asked for after its success is done.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from kinwave.io import catalog, kinwave_dir, safe_write
from kinwave.pipeline.stage_config import config_dict


class Outputs:
    """The outputs of one stage run: staged beside their final paths, renamed and registered at the end.

    Each writer returns the final path; the file appears there only when the stage has succeeded.
    """

    def __init__(self, stage: str, cfg: DictConfig, root: Path) -> None:
        self.stage = stage
        self.cfg = cfg
        self.root = root
        self._staged: list[tuple[Path, Path]] = []   # (temporary, final)
        self._locked: set[Path] = set()
        self._locks = ExitStack()
        self.run_values: dict[str, Any] = {}
        self._after: list[Callable[[], None]] = []
        self._folders: list[Path] = []

    def _lock(self, folder: Path) -> None:
        folder = folder.resolve()
        if folder not in self._locked:
            self._locks.enter_context(kinwave_dir.folder_lock(folder, self.root))
            self._locked.add(folder)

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
        """Let go of every folder lock this run holds."""
        self._locks.close()
        self._locked.clear()
