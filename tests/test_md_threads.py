"""The threaded time loop (``run(..., threads=2)``, kinwave.md.parallel) and the compressed lists.

Threads cannot change the numbers: each pair's force is computed once into a slot of its own, then
one thread adds them up in the serial kernel's order with its operations, and no build fuses
multiply-adds (kinwave.md.forces.FASTMATH). So the threaded loop gives the serial engine's bits on
one thread and on two, and resumes bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from md_points import close_pairs, random_centres

from kinwave import md
from kinwave.md import engine, neighbours

DT = 5.0e-5


def _flowing(seed: int = 0, length: float = 20.0) -> tuple[md.Tube, md.Grains, md.State]:
    tube, grains = md.Tube(length=length), md.Grains()
    s = md.initial_state(tube, grains, 25.0, velocity_scale=30.0, rng=np.random.default_rng(seed))
    return tube, grains, md.run(s, tube, grains, dt=DT, n_steps=400, sample_every=400).final


def _threaded_loop(state: md.State, tube: md.Tube, grains: md.Grains, n_steps: int, threads: int,
                   integrator: str) -> md.State:
    """kinwave.md.parallel's compiled loop on exactly ``threads`` threads (run() takes its serial
    loop for threads = 1)."""
    st = state.copy()
    ws = engine._workspace(st, tube, grains, 0.8 * grains.radius, 0.9, threads=2)
    if st.history_of != (integrator, DT):  # as run() does
        st.history = engine._start_history(st, integrator, DT, ws)
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        assert engine._advance(st, integrator, n_steps, DT, ws) == n_steps
    finally:
        numba.set_num_threads(before)
    return st


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_threaded_loop_gives_the_same_bits_on_one_and_two_threads_and_the_serial_run(integrator: str) -> None:
    tube, grains, s = _flowing()
    serial = md.run(s, tube, grains, dt=DT, n_steps=300, sample_every=300, integrator=integrator)
    one = _threaded_loop(s, tube, grains, 300, 1, integrator)
    two = _threaded_loop(s, tube, grains, 300, min(2, numba.config.NUMBA_NUM_THREADS), integrator)
    np.testing.assert_array_equal(two.positions, one.positions)
    np.testing.assert_array_equal(two.velocities, one.velocities)
    np.testing.assert_array_equal(two.history, one.history)
    np.testing.assert_array_equal(two.positions, serial.final.positions)
    np.testing.assert_array_equal(two.velocities, serial.final.velocities)
    np.testing.assert_array_equal(two.history, serial.final.history)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_threaded_run_agrees_with_serial_and_resumes_bit_for_bit(integrator: str) -> None:
    tube, grains, s = _flowing(1)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    serial = md.run(s, tube, grains, dt=DT, n_steps=400, sample_every=100, integrator=integrator)
    whole = md.run(s, tube, grains, dt=DT, n_steps=400, sample_every=100, integrator=integrator,
                   threads=threads)
    np.testing.assert_array_equal(whole.positions, serial.positions)
    half = md.run(s, tube, grains, dt=DT, n_steps=200, sample_every=100, integrator=integrator,
                  threads=threads)
    rest = md.run(half.final, tube, grains, dt=DT, n_steps=200, sample_every=100,
                  integrator=integrator, threads=threads)
    np.testing.assert_array_equal(rest.final.positions, whole.final.positions)
    np.testing.assert_array_equal(rest.final.velocities, whole.final.velocities)


def test_threaded_blow_up_names_the_same_step_and_discs() -> None:
    tube, grains = md.Tube(), md.Grains()
    state = md.initial_state(tube, grains, 25.0, velocity_scale=50.0, rng=np.random.default_rng(0))
    messages = []
    for threads in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
        with pytest.raises(md.BlowUpError) as info:
            md.run(state, tube, grains, dt=2e-3, n_steps=2000, sample_every=100, threads=threads)
        messages.append(str(info.value))
    assert messages[0] == messages[1]


def test_bad_thread_count_is_refused() -> None:
    tube, grains = md.Tube(), md.Grains()
    s = md.initial_state(tube, grains, 10.0, velocity_scale=1.0, rng=np.random.default_rng(0))
    for bad in (0, -1, 1.5, numba.config.NUMBA_NUM_THREADS + 1):
        with pytest.raises(ValueError, match="threads"):
            md.run(s, tube, grains, dt=DT, n_steps=1, threads=bad)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), length=st.sampled_from([0.7, 3.0, 15.0]))
def test_compressed_half_list_holds_every_close_pair_once(seed: int, length: float) -> None:
    x = random_centres(seed, length)
    n, cutoff = len(x), 0.25
    cap = n + 1
    off, idx = np.zeros(n + 1, dtype=np.int32), np.empty(n * cap, dtype=np.int32)
    most = neighbours.build_csr(x, 1.0, length, cutoff, cap, off, idx, np.zeros_like(x), True)
    close = close_pairs(x, length, cutoff)
    for i in range(n):
        assert list(idx[off[i]:off[i + 1]]) == [j for j in range(i + 1, n) if close[i, j]]
    assert most == max(off[i + 1] - off[i] for i in range(n))


def test_padded_and_compressed_layouts_round_trip() -> None:
    tube, grains, s = _flowing(2, 5.0)
    n, cap = s.n_particles, 40
    nbr, nn = np.zeros((n, cap), dtype=np.int64), np.zeros(n, dtype=np.int64)
    neighbours.build(s.positions, tube.width, tube.length, 0.28, nbr, nn, np.zeros_like(s.positions))
    off, idx = neighbours.padded_to_csr(nbr, nn)
    assert off[-1] == nn.sum() > n  # a full list of a dense flow: several neighbours a disc
    for i in range(n):
        np.testing.assert_array_equal(idx[off[i]:off[i + 1]], nbr[i, :nn[i]])
