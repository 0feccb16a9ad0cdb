"""A setting of the study, an integrator at a step dt, and its name in the outputs."""

from __future__ import annotations

from kinwave.md.engine import steps_per

Setting = tuple[str, float]  # (integrator, dt)


def key(setting: Setting) -> str:
    """A setting's name in the outputs, e.g. ``verlet@5e-05``."""
    return f"{setting[0]}@{setting[1]:.6g}"


def steps(duration: float, dt: float) -> int:
    """The number of steps of ``dt`` nearest ``duration`` s, at least one."""
    return max(1, int(round(duration / dt)))


def multiple(dt: float, base: float) -> int:
    """How many reference steps of ``base`` make one step of ``dt``."""
    return steps_per(dt, base, "dt", "the reference dt")
