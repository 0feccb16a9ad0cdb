"""`kinwave bench interfaces` runs and prints one JSON object a line (no timing is asserted)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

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


@pytest.mark.slow
def test_baseline_runs_a_commits_kernel_beside_this_one():
    """--baseline HEAD: the committed kernel, unpacked from git, timed in turn with this checkout's;
    both run the same seed, so both ran to the end and the speedup is their ratio of medians."""
    proc = subprocess.run([sys.executable, "-m", "kinwave.cli", "bench", "interfaces", "--sizes", "1e3",
                           "--repeats", "1", "--baseline", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    row, summary = (json.loads(line) for line in proc.stdout.splitlines())
    assert len(row["baseline_seconds"]) == len(row["same_run_seconds"]) == 1
    assert row["speedup"] == row["baseline_median_s"] / row["same_run_median_s"] > 0
    assert summary["speedup_against_baseline"] == {"1000": row["speedup"]}
