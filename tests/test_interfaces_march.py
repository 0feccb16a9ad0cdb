"""Fixed-step marching (the speed-vs-error baseline) converges to the exact event-driven result."""

from __future__ import annotations

import numpy as np
import pytest

from kinwave.interfaces.march import march
from kinwave.interfaces.model import evolve, initial_state


def test_single_collision_is_found_within_one_step():
    # the seam scenario of test_interfaces: region 2 collapses at t = 1 exactly
    x, rho = np.array([0.25, 0.6, 0.875]), np.array([0.75, 0.375, 0.125])
    count, contrast = march(x, rho, [0.5, 0.999, 1.002, 1.5], dt=1e-3)
    np.testing.assert_array_equal(count, [3, 3, 2, 2])
    exact = evolve(x, rho, [1.5])
    assert contrast[-1] == pytest.approx(exact.contrast[0], rel=1e-12)  # same two densities left


def test_error_falls_with_the_step():
    x, rho = initial_state(2000, 0.3, 0.8, length=1.0, r=1.0, rng=np.random.default_rng(4))
    times = np.geomspace(1e-3, 1.0, 20)
    exact = evolve(x, rho, times, snapshots=False)
    errors = [np.max(np.abs(march(x, rho, times, dt)[1] - exact.contrast)) for dt in (1e-2, 1e-3, 1e-4)]
    # an O(dt) method: each tenfold smaller step must cut the error at least threefold
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3


def test_bad_step_is_refused():
    with pytest.raises(ValueError, match="dt"):
        march(np.array([0.1, 0.5, 0.9]), np.full(3, 0.5), [1.0], dt=0.0)
