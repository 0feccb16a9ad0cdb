"""The LAMMPS peer deck (kinwave.md.lammps) against the paper's force law and closed forms.

The tests that run LAMMPS need ``lmp`` with the GRANULAR package: ``.ci/run`` installs the Debian
package ``lammps`` (which has it) where it can; where LAMMPS is absent they are skipped with the
install hint. The deck's pure-Python parts (data file, variables, parsing) are tested everywhere.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from kinwave.md import Grains, Tube, lammps

needs_lammps = pytest.mark.skipif(lammps.find_lammps() is None, reason=lammps.INSTALL_HINT)

GRAINS = Grains()  # the paper's k_n, gamma_n, gamma_s; default mass pi a^2 x 1 g/cm^2
A = GRAINS.radius
# Hertz contact time t_c = 3.21807 (m_e/k_n)^{2/5} v^{-1/5}; the constant is known to 6 figures.
HERTZ_TC = 3.21807


def paper_force(r_ij: np.ndarray, v_ij: np.ndarray, delta: float, m_e: float, g: Grains) -> np.ndarray:
    """Eqs. (1a)-(1b) on i from j, written out independently of both engines (r_ij = R_i - R_j)."""
    n = r_ij / np.linalg.norm(r_ij)
    s = np.array([n[1], -n[0]])  # n turned clockwise by pi/2
    f_n = g.k_n * delta**1.5 - g.gamma_n * m_e * (v_ij @ n)
    f_s = -g.gamma_s * m_e * (v_ij @ s)
    return f_n * n + f_s * s


@needs_lammps
def test_forces_are_the_paper_law_for_pairs_and_both_walls() -> None:
    """One force evaluation (`run 0`): oblique pair contact and discs in both walls, all moving."""
    tube = Tube(width=1.0, length=15.0, gravity=0.0)
    pos = np.array([[0.40, 5.0], [0.55, 5.1], [0.09, 10.0], [0.93, 2.0], [0.5, 12.0]])
    vel = np.array([[3.0, -2.0], [-1.0, 5.0], [-1.0, 7.0], [4.0, -6.0], [1.0, 1.0]])
    res = lammps.run_lammps(pos, vel, tube, GRAINS, dt=5e-5, n_steps=0, dump_every=1,
                            dump_format="%.17g")
    m = GRAINS.mass
    r = pos[0] - pos[1]
    f_pair = paper_force(r, vel[0] - vel[1], 2 * A - np.linalg.norm(r), m / 2, GRAINS)
    # a wall is a disc with a_j = m_j = infinity: m_e = m, normal from the wall into the tube
    f_left = paper_force(np.array([1.0, 0.0]), vel[2], A - pos[2, 0], m, GRAINS)
    f_right = paper_force(np.array([-1.0, 0.0]), vel[3], A - (tube.width - pos[3, 0]), m, GRAINS)
    expected = np.array([f_pair, -f_pair, f_left, f_right, [0.0, 0.0]])
    # forces of order 1e3 dyn printed to 17 digits: agreement to round-off (a few ulp of each term)
    np.testing.assert_allclose(res.forces[0], expected, rtol=1e-12, atol=1e-9)


@needs_lammps
def test_gravity_and_mass_make_free_fall() -> None:
    """A lone disc with no contact falls as y0 + v0 t - g t^2/2 (velocity Verlet is exact here)."""
    tube = Tube()
    res = lammps.run_lammps(np.array([[0.5, 14.0]]), np.array([[0.0, 1.0]]), tube, GRAINS,
                            dt=1e-3, n_steps=200, dump_every=50, dump_format="%.17g")
    t = res.times
    y = np.mod(14.0 + 1.0 * t - 0.5 * tube.gravity * t**2, tube.length)
    np.testing.assert_allclose(res.positions[:, 0, 1], y, rtol=0, atol=1e-10)  # round-off of ~1e3 adds
    np.testing.assert_allclose(res.velocities[:, 0, 1], 1.0 - tube.gravity * t, rtol=1e-13)


def _contact(gaps: np.ndarray, times: np.ndarray) -> tuple[float, float]:
    """Start and end of the overlap (gaps < 0), each linearly interpolated between two steps."""
    inside = np.flatnonzero(gaps < 0)
    i0, i1 = inside[0], inside[-1]
    t0 = times[i0 - 1] + gaps[i0 - 1] / (gaps[i0 - 1] - gaps[i0]) * (times[i0] - times[i0 - 1])
    t1 = times[i1] + gaps[i1] / (gaps[i1] - gaps[i1 + 1]) * (times[i1 + 1] - times[i1])
    return float(t0), float(t1)


def _collide(wall: bool, grains: Grains, v: float, steps_per_contact: int) -> tuple[float, float]:
    """Head-on collision at impact speed v, g = 0: (contact duration, restitution coefficient).

    wall=False: two discs closing along y at relative speed v; wall=True: one disc into x = 0.
    """
    m_e = grains.mass if wall else grains.mass / 2
    t_c = HERTZ_TC * (m_e / grains.k_n) ** 0.4 * v**-0.2
    dt = t_c / steps_per_contact
    gap = 0.3 * v * dt  # contact starts within the first step
    tube = Tube(width=2.0, length=15.0, gravity=0.0)
    if wall:
        pos, vel = np.array([[A + gap, 5.0]]), np.array([[-v, 0.0]])
    else:
        pos = np.array([[1.0, 5.0], [1.0, 5.0 + 2 * A + gap]])
        vel = np.array([[0.0, v / 2], [0.0, -v / 2]])
    n_steps = int(1.5 * t_c / dt) + 2
    res = lammps.run_lammps(pos, vel, tube, grains, dt=dt, n_steps=n_steps, dump_every=1,
                            dump_format="%.17g")
    if wall:
        gaps = res.positions[:, 0, 0] - A
        v_out = res.velocities[-1, 0, 0]
    else:
        gaps = res.positions[:, 1, 1] - res.positions[:, 0, 1] - 2 * A
        v_out = res.velocities[-1, 1, 1] - res.velocities[-1, 0, 1]
    t0, t1 = _contact(gaps, res.times)
    return t1 - t0, v_out / v


def _restitution_ode(grains: Grains, m_e: float, v: float) -> tuple[float, float]:
    """The 1D contact ODE m_e delta'' = -k_n delta^{3/2} - gamma_n m_e delta', integrated to 1e-12."""
    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -(grains.k_n * max(y[0], 0.0) ** 1.5 + grains.gamma_n * m_e * y[1]) / m_e]

    def parted(_t: float, y: np.ndarray) -> float:
        return y[0]

    parted.terminal, parted.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 1.0), [0.0, v], method="DOP853", rtol=1e-12, atol=1e-15,
                    events=parted, first_step=1e-9)
    return float(sol.t_events[0][0]), float(-sol.y_events[0][0][1] / v)


