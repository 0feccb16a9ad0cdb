"""LAMMPS as a peer engine for the tube scene: render the deck, run ``lmp``, parse its output.

The deck (``lammps_tube.in`` beside this module) maps the paper's force law, Eqs. (1a)-(1b) of Lee &
Leibig (1994), onto ``pair_style granular`` + ``fix wall/gran granular``:

* Hertz: LAMMPS's ``hertz`` force is ``k a delta`` with contact radius ``a = sqrt(R_eff delta)``, so its
  stiffness is ``k_n / sqrt(R_eff)``; ``R_eff = a_i a_j / (a_i + a_j)`` for two discs and ``R_eff = a_i``
  for a flat wall (:func:`hertz_stiffness`).
* ``damping mass_velocity`` is ``-gamma_n m_eff v_n`` (``m_eff = m_i`` at a wall, as the paper's
  ``m_j = infinity``), ``tangential linear_nohistory`` with ``x_gammat = gamma_s / gamma_n`` and
  ``mu = 1e30`` is ``-gamma_s m_eff v_t`` with no Coulomb limit.
* ``fix nve`` (velocity Verlet) never rotates the discs, so the contact's tangential velocity is that
  of the centres, as in Eq. (1b).

A run is one process, or ``ranks`` MPI processes started by a launcher (``mpirun -n K``, ``srun -n K``:
:func:`command`), each single-threaded (``OMP_NUM_THREADS=1``, no accelerator suffix); the deck cuts
the tube along y into one slab per rank. LAMMPS is the Debian package ``lammps`` (GRANULAR included);
:data:`INSTALL_HINT` says how to get it.
"""

from __future__ import annotations

import math
import os
import re
import shlex
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from kinwave.md import Grains, Tube
from kinwave.md.params import validate

DECK = Path(__file__).with_name("lammps_tube.in")
INSTALL_HINT = (
    "LAMMPS (`lmp`) was not found: install the Debian package (`apt-get install lammps`, which "
    "includes the GRANULAR package) or point KINWAVE_LMP at an lmp executable with GRANULAR"
)
# Tangential friction coefficient passed to LAMMPS: large enough that mu |F_n| never caps the shear
# force (the paper's Eq. (1b) has no Coulomb limit); |F_n| > 1e-30 |F_s| holds for any contact here.
NO_COULOMB_LIMIT = 1.0e30
_LOOP_TIME = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_CPU_USE = re.compile(r"([0-9.]+)% CPU use with")
_DANGEROUS = re.compile(r"Dangerous builds\s*=\s*(\d+)")
_DUMP_COLUMNS = ("id", "x", "y", "vx", "vy", "fx", "fy")
# Neighbour skin (cm): LAMMPS's own default for cgs units, and (fastest of 3 repeats) within 2 % of
# the fastest of 0.02-0.15 cm on the flowing paper tube at N = 375 and 37,500 (docs/lammps.md).
# LAMMPS rebuilds when a disc has moved skin/2 since the last build, the bulk flow included, so a
# larger skin than our engine's pays off.
DEFAULT_SKIN = 0.1
# Open MPI refuses to start as root unless told it may (CI and containers run as root); other
# launchers ignore these variables.
_AS_ROOT = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


class LammpsError(RuntimeError):
    """LAMMPS (or its MPI launcher) ended with an error; the message is LAMMPS's own."""


@dataclass(frozen=True)
class LammpsRun:
    """What one LAMMPS run produced: dumped frames (empty if ``dump_every`` was 0) and its timing."""

    steps: np.ndarray  # (T,) int64
    times: np.ndarray  # (T,) s
    positions: np.ndarray  # (T, N, 2) cm
    velocities: np.ndarray  # (T, N, 2) cm s-1
    forces: np.ndarray  # (T, N, 2) dyn, at the dumped step
    loop_seconds: float  # LAMMPS's own "Loop time" of the run (excludes start-up and set-up)
    loop_cpu_fraction: float  # LAMMPS's "% CPU use" of the loop / 100 (below 1 when the core was shared)
    dangerous_builds: int  # neighbour-list builds LAMMPS found too late (must be 0 for a correct run)
    wall_seconds: float  # the whole lmp process, start-up included
    n_steps: int
    log: str


def find_lammps() -> str | None:
    """Path of the ``lmp`` executable (``$KINWAVE_LMP`` if set, else ``lmp`` on PATH), or None."""
    override = os.environ.get("KINWAVE_LMP")
    if override:
        return shutil.which(override)
    return shutil.which("lmp") or shutil.which("lmp_serial")


