"""A read-only output folder stops a stage at its start, with exit 2 and one line naming the folder,
and the finished result in it stays as it was.

Root ignores permission bits; the test then runs the stage as root without the capabilities that
override them (``setpriv --bounding-set=-dac_override,-dac_read_search``), so a folder of mode 0555
is read-only for it as for any user.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# the reduced interfaces stage of tests/test_same_bytes.py: about 5 s
REDUCED = ["n0=200", "fig3.n0=40", "contrast.runs_paper=2", "contrast.runs_many=4", "contrast.n_linear=6",
           "contrast.n_log=6", "slope.runs=4", "count.n0=60", "count.seeds=10", "march.n0=200",
           "march.steps=[10,30]", "march.repeats=1", "workers=1"]
AS_ROOT = os.geteuid() == 0


def _run(args: list[str], cwd: Path, *, unprivileged: bool = False) -> subprocess.CompletedProcess[str]:
    prefix = ["setpriv", "--bounding-set=-dac_override,-dac_read_search"] if unprivileged and AS_ROOT else []
    return subprocess.run([*prefix, sys.executable, str(ROOT / "stages" / "interfaces.py"), *REDUCED, *args],
                          cwd=cwd, env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True, text=True,
                          timeout=300)


@pytest.mark.skipif(AS_ROOT and shutil.which("setpriv") is None,
                    reason="running as root without util-linux's setpriv, which drops the override of permissions")
def test_a_read_only_output_folder_stops_the_stage_at_its_start_and_keeps_the_result(tmp_path):
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")
    out = tmp_path / "out"
    first = _run([f"out_dir={out}", f"figures_dir={out}"], tmp_path)
    assert first.returncode == 0, first.stderr[-3000:]
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    out.chmod(0o555)
    try:
        again = _run([f"out_dir={out}", f"figures_dir={out}", "seed=1"], tmp_path, unprivileged=True)
    finally:
        out.chmod(0o755)
    assert again.returncode == 2, again.stderr[-3000:]
    last = again.stderr.strip().splitlines()[-1]
    assert f"output folder {out} is not writable: Permission denied" in last, last
    assert "Traceback" not in again.stderr and "march" not in again.stderr   # nothing was computed
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_an_output_folder_below_a_file_is_refused_naming_it(tmp_path):
    from kinwave.io import safe_write

    (tmp_path / "a_file").write_text("")
    with pytest.raises(PermissionError, match=r"output folder .*a_file/out .*nearest existing path .*a_file\b"):
        safe_write.check_writable(tmp_path / "a_file" / "out")
    safe_write.check_writable(tmp_path / "new" / "folder")   # a writable parent: fine, and nothing made
    assert not (tmp_path / "new").exists() and sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]
