"""`kinwave bench md` prints one JSON object a line with its fields (engine, size, steps, seconds, rate, ratios) (a tiny run:
this checks the plumbing, not the speed, which only the benchmark itself measures)."""

from __future__ import annotations

import json

import pytest

from kinwave.md import bench, lammps


def test_bench_prints_speeds_and_ratios(capsys: pytest.CaptureFixture[str]) -> None:
    engines = "kinwave-verlet,lammps" if lammps.find_lammps() else "kinwave-verlet"
    code = bench.main(["--sizes", "375", "--steps", "20", "--repeats", "1", "--warmup-time", "0.005",
                       "--engines", engines, "--thread-min-size", "375", "--threads", "1",
                       "--particle-steps", "3750"])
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


def test_bad_baseline_variant_is_refused_before_any_worktree(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        bench.main(["--baseline", "ee5e1b2+fast"])
    assert "REV+nocontract" in capsys.readouterr().err


def test_missing_lammps_is_reported_not_hidden(capsys: pytest.CaptureFixture[str],
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KINWAVE_LMP", "/nonexistent/lmp")
    code = bench.main(["--sizes", "375", "--steps", "10", "--repeats", "1", "--warmup-time", "0",
                       "--engines", "kinwave-verlet,lammps"])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert code == 1
    assert rows[0] == {"engine": "lammps", "error": lammps.INSTALL_HINT}
    assert rows[1]["engine"] == "kinwave-verlet" and "speedup_vs_lammps" not in rows[1]


def test_warm_up_is_capped_by_the_particle_step_budget() -> None:
    _, _, state = bench.flowing_state(375, warmup_time=0.01, seed=0)
    assert state.step == 200  # 0.01 s of dt = 5e-5, no cap
    _, _, state = bench.flowing_state(375, warmup_time=0.01, seed=0, warmup_particle_steps=375 * 30)
    assert state.step == 30


def test_every_variant_is_compiled_before_it_is_timed(capsys: pytest.CaptureFixture[str],
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    """A cold numba cache must not be timed: each integrator and thread count first runs
    COMPILE_STEPS untimed steps, then its timed repeats."""
    calls: list[tuple[str, int, int]] = []

    def spy(integrator: str, threads: int = 1):
        # what the bench calls, in order, is what is checked: no kernel needs to run (the threaded
        # kernels' first compile alone takes ~30 s; tests/test_md_threads.py runs them)
        def timed(state, tube, grains, steps):
            calls.append((integrator, threads, steps))
            return 1e-4 * steps, {"cpu_seconds": 1e-4 * steps}
        return timed

    monkeypatch.setattr(bench, "_time_kinwave", spy)
    assert bench.main(["--sizes", "375", "--steps", "20", "--repeats", "2", "--warmup-time", "0",
                       "--engines", "kinwave-verlet,kinwave-gear5", "--thread-min-size", "375",
                       "--threads", "1,2", "--particle-steps", "3750"]) == 0
    variants = {(i, t) for i, t, _ in calls}
    assert variants == {("verlet", 1), ("gear5", 1), ("verlet", 2), ("gear5", 2)}
    for variant in variants:
        assert [s for i, t, s in calls if (i, t) == variant] == [bench.COMPILE_STEPS, 20, 20], variant


def test_lammps_is_never_installed_unless_asked(capsys: pytest.CaptureFixture[str],
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KINWAVE_LMP", "/nonexistent/lmp")
    monkeypatch.setattr(bench.lammps, "find_lammps", lambda: None)

    def no_install(*args, **kwargs):
        raise AssertionError(f"bench ran {args} without --install-lammps")

    monkeypatch.setattr(bench.subprocess, "run", no_install)
    assert bench.main(["--sizes", "375", "--steps", "10", "--repeats", "1", "--warmup-time", "0",
                       "--engines", "lammps"]) == 1
