"""kinwave: a reproducible replication of J. Lee & M. Leibig, "Density waves in granular
flow: a kinetic wave approach", J. Phys. I France 4, 507 (1994).

Units are CGS throughout, as in the paper. The parts of the paper are subpackages:
``md`` (Eqs. (1a)-(1b)), ``analysis`` (Figs. 1-2, Eq. (3)), ``continuum`` (Eqs. (4)-(7)),
``interfaces`` (Figs. 3-4), ``studies`` (what crosses them); ``render``, ``io`` and ``pipeline``
know no physics. ``docs/equations.md`` maps each equation to its function and test.

Importing kinwave pins the numerics of the process to one code path, the same on every x86-64 CPU
from x86-64-v2 on (docs/reproducibility.md), so that every output is the same bytes on any of them:
numpy's run-time SIMD dispatch off (its X86_V2 baseline code only), OpenBLAS's Nehalem kernels on
one thread, and glibc's libm without its FMA variants. numpy and OpenBLAS read their variables when
numpy loads, which this import precedes in every stage (no stage imports numpy before kinwave);
glibc reads its tunables when a process starts, so a script started without them (a stage run by
``dvc repro`` or by hand) is started again with them, before it has computed anything. Every
process it starts inherits them. ``KINWAVE_NUMERICS=host`` leaves the process as it is (the CPU's
fastest code paths, outputs that depend on the CPU): for speed measurements only.
"""

import os
import sys

__version__ = "0.1.0"

# numpy's dispatch targets above its baseline X86_V2 (numpy >= 2.4 names them by group; a group the
# CPU lacks is off anyway).
NUMPY_DISABLED = ("X86_V3", "X86_V4", "AVX512_ICL", "AVX512_SPR")
# The OpenBLAS kernels every x86-64-v2 CPU runs, on one thread (a threaded dot product sums its
# parts in an order set by the thread count).
OPENBLAS = {"OPENBLAS_CORETYPE": "Nehalem", "OPENBLAS_NUM_THREADS": "1"}
# glibc's libm picks FMA-compiled exp, log, pow, sin, cos, ... on a CPU with FMA: other last bits.
GLIBC_HWCAPS = ("-FMA", "-FMA4")


def _merged_tunables(tunables: str) -> str:
    """``GLIBC_TUNABLES`` (``name=value`` items joined by ``:``) with GLIBC_HWCAPS in glibc.cpu.hwcaps."""
    items = [item for item in tunables.split(":") if item]
    for k, item in enumerate(items):
        name, _, value = item.partition("=")
        if name == "glibc.cpu.hwcaps":
            caps = [c for c in value.split(",") if c]
            items[k] = f"{name}={','.join(caps + [c for c in GLIBC_HWCAPS if c not in caps])}"
            return ":".join(items)
    return ":".join([*items, f"glibc.cpu.hwcaps={','.join(GLIBC_HWCAPS)}"])


def pinned_environment(environ: dict[str, str]) -> dict[str, str]:
    """``environ`` with the numerics pinned: numpy's disabled features added to those already listed
    (a CPU simulated by disabling some stays simulated), OpenBLAS's core type and threads set, the
    glibc hardware capabilities masked."""
    listed = environ.get("NPY_DISABLE_CPU_FEATURES", "").replace(",", " ").split()
    return {**environ, **OPENBLAS,
            "NPY_DISABLE_CPU_FEATURES": " ".join(listed + [f for f in NUMPY_DISABLED if f not in listed]),
            "GLIBC_TUNABLES": _merged_tunables(environ.get("GLIBC_TUNABLES", ""))}


def _started_with(name: str, value: str) -> bool:
    """Whether this process was started with ``name=value`` in its environment (Linux)."""
    try:
        with open("/proc/self/environ", "rb") as f:
            return f"{name}={value}".encode() in f.read().split(b"\0")
    except OSError:
        return True  # no /proc: nothing to compare with, nothing to restart for


def _restartable() -> bool:
    """A script started as a file (``python stages/x.py``, a console script): not ``-c``, ``-m``,
    an interactive session or a test runner, whose process a restart would not carry on."""
    main = sys.modules.get("__main__")
    return (getattr(main, "__spec__", None) is None and bool(getattr(main, "__file__", None))
            and not sys.flags.interactive and "pytest" not in sys.modules
            and not os.environ.get("_KINWAVE_NUMERICS_RESTARTED"))


def _pin_numerics() -> None:
    if os.environ.get("KINWAVE_NUMERICS") == "host":
        return
    pinned = pinned_environment(dict(os.environ))
    os.environ.update(pinned)
    if not _started_with("GLIBC_TUNABLES", pinned["GLIBC_TUNABLES"]) and _restartable():
        sys.stdout.flush()
        sys.stderr.flush()
        os.execve(sys.executable, [sys.executable, *sys.orig_argv[1:]],
                  {**pinned, "_KINWAVE_NUMERICS_RESTARTED": "1"})


_pin_numerics()
