"""MD trajectories in the H5MD layout (https://www.nongnu.org/h5md/), written as a run goes.

    /h5md                        version [1, 1], author (the configured user, :func:`author_name`),
                                 creator (name, version), units module (version [1, 0], system
                                 "SI"): every ``unit`` attribute is an H5MD unit string (SI symbols
                                 with prefixes: "cm", "cm s-1", "s", "Angstrom ps-1")
    /particles/tube/box          dimension 2, boundary ["none", "periodic"]; edges [W, L] (cm)
    /particles/tube/position     value (T, N, 2) float32 cm; step (T,) int64; time (T,) float64 s
    /particles/tube/velocity     value (T, N, 2) float32 cm s-1; step; time
    /parameters                  attributes: rho0, dt, integrator, W, L, a, m, k_n, ... seed
    /                            attribute complete: False until the run finished; provenance
                                 (:func:`kinwave.io.provenance.to_hdf5_attrs`: nothing run-dependent)

Precision: single precision is what the analysis needs, binning discs into regions of 1 cm and
averaging velocities of ~100 cm/s: float32 resolves positions to ~1e-6 cm at L = 15 and velocities
to ~1e-5 cm/s, far below the statistical errors. Values are chunked (100 frames) and compressed
(shuffle + gzip), about 4 bytes a disc and frame for both datasets together.

The layout is 2-D (the paper's tube), which pyh5md reads as it is; MDAnalysis reads only 3-D boxes
with a box per frame and length units in Angstrom or nm, so ``kinwave export`` writes a copy it
opens (:mod:`kinwave.md.h5md_export`).

This module is the one that knows the layout: every other module writes a trajectory through
:class:`Writer` and reads one through :func:`load`, :func:`frame_shape`, :func:`box_edges`,
:func:`parameters` and :func:`is_complete`; a checker names what it needs by :data:`DATASETS`.
"""

from __future__ import annotations

import errno
import getpass
import os
import shutil
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from kinwave import __version__
from kinwave.md.state import State, Trajectory

PARTICLES = "particles"
GROUP = f"{PARTICLES}/tube"
POSITIONS = f"{GROUP}/position/value"
VELOCITIES = f"{GROUP}/velocity/value"
TIMES = f"{GROUP}/position/time"
EDGES = f"{GROUP}/box/edges"
PARAMETERS = "parameters"
# the datasets a reader of the frames needs (positions, their times, velocities, the box)
DATASETS = (POSITIONS, TIMES, VELOCITIES, EDGES)
CHUNK_FRAMES = 100
BUFFER_FRAMES = 1000  # frames held in memory between writes
_FIELDS = (("position", "cm"), ("velocity", "cm s-1"))
# Room kept for what HDF5 adds to a write beside the frames (chunk index, attributes): a write is
# refused before it starts unless the frames, uncompressed, and this much more fit on the disk.
_METADATA_ROOM = 1 << 20


class IncompleteTrajectoryError(RuntimeError):
    """The file is marked incomplete: its run was stopped, crashed or is still going."""


def _disk_full(exc: BaseException) -> bool:
    """Whether an h5py error is HDF5's report of a full disk (a RuntimeError naming errno 28)."""
    text = str(exc)
    return f"errno = {errno.ENOSPC}" in text or "No space left on device" in text


def _check_room(path: str | os.PathLike[str], nbytes: int) -> None:
    """OSError (ENOSPC) unless ``nbytes`` and _METADATA_ROOM fit on the disk of ``path``. Asked
    before HDF5 writes: once one of its writes has failed on a full disk, the library holds the file
    in a state that it can neither write nor close, and its clean-up at exit crashes the interpreter
    (a segmentation fault, after a traceback per object). Refused here, the file holds nothing
    unwritten and closes cleanly (:meth:`Writer.abandon`)."""
    free = shutil.disk_usage(Path(path).parent).free
    if free < nbytes + _METADATA_ROOM:
        raise OSError(errno.ENOSPC, f"No space left on device writing {path}: {free} bytes free, "
                                    f"{nbytes + _METADATA_ROOM} needed for the next frames")