def hertz_stiffness(grains: Grains) -> tuple[float, float]:
    """LAMMPS ``hertz`` stiffnesses (pair, wall) equal to the paper's k_n delta^{3/2}, Eq. (1a).

    LAMMPS's Hertz force is k sqrt(R_eff delta) delta, hence k = k_n / sqrt(R_eff), with
    R_eff = a/2 for two equal discs and R_eff = a for a disc on a flat wall (a_j = infinity).
    """
    a = grains.radius
    return grains.k_n / math.sqrt(a * a / (a + a)), grains.k_n / math.sqrt(a)


def deck_variables(
    tube: Tube,
    grains: Grains,
    *,
    dt: float,
    n_steps: int,
    data_file: Path,
    dump_every: int = 0,
    dump_file: Path | None = None,
    dump_format: str = "%.9g",
    skin: float = DEFAULT_SKIN,
    sort_every: int = 1000,
    sort_bin: float = 0.0,
    start_step: int = 0,
    frames_every: int = 0,
    frames_file: Path | None = None,
    end_file: Path | None = None,
) -> dict[str, str]:
    """The ``-var`` values that turn the deck into the given tube run (every number it uses).

    The run starts at step ``start_step`` (the steps the dumps record); ``frames_every`` > 0 dumps
    positions and velocities in LAMMPS's binary format (doubles) to ``frames_file`` every that many
    steps, the start included when it is a multiple; ``end_file`` gets the end state in it."""
    validate(tube, grains)
    _check_positive(dt=dt, skin=skin)
    if grains.gamma_n == 0.0 and grains.gamma_s != 0.0:
        # LAMMPS's shear damping is x_gammat * (normal damping): it cannot be non-zero when gamma_n is 0.
        raise ValueError(f"gamma_s must be 0 when gamma_n is 0 in the LAMMPS mapping, got {grains.gamma_s}")
    if min(n_steps, dump_every, sort_every, start_step, frames_every) < 0:
        raise ValueError(
            f"n_steps, dump_every, sort_every, start_step and frames_every must be >= 0, got {n_steps}, "
            f"{dump_every}, {sort_every}, {start_step}, {frames_every}"
        )
    for name, path in (("frames_file", frames_file), ("end_file", end_file)):
        if path is not None and Path(path).suffix != ".bin":
            raise ValueError(f"{name} must end in .bin (LAMMPS writes binary dumps there), got {path}")
    k_pair, k_wall = hertz_stiffness(grains)
    values = {
        "data_file": str(data_file),
        "mass": grains.mass,
        "k_pair": k_pair,
        "k_wall": k_wall,
        "gamma_n": grains.gamma_n,
        "x_gammat": grains.gamma_s / grains.gamma_n if grains.gamma_n > 0.0 else 0.0,
        "width": tube.width,
        "gravity": tube.gravity,
        "dt": dt,
        "n_steps": int(n_steps),
        "skin": skin,
        "sort_every": int(sort_every),
        "sort_bin": sort_bin,
        "dump_every": int(dump_every),
        "dump_file": str(dump_file) if dump_file is not None else "none",
        "dump_format": dump_format,
        "start_step": int(start_step),
        "frames_every": int(frames_every),
        "frames_file": str(frames_file) if frames_file is not None else "none",
        "end_file": str(end_file) if end_file is not None else "none",
        "write_end": int(end_file is not None),
    }
    # repr of a float is the shortest text that reads back to the same double
    return {k: v if isinstance(v, str) else repr(float(v)) if isinstance(v, float) else str(v)
            for k, v in values.items()}


def write_data_file(
    path: Path, positions: np.ndarray, velocities: np.ndarray, tube: Tube, grains: Grains
) -> None:
    """Write a LAMMPS ``atom_style sphere`` data file of the tube: box [0, W] x [0, L), discs at z = 0."""
    positions = np.asarray(positions, dtype=np.float64)
    velocities = np.asarray(velocities, dtype=np.float64)
    n = positions.shape[0]
    if positions.ndim != 2 or positions.shape[1] != 2 or velocities.shape != positions.shape or n == 0:
        raise ValueError(
            f"positions and velocities must both have shape (N, 2) with N >= 1, got "
            f"{positions.shape} and {velocities.shape}"
        )
    if not (np.isfinite(positions).all() and np.isfinite(velocities).all()):
        raise ValueError("positions and velocities must be finite")
    x = positions[:, 0]
    if x.min() < 0.0 or x.max() > tube.width:
        raise ValueError(
            f"particle centres must lie between the walls, 0 <= x <= W = {tube.width}; "
            f"got x in [{x.min()}, {x.max()}]"
        )
    y = wrapped(positions, tube.length)[:, 1]
    # repr of a Python float is the shortest string that reads back to the same double
    atoms = "\n".join(
        f"{i} 1 {2.0 * grains.radius!r} 1.0 {xi!r} {yi!r} 0.0"
        for i, (xi, yi) in enumerate(zip(x.tolist(), y.tolist()), start=1)
    )
    vels = "\n".join(
        f"{i} {vx!r} {vy!r} 0.0 0.0 0.0 0.0" for i, (vx, vy) in enumerate(velocities.tolist(), start=1)
    )
    path.write_text(
        "kinwave tube (Lee & Leibig 1994)\n\n"
        f"{n} atoms\n1 atom types\n\n"
        f"0.0 {tube.width!r} xlo xhi\n0.0 {tube.length!r} ylo yhi\n-0.5 0.5 zlo zhi\n\n"
        f"Atoms # sphere\n\n{atoms}\n\nVelocities\n\n{vels}\n"
    )


