"""Progress of a long loop, readable on a terminal and in a log file alike.

On a terminal one line is redrawn in place (``\\r``) at most every ``tty_interval`` seconds; in a log
(stderr not a TTY: ``dvc repro``, a batch job) a new line is written every ``log_interval`` seconds,
so a log holds a line every few seconds, not ten redraws a second. The rate and the time left are
measured from the end of the first update on, so the first chunk of work, which pays for numba's
compilation or the loading of its cache, does not enter the estimate.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO


def _clock(seconds: float) -> str:
    seconds = max(0, int(round(seconds)))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:d}:{s:02d}"


class Progress:
    """Counts ``done`` out of ``total`` units of ``unit`` and reports them on ``stream``."""

    def __init__(self, total: int, *, label: str, unit: str = "step", stream: TextIO | None = None,
                 log_interval: float = 5.0, tty_interval: float = 0.5,
                 clock: Callable[[], float] | None = None) -> None:
        if total < 0:
            raise ValueError(f"total must be >= 0, got {total}")
        self.total, self.label, self.unit = total, label, unit
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = tty_interval if self.tty else log_interval
        self._now = clock or time.monotonic
        self.done = 0
        self._start = self._now()
        self._rate_from: tuple[float, int] | None = None   # (time, done) after the first update
        self._last_report = self._start

    def rate(self) -> float | None:
        """Units per second since the first update (None until a second update has come)."""
        if self._rate_from is None:
            return None
        t0, n0 = self._rate_from
        elapsed = self._now() - t0
        return (self.done - n0) / elapsed if elapsed > 0 and self.done > n0 else None

    def line(self, note: str = "") -> str:
        """The text of one report: label, done/total, percentage, rate, elapsed, time left."""
        pct = 100.0 * self.done / self.total if self.total else 100.0
        rate = self.rate()
        elapsed = self._now() - self._start
        parts = [f"{self.label}: {self.done}/{self.total} {self.unit}s ({pct:.0f} %)"]
        if note:
            parts.append(note)
        if rate:
            parts.append(f"{rate:.3g} {self.unit}s/s")
            parts.append(f"elapsed {_clock(elapsed)}, left {_clock((self.total - self.done) / rate)}")
        else:
            parts.append(f"elapsed {_clock(elapsed)}")
        return ", ".join(parts)

    def update(self, n: int, note: str = "") -> None:
        """``n`` more units are done; report if the interval has passed (or all are done)."""
        self.done += n
        now = self._now()
        if self._rate_from is None:
            self._rate_from = (now, self.done)
        if now - self._last_report >= self.interval or self.done >= self.total:
            self._write(self.line(note))
            self._last_report = now

    def _write(self, text: str) -> None:
        if self.tty:
            self.stream.write("\r" + text + "\x1b[K")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the terminal line (a log needs nothing more)."""
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


class Phases:
    """The wall time of each phase of a long computation, told as each one ends (a line on
    ``stream``, e.g. ``md_speed_vs_error: stability scan done in 12.3 s``) and kept in
    :attr:`seconds`; :meth:`start` announces a long phase before it begins."""

    def __init__(self, label: str, *, stream: TextIO | None = None,
                 clock: Callable[[], float] | None = None) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self._now = clock or time.perf_counter
        self._since = self._now()
        self.seconds: dict[str, float] = {}

    def start(self, what: str) -> None:
        """Say what is about to run (a phase that takes minutes)."""
        self.stream.write(f"{self.label}: {what}\n")
        self.stream.flush()

    def mark(self, phase: str) -> float:
        """``phase`` has ended: its seconds since the previous mark (or the start), told and kept."""
        now = self._now()
        self.seconds[phase] = round(now - self._since, 3)
        self._since = now
        self.stream.write(f"{self.label}: {phase} done in {self.seconds[phase]:.1f} s\n")
        self.stream.flush()
        return self.seconds[phase]
