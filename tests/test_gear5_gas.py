"""Gear-5's energy bias (docs/md.md, "Gear-5 in an elastic gas") and the elastic-gas script's rows.

The step matrix of the six-value Gear corrector on x'' = -w^2 x (scripts/gear5_stability.py): the
velocity-dependent set (c0 = 3/20) amplifies the oscillation at every w dt, the position-only set
(c0 = 3/16) damps it below w dt ~ 0.33; both are unstable past w dt ~ 0.4. Exact linear algebra,
so the signs are tested, and the magnitudes the docs quote to their printed digits.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_velocity_dependent_corrector_amplifies_an_undamped_oscillation():
    stab = _script("gear5_stability")
    for z in (0.1, 0.2, 0.3):
        assert stab.principal_growth(z, stab.CORRECTORS["3/20"]) > 0
        assert stab.principal_growth(z, stab.CORRECTORS["3/16"]) < 0
    # the numbers docs/md.md quotes (growth over one period at w dt = 0.2), to their printed digits
    per_period = {name: (1 + stab.principal_growth(0.2, c)) ** (2 * 3.141592653589793 / 0.2) - 1
                  for name, c in stab.CORRECTORS.items()}
    assert per_period["3/20"] == pytest.approx(5.7e-6, abs=0.05e-6)
    assert per_period["3/16"] == pytest.approx(-1.1e-5, abs=0.05e-5)
    assert stab.principal_growth(0.5, stab.CORRECTORS["3/16"]) > 0


def test_a_tiny_step_has_no_growth_to_round_off():
    """Consistency: as w dt -> 0 the step matrix tends to the exact rotation (|lambda| -> 1); its
    growth falls as (w dt)^8 (1.8e-7 at 0.2, 7e-10 at 0.1), below 1e-20 at w dt = 1e-3, so 1e-12
    leaves room for the eigenvalue solver's round-off only."""
    stab = _script("gear5_stability")
    assert abs(stab.principal_growth(1e-3, stab.CORRECTORS["3/20"])) < 1e-12


def test_a_blow_up_is_a_row_not_a_traceback():
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "elastic_gas.py"), "--integrators",
                           "gear5,verlet", "--dts", "2e-4", "--duration", "0.5", "--velocity-scale", "100"],
                          capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r["integrator"] for r in rows] == ["gear5", "verlet"]
    for row in rows:
        assert "overlaps" in row["blow_up"]["message"] and row["blow_up"]["t_s"] <= 0.5