@needs_lammps
@pytest.mark.parametrize("wall", [False, True], ids=["pair", "wall"])
def test_undamped_collision_has_the_hertz_contact_time_and_recovers_the_energy(wall: bool) -> None:
    v = 50.0  # cm/s, the scale of impact speeds in the paper's flow
    elastic = Grains(gamma_n=0.0, gamma_s=0.0)
    duration, e = _collide(wall, elastic, v, steps_per_contact=1000)
    m_e = elastic.mass if wall else elastic.mass / 2
    t_c = HERTZ_TC * (m_e / elastic.k_n) ** 0.4 * v**-0.2
    # 6-figure constant (+-1.6e-6 relative) plus the O(dt^2) Verlet error, ~2e-6 at t_c/dt = 1000
    assert duration == pytest.approx(t_c, rel=1e-5)
    # Verlet's energy error after one contact: 1 - e^2 ~ 4e-8 at t_c/dt = 1000 (O(dt^2), measured)
    assert e == pytest.approx(1.0, abs=1e-6)


@needs_lammps
@pytest.mark.parametrize("wall", [False, True], ids=["pair", "wall"])
def test_damped_collision_matches_the_contact_ode(wall: bool) -> None:
    v = 50.0
    duration, e = _collide(wall, GRAINS, v, steps_per_contact=2000)
    t_ode, e_ode = _restitution_ode(GRAINS, GRAINS.mass if wall else GRAINS.mass / 2, v)
    # LAMMPS's Verlet damps with the half-kicked velocity, a first-order error in dt: measured on the
    # pair, e - e_ode = 5.0e-4, 1.9e-4, 3.2e-5 at t_c/dt = 500, 1000, 2000, so 1e-4 at 2000 is 3x it.
    assert e == pytest.approx(e_ode, abs=1e-4)
    assert duration == pytest.approx(t_ode, rel=2e-4)  # same first-order error, measured 7e-5


def test_stiffness_mapping_is_k_n_over_sqrt_r_eff() -> None:
    k_pair, k_wall = lammps.hertz_stiffness(GRAINS)
    delta = 1e-3
    # LAMMPS hertz: F = k sqrt(R_eff delta) delta must equal k_n delta^{3/2}
    assert k_pair * math.sqrt(A / 2 * delta) * delta == pytest.approx(GRAINS.k_n * delta**1.5, rel=1e-14)
    assert k_wall * math.sqrt(A * delta) * delta == pytest.approx(GRAINS.k_n * delta**1.5, rel=1e-14)


