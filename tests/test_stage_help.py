"""``--help`` of a stage: its own parameters with meaning and units, at once, with no heavy import."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STAGES = sorted(p.stem for p in (ROOT / "stages").glob("*.py"))
PROBE = """
import runpy, sys
sys.argv = [{script!r}, "--help"]
runpy.run_path({script!r}, run_name="__main__")
heavy = sorted(m for m in ("numba", "scipy", "matplotlib", "h5py", "pandas") if m in sys.modules)
print("HEAVY:", ",".join(heavy))
"""


@pytest.mark.parametrize("name", STAGES)
def test_help_lists_the_stage_parameters_without_importing_the_physics(name: str) -> None:
    script = f"stages/{name}.py"
    proc = subprocess.run([sys.executable, "-c", PROBE.format(script=script)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert out.startswith(f"stage {name}:"), out[:200]
    own = (ROOT / "conf" / f"{name}.yaml")
    if own.is_file():
        first_key = next(line.split(":")[0] for line in own.read_text().splitlines()
                         if line and line[0].isalpha() and not line.startswith("defaults"))
        assert f"\n{first_key}:" in out
    assert out.rstrip().endswith("HEAVY:"), f"--help imported {out.rsplit('HEAVY:', 1)[-1].strip()}"
