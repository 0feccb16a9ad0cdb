"""The quick part of the fault-and-fuzz harness (tests/fault_fuzz): every bad input of its table
rejected with a message that names the key or the file (checked in this process: the calls the
stages make before they write anything), one of them through the real stage, and one seeded random
kill of a real run, resumed bit for bit. The full harness (every input through the stage, many kills,
dvc repro, a full disk) is ``python -m tests.fault_fuzz --inputs process --kills 60``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tests.fault_fuzz import cases, faults, inputs
from tests.md_run_helpers import SMALL


def test_every_bad_input_is_rejected_clearly(tmp_path: Path) -> None:
    rows = inputs.bad_inputs(tmp_path, "library")
    classes = (cases.MD_RUN_CASES, cases.MD_BLOW_UP_CASES, cases.INTERFACES_CASES, cases.BIN_FIELDS_CASES,
               cases.FLUX_DENSITY_CASES)
    assert len(rows) == sum(map(len, classes)) + 2   # and the empty multirun, the catalogue's copies
    failed = [(o.case, o.verdict, o.said) for o in rows if o.verdict != "clear"]
    assert not failed


def test_a_bad_input_through_the_stage_is_one_line_and_exit_2(tmp_path: Path) -> None:
    err, traceback_shown = inputs.stage_process("md_run", [*SMALL, f"out_dir={tmp_path / 'o'}", "duration=nan"],
                                                tmp_path)
    # refused by the schema's type check (kinwave.pipeline.schemas.md_run) before run_config's ranges
    assert err == "[kinwave] stage md_run failed: ConfigError: config key 'duration' = nan: must be a finite number"
    assert not traceback_shown
    assert not (tmp_path / "o").exists()  # rejected before any file or folder was made


def test_a_random_kill_that_damaged_a_checkpoint_resumes_bit_for_bit(tmp_path: Path) -> None:
    # (a plain kill: tests/test_md_checkpoint.py)
    # 10 s simulated (4 checkpoints inside the run): killed after 0-3 of them
    short = ("duration=10.0",)
    ref = tmp_path / "reference" / "out"
    assert faults.run_md(tmp_path / "reference", ref, *short).returncode == 0
    fault = faults.random_kill(tmp_path, ref, np.random.default_rng(7), 0, damage=True, extra=short,
                               most_checkpoints=3)
    assert fault.survived and "had already finished" not in fault.detail, fault
