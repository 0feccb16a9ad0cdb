"""What limits the MD's time step: the contact time of Eq. (1a)'s Hertz law at the flow's impact
speeds, the largest overlap of a contact, and the damping rates gamma_n, gamma_s.

Used before a run (kinwave.md.run_config: a warning when dt resolves a contact in fewer than
:data:`MIN_CONTACT_STEPS` steps) and when the blow-up guard stops one (kinwave.md.engine: which of
the time step, the damping and the impact speeds is the likely cause).

The undamped Hertz contact, m_e delta'' = -k_n delta^{3/2}, delta'(0) = v, lasts

    t_c = (4/5) B(2/5, 1/2) (5/4)^{2/5} (m_e/k_n)^{2/5} v^{-1/5} = 3.21807 (m_e/k_n)^{2/5} v^{-1/5}

and reaches delta_max = (5 m_e v^2 / (4 k_n))^{2/5}; damping shortens neither by much at the
paper's gamma_n (docs/md.md: contact times within 5 % of t_c).
"""

from __future__ import annotations

import math

from kinwave.md.params import Grains, Tube


class ResolutionWarning(UserWarning):
    """A time step that runs but resolves the contacts poorly (the stage shows it as one line)."""

HERTZ_CONSTANT = 0.8 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9) * 1.25**0.4  # = 3.21807...

# Fewer steps a contact than this and the run still goes, but its collisions are poorly resolved:
# the restitution error is first order in dt (docs/md.md), and the paper's dt gives 17-44 steps.
MIN_CONTACT_STEPS = 10

# gamma x dt above which explicit steps of damped contacts blow up. One contact's bound is 2
# (velocity Verlet on v' = -gamma v); a disc pressed by z neighbours is damped about z times
# faster. Measured on the small scene (rho0 = 20, L = 3, dt = 5e-5, Verlet, seed 3): runs at
# gamma_n dt = 0.5, blows up at 0.75 and above. The paper's gamma_n dt is 0.025.
DAMPING_LIMIT = 0.5


def effective_mass(grains: Grains, wall: bool) -> float:
    """m_e: m/2 for two equal discs, m for a disc and a wall (m_j = infinity)."""
    return grains.mass if wall else 0.5 * grains.mass


def hertz_contact_time(grains: Grains, speed: float, wall: bool = False) -> float:
    """t_c = 3.21807 (m_e/k_n)^{2/5} v^{-1/5} of the undamped Hertz contact (s)."""
    return HERTZ_CONSTANT * (effective_mass(grains, wall) / grains.k_n) ** 0.4 * speed**-0.2


def hertz_max_overlap(grains: Grains, speed: float, wall: bool = False) -> float:
    """delta_max = (5 m_e v^2 / (4 k_n))^{2/5} of the undamped Hertz contact (cm)."""
    return (5.0 * effective_mass(grains, wall) * speed**2 / (4.0 * grains.k_n)) ** 0.4


def fall_speed(tube: Tube) -> float:
    """sqrt(2 g L): the speed of a free fall through the tube's length, the scale of the impact
    speeds of the flow (172 cm/s in the paper's scene; docs/md.md measures contacts at 10-200)."""
    return math.sqrt(2.0 * tube.gravity * tube.length)


def contact_steps(grains: Grains, dt: float, speed: float) -> float:
    """Steps of ``dt`` in the shortest contact at ``speed``: two discs (m_e = m/2) meeting head-on."""
    return hertz_contact_time(grains, speed) / dt if speed > 0 else math.inf


def resolution_warning(tube: Tube, grains: Grains, dt: float, velocity_scale: float) -> str | None:
    """A one-line warning when ``dt`` resolves a contact at the flow's impact speed scale (the
    larger of :func:`fall_speed` and ``velocity_scale``) in fewer than MIN_CONTACT_STEPS steps."""
    speed = max(fall_speed(tube), velocity_scale)
    steps = contact_steps(grains, dt, speed)
    if steps >= MIN_CONTACT_STEPS:
        return None
    t_c = hertz_contact_time(grains, speed)
    return (f"config key 'dt' = {dt!r}: a contact lasts {steps:.2g} steps (Hertz contact time "
            f"{t_c * 1e3:.3g} ms of two discs meeting at {speed:.3g} cm/s, the speed of a fall through "
            f"the tube); collisions are poorly resolved below {MIN_CONTACT_STEPS} steps, "
            f"dt <= {t_c / MIN_CONTACT_STEPS:.2g} s gives {MIN_CONTACT_STEPS}")


def likely_cause(tube: Tube, grains: Grains, dt: float, speed: float, max_overlap: float) -> str:
    """Why a run blew up, in one clause naming the key to change, judged from the config, not from
    the speeds of the blow-up itself: gravity, when even an exact contact at the fall speed overlaps
    a wall beyond ``max_overlap`` (cm); else the time step, when it resolves a contact at the fall
    speed (``speed``, of the disc the guard named, without gravity) in fewer than MIN_CONTACT_STEPS
    steps; else the damping, when gamma x dt exceeds DAMPING_LIMIT; else the time step or the state."""
    fall = fall_speed(tube)
    overlap = hertz_max_overlap(grains, fall, wall=True)
    if overlap > max_overlap:
        return (f"likely cause: tube.gravity = {tube.gravity:g} cm s^-2 makes falls of sqrt(2 g L) = {fall:.4g} cm/s, "
                f"at which even an exact Hertz contact overlaps a wall by {overlap:.3g} cm, beyond the limit "
                f"{max_overlap:.3g} cm (lower tube.gravity or raise grains.k_n)")
    v = fall if fall > 0 or not math.isfinite(speed) else speed
    steps = contact_steps(grains, dt, v)
    if steps < MIN_CONTACT_STEPS:
        return f"likely cause: the time step dt = {dt:g} s is too large: a contact at {v:.4g} cm/s lasts {steps:.2g} steps of it"
    rates = [(key, g) for key, g in (("grains.gamma_n", grains.gamma_n), ("grains.gamma_s", grains.gamma_s))
             if g * dt > DAMPING_LIMIT]
    if rates:
        key, g = max(rates, key=lambda kg: kg[1])
        return (f"likely cause: the damping {key} = {g:g} s^-1 is too strong for the step: {key} x dt = "
                f"{g * dt:.3g}, explicit steps of damped contacts are stable below about {DAMPING_LIMIT:g}")
    return (f"likely cause: the time step dt = {dt:g} s, though a contact at {v:.4g} cm/s lasts {steps:.2g} steps "
            f"of it, or a state no run of these parameters reaches (discs placed overlapping)")
