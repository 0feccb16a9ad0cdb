"""The MD time loop on several threads (numba ``prange``), for large tubes: ``run(..., threads=2)``.

The serial kernel computes each pair once from a half neighbour list and adds its force to both
discs (Newton's third law): a parallel loop cannot do that without races. The threaded engine uses
:func:`kinwave.md.forces.accelerations_half_chunked` instead: the list is cut into one range of
pairs per thread, each thread finds the contacts of its range and computes their forces into slots
of their own, one thread adds them up in list order, and threads finish the discs (walls,
gravity). Those are the serial kernel's operations in its order, so a threaded run gives the serial
engine's numbers to the last bit, on any number of threads (tested). The step loops of
:mod:`kinwave.md.integrators` (whose loops over discs are ``numba.prange``) are compiled here a
second time with ``parallel=True`` and that kernel: no second copy of the force law or of the
integrators.

Speed (docs/md.md): the adding-up pass, the list build and the thread start-ups stay serial.

Not cached on disk: numba's cache key does not include the ``parallel`` flag, so caching these
variants of the same functions could hand the serial dispatchers the threaded machine code (or
the reverse); they compile once per process instead (~10 s).
"""

from __future__ import annotations

import types

import numba

from kinwave import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from kinwave.md import integrators
from kinwave.md.forces import FASTMATH, accelerations_half_chunked
from kinwave.md.neighbours import wrap_y


def _rebound(dispatcher: numba.core.registry.CPUDispatcher, **names: object) -> types.FunctionType:
    """The Python function of ``dispatcher`` with some of the globals it calls replaced."""
    f = dispatcher.py_func
    scope = dict(f.__globals__)
    scope.update(names)
    return types.FunctionType(f.__code__, scope, f.__name__, f.__defaults__, f.__closure__)


accelerations_half_threaded = numba.njit(parallel=True, fastmath=FASTMATH, error_model="numpy")(
    accelerations_half_chunked.py_func)
_neighbour_forces = numba.njit(_rebound(integrators.neighbour_forces,
                                        accelerations_half_csr=accelerations_half_threaded))
_forces_at = numba.njit(_rebound(integrators.forces_at, neighbour_forces=_neighbour_forces))
# (``wrap_y`` not inlined by numba here: its inline="always" IR, shared with the serial loops, met a
# parfor transform that gave wrong numbers for the second loop compiled; LLVM still inlines it.)
_wrap_y = numba.njit(wrap_y.py_func)
verlet_steps = numba.njit(parallel=True, error_model="numpy")(_rebound(integrators.verlet_steps, forces_at=_forces_at,
                                                  wrap_y=_wrap_y))
gear5_steps = numba.njit(parallel=True, error_model="numpy")(_rebound(integrators.gear5_steps, forces_at=_forces_at,
                                                 wrap_y=_wrap_y))