def wrapped(positions: np.ndarray, length: float) -> np.ndarray:
    """A copy of (N, 2) positions with y in [0, L) (LAMMPS moves discs back into its periodic box
    only when it rebuilds its lists, so a dump holds y slightly outside it)."""
    out = np.array(positions, dtype=np.float64)
    out[:, 1] = np.mod(out[:, 1], length)
    out[out[:, 1] >= length, 1] = 0.0  # mod can round up to L itself
    return out


def parse_dump(path: Path, n_atoms: int) -> tuple[np.ndarray, np.ndarray]:
    """Read a ``dump custom`` file with the deck's columns, sorted by id: (steps (T,), data (T, N, 7))."""
    lines = path.read_text().splitlines()
    per_frame = 9 + n_atoms
    if len(lines) % per_frame or (lines and lines[8].split()[2:] != list(_DUMP_COLUMNS)):
        raise ValueError(f"{path} is not a dump of {n_atoms} atoms with columns {_DUMP_COLUMNS}")
    n_frames = len(lines) // per_frame
    steps = np.array([int(lines[k * per_frame + 1]) for k in range(n_frames)], dtype=np.int64)
    data = np.empty((n_frames, n_atoms, len(_DUMP_COLUMNS)))
    for k in range(n_frames):
        body = lines[k * per_frame + 9 : (k + 1) * per_frame]
        data[k] = np.array(" ".join(body).split(), dtype=np.float64).reshape(n_atoms, -1)
    return steps, data


def parse_loop_time(log: str) -> tuple[float, int]:
    """LAMMPS's "Loop time of S on P procs for N steps": (S in seconds, N) of the last run."""
    found = _LOOP_TIME.findall(log)
    if not found:
        raise ValueError("no 'Loop time' line in the LAMMPS log")
    seconds, _procs, steps, _atoms = found[-1]
    return float(seconds), int(steps)


def read_binary_dump(path: Path) -> Iterator[tuple[int, np.ndarray]]:
    """The frames of a binary ``dump custom`` (LAMMPS's format, revisions 1-2): (step, (N, columns)
    array of doubles), the rows in the order of column 0 (the atom id), one frame in memory at a time."""
    with open(path, "rb") as fh:
        while head := fh.read(8):
            step = int(np.frombuffer(head, "<i8")[0])
            revision = 1
            if step < 0:  # newer format: -len(magic), magic, endian flag, revision, then the step
                fh.read(-step)
                _endian, revision = (int(v) for v in _read(fh, "<i4", 2))
                step = int(_read(fh, "<i8", 1)[0])
            n_atoms = int(_read(fh, "<i8", 1)[0])
            triclinic = int(_read(fh, "<i4", 1)[0])
            fh.read(6 * 4 + 6 * 8 + (3 * 8 if triclinic else 0))  # boundary flags, box (and tilt)
            size_one = int(_read(fh, "<i4", 1)[0])
            if revision > 1:  # units text, an optional time, the columns' names
                fh.read(int(_read(fh, "<i4", 1)[0]))
                if fh.read(1) != b"\0":
                    fh.read(8)
                fh.read(int(_read(fh, "<i4", 1)[0]))
            chunks = [_read(fh, "<f8", int(_read(fh, "<i4", 1)[0])) for _ in range(int(_read(fh, "<i4", 1)[0]))]
            data = np.concatenate(chunks).reshape(n_atoms, size_one)
            yield step, data[np.argsort(data[:, 0], kind="stable")]


def _read(fh: BinaryIO, dtype: str, count: int) -> np.ndarray:
    raw = fh.read(np.dtype(dtype).itemsize * count)
    if len(raw) != np.dtype(dtype).itemsize * count:
        raise ValueError(f"{fh.name}: binary dump cut short")
    return np.frombuffer(raw, dtype)


