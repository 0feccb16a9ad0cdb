"""A step in which two discs may close in by more than engine.max_step (2a by default) is refused,
naming a disc and its speed: beyond it two discs can pass through each other between two steps,
never seen in contact. A common motion of all discs is not limited."""

from __future__ import annotations

import numpy as np
import pytest

from kinwave import md
from kinwave.md.state import State

TUBE, GRAINS = md.Tube(width=1.0, length=3.0, gravity=0.0), md.Grains()
DT = 5e-5


def _head_on(speed: float) -> State:
    """Two discs 1 cm apart on the tube's axis, approaching each other at +-speed."""
    pos = np.array([[0.5, 1.0], [0.5, 2.0]])
    vel = np.array([[0.0, speed], [0.0, -speed]])
    return State(pos, vel)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_discs_at_1e4_cm_per_s_are_refused_not_passed_through(integrator: str) -> None:
    # 1e4 cm/s x 5e-5 s = 0.5 cm = 5 a a step each: the pair closes in by 10 a a step
    with pytest.raises(md.BlowUpError, match=r"step 0 .*two discs may close in by 1 cm in one step \(disc [01], "
                                             r"the farthest from the mean velocity, moves at 1e\+04 cm/s\), "
                                             r"more than the limit max_step = 0\.2 cm \(2 a\)"):
        md.run(_head_on(1e4), TUBE, GRAINS, dt=DT, n_steps=200, integrator=integrator, sample_every=10)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_a_state_at_1e200_cm_per_s_does_not_run(integrator: str) -> None:
    st = State(np.array([[0.5, 1.0], [0.5, 2.0], [0.3, 2.6]]), np.zeros((3, 2)))
    st.velocities[1] = (0.0, 1e200)
    with pytest.raises(md.BlowUpError, match=r"step 0 .*\(disc 1, the farthest from the mean velocity, moves at 1e\+200 cm/s\)"):
        md.run(st, TUBE, GRAINS, dt=DT, n_steps=10, integrator=integrator, sample_every=1)


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_just_below_the_limit_the_discs_collide(integrator: str) -> None:
    # +-1900 cm/s: the pair closes in by 1.9 a a step (limit 2 a); it is seen in contact and bounces
    # back (or the overlap guard stops the run), never ending on the far side of the other disc
    try:
        tr = md.run(_head_on(1900.0), TUBE, GRAINS, dt=DT, n_steps=400, integrator=integrator, sample_every=1)
    except md.BlowUpError as exc:
        assert "overlaps" in str(exc)
        return
    y = tr.positions[:, :, 1]
    assert (y[:, 0] < y[:, 1]).all()  # disc 0 stays below disc 1: no crossing


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_a_common_fall_at_any_speed_runs(integrator: str) -> None:
    st = _head_on(0.0)
    st.velocities[:] = (0.0, -1e5)  # both at 1e5 cm/s (50 a a step), side by side in y: no pair closes in
    tr = md.run(st, TUBE, GRAINS, dt=DT, n_steps=20, integrator=integrator, sample_every=20)
    assert tr.final.step == 20


def test_max_step_is_checked() -> None:
    with pytest.raises(ValueError, match=r"max_step must be in \(0, 2\]"):
        md.run(_head_on(1.0), TUBE, GRAINS, dt=DT, n_steps=1, max_step=2.5)
