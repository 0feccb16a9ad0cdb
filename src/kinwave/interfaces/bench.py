"""``kinwave bench interfaces``: wall time and memory of the exact interface model run to the end.

Each size runs in its own subprocess (so its peak resident memory is its own), after a warm-up
call that loads the compiled kernel; each run is a full ``simulate`` call (initial state, flux
tables, event loop) until fewer than three interfaces remain. Prints one JSON object a line: one
per size, then a summary with the growth exponent of the median time against N0 and the time per
N0 log N0 relative to the smallest size (O(N log N) means that ratio stays ~1; memory-bound cache
misses make it creep up). Budgets: 1.5 s at N0 = 10^6, 10 s at 10^7; each row gives
budget / median (>= 1 within budget) and the peak resident memory per interface.

``--baseline COMMIT`` measures a former kernel in the same run: that commit's ``src/`` is unpacked
(``git archive``) into a temporary folder, and for each size one process of it and one of this
checkout run seed 0 in turn, ``--repeats`` times; the row gains the medians of both
(``baseline_median_s``, ``same_run_median_s``) and ``speedup`` = baseline / this.

    kinwave bench interfaces [--sizes 1e4,1e5,1e6,1e7] [--repeats 3] [--baseline COMMIT]
"""

from __future__ import annotations

import argparse
import io
import json
import os
import resource
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

BUDGET_SECONDS = {10**6: 1.5, 10**7: 10.0}
T_END = 1e12  # in R L / J0: far beyond the last collision (~4e4 at N0 = 10^7)


def _one_size(n0: int, repeats: int) -> dict[str, object]:
    from kinwave.interfaces.model import simulate

    simulate(100, 0.3, 0.8, [T_END], seed=0, snapshots=False)  # load / compile the kernel
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    seconds, events, final = [], 0, 0
    for seed in range(repeats):
        start = time.perf_counter()
        run = simulate(n0, 0.3, 0.8, [T_END], seed=seed, snapshots=False)
        seconds.append(time.perf_counter() - start)
        events, final = run.n_events, int(run.count[0])
    peak_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    median = float(np.median(seconds))
    row: dict[str, object] = {
        "bench": "interfaces", "n0": n0, "seconds": seconds, "median_s": median,
        "events": events, "final_count": final, "ran_to_end": final < 3,
        "ns_per_event": 1e9 * median / max(events, 1),
        "peak_rss_mb": peak_kb / 1024, "peak_rss_bytes_per_interface": peak_kb * 1024 / n0,
        "rss_growth_bytes_per_interface": (peak_kb - rss_before) * 1024 / n0,
        "loadavg_1min": os.getloadavg()[0],
    }
    if n0 in BUDGET_SECONDS:
        row["budget_s"] = BUDGET_SECONDS[n0]
        row["budget_ratio"] = BUDGET_SECONDS[n0] / median
        row["within_budget"] = median < BUDGET_SECONDS[n0]
    return row


def _run_single(size: int, repeats: int, pythonpath: str | None = None) -> dict[str, object]:
    """One size measured in a fresh process (of the kinwave on ``pythonpath`` when given)."""
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = pythonpath
    proc = subprocess.run([sys.executable, "-m", "kinwave.interfaces.bench", "--single", str(size),
                           "--repeats", str(repeats)], capture_output=True, text=True, check=True, env=env)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _unpacked_source(commit: str, into: str) -> str:
    """``src/`` of ``commit`` of this repository unpacked into ``into``; returns its path."""
    root = Path(__file__).resolve().parents[3]
    archive = subprocess.run(["git", "-C", str(root), "archive", "--format=tar", commit, "src"],
                             capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return str(Path(into) / "src")


def _same_run(size: int, repeats: int, baseline_src: str) -> dict[str, object]:
    """Medians of ``repeats`` alternating runs of seed 0: the baseline's process, then this one's."""
    base, ours = [], []
    for _ in range(repeats):
        base.append(float(_run_single(size, 1, baseline_src)["median_s"]))
        ours.append(float(_run_single(size, 1)["median_s"]))
    b, o = float(np.median(base)), float(np.median(ours))
    return {"baseline_seconds": base, "same_run_seconds": ours, "baseline_median_s": b,
            "same_run_median_s": o, "speedup": b / o}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="kinwave bench interfaces", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", default="1e4,1e5,1e6,1e7", help="comma-separated N0 values")
    parser.add_argument("--repeats", type=int, default=3, help="runs per size (the median is reported)")
    parser.add_argument("--baseline", help="a git commit whose kernel runs beside this one in the same run")
    parser.add_argument("--single", type=float, help=argparse.SUPPRESS)  # internal: one size, this process
    args = parser.parse_args(argv)
    if args.repeats < 1:
        raise SystemExit("--repeats must be >= 1")
    if args.single is not None:
        print(json.dumps(_one_size(int(args.single), args.repeats)), flush=True)
        return 0
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    if min(sizes) < 100:
        raise SystemExit(f"--sizes: each N0 must be >= 100, got {min(sizes)}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        baseline_src = _unpacked_source(args.baseline, tmp) if args.baseline else None
        for size in sizes:
            row = _run_single(size, args.repeats)
            if baseline_src is not None:
                row.update(_same_run(size, args.repeats, baseline_src))
            print(json.dumps(row), flush=True)
            rows.append(row)
    n = np.array([r["n0"] for r in rows], dtype=float)
    t = np.array([r["median_s"] for r in rows])
    per_nlogn = t / (n * np.log(n))
    summary = {
        "bench": "interfaces", "summary": True,
        "growth_exponent": float(np.polyfit(np.log(n), np.log(t), 1)[0]) if n.size > 1 else None,
        "time_per_nlogn_relative_to_smallest": {str(int(k)): float(v / per_nlogn[0]) for k, v in zip(n, per_nlogn)},
        "rss_bytes_per_interface_at_largest": rows[-1]["rss_growth_bytes_per_interface"],
        "all_within_budget": all(r.get("within_budget", True) for r in rows),
        "speedup_against_baseline": {str(r["n0"]): r["speedup"] for r in rows if "speedup" in r} or None,
        "note": "one core; the machine may be shared (see loadavg_1min per row)",
    }
    print(json.dumps(summary), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
