"""The exact event-driven interface model against closed forms, invariants and a brute-force
re-implementation (Lee & Leibig 1994, the model of interacting kinetic waves)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinwave.interfaces.model import ParabolicFlux, evolve, initial_state, simulate


def _u_parabola(a: float, b: float) -> float:
    """U(a, b) for J0 = R = 1: (j(a) - j(b))/(a - b) = 1 - a - b."""
    return 1.0 - a - b


def brute_force(x, rho, t_end, length=1.0, velocity=_u_parabola):
    """O(N^2) reference: at each step find every region's collapse time, advance all interfaces to
    the earliest, swallow all regions collapsing then (adjacent ones merge into one interface).
    Returns the event list [(time, original region index)] and the final (positions, densities)."""
    xs, rs, ids = list(map(float, x)), list(map(float, rho)), list(range(len(x)))
    t, events = 0.0, []
    while len(xs) >= 3:
        n = len(xs)
        u = [velocity(rs[i - 1], rs[i]) for i in range(n)]
        lens = [(xs[i + 1] if i + 1 < n else xs[0] + length) - xs[i] for i in range(n)]
        tc = [lens[i] / (u[i] - u[(i + 1) % n]) if u[i] > u[(i + 1) % n] else math.inf for i in range(n)]
        dt = min(tc)
        if t + dt > t_end:
            break
        t += dt
        xs = [xs[i] + u[i] * dt for i in range(n)]
        gone = [i for i in range(n) if tc[i] <= dt * (1 + 1e-12)][: n - 1]
        events += [(t, ids[i]) for i in gone]
        keep = [i for i in range(n) if i not in gone]
        xs, rs, ids = [xs[i] for i in keep], [rs[i] for i in keep], [ids[i] for i in keep]
    n = len(xs)
    u = [velocity(rs[i - 1], rs[i]) for i in range(n)]
    final = np.mod([xs[i] + u[i] * (t_end - t) for i in range(n)], length)
    order = np.argsort(final)
    return events, final[order], np.asarray(rs)[order]


def _random_state(n, seed, length=1.0):
    return initial_state(n, 0.3, 0.8, length=length, r=1.0, rng=np.random.default_rng(seed))


def _mass(positions, densities, length):
    widths = np.diff(np.append(positions, positions[0] + length))
    return float(np.sum(widths * densities))


@settings(max_examples=60, deadline=None)
@given(n=st.integers(3, 40), seed=st.integers(0, 2**32 - 1), length=st.sampled_from([1.0, 3.5]))
def test_event_by_event_agreement_with_brute_force(n, seed, length):
    x, rho = _random_state(n, seed, length)
    t_end = 50.0 * length  # long enough for almost every run to end with two regions
    run = evolve(x, rho, [t_end], length=length, diagnostics=True)
    ref_events, ref_x, ref_rho = brute_force(x, rho, t_end, length)
    got = sorted(zip(run.events["time"], run.events["region"]))
    ref = sorted(ref_events)
    assert [k for _, k in got] == [k for _, k in ref]
    # event times: both accumulate round-off over <= 40 events, far below 1e-9 relative
    np.testing.assert_allclose([t for t, _ in got], [t for t, _ in ref], rtol=1e-9, atol=1e-12)
    assert run.count[0] == len(ref_x)
    np.testing.assert_array_equal(run.densities[0], ref_rho)
    np.testing.assert_allclose(run.positions[0], ref_x, atol=1e-9 * length)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(3, 300), seed=st.integers(0, 2**32 - 1))
def test_invariants_at_every_event(n, seed):
    x, rho = _random_state(n, seed)
    times = np.array([0.0, 0.01, 0.1, 1.0, 100.0])
    run = evolve(x, rho, times, diagnostics=True)
    mass0 = float(np.sum(np.diff(np.append(x, x[0] + 1.0)) * rho))
    # mass: sum of n0 terms rho*l with positions of size ~ 1 + t|U| <= 100: round-off ~ 1e-13
    np.testing.assert_allclose(run.events["mass"], mass0, rtol=0, atol=1e-12)
    # no crossing: every region length stays >= 0 up to the round-off of a difference of positions
    assert np.all(run.events["min_length"] >= -1e-12)
    assert np.all(np.diff(run.count) <= 0) and run.count[0] == n
    for pos, den, count, m in zip(run.positions, run.densities, run.count, run.contrast):
        assert len(pos) == count and np.all(np.diff(pos) >= 0) and np.all((pos >= 0) & (pos < 1.0))
        assert set(den.tolist()) <= set(rho.tolist())  # only initial densities ever appear
        np.testing.assert_allclose(_mass(pos, den, 1.0), mass0, atol=1e-12)
        # the incremental contrast against a direct sum over the regions
        np.testing.assert_allclose(m, np.mean(np.abs(den - np.roll(den, -1))), rtol=1e-12, atol=1e-15)


def test_triple_collision_swallows_both_regions():
    # densities a, b, c, d = 3/8, 1/8, 3/4, 1/4 (J0 = R = 1, U = 1 - a - b): regions b and c
    # collapse at t = 1 at x = 2, where three interfaces meet. Processed one after the other, the
    # a|c interface (U = -1/8) would leave c|d (U = 0) and c would grow back; the model swallows
    # both and leaves one a|d interface moving at U = 3/8. All numbers are dyadic: ties are exact.
    x = np.array([0.5, 1.5, 1.875, 2.0])
    rho = np.array([0.375, 0.125, 0.75, 0.25])
    run = evolve(x, rho, [0.5, 1.0, 2.0], length=4.0, diagnostics=True)
    np.testing.assert_array_equal(run.count, [4, 2, 2])
    assert sorted(run.events["region"].tolist()) == [1, 2]
    np.testing.assert_array_equal(run.events["time"], [1.0, 1.0])
    np.testing.assert_allclose(run.positions[2], [0.5 + 0.375 * 2, 2.0 + 0.375], atol=1e-15)
    np.testing.assert_array_equal(run.densities[2], [0.375, 0.25])
    events, ref_x, _ = brute_force(x, rho, 2.0, length=4.0)
    assert sorted(k for _, k in events) == [1, 2]
    np.testing.assert_allclose(run.positions[2], ref_x, atol=1e-15)


def test_simultaneous_collisions_far_apart():
    # the same 4-region motif twice on a ring of length 8: two collisions at t = 1, x = 2 and 6
    x = np.array([0.5, 1.5, 1.875, 2.0, 4.5, 5.5, 5.875, 6.0])
    rho = np.tile([0.375, 0.125, 0.75, 0.25], 2)
    run = evolve(x, rho, [1.0], length=8.0, diagnostics=True)
    assert run.count[0] == 4
    assert sorted(run.events["region"].tolist()) == [1, 2, 5, 6]
    np.testing.assert_array_equal(run.events["time"], np.ones(4))
    np.testing.assert_allclose(run.events["mass"], _mass(x, rho, 8.0), atol=1e-14)


def test_periodic_wrap_and_collision_across_the_seam():
    # region 2 (density 1/8) spans the seam, between 3/8 (left) and 3/4 (right): it shrinks at
    # (J0/R^2)(c - a) = 3/8 from length 0.375 and collapses at t = 1; meanwhile its left
    # interface (U = 1 - 3/8 - 1/8 = 1/2) moves out through x = 1 and comes back in at x ~ 0.
    x = np.array([0.25, 0.6, 0.875])
    rho = np.array([0.75, 0.375, 0.125])
    run = evolve(x, rho, [0.5, 0.999, 1.0], length=1.0, diagnostics=True)
    np.testing.assert_array_equal(run.count, [3, 3, 2])
    np.testing.assert_array_equal(run.events["region"], [2])
    np.testing.assert_allclose(run.events["time"], [1.0], rtol=1e-15)
    for pos, den in zip(run.positions, run.densities):
        assert np.all((pos >= 0) & (pos < 1.0)) and np.all(np.diff(pos) >= 0)
        np.testing.assert_allclose(_mass(pos, den, 1.0), _mass(x, rho, 1.0), atol=1e-15)
    # at t = 0.5: 0.875 + 0.25 wraps to 0.125; 0.25 + 0.125/2; 0.6 - 0.125/2
    np.testing.assert_allclose(run.positions[0], [0.125, 0.3125, 0.5375], atol=1e-15)
    np.testing.assert_array_equal(run.densities[0], [0.125, 0.75, 0.375])


def test_equal_densities_move_at_the_characteristic_speed():
    # a uniform ring: every interface is a contact discontinuity moving at j'(rho) = 1 - 2 rho
    x = np.array([0.1, 0.4, 0.7])
    run = evolve(x, np.full(3, 0.3), [2.0])
    np.testing.assert_allclose(run.positions[0], np.sort(np.mod(x + 0.4 * 2.0, 1.0)), atol=1e-14)
    assert run.count[0] == 3 and run.contrast[0] == 0.0
    # equal neighbours inside a varied ring: the 0.5|0.5 interface (j' = 0) stays put
    run = evolve(np.array([0.0, 0.3, 0.6]), np.array([0.3, 0.5, 0.5]), [0.1, 0.2])
    assert 0.6 in run.positions[1].tolist()


def _cubic(rho):
    return rho * (1.0 - rho) ** 2  # a non-parabolic flux, derivative (1 - rho)(1 - 3 rho)


def _u_cubic(a, b):
    return (_cubic(a) - _cubic(b)) / (a - b) if a != b else (1 - a) * (1 - 3 * a)


@settings(max_examples=25, deadline=None)
@given(n=st.integers(3, 30), seed=st.integers(0, 2**32 - 1))
def test_user_flux_agrees_with_brute_force(n, seed):
    x, rho = _random_state(n, seed)
    run = evolve(x, rho, [20.0], flux=_cubic, diagnostics=True)
    events, ref_x, ref_rho = brute_force(x, rho, 20.0, velocity=_u_cubic)
    assert sorted(run.events["region"].tolist()) == sorted(k for _, k in events)
    # U from precomputed j: the secant's cancellation error ~ eps j/|a - b| stays < 1e-9 here
    np.testing.assert_allclose(run.positions[0], ref_x, atol=1e-8)
    np.testing.assert_allclose(run.events["mass"], _mass(x, rho, 1.0), atol=1e-12)


def test_user_flux_equal_densities_use_the_derivative():
    # contact discontinuity of the cubic flux: speed j'(0.3) = 0.7 * 0.1 = 0.07 (central
    # differences of step 1e-6: error ~ h^2 j''' ~ 1e-12)
    run = evolve(np.array([0.2, 0.5, 0.8]), np.full(3, 0.3), [1.0], flux=_cubic)
    np.testing.assert_allclose(run.positions[0], [0.27, 0.57, 0.87], atol=1e-10)


def test_parabola_given_as_plain_function_matches_default():
    a = simulate(500, 0.3, 0.8, [0.01, 0.1, 1.0], seed=7)
    b = simulate(500, 0.3, 0.8, [0.01, 0.1, 1.0], seed=7, flux=lambda rho: rho * (1 - rho))
    np.testing.assert_array_equal(a.count, b.count)
    np.testing.assert_allclose(a.contrast, b.contrast, rtol=1e-12)


def test_scalar_only_flux_is_applied_point_by_point():
    flux = lambda rho: math.sqrt(rho) * (1.0 - rho)  # noqa: E731 - math.sqrt refuses arrays
    x, rho = _random_state(20, 3)
    run = evolve(x, rho, [5.0], flux=flux)
    ref = evolve(x, rho, [5.0], flux=lambda r: np.sqrt(r) * (1.0 - r))
    np.testing.assert_array_equal(run.positions[0], ref.positions[0])


def test_parabolic_flux_and_derivative():
    f = ParabolicFlux(j0=2.0, r=4.0)
    assert f(2.0) == pytest.approx(0.5)  # the maximum, J0/4, at rho = R/2
    assert f.derivative(2.0) == 0.0 and f.derivative(0.0) == pytest.approx(0.5)  # J0/R at rho = 0


def test_initial_state_is_uniform():
    from scipy import stats

    x, rho = initial_state(5000, 0.3, 0.8, length=2.5, r=1.0, rng=np.random.default_rng(2))
    assert np.all(np.diff(x) >= 0) and x[0] >= 0 and x[-1] < 2.5
    # Kolmogorov-Smirnov at the 1e-3 level (one fixed draw: a deterministic check of the law)
    assert stats.kstest(x / 2.5, "uniform").pvalue > 1e-3
    assert stats.kstest((rho - 0.3) / 0.5, "uniform").pvalue > 1e-3


def test_same_seed_same_numbers_and_seeds_differ():
    a = simulate(1000, 0.3, 0.8, [0.0, 0.05], seed=3)
    b = simulate(1000, 0.3, 0.8, [0.0, 0.05], seed=3)
    c = simulate(1000, 0.3, 0.8, [0.0, 0.05], seed=4)
    np.testing.assert_array_equal(a.positions[1], b.positions[1])
    np.testing.assert_array_equal(a.contrast, b.contrast)
    assert not np.array_equal(a.densities[0], c.densities[0])


def test_runs_to_the_end_and_stops_below_three_interfaces():
    run = simulate(2000, 0.3, 0.8, [1e6], seed=1)
    assert run.count[0] == 2 and run.n_events == 1998 and run.t_last_event < 1e6
    a, b = run.densities[0]
    # two regions: M = (|a - b| + |b - a|)/2; the running sum has drifted by a few eps at most
    np.testing.assert_allclose(run.contrast[0], abs(a - b), rtol=1e-14)
    assert simulate(2000, 0.3, 0.8, [1e6], seed=1, snapshots=False).positions == []


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rho_min": -0.1}, "rho_min"),
        ({"rho_max": 1.5}, "rho_max"),
        ({"rho_min": 0.5, "rho_max": 0.5}, "W = "),
        ({"rho_min": 0.6, "rho_max": 0.5}, "W = "),
        ({"n0": 0}, "n0"),
        ({"n0": 2.5}, "n0"),
        ({"times": [0.1, 0.05]}, "non-decreasing"),
        ({"times": [0.0, np.nan]}, "finite"),
        ({"times": [-1.0]}, ">= 0"),
        ({"times": []}, "non-empty"),
        ({"length": np.inf}, "length"),
        ({"j0": 0.0}, "j0"),
        ({"r": -1.0}, "r must"),
        ({"rho_min": np.nan}, "rho_min"),
        ({"seed": -1}, "seed"),
        ({"flux": 3.0}, "flux"),
        ({"flux": lambda rho: np.where(rho > 0.5, np.inf, rho)}, "flux must return finite"),
    ],
)
def test_bad_input_is_refused_with_the_parameter_named(kwargs, match):
    args = {"n0": 10, "rho_min": 0.3, "rho_max": 0.8, "times": [0.0, 0.1]} | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(args.pop("n0"), args.pop("rho_min"), args.pop("rho_max"), args.pop("times"), **args)


@pytest.mark.parametrize(
    ("positions", "densities", "match"),
    [
        ([0.1, 0.5], [0.3, 0.4, 0.5], "same length"),
        ([0.5, 0.1, 0.7], [0.3, 0.4, 0.5], "ascending"),
        ([0.1, 0.5, 1.0], [0.3, 0.4, 0.5], r"\[0, length=1.0\)"),
        ([0.1, 0.5, 0.7], [0.3, 1.4, 0.5], r"\[0, R=1.0\]"),
        ([0.1, 0.5, 0.7], [0.3, np.nan, 0.5], "densities must be finite"),
    ],
)
def test_bad_state_is_refused(positions, densities, match):
    with pytest.raises(ValueError, match=match):
        evolve(np.array(positions), np.array(densities), [1.0])
