"""`kinwave bench interfaces` runs and prints one JSON object a line (no timing is asserted)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bench_prints_json_lines():
    env = dict(os.environ)
    proc = subprocess.run([sys.executable, "-m", "kinwave.cli", "bench", "interfaces", "--sizes", "1e3,4e3",
                           "--repeats", "1"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r.get("n0") for r in rows[:2]] == [1000, 4000]
    assert all(r["ran_to_end"] and r["final_count"] == 2 and r["events"] == r["n0"] - 2 for r in rows[:2])
    assert rows[2]["summary"] and set(rows[2]["time_per_nlogn_relative_to_smallest"]) == {"1000", "4000"}
