"""Write the HTML page `dvc plots show` and `dvc plots diff` fill (.dvc/plots/offline.html), with
vega, vega-lite and vega-embed inlined, so that the plots render with no network.

DVC's own page loads the three libraries from a CDN (dvc_render.vega.VegaRenderer.SCRIPTS), so its
vega plots are blank offline. A custom template (``plots.html_template`` in .dvc/config) replaces
that page; this one has no ``{scripts}`` placeholder, so those CDN tags are never added, and carries
the same versions of the three libraries in its own ``<script>`` elements. Rebuild it from the
packages of the npm registry, unpacked (``npm pack vega@5.20.2 vega-lite@5.2.0 vega-embed@6.18.2``,
then ``tar xzf`` each into a folder of its name without ``.tgz``)::

    .venv/bin/python scripts/plots_template.py /tmp/npm   # the folder holding the three unpacked packages
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEMPLATE = ROOT / ".dvc" / "plots" / "offline.html"

# The versions dvc_render's page loads (VegaRenderer.SCRIPTS), and each package's minified build.
LIBRARIES = (("vega", "5.20.2", "build/vega.min.js"),
             ("vega-lite", "5.2.0", "build/vega-lite.min.js"),
             ("vega-embed", "6.18.2", "build/vega-embed.min.js"))

# dvc_render's PAGE_HTML with the libraries in place of its {scripts}; {refresh_tag} and {plot_divs}
# are the placeholders DVC fills.
PAGE = """<!DOCTYPE html>
<html>
<head>
    {{refresh_tag}}
    <meta charset="utf-8">
    <title>DVC Plot</title>
    <!-- Written by scripts/plots_template.py: {versions}, inlined so that the plots render with
         no network. Their licenses follow.
{licenses}
    -->
{scripts}
    <style>
        table {{
            border-spacing: 15px;
        }}
    </style>
</head>
<body>
    {{plot_divs}}
</body>
</html>
"""


def script(name: str, version: str, code: str) -> str:
    """One library as an inline ``<script>`` element (its source may not close the element)."""
    if "</script" in code.lower():
        raise ValueError(f"{name}@{version} holds '</script': it cannot be inlined as it is")
    for placeholder in ("{scripts}", "{plot_divs}", "{refresh_tag}"):
        if placeholder in code:
            raise ValueError(f"{name}@{version} holds DVC's placeholder {placeholder}: DVC would replace it")
    digest = hashlib.sha256(code.encode()).hexdigest()
    return f'    <script data-library="{name}@{version}" data-sha256="{digest}">\n{code}\n    </script>'


def page(packages: Path) -> str:
    """The template from the unpacked packages under ``packages`` (``<name>-<version>/package/``)."""
    parts, licenses = [], []
    for name, version, build in LIBRARIES:
        folder = packages / f"{name}-{version}" / "package"
        found = json.loads((folder / "package.json").read_text())["version"]
        if found != version:
            raise ValueError(f"{folder}: version {found}, expected {version}")
        parts.append(script(name, version, (folder / build).read_text(encoding="utf8")))
        notice, _, terms = (folder / "LICENSE").read_text(encoding="utf8").partition("\n\n")
        licenses.append((f"{name}@{version}: {notice.strip()}", terms.strip().replace("--", "- -")))
    versions = ", ".join(f"{name}@{version}" for name, version, _ in LIBRARIES)
    return PAGE.format(versions=versions, licenses=license_text(licenses), scripts="\n".join(parts))


def license_text(licenses: list[tuple[str, str]]) -> str:
    """Each library's copyright notice, then the terms: once when all three are the same BSD terms."""
    if len({terms for _, terms in licenses}) == 1:
        return "\n".join(notice for notice, _ in licenses) + "\n\n" + licenses[0][1]
    return "\n\n".join(f"{notice}\n\n{terms}" for notice, terms in licenses)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("packages", type=Path, help="folder holding the unpacked npm packages")
    args = parser.parse_args()
    TEMPLATE.parent.mkdir(parents=True, exist_ok=True)
    TEMPLATE.write_text(page(args.packages), encoding="utf8")
    print(TEMPLATE)


if __name__ == "__main__":
    main()
