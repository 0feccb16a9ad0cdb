"""Progress lines: a line every few seconds in a log, the rate measured without the first chunk."""

from __future__ import annotations

import io

import pytest

from kinwave.io.progress import Progress


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_a_log_gets_a_line_every_interval_not_every_update() -> None:
    clock, out = FakeClock(), io.StringIO()
    bar = Progress(1000, label="MD verlet", stream=out, log_interval=5.0, clock=clock)
    for _ in range(100):          # 100 updates, 0.2 s apart: 20 s in all
        clock.t += 0.2
        bar.update(10)
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    assert len(lines) == 4        # at t = 5, 10, 15 and the last (all done) at t = 20
    assert lines[-1].startswith("MD verlet: 1000/1000 steps (100 %)")


def test_rate_and_time_left_leave_out_the_first_chunk() -> None:
    """The first chunk takes 30 s (compilation); then 100 steps/s. The rate is 100 steps/s, not
    the mean over the whole run, and the time left follows from it."""
    clock, out = FakeClock(), io.StringIO()
    bar = Progress(10_000, label="MD", stream=out, log_interval=1e9, clock=clock)
    clock.t = 30.0
    bar.update(100)
    for _ in range(10):
        clock.t += 1.0
        bar.update(100)
    assert bar.rate() == pytest.approx(100.0)
    assert "left 1:29" in bar.line()   # 8900 steps left at 100 steps/s = 89 s


def test_a_terminal_line_is_redrawn_in_place() -> None:
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    clock, out = FakeClock(), Tty()
    bar = Progress(10, label="MD", stream=out, tty_interval=0.5, clock=clock)
    for _ in range(10):
        clock.t += 1.0
        bar.update(1)
    bar.close()
    text = out.getvalue()
    assert text.count("\r") == 10 and text.endswith("\n") and text.count("\n") == 1


def test_negative_total_is_refused() -> None:
    with pytest.raises(ValueError, match="total"):
        Progress(-1, label="x")


def test_an_md_run_reports_its_progress_in_a_log(capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    from kinwave.md import Grains, Tube, initial_state, run

    tube, grains = Tube(length=3.0), Grains()
    state = initial_state(tube, grains, 10.0, velocity_scale=10.0, rng=np.random.default_rng(0))
    run(state, tube, grains, dt=5e-5, n_steps=400, sample_every=100, progress=True)
    lines = capsys.readouterr().err.splitlines()
    assert lines and lines[-1].startswith("MD verlet: 400/400 steps (100 %), t = 0.020 s")


def test_phases_tell_and_keep_the_time_of_each():
    import io

    from kinwave.io.progress import Phases

    t = iter([0.0, 2.0, 2.5, 7.5])
    out = io.StringIO()
    phases = Phases("study", stream=out, clock=lambda: next(t))
    phases.mark("warm-up")
    phases.start("observables: 4 runs")
    phases.mark("stability")
    phases.mark("observables")
    assert phases.seconds == {"warm-up": 2.0, "stability": 0.5, "observables": 5.0}
    assert out.getvalue().splitlines() == ["study: warm-up done in 2.0 s", "study: observables: 4 runs",
                                           "study: stability done in 0.5 s", "study: observables done in 5.0 s"]