def test_data_file_round_trips_positions_exactly(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    tube = Tube()
    pos = np.column_stack([rng.uniform(A, 1 - A, 7), rng.uniform(-1.0, 16.0, 7)])
    vel = rng.normal(0.0, 10.0, (7, 2))
    lammps.write_data_file(tmp_path / "d", pos, vel, tube, GRAINS)
    lines = (tmp_path / "d").read_text().splitlines()
    atoms = np.array([ln.split() for ln in lines[lines.index("Atoms # sphere") + 2:][:7]], dtype=float)
    np.testing.assert_array_equal(atoms[:, 4], pos[:, 0])
    np.testing.assert_array_equal(atoms[:, 5], np.mod(pos[:, 1], tube.length))
    assert (atoms[:, 5] >= 0).all() and (atoms[:, 5] < tube.length).all()
    assert np.all(atoms[:, 2] == 2 * A)


@pytest.mark.parametrize(
    ("change", "name"),
    [({"dt": 0.0}, "dt"), ({"dt": -1.0}, "dt"), ({"n_steps": -1}, "n_steps"), ({"skin": 0.0}, "skin")],
)
def test_bad_run_parameters_name_the_parameter(tmp_path: Path, change: dict, name: str) -> None:
    kwargs = {"dt": 5e-5, "n_steps": 10, "data_file": tmp_path / "d"} | change
    with pytest.raises(ValueError, match=name):
        lammps.deck_variables(Tube(), GRAINS, **kwargs)


@pytest.mark.parametrize(("tube", "grains", "name"), [
    (Tube(), Grains(radius=0.0), "radius"), (Tube(width=0.1), GRAINS, "width"), (Tube(), Grains(k_n=-1.0), "k_n"),
])
def test_bad_scene_names_the_parameter(tmp_path: Path, tube: Tube, grains: Grains, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        lammps.deck_variables(tube, grains, dt=5e-5, n_steps=1, data_file=tmp_path / "d")


def test_shear_damping_without_normal_damping_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="gamma_s"):
        lammps.deck_variables(Tube(), Grains(gamma_n=0.0), dt=5e-5, n_steps=1, data_file=tmp_path / "d")


def test_positions_outside_the_walls_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="between the walls"):
        lammps.write_data_file(tmp_path / "d", np.array([[1.2, 3.0]]), np.zeros((1, 2)), Tube(), GRAINS)


def test_loop_time_is_parsed_from_the_last_run() -> None:
    log = ("Loop time of 0.5 on 1 procs for 10 steps with 3 atoms\n"
           "Loop time of 1.25e+01 on 1 procs for 2000 steps with 375 atoms\n")
    assert lammps.parse_loop_time(log) == (12.5, 2000)
    with pytest.raises(ValueError, match="Loop time"):
        lammps.parse_loop_time("ERROR: nothing ran")


def test_missing_lammps_gives_the_install_hint(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KINWAVE_LMP", "/nonexistent/lmp")
    with pytest.raises(FileNotFoundError, match="apt-get install lammps"):
        lammps.run_lammps(np.array([[0.5, 1.0]]), np.zeros((1, 2)), Tube(), GRAINS, dt=1e-4, n_steps=1)


@needs_lammps
def test_forces_on_a_flowing_tube_equal_the_engine_kernel() -> None:
    """Every contact of a colliding paper tube (pairs across the periodic seam, both walls, gravity):
    LAMMPS's force / m equals kinwave's acceleration kernel at the same positions and velocities."""
    from kinwave.md import initial_state, run
    from kinwave.md.forces import accelerations, force_params
    from kinwave.md.neighbours import build, capacity

    tube = Tube()
    state = initial_state(tube, GRAINS, 25.0, velocity_scale=10.0, rng=np.random.default_rng(5))
    state = run(state, tube, GRAINS, dt=5e-5, n_steps=4000, sample_every=4000).final  # 0.2 s of flow
    x, v = state.positions, state.velocities
    res = lammps.run_lammps(x, v, tube, GRAINS, dt=5e-5, n_steps=0, dump_every=1, dump_format="%.17g")
    skin = 0.04
    nbr = np.zeros((len(x), capacity(A, skin, 0.5 * A) + 1), dtype=np.int64)
    nn = np.zeros(len(x), dtype=np.int64)
    build(x, tube.width, tube.length, 2 * A + skin, nbr, nn, np.zeros_like(x))
    p = force_params(tube.width, tube.length, tube.gravity, A, GRAINS.mass, GRAINS.k_n,
                     GRAINS.gamma_n, GRAINS.gamma_s)
    acc, worst, partner = np.zeros_like(x), np.zeros(len(x)), np.zeros(len(x), dtype=np.int64)
    accelerations(x, v, nbr, nn, p, acc, worst, partner)
    assert (worst > 0).mean() > 0.3 and (partner < 0).any()  # many contacts, some with a wall
    # the same sums of a few contact forces in a different order and formulation: round-off
    # (measured 8e-15 of the largest acceleration; 1e-12 leaves room for another compiler)
    np.testing.assert_allclose(res.forces[0] / GRAINS.mass, acc, rtol=0, atol=1e-12 * np.abs(acc).max())
