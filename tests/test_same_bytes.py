"""Same config, seed and code give the same bytes in every output, in any folder.

The reduced chain md_run -> bin_fields -> flux_density (6 cm tube, 90 discs, 4 s), and a reduced
interfaces stage (whose speed-against-error study measures seconds), run twice, in two
project folders, at different times; every file under ``data/`` (trajectory, final state, fields,
figures, JSON, catalogue indexes) must be byte for byte the same. Within one folder, md_run into a
second out_dir gives the same trajectory, final state and index. What does differ between the
runs (time, host, commit, wall time) is only in the untracked run records under ``.kinwave/``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MD = ["rho0=15", "seed=0", "duration=4.0", "tube.length=6.0", "progress=false"]
CHAIN = [
    ("md_run", [*MD, "out_dir=data/md"]),
    ("bin_fields", ["trajectory=data/md/trajectory.h5", "fields.n_regions=6", "fig1.t_end=1.0",
                    "scene.length=6.0", "scene.rho0=15",
                    "out_dir=data/bf", "figures_dir=data/bf"]),
    # a 4 s record: 2 s of steady data kept (the paper scene keeps 5), probes of 0.25 s (not 0.5)
    ("flux_density", ["fields_file=data/bf/fields.h5", "flux.n_blocks=5", "steady.min_remaining=2.0",
                      "steady.probe=0.25", "out_dir=data/fd", "figures_dir=data/fd"]),
    # its speed-against-error figure is against steps; the measured seconds go to timings_file
    ("interfaces", ["n0=200", "fig3.n0=40", "contrast.runs_paper=2", "contrast.runs_many=4", "contrast.n_linear=6",
                    "contrast.n_log=6", "slope.runs=4", "count.n0=60", "count.seeds=10", "march.n0=200",
                    "march.steps=[10,30]", "march.repeats=1", "out_dir=data/if", "figures_dir=data/if"]),
]


def _run(stage: str, args: list[str], cwd: Path) -> None:
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, f"{stage} {args}:\n{proc.stderr[-3000:]}"


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_the_reduced_chain_gives_the_same_bytes_in_two_folders(tmp_path):
    projects = [tmp_path / "one", tmp_path / "two"]
    for project in projects:
        project.mkdir()
        (project / "dvc.yaml").write_text("stages: {}\n")
        for stage, args in CHAIN:
            _run(stage, args, project)
    _run("md_run", [*MD, "out_dir=data/md_again"], projects[0])

    one, two = (_files(p / "data") for p in projects)
    assert sorted(two) == sorted(k for k in one if not k.startswith("md_again/"))
    assert {"md/trajectory.h5", "md/final_state.npz", "md/md_run.catalog.json", "bf/fields.h5",
            "bf/fig1_fields.png", "bf/bin_fields.catalog.json", "fd/flux_density.json",
            "fd/fig2_flux_density.png", "fd/flux_density.catalog.json", "if/interfaces_speed_vs_error.png",
            "if/interfaces.json", "if/interfaces.h5", "if/fig4_contrast.pdf"} <= set(two)
    differ = [name for name in two if one[name] != two[name]]
    assert differ == [], f"outputs that differ between two identical runs: {differ}"
    again = {k.split("/", 1)[1]: v for k, v in one.items() if k.startswith("md_again/")}
    assert again == {k.split("/", 1)[1]: v for k, v in one.items() if k.startswith("md/")}
    # what varies is kept, untracked, beside the project
    records = [p / ".kinwave" / "runs" / "md_run.json" for p in projects]
    assert all(r.is_file() for r in records) and records[0].read_bytes() != records[1].read_bytes()


@pytest.mark.parametrize("suffix", [".png", ".pdf", ".svg"])
def test_a_figure_saved_twice_has_the_same_bytes(tmp_path, suffix):
    import time

    from matplotlib.figure import Figure

    from kinwave.io import safe_write

    def save(name: str) -> bytes:
        fig = Figure()
        ax = fig.add_subplot()
        ax.plot([0, 1], [0, 1], clip_on=True)
        ax.set_title("t = 0.486 R L / J0")
        return safe_write.save_figure(fig, tmp_path / f"{name}{suffix}", dpi=150).read_bytes()

    first = save("a")
    time.sleep(1.1)  # PDF dates have a resolution of one second
    assert save("b") == first
