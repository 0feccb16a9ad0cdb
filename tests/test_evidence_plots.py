"""The figure writers produce small PNGs (< 300 KB, the paper_figures budget) from synthetic inputs."""

import numpy as np

from kinwave.analysis.fields import Fields
from kinwave.render import md_figures


def test_fig1_both_versions_are_small_pngs(tmp_path):
    rng = np.random.default_rng(0)
    counts = rng.integers(0, 30, size=(600, 15))
    vel = np.where(counts > 0, -20 + rng.standard_normal(counts.shape), np.nan)
    f = Fields(np.arange(600) * 5e-3, counts, vel, 15.0, 1.0, {"rho0": 25.0})
    for fn, name in ((md_figures.fig1_grayscale, "g.png"), (md_figures.fig1_color, "c.png")):
        path = fn(f, tmp_path / name)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size < 300_000
