"""conf/paper.yaml holds the paper's numbers once: every entry quotes the paper, the stage configs
read the numbers from it rather than typing them, and conf/sweep.yaml is the paper's rho0 grid."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

CONF = Path(__file__).resolve().parents[1] / "conf"
# the paper's TeX, beside the checkout (the repository names no path of one machine)
PAPER_TEX = CONF.parents[1] / "shared" / "paper" / "lee-leibig-1994-density-waves.tex"
PAPER = OmegaConf.to_container(OmegaConf.load(CONF / "paper.yaml"))
# numbers only the paper would give: its U(rho0) values and errors, rho0 = 18.7 / 22.5, t = .486,
# the 33 interfaces, k_n
DISTINCTIVE = [-41.0, 113.0, 18.7, 22.5, 0.486, 33, 1.0e6, 11.0]
# Regular grids of a stage's own design, left out of the scan: eq3_across_runs's rho0 grid runs from
# 10 to 25 in steps of 1.25 (and 0.5 over the rise of J), so its 11th point is 22.5 by arithmetic,
# not by reference to the paper's fourth density (its paper_scene run set reads those from paper.yaml)
GRIDS = [("eq3_across_runs.yaml", ("run_sets", "grid", "rho0s"))]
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


def paper_tex() -> str:
    """The paper's TeX, found beside the checkout (../shared/paper); missing: a skip on a developer's
    machine, a failure in CI (CI=true), where a copy of shared/ sits beside the clone."""
    if not PAPER_TEX.is_file():
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(f"the paper's TeX is missing: {PAPER_TEX} (CI must provide shared/ beside the clone)")
        pytest.skip(f"the paper's TeX is not beside this checkout: {PAPER_TEX}")
    return PAPER_TEX.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def tex() -> str:
    return canonical(tex_to_text(paper_tex()))


@pytest.mark.parametrize("name", [n for n, _ in entries(PAPER)])
def test_each_quote_is_the_papers_words(tex, name):
    """Every quote, symbols and non-ASCII ones included, is in the TeX (both written canonically)."""
    quote = dict(entries(PAPER))[name]["quote"]
    for part in quote.split(" ... "):
        assert canonical(part) in tex, (name, part)


@pytest.mark.parametrize("name", [n for n, _ in entries(PAPER)])
def test_each_value_is_in_its_own_quote(name):
    """The number an entry gives is the number its quote states (a retyped value that no longer
    matches the paper's words fails here, whatever else reads it)."""
    e = dict(entries(PAPER))[name]
    if name in NOT_IN_QUOTE:
        assert e["value"] == NOT_IN_QUOTE[name][0], name
        return
    stated = quoted_numbers(e["quote"])
    for x in numbers(e["value"]):
        assert any(math.isclose(x, q, rel_tol=1e-9) for q in stated), (name, x, sorted(stated))


# Entries whose value the quote does not write as a number: (value, why)
NOT_IN_QUOTE = {
    "md.g": (981.0, "the paper names gravity but prints no value: standard g"),
    "md.integrator": ("gear5", "the paper says 'fifth order predictor-corrector'"),
    "continuum.shear_layer_in_diameters": (1.0, "'of order of D': one diameter"),
    "interfaces.linear_rise": (None, "a shape, no number"),
}

# TeX to plain text: the paper's own macros, the symbols its quotes use
_MACROS = (("\\Mz", "M(0)"), ("\\Mt", "M(t)"), ("\\nz", "N_0"), ("\\nt", "N(t)"), ("\\rzero", "\\rho_o"),
           ("\\flxdens", "j(\\rho)"))
_SYMBOLS = (("\\rho", "ρ"), ("\\gamma", "γ"), ("\\times", "×"), ("\\pm", "±"), ("\\approx", "≈"),
            ("\\cdot", "·"))


def tex_to_text(text: str) -> str:
    """The TeX with its macros expanded and its symbols written as the quotes write them."""
    for macro, meaning in _MACROS + _SYMBOLS:
        text = re.sub(re.escape(macro) + r"(?![A-Za-z])", lambda _m, s=meaning: s, text)
    return text


def canonical(text: str) -> str:
    """Text without TeX markup ($ { } \\ ~), with ASCII minus signs, and without any white space
    (TeX spaces around _ ^ and line breaks are not the paper's words)."""
    text = text.replace("\u2212", "-").replace("i.e.", "ie")
    for mark in ("$", "{", "}", "\\", "~"):
        text = text.replace(mark, "")
    return "".join(text.split())


def quoted_numbers(quote: str) -> set[float]:
    """The numbers a quote states: 5.0 × 10^-5, 10,000, .486, 2W/3 (a fraction of W), 5 ms (in s)
    and plain ones."""
    q = quote.replace("\u2212", "-")
    found = {float(m.replace(",", "")) * 10.0 ** int(e)
             for m, e in re.findall(r"(\d[\d.]*)\s*×\s*10\^\{?(-?\d+)", q)}
    found |= {float(m) * 1e-3 for m in re.findall(r"(\d+\.?\d*)\s*ms\b", q)}
    found |= {float(a) / float(b) for a, b in re.findall(r"(\d+)\s*[A-Za-z]?\s*/\s*(\d+)", q)}
    found |= {float(m.replace(",", "")) for m in re.findall(r"-?(?:\d{1,3}(?:,\d{3})+|\d+\.?\d*|\.\d+)", q)}
    return found


@pytest.mark.parametrize("path", STAGE_CONFIGS, ids=lambda p: p.name)
def test_stage_configs_type_no_number_of_the_paper(path):
    raw = OmegaConf.to_container(OmegaConf.load(path))  # uninterpolated: what the file types
    for file, keys in GRIDS:
        if path.name == file:  # a regular grid whose points fall on a paper number by arithmetic
            node = raw
            for key in keys[:-1]:
                node = node[key]
            node.pop(keys[-1])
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
    assert stage_config("wave_sensitivity").rho0s == [row[0] for row in PAPER["waves"]["wave_velocity"]["value"]]