class Writer:
    """Append frames to a new trajectory file (:meth:`create`).

    Up to ``buffer_frames`` frames are held between writes, as the file stores them: positions and
    velocities in single precision, steps and times."""

    def __init__(self, fh: h5py.File, buffer_frames: int = BUFFER_FRAMES) -> None:
        if not (isinstance(buffer_frames, (int, np.integer)) and buffer_frames >= 1):
            raise ValueError(f"buffer_frames must be an integer >= 1, got {buffer_frames!r}")
        self._fh = fh
        n = fh[POSITIONS].shape[1]
        # untouched pages of np.empty cost no memory: the buffers weigh the most frames ever held
        self._values = {name: np.empty((buffer_frames, n, 2), dtype=np.float32) for name, _ in _FIELDS}
        self._steps = np.empty(buffer_frames, dtype=np.int64)
        self._times = np.empty(buffer_frames, dtype=np.float64)
        self._held = 0

    @classmethod
    def create(cls, path: str | os.PathLike[str], *, n_particles: int, box: tuple[float, float],
               parameters: dict[str, Any], provenance: dict[str, Any] | None = None,
               author: str | None = None, buffer_frames: int = BUFFER_FRAMES) -> Writer:
        """A new file (an existing one is replaced), marked incomplete; ``buffer_frames`` frames are
        held between writes. ``author`` defaults to :func:`author_name` of the provenance's config."""
        from kinwave.io import provenance as prov

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        _check_room(path, 0)
        fh = h5py.File(path, "w")
        fh.attrs["complete"] = False
        if provenance is not None:
            prov.to_hdf5_attrs(fh, provenance)
        name = author if author is not None else author_name((provenance or {}).get("config", {}))
        write_header(fh, author=name)
        grp = fh.create_group(GROUP)
        bx = grp.create_group("box")
        bx.attrs["dimension"] = 2
        bx.attrs["boundary"] = np.array(["none", "periodic"], dtype=h5py.string_dtype())
        edges = bx.create_dataset("edges", data=np.array(box, dtype=np.float64))
        edges.attrs["unit"] = "cm"
        for name, unit in _FIELDS:
            g = grp.create_group(name)
            val = g.create_dataset("value", shape=(0, n_particles, 2), maxshape=(None, n_particles, 2),
                                   dtype=np.float32, chunks=(CHUNK_FRAMES, n_particles, 2),
                                   compression="gzip", compression_opts=4, shuffle=True)
            val.attrs["unit"] = unit
            g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(1024,))
            t = g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(1024,))
            t.attrs["unit"] = "s"
        par = fh.create_group(PARAMETERS)
        for k, v in parameters.items():
            par.attrs[k] = v
        fh.flush()
        return cls(fh, buffer_frames)

    @property
    def n_frames(self) -> int:
        return int(self._fh[POSITIONS].shape[0]) + self._held

    def append(self, state: State) -> None:
        """Add a frame: ``state``'s time, step, and positions and velocities rounded to single
        precision (its integrator history is not stored)."""
        self._put(state.positions, state.velocities, state.step, state.time)

    def extend(self, steps: np.ndarray, times: np.ndarray, positions: np.ndarray,
               velocities: np.ndarray) -> None:
        """Add a block of frames (T,), (T,), (T, N, 2), (T, N, 2), as :meth:`append` adds one."""
        for k in range(len(steps)):
            self._put(positions[k], velocities[k], steps[k], times[k])

    def _put(self, positions: np.ndarray, velocities: np.ndarray, step: int, time: float) -> None:
        i = self._held
        self._values["position"][i] = positions
        self._values["velocity"][i] = velocities
        self._steps[i], self._times[i] = step, time
        self._held += 1
        if self._held == len(self._steps):
            self.flush()

    def flush(self) -> None:
        """Write the buffered frames and flush the file to disk; a full disk is an OSError (ENOSPC)
        naming the file, as Python's own writes report it, not HDF5's RuntimeError."""
        per_frame = 2 * (self._values["position"].shape[1] * 2 * 4 + 8 + 8)
        self._check_room(self._held * per_frame)
        try:
            self._write_held()
        except RuntimeError as exc:
            if _disk_full(exc):
                raise OSError(errno.ENOSPC, f"No space left on device writing {self._fh.filename}") from None
            raise

    def _check_room(self, nbytes: int) -> None:
        _check_room(self._fh.filename, nbytes)

    def _write_held(self) -> None:
        k = self._held
        if k:
            n0 = int(self._fh[POSITIONS].shape[0])
            self._resize(n0 + k)
            for name, _ in _FIELDS:
                g = self._fh[f"{GROUP}/{name}"]
                g["value"][n0:n0 + k] = self._values[name][:k]
                g["step"][n0:n0 + k] = self._steps[:k]
                g["time"][n0:n0 + k] = self._times[:k]
            self._held = 0
        self._fh.flush()

    def _resize(self, n: int) -> None:
        for name, _ in _FIELDS:
            g = self._fh[f"{GROUP}/{name}"]
            for ds in ("value", "step", "time"):
                g[ds].resize(n, axis=0)

    def close(self, complete: bool) -> None:
        """Write what is buffered, set the ``complete`` attribute and close the file."""
        self.flush()
        self._check_room(0)
        try:
            self._fh.attrs["complete"] = bool(complete)
            self._fh.close()
        except RuntimeError as exc:
            if _disk_full(exc):
                raise OSError(errno.ENOSPC, f"No space left on device writing {self._fh.filename}") from None
            raise


    def abandon(self) -> None:
        """Close the file after a failed write, without writing more frames; the file stays marked
        incomplete (after a write refused by the room check, it closes cleanly)."""
        try:
            self._fh.close()
        except (OSError, RuntimeError, ValueError):
            pass


