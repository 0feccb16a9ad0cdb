"""The MD time loop on several threads (numba ``prange``), for large tubes: ``run(..., threads=2)``.

The serial kernel computes each pair once from a half neighbour list and uses it for both discs
(Newton's third law). Adding a pair's force to both discs from a parallel loop would race, so the
kernel never does: each contact's force goes to a slot of its own (threads take one range of discs
each, kinwave.md.forces.pair_forces), and each disc then pulls the slots of its pairs, (h, i) from a
reverse list and its own (i, j), in a fixed order (kinwave.md.forces.disc_acceleration), in the
integrator's pass over the discs. Nothing is summed across threads, so a threaded run gives the
serial engine's numbers to the last bit, on any number of threads (tested). The step loops of
:mod:`kinwave.md.integrators` (whose loops over discs are ``numba.prange``) are compiled here a
second time with ``parallel=True`` and that kernel: no second copy of the force law or of the
integrators.

Speed (docs/md.md): the list build stays serial (every ~30 steps), and each step starts three
parallel loops.

Not cached on disk: numba's cache key does not include the ``parallel`` flag, so caching these
variants of the same functions could hand the serial dispatchers the threaded machine code (or
the reverse); they compile once per process instead (~10 s).
"""

from __future__ import annotations

import types

import numba

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.md import integrators
from kinwave.md.forces import FASTMATH, accelerations_half_csr, pair_forces
from kinwave.md.neighbours import wrap_y


def _rebound(dispatcher: numba.core.registry.CPUDispatcher, **names: object) -> types.FunctionType:
    """The Python function of ``dispatcher`` with some of the globals it calls replaced."""
    f = dispatcher.py_func
    scope = dict(f.__globals__)
    scope.update(names)
    return types.FunctionType(f.__code__, scope, f.__name__, f.__defaults__, f.__closure__)


_KERNEL = {"parallel": True, "fastmath": FASTMATH, "error_model": "numpy"}
pair_forces_threaded = numba.njit(**_KERNEL)(pair_forces.py_func)
accelerations_half_threaded = numba.njit(**_KERNEL)(_rebound(accelerations_half_csr,
                                                             pair_forces=pair_forces_threaded))
_pair_forces_at = numba.njit(_rebound(integrators.pair_forces_at, pair_forces=pair_forces_threaded))
# (``wrap_y`` not inlined by numba here: its inline="always" IR, shared with the serial loops, met a
# parfor transform that gave wrong numbers for the second loop compiled; LLVM still inlines it.)
_wrap_y = numba.njit(wrap_y.py_func)
verlet_steps = numba.njit(parallel=True)(_rebound(integrators.verlet_steps, pair_forces_at=_pair_forces_at,
                                                  wrap_y=_wrap_y))
gear5_steps = numba.njit(parallel=True)(_rebound(integrators.gear5_steps, pair_forces_at=_pair_forces_at,
                                                 wrap_y=_wrap_y))
