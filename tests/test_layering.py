"""Dependencies between the parts of the package run one way (read statically, nothing imported).

md (Eqs. (1a)-(1b)) knows nothing of what is computed from its trajectories; the analysis
(Figs. 1-2, Eq. (3)) nothing of the studies, the continuum, the interface model or what runs and
publishes them; the continuum (Eqs. (4)-(7)) and the interface model (Figs. 3-4) nothing of each
other, of the studies or of the pipeline; the studies nothing of the pipeline; render and io know
no physics; the pipeline (the stage wrapper, the configs' schemas, the command) no physics and
nothing of what is published; publish (the report, the metrics and the plot data) reads the stages'
outputs, taking result types from the analysis that owns them but nothing of the MD, the continuum,
the interface model or the studies (their theory curves come from the stages' outputs), and draws
nothing. Imports under ``if TYPE_CHECKING:`` are type-only and allowed. No two subpackages import
each other, directly or through others.
"""

from __future__ import annotations

import pytest
from kinwave_imports import SRC, imported_modules, package_modules, subpackage

PHYSICS = {"md", "analysis", "continuum", "interfaces", "studies"}
RUNNERS = {"pipeline", "publish"}  # what runs the stages and what publishes their outputs
FORBIDDEN = {
    "md": {"analysis", "continuum", "interfaces", "studies", "render"} | RUNNERS,
    "analysis": {"studies", "render", "continuum", "interfaces"} | RUNNERS,
    "continuum": {"interfaces", "studies", "render"} | RUNNERS,
    "interfaces": {"md", "analysis", "continuum", "studies", "render"} | RUNNERS,
    "studies": {"render"} | RUNNERS,
    "render": PHYSICS | RUNNERS,
    "io": PHYSICS | {"render"} | RUNNERS,
    "pipeline": PHYSICS | {"render", "publish"},
    "publish": {"md", "continuum", "interfaces", "studies", "pipeline"},   # its page is drawn by render
}


def part_imports(src=SRC) -> dict[str, dict[str, set[str]]]:
    """For each subpackage, the other subpackages it imports at run time, each with the modules
    that import it: ``{"render": {"analysis": {"kinwave.render.md_figures"}}}``."""
    graph: dict[str, dict[str, set[str]]] = {}
    for name, file in package_modules(src).items():
        part = subpackage(name, src)
        if part is None:
            continue
        for imported in imported_modules(file, src):
            other = subpackage(imported, src)
            if other is not None and other != part:
                graph.setdefault(part, {}).setdefault(other, set()).add(name)
    return graph


def violations(graph: dict[str, dict[str, set[str]]]) -> list[str]:
    return [f"{module} imports kinwave.{other} (the {part} layer must not)"
            for part, banned in FORBIDDEN.items()
            for other, modules in sorted(graph.get(part, {}).items()) if other in banned
            for module in sorted(modules)]


def cycles(graph: dict[str, dict[str, set[str]]]) -> list[list[str]]:
    """Every import cycle between subpackages, each as the path around it (a -> b -> a)."""
    found: list[list[str]] = []

    def walk(path: list[str]) -> None:
        for nxt in sorted(graph.get(path[-1], {})):
            if nxt == path[0]:
                found.append(path + [nxt])
            elif nxt not in path and nxt > path[0]:  # each cycle once, from its smallest member
                walk(path + [nxt])

    for start in sorted(graph):
        walk([start])
    return found


def test_layers_import_only_downwards():
    assert violations(part_imports()) == []


def test_no_import_cycle_between_subpackages():
    assert cycles(part_imports()) == []


def test_every_part_of_the_paper_is_a_subpackage():
    parts = {subpackage(m) for m in package_modules()} - {None}
    assert parts >= PHYSICS | {"render", "io"} | RUNNERS


def test_every_part_has_a_row():
    assert {subpackage(m) for m in package_modules()} - {None} == set(FORBIDDEN)


# --- the checks fail where they should -------------------------------------------------------

def _package(tmp_path, files: dict[str, str]):
    src = tmp_path / "src"
    for rel, text in {"__init__.py": "", **files}.items():
        path = src / "kinwave" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        init = path.parent / "__init__.py"
        if not init.exists():
            init.write_text("")
    return src


@pytest.mark.parametrize("importer, statement, expected", [
    ("md/engine.py", "from kinwave.analysis import fields\n", "kinwave.md.engine imports kinwave.analysis"),
    ("md/engine.py", "from ..analysis import fields\n", "kinwave.md.engine imports kinwave.analysis"),
    ("analysis/flux.py", "def f():\n    import kinwave.pipeline.report\n", "kinwave.analysis.flux imports kinwave.pipeline"),
    ("render/figs.py", "from kinwave.analysis.fields import Fields\n", "kinwave.render.figs imports kinwave.analysis"),
    ("io/catalog.py", "from kinwave import md\n", "kinwave.io.catalog imports kinwave.md"),
    ("pipeline/cli.py", "from kinwave.analysis import fields\n", "kinwave.pipeline.cli imports kinwave.analysis"),
    ("pipeline/cli.py", "from kinwave.publish import report\n", "kinwave.pipeline.cli imports kinwave.publish"),
    ("publish/plot_data.py", "import kinwave.md.engine\n", "kinwave.publish.plot_data imports kinwave.md"),
    ("publish/summary.py", "from kinwave.interfaces import theory\n", "kinwave.publish.summary imports kinwave.interfaces"),
    ("continuum/study.py", "from kinwave.interfaces import theory\n", "kinwave.continuum.study imports kinwave.interfaces"),
])
def test_a_forbidden_import_is_caught(tmp_path, importer, statement, expected):
    src = _package(tmp_path, {"analysis/fields.py": "", "md/engine.py": "", "pipeline/report.py": "",
                              "publish/report.py": "", "render/md_figures.py": "", "interfaces/theory.py": "",
                              importer: statement})
    found = violations(part_imports(src))
    assert len(found) == 1 and found[0].startswith(expected), found


def test_a_type_only_import_is_allowed(tmp_path):
    src = _package(tmp_path, {"analysis/fields.py": "",
                              "render/figs.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                                                "    from kinwave.analysis.fields import Fields\n"})
    assert violations(part_imports(src)) == []


def test_a_cycle_through_a_third_package_is_caught(tmp_path):
    src = _package(tmp_path, {"continuum/a.py": "from kinwave.interfaces import b\n",
                              "interfaces/b.py": "from kinwave.studies import c\n",
                              "studies/c.py": "import kinwave.continuum.a\n"})
    assert cycles(part_imports(src)) == [["continuum", "interfaces", "studies", "continuum"]]
