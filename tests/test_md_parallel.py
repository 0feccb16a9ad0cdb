"""The half-list force kernels: the chunked one (kinwave.md.parallel's, on threads) gives the serial
kernel's bits, and both agree with the independent full-list kernel."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from kinwave.md import Grains, Tube, initial_state
from kinwave.md.forces import (
    accelerations_csr,
    accelerations_half_chunked,
    accelerations_half_csr,
    force_params,
    half_work_arrays,
)
from kinwave.md.neighbours import build_csr, capacity
from kinwave.md.parallel import accelerations_half_threaded


def _compressed_tube(seed: int, half: bool) -> tuple[np.ndarray, ...]:
    """A dense paper-like tube squeezed by 2 % along y, so most discs touch several others, moving."""
    tube, grains = Tube(length=30.0), Grains()
    state = initial_state(tube, grains, 25.0, velocity_scale=20.0, rng=np.random.default_rng(seed))
    x = state.positions.copy()
    x[:, 1] *= 0.98
    squeezed = Tube(length=tube.length * 0.98)
    skin, n = 0.04, len(x)
    cap = capacity(grains.radius, skin, 0.05) + 1
    off, idx = np.zeros(n + 1, dtype=np.int64), np.empty(n * cap, dtype=np.int64)
    build_csr(x, squeezed.width, squeezed.length, 2 * grains.radius + skin, cap, off, idx,
              np.zeros_like(x), half)
    p = force_params(squeezed.width, squeezed.length, squeezed.gravity, grains.radius, grains.mass,
                     grains.k_n, grains.gamma_n, grains.gamma_s)
    return x, state.velocities, off, idx, p


def _serial(seed: int) -> tuple[np.ndarray, ...]:
    """The compressed tube's half list and the serial kernel's accelerations and largest overlap."""
    x, v, off, idx, p = _compressed_tube(seed, half=True)
    acc = np.zeros((len(x), 2))
    most = accelerations_half_csr(x, v, off, idx, *half_work_arrays(off, len(x), 1, off[-1]), p, acc)
    return x, v, off, idx, p, acc, most


@pytest.mark.parametrize("seed", [0, 1])
def test_chunked_kernel_gives_the_same_bits_on_any_number_of_chunks_and_threads(seed: int) -> None:
    x, v, off, idx, p, serial, most = _serial(seed)
    n = len(x)
    assert most > 0
    for chunks in (2, 3, 7):
        for kernel, threads in ((accelerations_half_chunked, 1), (accelerations_half_threaded, 1),
                                (accelerations_half_threaded, 2)):
            acc = np.zeros((n, 2))
            work_i, work_f = half_work_arrays(off, n, chunks, off[-1])
            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
            try:
                assert kernel(x, v, off, idx, work_i, work_f, p, acc) == most
            finally:
                numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
            assert not work_f[0].any()  # the sums are left at zero for the next call
            # The serial kernel's operations in its order, and no build fuses multiply-adds
            # (kinwave.md.forces.FASTMATH): the same bits in every build.
            np.testing.assert_array_equal(acc, serial)


@pytest.mark.parametrize("seed", [0, 1])
def test_half_list_kernel_agrees_with_the_full_list_kernel(seed: int) -> None:
    x, v, _, _, p, half, most = _serial(seed)
    n = len(x)
    full, worst, partner = np.zeros((n, 2)), np.zeros(n), np.zeros(n, dtype=np.int64)
    accelerations_csr(x, v, *_compressed_tube(seed, half=False)[2:4], p, full, worst, partner)
    assert (worst > 0).mean() > 0.5  # the test exercises contacts, not free flight
    assert most == worst.max()
    # Each pair computed once (half) or twice (full), summed in different orders: agreement to a
    # few ulp of the largest acceleration.
    np.testing.assert_allclose(half, full, rtol=0, atol=1e-13 * np.abs(full).max())


@pytest.mark.parametrize("seed", [0, 1])
def test_small_and_large_tube_paths_of_the_serial_kernel_give_the_same_bits(seed: int,
                                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    """The branch per pair (tubes below PREDICTABLE_BELOW discs) and the compaction (above) are two
    loops over the same sums in the same order. The compiled kernel has the threshold built in, so
    both paths run as Python (calling the same compiled force law): they must give the same bits
    as the compiled kernel (no build fuses multiply-adds, kinwave.md.forces.FASTMATH)."""
    from kinwave.md import forces

    x, v, off, idx, p, compiled, most = _serial(seed)
    n = len(x)
    assert n < forces.PREDICTABLE_BELOW  # this tube takes the branch path when compiled
    for threshold in (0, n + 1):  # the compaction path, then the branch path
        monkeypatch.setattr(forces, "PREDICTABLE_BELOW", threshold)
        acc = np.zeros((n, 2))
        work_i, work_f = half_work_arrays(off, n, 1, off[-1])
        assert forces.accelerations_half_csr.py_func(x, v, off, idx, work_i, work_f, p, acc) == most
        np.testing.assert_array_equal(acc, compiled)
