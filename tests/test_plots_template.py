"""`dvc plots show` renders with no network: .dvc/config names the page .dvc/plots/offline.html, which
carries vega, vega-lite and vega-embed itself (scripts/plots_template.py) and leaves no place for the
CDN tags DVC's own page would load them with."""

from __future__ import annotations

import configparser
import hashlib
import importlib.util
import re

import pytest
from dvc_pipeline import ROOT
from dvc_render import render_html
from dvc_render.vega import VegaRenderer

TEMPLATE = ROOT / ".dvc" / "plots" / "offline.html"

spec = importlib.util.spec_from_file_location("plots_template", ROOT / "scripts" / "plots_template.py")
plots_template = importlib.util.module_from_spec(spec)
spec.loader.exec_module(plots_template)  # type: ignore[union-attr]

SCRIPT = re.compile(r'<script data-library="([^"]+)" data-sha256="([0-9a-f]{64})">\n(.*?)\n    </script>', re.S)


def test_dvc_config_names_the_offline_template():
    config = configparser.ConfigParser()
    config.read(ROOT / ".dvc" / "config")
    assert (ROOT / ".dvc" / config['plots']["html_template"].strip()).resolve() == TEMPLATE


def test_the_template_inlines_the_three_libraries_dvc_render_loads():
    page = TEMPLATE.read_text(encoding="utf8")
    found = SCRIPT.findall(page)
    assert [lib for lib, _, _ in found] == [f"{name}@{version}" for name, version, _ in plots_template.LIBRARIES]
    for lib, digest, code in found:  # the code is the package's build as written, not a stub
        assert hashlib.sha256(code.encode()).hexdigest() == digest and len(code) > 50_000, lib
    # the versions DVC's own page loads from the CDN
    for name, version, _ in plots_template.LIBRARIES:
        assert f"npm/{name}@{version}" in VegaRenderer.SCRIPTS
    assert "{plot_divs}" in page and "{scripts}" not in page
    assert "src=" not in re.sub(SCRIPT, "", page)


def test_a_page_rendered_with_it_loads_nothing_from_the_network(tmp_path):
    renderer = VegaRenderer([{"rho": 1.0, "j": -2.0, "rev": "HEAD", "filename": "f.csv", "field": "j"}], "flux",
                            template="linear", x="rho", y="j")
    out = render_html([renderer], tmp_path / "index.html", html_template=TEMPLATE)
    page = (tmp_path / "index.html").read_text(encoding="utf8")
    assert out and "vegaEmbed(" in page
    assert not re.search(r"<script[^>]*\ssrc=", page)


@pytest.mark.parametrize("bad", ["x</script>y", "a{plot_divs}b"])
def test_code_that_would_break_the_page_is_refused(bad):
    with pytest.raises(ValueError, match="vega@1"):
        plots_template.script("vega", "1", bad)