def command(executable: str, variables: dict[str, str], work: Path, *, ranks: int = 1,
            launcher: str = "mpirun") -> list[str]:
    """The command line of one run of the deck: ``lmp`` alone on one rank, else ``launcher -n ranks
    lmp`` (``launcher`` split as a shell would: e.g. ``mpirun --oversubscribe``, ``srun``)."""
    if not (isinstance(ranks, int) and ranks >= 1):
        raise ValueError(f"ranks must be an integer >= 1, got {ranks!r}")
    cmd = [executable, "-in", str(DECK), "-log", str(work / "log.lammps"), "-screen", "none", "-nocite"]
    for name, value in variables.items():
        cmd += ["-var", name, value]
    return cmd if ranks == 1 else [*shlex.split(launcher), "-n", str(ranks), *cmd]


def execute(variables: dict[str, str], work: Path, *, executable: str | None = None, ranks: int = 1,
            launcher: str = "mpirun") -> tuple[str, float]:
    """Run the deck with ``variables`` in the folder ``work`` on ``ranks`` MPI ranks: (its log, the
    wall time of the whole command). FileNotFoundError (:data:`INSTALL_HINT`) without LAMMPS,
    :class:`LammpsError` with LAMMPS's message when the run fails."""
    exe = executable or find_lammps()
    if exe is None:
        raise FileNotFoundError(INSTALL_HINT)
    env = dict(os.environ, OMP_NUM_THREADS="1", **(_AS_ROOT if ranks > 1 else {}))
    start = time.perf_counter()
    proc = subprocess.run(command(exe, variables, work, ranks=ranks, launcher=launcher), cwd=work, env=env,
                          capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    log_path = work / "log.lammps"
    log = log_path.read_text() if log_path.exists() else ""
    if proc.returncode != 0:
        errors = list(dict.fromkeys(ln.strip() for ln in (log + proc.stdout + proc.stderr).splitlines()
                                    if "ERROR" in ln))
        raise LammpsError(f"LAMMPS failed (exit {proc.returncode}): "
                          + ("; ".join(errors) or (proc.stderr or proc.stdout)[-2000:].strip()))
    return log, wall


def run_lammps(
    positions: np.ndarray,
    velocities: np.ndarray,
    tube: Tube,
    grains: Grains,
    *,
    dt: float,
    n_steps: int,
    dump_every: int = 0,
    dump_format: str = "%.9g",
    skin: float = DEFAULT_SKIN,
    sort_every: int = 1000,
    sort_bin: float = 0.0,
    executable: str | None = None,
    ranks: int = 1,
    launcher: str = "mpirun",
) -> LammpsRun:
    """Run the tube deck from the given state for ``n_steps`` of ``dt`` and read it back.

    ``dump_every`` > 0 dumps positions, velocities and forces every that many steps (step 0 included);
    frames come back sorted by particle, in the order of ``positions``. One core unless ``ranks`` > 1
    (:func:`command`). Raises FileNotFoundError (with :data:`INSTALL_HINT`) when LAMMPS is absent and
    :class:`LammpsError` with LAMMPS's message when the run fails.
    """
    exe = executable or find_lammps()
    if exe is None:
        raise FileNotFoundError(INSTALL_HINT)
    n_atoms = np.asarray(positions).shape[0]
    with tempfile.TemporaryDirectory(prefix="kinwave-lammps-") as tmp:
        work = Path(tmp)
        write_data_file(work / "tube.data", positions, velocities, tube, grains)
        variables = deck_variables(
            tube, grains, dt=dt, n_steps=n_steps, data_file=work / "tube.data",
            dump_every=dump_every, dump_file=work / "tube.dump", dump_format=dump_format,
            skin=skin, sort_every=sort_every, sort_bin=sort_bin,
        )  # fmt: skip
        log, wall = execute(variables, work, executable=exe, ranks=ranks, launcher=launcher)
        loop_seconds, steps_done = parse_loop_time(log)
        dangerous = _DANGEROUS.findall(log)
        cpu_use = _CPU_USE.findall(log)
        if dump_every > 0:
            steps, data = parse_dump(work / "tube.dump", n_atoms)
        else:
            steps, data = np.zeros(0, dtype=np.int64), np.zeros((0, n_atoms, len(_DUMP_COLUMNS)))
    return LammpsRun(
        steps=steps,
        times=steps * dt,
        positions=np.ascontiguousarray(data[:, :, 1:3]),
        velocities=np.ascontiguousarray(data[:, :, 3:5]),
        forces=np.ascontiguousarray(data[:, :, 5:7]),
        loop_seconds=loop_seconds,
        loop_cpu_fraction=float(cpu_use[-1]) / 100.0 if cpu_use else float("nan"),
        dangerous_builds=int(dangerous[-1]) if dangerous else 0,
        wall_seconds=wall,
        n_steps=steps_done,
        log=log,
    )


def _check_positive(**values: float) -> None:
    for name, value in values.items():
        if not value > 0.0:
            raise ValueError(f"{name} must be > 0, got {value}")
