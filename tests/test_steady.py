"""Steady-state detection on synthetic relaxing signals, and a loud failure when never reached."""

import numpy as np
import pytest
from scipy.signal import lfilter

from kinwave.analysis import steady

KW = dict(step=0.25, probe=0.5, last_fraction=0.5, n_batches=5, z_max=3.0)


def _relaxing(tau, t_end=20.0, dt=5e-3, sigma=5.0, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(0, t_end, dt)
    return t, -300.0 * (1 - np.exp(-t / tau)) + sigma * rng.standard_normal(len(t))


def test_detects_relaxation_after_a_few_relaxation_times():
    t, v = _relaxing(tau=1.0)
    s = steady.detect(t, v, min_remaining=5.0, **KW)
    # The 0.5 s probe after t_s carries a mean offset ~ 300 e^{-t_s} (tau = 1 s, e^{-0.25} ~ 0.8 over
    # the probe); for white noise sigma = 5 the error of a 100-sample mean is 0.5, so |z| <= 3
    # needs 300 * 0.9 e^{-t_s} <~ 1.5: t_s ~ 5.2 s; the grid step (0.25 s) and noise give +/- ~1 s.
    assert 4.0 < s.time < 6.5
    assert "centre-of-mass" in s.criterion and abs(s.z) <= 3.0


def test_slower_relaxation_is_detected_later():
    t, v1 = _relaxing(tau=0.5)
    _, v2 = _relaxing(tau=2.0)
    s1 = steady.detect(t, v1, min_remaining=4.0, **KW)
    s2 = steady.detect(t, v2, min_remaining=4.0, **KW)
    assert s2.time > s1.time + 2.0


def test_stationary_correlated_noise_is_steady_from_the_start():
    # AR(1), phi = 0.95 (correlation time 20 samples = 0.1 s < the 0.5 s probe << batches of 2 s):
    # the probe's error comes from probe-long blocks, so the correlation is accounted for and the
    # start is accepted (|z| <= 3 fails with p ~ 0.3 % for exact errors)
    rng = np.random.default_rng(5)
    v = -50 + lfilter([1.0], [1.0, -0.95], 3 * rng.standard_normal(4000))
    s = steady.detect(np.arange(4000) * 5e-3, v, min_remaining=5.0, **KW)
    assert s.time == 0.0


def test_free_fall_never_reaches_steady_state():
    t = np.arange(0, 10, 5e-3)
    v = -981.0 * t + np.random.default_rng(0).standard_normal(len(t))
    with pytest.raises(steady.SteadyStateNotReached, match=r"never reached.*\|z\| <= 3.0.*centre-of-mass"):
        steady.detect(t, v, min_remaining=4.0, **KW)


def test_too_short_record_is_an_error():
    t, v = _relaxing(tau=1.0, t_end=4.0)
    with pytest.raises(steady.SteadyStateNotReached, match="too short"):
        steady.detect(t, v, min_remaining=6.0, **KW)


def test_a_transient_shorter_than_the_probe_is_not_accepted():
    # a 0.2 s transient of amplitude 40 at the start of 20 s of noise (sigma 5): its weight in a
    # 0.5 s probe is ~ 40 * 0.1 s / 0.5 s = 8 >> the probe error 0.5, so t_s must skip it
    rng = np.random.default_rng(2)
    t = np.arange(0, 20, 5e-3)
    v = -50 + 40 * np.exp(-t / 0.1) + 5 * rng.standard_normal(len(t))
    s = steady.detect(t, v, min_remaining=5.0, **KW)
    assert 0.25 <= s.time <= 1.0


def test_bad_parameters():
    t, v = _relaxing(tau=1.0, t_end=2.0)
    with pytest.raises(ValueError, match="step"):
        steady.detect(t, v, min_remaining=1.0, **{**KW, "step": 0.0})
    with pytest.raises(ValueError, match="last_fraction"):
        steady.detect(t, v, min_remaining=1.0, **{**KW, "last_fraction": 1.5})
    with pytest.raises(ValueError, match="min_remaining"):
        steady.detect(t, v, min_remaining=1.0, **KW)
