"""``python -m tests.fault_fuzz``: the bad inputs and the faults, as Markdown tables, and the counts
as the last line (JSON)."""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

import tests.fault_fuzz
from tests.fault_fuzz.faults import Fault, faults
from tests.fault_fuzz.inputs import Outcome, bad_inputs


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(c.replace("|", "/") for c in row) + " |" for row in rows]
    return "\n".join(lines)


def counts(inputs: list[Outcome], found: list[Fault]) -> dict[str, int]:
    return {"bad_inputs_tried": len(inputs),
            "clear": sum(o.verdict == "clear" for o in inputs),
            "unclear": sum(o.verdict == "unclear" for o in inputs),
            "silent": sum(o.verdict == "silent" for o in inputs),
            "faults_injected": len(found), "faults_survived": sum(f.survived for f in found)}


def main(argv: list[str] | None = None) -> dict[str, int]:
    ap = argparse.ArgumentParser(prog="python -m tests.fault_fuzz",
                                 description=tests.fault_fuzz.__doc__.splitlines()[0])
    ap.add_argument("--inputs", choices=("library", "process"), default="library")
    ap.add_argument("--kills", type=int, default=20, help="random SIGKILLs of md_run (default 20)")
    ap.add_argument("--seed", type=int, default=0, help="seeds the kill times")
    ap.add_argument("--work", type=Path, default=None, help="folder for the throwaway runs")
    ap.add_argument("--no-faults", action="store_true", help="the bad inputs only")
    args = ap.parse_args(argv)
    work = args.work or Path(tempfile.mkdtemp(prefix="kinwave-fault-fuzz-"))
    work.mkdir(parents=True, exist_ok=True)
    clock = time.perf_counter()
    inputs = bad_inputs(work, args.inputs)
    print(f"## Bad inputs ({args.inputs})\n")
    print(_table(["input", "expected in the message", "verdict", "what happened"],
                 [[o.case, o.expected, o.verdict, o.said] for o in inputs]))
    found: list[Fault] = []
    if not args.no_faults:
        try:
            found = faults(work, args.kills, np.random.default_rng(args.seed))
        except Exception:  # noqa: BLE001 - a harness failure is reported, not hidden
            traceback.print_exc()
            raise
        print("\n## Faults\n")
        print(_table(["fault", "detail", "survived", "note"],
                     [[f.kind, f.detail, "yes" if f.survived else "NO", f.note] for f in found]))
    summary = counts(inputs, found)
    summary["wall_s"] = round(time.perf_counter() - clock, 1)
    print("\n" + json.dumps(summary))
    if args.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return summary


if __name__ == "__main__":
    main()
