"""conf/paper.yaml holds the paper's numbers once: every entry quotes the paper, the stage configs
read the numbers from it rather than typing them, and conf/sweep.yaml is the paper's rho0 grid."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

CONF = Path(__file__).resolve().parents[1] / "conf"
PAPER_TEX = Path("/work/shared/paper/lee-leibig-1994-density-waves.tex")
PAPER = OmegaConf.to_container(OmegaConf.load(CONF / "paper.yaml"))
# numbers only the paper would give: its U(rho0) values and errors, rho0 = 18.7 / 22.5, t = .486,
# the 33 interfaces, k_n
DISTINCTIVE = [-41.0, 113.0, 18.7, 22.5, 0.486, 33, 1.0e6, 11.0]
STAGE_CONFIGS = sorted(p for p in CONF.glob("*.yaml") if p.name not in ("paper.yaml", "sweep.yaml"))


def entries(node, path=()):
    if isinstance(node, dict) and "value" in node and "quote" in node:
        yield ".".join(path), node
    elif isinstance(node, dict):
        for k, v in node.items():
            yield from entries(v, (*path, k))


def numbers(node):
    if isinstance(node, bool):
        return
    if isinstance(node, (int, float)):
        yield float(node)
    elif isinstance(node, dict):
        for v in node.values():
            yield from numbers(v)
    elif isinstance(node, list):
        for v in node:
            yield from numbers(v)


def test_every_paper_entry_says_what_the_paper_says_and_where():
    found = list(entries(PAPER))
    assert len(found) >= 25
    for name, e in found:
        assert e["quote"] and e["where"], name
    if PAPER_TEX.is_file():  # the quotes are the paper's words: those without symbols, verbatim
        tex = plain(PAPER_TEX.read_text())
        verbatim = [e["quote"] for _, e in found if e["quote"].isascii()]
        assert len(verbatim) >= 15
        for quote in verbatim:
            for part in quote.split(" ... "):
                assert plain(part) in tex, quote


def plain(text: str) -> str:
    """Text with the paper's macros expanded, without TeX markup ($ { } \\ i.e.\\), single spaces."""
    for macro, meaning in (("\\Mz", "M(0)"), ("\\Mt", "M(t)"), ("\\nz", "N_0"), ("\\nt", "N(t)")):
        text = text.replace(macro, meaning)
    for mark in ("$", "{", "}", "\\", "i.e. "):
        text = text.replace(mark, "")
    return " ".join(text.split())


@pytest.mark.parametrize("path", STAGE_CONFIGS, ids=lambda p: p.name)
def test_stage_configs_type_no_number_of_the_paper(path):
    raw = OmegaConf.to_container(OmegaConf.load(path))  # uninterpolated: what the file types
    typed = [x for x in numbers(raw) if any(math.isclose(x, d) for d in DISTINCTIVE)]
    assert not typed, f"{path.name} types {typed}: read them from conf/paper.yaml"


def test_the_sweep_is_the_papers_rho0_grid_and_the_fig1_scene():
    sweep = OmegaConf.to_container(OmegaConf.load(CONF / "sweep.yaml"))
    assert set(sweep) >= {"rho0", "seeds"}  # dvc.yaml reads these two through `vars:`
    paper_rho = [row[0] for row in PAPER["waves"]["wave_velocity"]["value"]]
    assert sweep["rho0"] == sorted(paper_rho + [PAPER["md"]["rho0"]["value"]])
    assert len(set(sweep["seeds"])) == len(sweep["seeds"]) >= 2


def test_stages_compose_the_papers_numbers():
    md = stage_config("md_run")
    assert (md.dt, md.rho0, md.tube.width, md.tube.length, md.grains.radius, md.grains.k_n) == (
        5.0e-5, 25.0, 1.0, 15.0, 0.1, 1.0e6)
    assert stage_config("md_speed_vs_error").scene.dt == md.dt
    wv = stage_config("wave_velocity_table").paper_wave_velocity
    assert [list(r) for r in wv] == [[10.0, -41.0, 2.0], [15.0, 5.0, 9.0], [18.7, 12.0, 11.0], [22.5, 113.0, 4.0]]
    ifc = stage_config("interfaces")
    assert (ifc.n0, ifc.fig3.n0, ifc.fig3.t, ifc.count.t, ifc.rho_min, ifc.rho_max) == (10000, 400, 0.486, 0.486,
                                                                                         0.3, 0.8)
    assert stage_config("wave_sensitivity").rho0s == [10.0, 22.5]