def write_header(fh: h5py.File, *, author: str, creator: str = "kinwave") -> None:
    """Create ``/h5md`` in an open, new file: version, author, creator (with kinwave's version) and
    the units module (the module docstring's first row)."""
    h5 = fh.create_group("h5md")
    h5.attrs["version"] = np.array([1, 1], dtype=np.int32)
    h5.create_group("author").attrs["name"] = author
    made_by = h5.create_group("creator")
    made_by.attrs["name"] = creator
    made_by.attrs["version"] = __version__
    units = h5.create_group("modules/units")
    units.attrs["version"] = np.array([1, 0], dtype=np.int32)
    units.attrs["system"] = "SI"


def author(fh: h5py.File) -> str:
    """The ``/h5md/author`` name of an open file, "unknown" if it names none."""
    return fh["h5md/author"].attrs.get("name", "unknown") if "h5md/author" in fh else "unknown"


def author_name(config: dict[str, Any]) -> str:
    """The H5MD author: the config's ``author`` (a person, set once so that every machine writes
    the same bytes), else the login name of the user running it ($USER), else "unknown"."""
    configured = config.get("author")
    if isinstance(configured, str) and configured.strip():
        return configured.strip()
    try:
        return os.environ.get("USER") or getpass.getuser()
    except (KeyError, OSError):  # no passwd entry for the uid (some containers)
        return "unknown"


def is_complete(path: str | os.PathLike[str]) -> bool:
    with h5py.File(path, "r") as fh:
        return bool(fh.attrs.get("complete", False))


def parameters(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``/parameters`` attributes of a trajectory file as Python numbers and strings (none if
    the file has no ``/parameters``)."""
    with h5py.File(path, "r") as fh:
        if PARAMETERS not in fh:
            return {}
        return {k: (v.item() if hasattr(v, "item") else v) for k, v in fh[PARAMETERS].attrs.items()}


def frame_shape(path: str | os.PathLike[str]) -> tuple[int, int]:
    """(frames, discs) of a trajectory file's positions, read without its frames."""
    with h5py.File(path, "r") as fh:
        n_frames, n_discs = fh[POSITIONS].shape[:2]
    return int(n_frames), int(n_discs)


def box_edges(path: str | os.PathLike[str]) -> np.ndarray:
    """The box edges of a trajectory file as stored, [W, L] (cm) in a whole file."""
    with h5py.File(path, "r") as fh:
        return np.asarray(fh[EDGES][()], dtype=float)


def is_trajectory(names: Any) -> bool:
    """Whether a file holding the datasets ``names`` (paths without the leading /) is laid out as a
    trajectory: anything under ``/particles``."""
    return any(name.startswith(f"{PARTICLES}/") for name in names)


def load(path: str | os.PathLike[str], *, allow_incomplete: bool = False) -> Trajectory:
    """Read a trajectory; a file marked incomplete raises :class:`IncompleteTrajectoryError`.

    ``final`` is the last frame (single precision, as stored); the integrator history is not stored.
    """
    with h5py.File(path, "r") as fh:
        if not bool(fh.attrs.get("complete", False)) and not allow_incomplete:
            raise IncompleteTrajectoryError(
                f"{path} is marked incomplete (attribute complete = False): its run was stopped "
                f"before the end, crashed, or is still running; rerun the stage to resume or finish it")
        pos = fh[POSITIONS][...].astype(np.float64)
        vel = fh[VELOCITIES][...].astype(np.float64)
        steps = fh[f"{GROUP}/position/step"][...]
        times = fh[TIMES][...]
    if len(steps):
        final = State(pos[-1].copy(), vel[-1].copy(), float(times[-1]), int(steps[-1]))
    else:
        final = State(np.zeros((pos.shape[1], 2)), np.zeros((pos.shape[1], 2)))
    return Trajectory(times=times, steps=steps, positions=pos, velocities=vel, final=final)
