"""`kinwave bench md` prints one JSON object a line with the fields the issue asks for (a tiny run:
this checks the plumbing, not the speed, which only the benchmark itself measures)."""

from __future__ import annotations

import json

import pytest

from kinwave.md import bench, lammps


def test_bench_prints_speeds_and_ratios(capsys: pytest.CaptureFixture[str]) -> None:
    engines = "kinwave-verlet,lammps" if lammps.find_lammps() else "kinwave-verlet"
    code = bench.main(["--sizes", "375", "--steps", "20", "--repeats", "1", "--warmup-time", "0.005",
                       "--engines", engines, "--thread-min-size", "375", "--threads", "1",
                       "--particle-steps", "3750", "--no-install"])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert code == 0
    by_engine = {r["engine"]: r for r in rows}
    for row in rows:
        assert {"engine", "n_particles", "steps", "seconds", "particle_steps_per_s"} <= row.keys()
        assert row["particle_steps_per_s"] == pytest.approx(row["n_particles"] * row["steps"] / row["seconds"])
    assert by_engine["kinwave-verlet"]["n_particles"] == 375 and by_engine["kinwave-verlet"]["steps"] == 20
    if "lammps" in by_engine:
        ours, peer = by_engine["kinwave-verlet"], by_engine["lammps"]
        assert ours["speedup_vs_lammps"] == pytest.approx(ours["particle_steps_per_s"] / peer["particle_steps_per_s"])
    assert by_engine["kinwave-force-kernel-threaded-half-list"]["steps"] == 100  # at least 100 evaluations
    assert by_engine["kinwave-force-kernel-serial-half-list"]["speedup_vs_serial"] == 1.0


def test_default_steps_budget() -> None:
    assert bench.default_steps(375, 1.0e7) == 26667
    assert bench.default_steps(375000, 1.0e7) == 100  # floor of 100 steps


def test_bad_engine_is_refused() -> None:
    with pytest.raises(SystemExit):
        bench.main(["--engines", "gromacs"])


def test_missing_lammps_is_reported_not_hidden(capsys: pytest.CaptureFixture[str],
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KINWAVE_LMP", "/nonexistent/lmp")
    code = bench.main(["--sizes", "375", "--steps", "10", "--repeats", "1", "--warmup-time", "0",
                       "--engines", "kinwave-verlet,lammps", "--no-install"])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert code == 1
    assert rows[0] == {"engine": "lammps", "error": lammps.INSTALL_HINT}
    assert rows[1]["engine"] == "kinwave-verlet" and "speedup_vs_lammps" not in rows[1]


def test_warm_up_is_capped_by_the_particle_step_budget() -> None:
    _, _, state = bench.flowing_state(375, warmup_time=0.01, seed=0)
    assert state.step == 200  # 0.01 s of dt = 5e-5, no cap
    _, _, state = bench.flowing_state(375, warmup_time=0.01, seed=0, warmup_particle_steps=375 * 30)
    assert state.step == 30
