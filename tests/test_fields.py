"""Binning positions into the paper's vertical regions: hand counts, boundaries, seam, empty regions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinwave.analysis import fields

L, W, N_REG = 15.0, 1.0, 15


def _one_frame(ys, vys, width=W):
    ys = np.asarray(ys, float)
    pos = np.stack([np.full_like(ys, 0.5 * width), ys], axis=-1)[None]
    vel = np.stack([np.zeros_like(ys), np.asarray(vys, float)], axis=-1)[None]
    return fields.bin_fields(np.array([0.0]), pos, vel, length=L, width=width, n_regions=N_REG)


def test_hand_counts_density_and_mean_velocity():
    f = _one_frame([0.5, 0.7, 3.2, 14.9], [-10.0, -30.0, 5.0, -1.0])
    expected = np.zeros(N_REG, int)
    expected[[0, 3, 14]] = [2, 1, 1]
    np.testing.assert_array_equal(f.counts[0], expected)
    np.testing.assert_allclose(f.density[0], expected)  # region area 1 cm x 1 cm
    assert f.velocity[0, 0] == pytest.approx(-20.0)
    assert f.velocity[0, 3] == pytest.approx(5.0)


def test_density_divides_by_region_area():
    f = _one_frame([0.5, 0.6], [0.0, 0.0], width=2.0)
    assert f.density[0, 0] == pytest.approx(2 / (1.0 * 2.0))


def test_empty_region_velocity_is_nan_not_zero():
    f = _one_frame([0.5], [-3.0])
    assert np.isnan(f.velocity[0, 1:]).all()
    assert f.velocity[0, 0] == -3.0


def test_centre_exactly_on_boundary_counts_in_region_above():
    f = _one_frame([1.0, 7.0], [0.0, 0.0])
    assert f.counts[0, 1] == 1 and f.counts[0, 0] == 0
    assert f.counts[0, 7] == 1 and f.counts[0, 6] == 0


def test_periodic_seam():
    # y = L is the seam: region 0; just below 0 (and the float -1e-17 mod L == L case): last region
    f = _one_frame([L, -1e-17, -0.2, L + 0.5], [0.0, 0.0, 0.0, 0.0])
    assert f.counts[0, 0] == 2
    assert f.counts[0, N_REG - 1] == 2


def test_float32_positions_are_binned_like_float64():
    rng = np.random.default_rng(1)
    y = rng.uniform(0, L, size=(3, 50))
    pos = np.stack([np.zeros_like(y), y], -1)
    a = fields.bin_fields(np.arange(3.0), pos, pos, length=L, width=W, n_regions=N_REG)
    b = fields.bin_fields(np.arange(3.0), pos.astype(np.float32), pos, length=L, width=W, n_regions=N_REG)
    # float32 rounding can move a centre across a boundary only if it lies within ~1e-6 cm of it
    assert np.abs(a.counts - b.counts).sum() <= 2


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-30, 30, allow_nan=False), min_size=1, max_size=40))
def test_every_particle_counted_once(ys):
    f = _one_frame(ys, np.ones(len(ys)))
    assert f.counts.sum() == len(ys)
    occupied = f.counts[0] > 0
    np.testing.assert_allclose(f.velocity[0, occupied], 1.0)


def test_bad_input_names_parameter():
    with pytest.raises(ValueError, match="n_regions"):
        fields.region_index(np.zeros(3), L, 0)
    with pytest.raises(ValueError, match="shape"):
        fields.bin_fields(np.zeros(1), np.zeros((1, 3)), np.zeros((1, 3)), length=L, width=W, n_regions=3)
    with pytest.raises(ValueError, match="sample_interval"):
        fields.subsample_every(np.arange(10) * 5e-3, 7e-3)
    assert fields.subsample_every(np.arange(10) * 2.5e-3, 5e-3) == 2


def test_save_load_roundtrip(tmp_path):
    f = _one_frame([0.5, 3.2], [-1.0, 2.0])
    path = fields.save(tmp_path / "f.h5", f, {"stage": "t", "config": {}, "seed": 0,
                                              "git": {"commit": "x", "dirty": False},
                                              "created": "now", "kinwave_version": "0"})
    g = fields.load(path)
    np.testing.assert_array_equal(g.counts, f.counts)
    np.testing.assert_array_equal(np.isnan(g.velocity), np.isnan(f.velocity))
    assert g.length == L and g.width == W


def test_regions_of_1_5_cm_in_a_tube_0_8_cm_wide():
    # 10 regions of 1.5 cm, area 1.2 cm^2: hand counts, densities count / 1.2, region centres
    ys = [0.2, 1.49, 1.5, 4.4, 14.99]
    pos = np.stack([np.full(len(ys), 0.4), ys], -1)[None]
    vel = np.stack([np.zeros(len(ys)), [-10.0, -20.0, 4.0, 1.0, -2.0]], -1)[None]
    f = fields.bin_fields(np.array([0.0]), pos, vel, length=L, width=0.8, n_regions=10)
    expected = np.zeros(10, int)
    expected[[0, 1, 2, 9]] = [2, 1, 1, 1]
    np.testing.assert_array_equal(f.counts[0], expected)
    np.testing.assert_allclose(f.density[0], expected / 1.2)
    np.testing.assert_allclose(f.region_centres[:3], [0.75, 2.25, 3.75])
    assert f.velocity[0, 0] == pytest.approx(-15.0)
    # the centre-of-mass velocity weighs regions by their counts: (-10 - 20 + 4 + 1 - 2) / 5
    assert f.centre_of_mass_velocity()[0] == pytest.approx(-27 / 5)
