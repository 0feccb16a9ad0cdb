"""Checks of config values, run before a stage touches any file or allocates any large array.

Each check reads one dotted key of a (resolved, plain-dict) config and raises :class:`ConfigError`
naming the key, the value it has and the values it may have: strings, NaN, infinities and booleans
where numbers belong, numbers out of range, intervals that are not whole multiples of another.
:func:`fits_in_memory` and :func:`fits_on_disk` compare an estimate of what a run needs with what
the machine has, before anything is allocated or written.
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np



class ConfigError(ValueError):
    """A config value a stage cannot use; the message names the key, the value and the allowed range."""


class ResourceError(ValueError):
    """A run would need more memory or disk than there is; the message says how much of each."""


def lookup(conf: Mapping[str, Any], key: str) -> Any:
    """The value at dotted ``key`` (``"tube.width"``); ConfigError if the config lacks it."""
    node: Any = conf
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise ConfigError(f"config key '{key}' is missing")
        node = node[part]
    return node


def _shown(value: Any) -> str:
    return f"{value!r} ({type(value).__name__})"


# The largest seed: a seed is stored as a 64-bit signed integer (an HDF5 attribute of every
# output's provenance), and numpy's generators take any non-negative one.
SEED_MAX = 2**63 - 1


def bound(x: float) -> str:
    """A bound of an interval as a message shows it: an integer whole, a float with %g."""
    return str(x) if isinstance(x, int) else f"{x:g}"


def _interval(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    left = "(" if lo_open or lo is None else "["
    right = ")" if hi_open or hi is None else "]"
    return f"{left}{'-inf' if lo is None else bound(lo)}, {'inf' if hi is None else bound(hi)}{right}"


def number(conf: Mapping[str, Any], key: str, *, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, hi_open: bool = False) -> float:
    """A finite real number (not a bool, not a string) in the interval given by ``lo``/``hi``
    (``*_open``: the bound itself excluded)."""
    value = lookup(conf, key)
    allowed = f"a finite number in {_interval(lo, hi, lo_open, hi_open)}"
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(f"config key '{key}' = {_shown(value)}: must be {allowed}")
    x = float(value)
    if not math.isfinite(x) or (lo is not None and (x < lo or (lo_open and x == lo))) \
            or (hi is not None and (x > hi or (hi_open and x == hi))):
        raise ConfigError(f"config key '{key}' = {value!r}: must be {allowed}")
    return x


def integer(conf: Mapping[str, Any], key: str, *, lo: int | None = None, hi: int | None = None) -> int:
    """A whole number (an int, not a bool, nor a float such as 1.5 or 2.0) in [lo, hi]."""
    value = lookup(conf, key)
    allowed = f"an integer in {_interval(lo, hi, False, False)}"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ConfigError(f"config key '{key}' = {_shown(value)}: must be {allowed}")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ConfigError(f"config key '{key}' = {value!r}: must be {allowed}")
    return int(value)


def boolean(conf: Mapping[str, Any], key: str) -> bool:
    """true or false (not 0/1, not a string)."""
    value = lookup(conf, key)
    if not isinstance(value, bool):
        raise ConfigError(f"config key '{key}' = {_shown(value)}: must be true or false")
    return value


def choice(conf: Mapping[str, Any], key: str, options: Sequence[str]) -> str:
    """One of ``options``."""
    value = lookup(conf, key)
    if not isinstance(value, str) or value not in options:
        raise ConfigError(f"config key '{key}' = {_shown(value)}: must be one of {', '.join(options)}")
    return value


def text(conf: Mapping[str, Any], key: str) -> str:
    """A non-empty string (a path, a name)."""
    value = lookup(conf, key)
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(f"config key '{key}' = {_shown(value)}: must be a non-empty string")
    return value


def whole_multiple(conf: Mapping[str, Any], key: str, base: float, base_name: str, *,
                   at_least: int = 1, rtol: float = 1e-9) -> int:
    """``key``'s value as a whole number >= ``at_least`` of ``base`` (named ``base_name``), to ``rtol``
    relative (round-off in decimal configs such as 5e-3 / 5e-5 is ~1e-16)."""
    x = number(conf, key, lo=0.0, lo_open=True)
    n = int(round(x / base))
    if abs(n * base - x) > rtol * x:
        raise ConfigError(f"config key '{key}' = {x:g} s: must be a whole multiple of {base_name} = "
                          f"{base:g} s (nearest: {max(n, 1) * base:g} s)")
    if n < at_least:
        raise ConfigError(f"config key '{key}' = {x:g} s: must be at least {at_least} x {base_name} = "
                          f"{at_least * base:g} s")
    return n


def _gb(n: float) -> str:
    return f"{n / 1e9:.3g} GB" if n < 1e12 else f"{n / 1e12:.3g} TB"


def available_memory() -> int:
    """Bytes this process may still allocate: MemAvailable of /proc/meminfo, or the cgroup's
    remaining limit when that is smaller (a container)."""
    have = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                have = int(line.split()[1]) * 1024
    except OSError:
        pass
    for limit_file, usage_file in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                                   ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                    "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            limit = Path(limit_file).read_text().strip()
            usage = int(Path(usage_file).read_text().strip())
        except (OSError, ValueError):
            continue
        if limit.isdigit():
            left = int(limit) - usage
            have = left if have is None else min(have, left)
    if have is None:
        have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")
    return max(int(have), 0)


def fits_in_memory(what: str, need: float, have: int | None = None) -> None:
    """ResourceError if ``need`` bytes (``what`` says for what) exceed the memory available."""
    have = available_memory() if have is None else have
    if need > have:
        raise ResourceError(f"{what}: needs about {_gb(need)} of memory; {_gb(have)} is available")


def free_disk(path: str | os.PathLike[str]) -> int:
    """Free bytes on the file system that holds ``path`` (or its nearest existing parent)."""
    p = Path(path).resolve()
    while not p.exists():
        p = p.parent
    return shutil.disk_usage(p).free


def fits_on_disk(what: str, need: float, path: str | os.PathLike[str]) -> None:
    """ResourceError if ``need`` bytes (``what`` says for what) exceed the free space at ``path``."""
    have = free_disk(path)
    if need > have:
        raise ResourceError(f"{what}: needs about {_gb(need)} of disk at {path}; {_gb(have)} is free")
