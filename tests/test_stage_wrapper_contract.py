"""The stage wrapper's promise: outputs are written aside and renamed onto their final paths only
when the stage has succeeded, so a failing stage leaves the previous good output as it was.

Guards a wrapper that writes straight to the final path: the final file would change while the
stage runs, and a failing stage's clean-up would then delete the previous good output.
"""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from kinwave.pipeline.stage_wrapper import run_stage


def _run(tmp_path, text: str, *, fail: bool, seen: list[str]) -> None:
    final = tmp_path / "out" / "result.txt"

    def fn(cfg, out) -> None:
        out.text(final, text)
        seen.append(final.read_text() if final.exists() else "<absent>")  # the final path, mid-stage
        if fail:
            raise ValueError("the stage fails after writing its output")

    run_stage("contract_probe", fn, OmegaConf.create({"seed": 0, "out_dir": str(tmp_path / "out")}))


def test_a_failing_stage_leaves_the_previous_output_untouched(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)   # the project root of run_stage: its catalogue and run records
    final = tmp_path / "out" / "result.txt"
    seen: list[str] = []
    _run(tmp_path, "good", fail=False, seen=seen)
    assert final.read_text() == "good" and seen == ["<absent>"]   # nothing at the final path until done
    with pytest.raises(SystemExit) as exc:
        _run(tmp_path, "bad", fail=True, seen=seen)
    assert exc.value.code == 2
    assert seen[-1] == "good"              # while the failing stage ran, the final path kept the good bytes
    assert final.read_text() == "good"     # and after it failed
    assert list(final.parent.glob(".result.txt.tmp-*")) == []   # nothing half-written left behind
