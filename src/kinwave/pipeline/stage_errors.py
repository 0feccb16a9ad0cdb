"""The error policy of a stage run: what ends it with one line (and which exit code), what keeps
its traceback, and how kinwave's own warnings are shown.

A stage that fails on its input or its surroundings (a ValueError such as a config value out of
range, one of kinwave's own errors, an OSError such as a full disk, a locked output folder) ends
with exit code 2 and one line naming the error, no traceback (``KINWAVE_TRACEBACK=1`` shows it);
anything else is a bug and keeps its traceback (exit 1); Ctrl-C ends it with one line too (exit
130): where it stopped and, for a stage that keeps checkpoints, the command that resumes.
"""

from __future__ import annotations

import os
import shlex
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

from kinwave.io.kinwave_dir import OutputLockedError


def log(message: str) -> None:
    """One line of the wrapper's own on stderr, ``[kinwave] ...``."""
    print(f"[kinwave] {message}", file=sys.stderr, flush=True)


@contextmanager
def one_line_warnings(name: str) -> Iterator[None]:
    """Show each warning of kinwave's own (a coarse time step, a replaced catalogue file) as one
    line, as the failures are; any other warning as Python shows it."""
    original = warnings.showwarning

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int,
             file: TextIO | None = None, line: str | None = None) -> None:
        if category.__module__.startswith("kinwave."):
            log(f"stage {name}: warning: {message}")
        else:
            original(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = original


def reported(exc: BaseException) -> bool:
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


def exit_for(name: str, exc: BaseException) -> None:
    """End the run that ``exc`` stopped as the policy says (SystemExit 130 or 2, with its one
    line); return for a bug, which the caller re-raises with its traceback."""
    if os.environ.get("KINWAVE_TRACEBACK"):
        return
    if isinstance(exc, KeyboardInterrupt):
        log(interrupted_line(name, exc))
        raise SystemExit(130) from None
    if reported(exc):
        log(f"stage {name} failed: {type(exc).__name__}: {exc}")
        raise SystemExit(2) from None
