"""The figure functions return matplotlib Figures a reader can use (axes with units), which save to
small PNGs (< 300 KB, the paper_figures budget) at 150 dpi; render/ holds no pyplot state, no
savefig and no physics."""

import ast
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from kinwave.analysis.fields import Fields
from kinwave.io import safe_write
from kinwave.render import md_figures

RENDER = Path(md_figures.__file__).parent


def test_fig1_both_versions_are_labelled_small_pngs(tmp_path):
    rng = np.random.default_rng(0)
    counts = rng.integers(0, 30, size=(600, 15))
    vel = np.where(counts > 0, -20 + rng.standard_normal(counts.shape), np.nan)
    f = Fields(np.arange(600) * 5e-3, counts, vel, 15.0, 1.0, {"rho0": 25.0})
    for fn, name in ((md_figures.fig1_grayscale, "g.png"), (md_figures.fig1_color, "c.png")):
        fig = fn(f)
        assert isinstance(fig, Figure)
        labels = [ax.get_ylabel() for ax in fig.axes] + [ax.get_xlabel() for ax in fig.axes]
        assert "time t (s)" in labels and "height y (cm)" in labels
        assert any("cm$^{-2}$" in lab for lab in labels) and any("cm s$^{-1}$" in lab for lab in labels)  # colour bars
        # the strips show the fields themselves: density, and velocity (downward speed in grey),
        # one box per (sample, region), time from the first sample to one interval past the last
        shown = [ax.images[0] for ax in fig.axes if ax.images]
        sign = -1.0 if fn is md_figures.fig1_grayscale else 1.0
        np.testing.assert_array_equal(np.ma.filled(shown[0].get_array(), np.nan), f.density.T)
        np.testing.assert_array_equal(np.ma.filled(shown[1].get_array(), np.nan), sign * f.velocity.T)
        assert shown[0].get_extent() == [0.0, 600 * 5e-3, 0.0, 15.0]
        path = safe_write.save_figure(fig, tmp_path / name, dpi=150)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size < 300_000


def test_render_keeps_no_global_state_and_knows_no_physics():
    for module in sorted(RENDER.glob("*.py")):
        tree = ast.parse(module.read_text())
        type_only = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                     and ast.unparse(node.test) == "TYPE_CHECKING" for n in ast.walk(node)}
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] + ([node.module] if isinstance(node, ast.ImportFrom) else [])
                assert not any(n and n.startswith("matplotlib.pyplot") for n in names), module.name
                if id(node) not in type_only:
                    assert not any(n and n.startswith("kinwave") for n in names), f"{module.name} imports {names}"
            if isinstance(node, ast.Attribute):
                assert node.attr not in ("use", "savefig"), f"{module.name} calls .{node.attr}"
