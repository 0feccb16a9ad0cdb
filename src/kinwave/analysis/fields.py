"""Coarse-grained density and velocity fields along the tube (the paper's Fig. 1 measurement).

Lee & Leibig (1994), text before Fig. 1: "At a given time, we divide the tube into 15 vertical
regions of equal length, and measure the density and the average velocity in each region."

Conventions (MD contract): y runs along the tube, periodic on [0, L), gravity along -y, so the mean
vertical velocity is negative.

**Which region a particle belongs to: by its centre.** Region ``k`` is the half-open interval
``[k*L/n, (k+1)*L/n)``; a particle whose centre lies exactly on the boundary ``y = k*L/n`` counts
in region ``k`` (the one above the boundary). Centres are first wrapped into ``[0, L)``: ``y = L``
is the seam and counts in region 0, ``y`` just below 0 counts in the last region. A particle
straddling a boundary is counted once, wholly in the region of its centre (the paper counts
particles, so a region of unit area holds a whole number of them).

Density = count / (region length * W) in cm^-2; velocity = mean v_y of the particles in the region
(cm s^-1); a region holding no particle has an *undefined* velocity, stored as NaN, never 0.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from kinwave.analysis import field_inputs
from kinwave.io import provenance, safe_write
from kinwave.io.config_check import fits_in_memory
from kinwave.md import h5md

if TYPE_CHECKING:
    from kinwave.md.scene import Scene

# what the fields of an in-process run keep of the parameters its trajectory would record
_RUN_PARAMETERS = ("rho0", "seed", "dt", "integrator", "m", "W", "L")


@dataclass(frozen=True)
class Fields:
    """Space-time fields: ``counts``/``density``/``velocity`` have shape (T, n_regions).

    ``region_centres`` (n_regions,) in cm, ``times`` (T,) in s; ``velocity`` is NaN where a region
    is empty.
    """

    times: np.ndarray
    counts: np.ndarray
    velocity: np.ndarray
    length: float
    width: float
    parameters: dict[str, Any] = field(default_factory=dict)  # MD parameters of the source run (rho0, dt, seed, ...)

    @property
    def n_regions(self) -> int:
        return int(self.counts.shape[1])

    @property
    def region_length(self) -> float:
        return self.length / self.n_regions

    @property
    def region_area(self) -> float:
        return self.region_length * self.width

    @property
    def density(self) -> np.ndarray:
        return self.counts / self.region_area

    @property
    def region_centres(self) -> np.ndarray:
        return (np.arange(self.n_regions) + 0.5) * self.region_length

    @property
    def sample_interval(self) -> float:
        if len(self.times) < 2:
            raise ValueError("sample_interval needs at least 2 samples")
        return float(np.median(np.diff(self.times)))

    def window(self, t_start: float, t_end: float = float("inf")) -> "Fields":
        """The samples at times t_start <= t < t_end."""
        keep = (self.times >= t_start) & (self.times < t_end)
        return Fields(self.times[keep], self.counts[keep], self.velocity[keep], self.length, self.width,
                      self.parameters)

    def centre_of_mass_velocity(self) -> np.ndarray:
        """Mean v_y over all particles at each sample (cm s^-1), from the region sums."""
        total = np.where(self.counts > 0, self.velocity * self.counts, 0.0).sum(axis=1)
        return total / self.counts.sum(axis=1)


def region_index(y: np.ndarray, length: float, n_regions: int) -> np.ndarray:
    """Region of each particle centre ``y`` (any shape): ``floor((y mod L) / (L/n))`` in [0, n).

    Half-open regions ``[k L/n, (k+1) L/n)``; see the module docstring for boundary and seam rules.
    """
    if not length > 0:
        raise ValueError(f"length must be > 0 (cm), got {length}")
    if n_regions < 1:
        raise ValueError(f"n_regions must be >= 1, got {n_regions}")
    yw = np.mod(np.asarray(y, dtype=np.float64), length)
    idx = np.floor(yw * (n_regions / length)).astype(np.int64)
    # y a hair below 0 wraps to exactly L in floating point (-1e-17 mod 15 == 15.0): last region.
    return np.minimum(idx, n_regions - 1)


def bin_fields(times: np.ndarray, positions: np.ndarray, velocities: np.ndarray, *,
               length: float, width: float, n_regions: int) -> Fields:
    """Count particles and average v_y per region at every sample (positions/velocities (T, N, 2))."""
    pos = np.asarray(positions)
    vel = np.asarray(velocities)
    if pos.ndim != 3 or pos.shape[2] != 2 or vel.shape != pos.shape:
        raise ValueError(f"positions and velocities must both have shape (T, N, 2), got {pos.shape}, {vel.shape}")
    if not width > 0:
        raise ValueError(f"width must be > 0 (cm), got {width}")
    n_t, n_p = pos.shape[:2]
    idx = region_index(pos[:, :, 1], length, n_regions)
    flat = idx + n_regions * np.arange(n_t)[:, None]
    counts = np.bincount(flat.ravel(), minlength=n_t * n_regions).reshape(n_t, n_regions)
    vsum = np.bincount(flat.ravel(), weights=vel[:, :, 1].astype(np.float64).ravel(),
                       minlength=n_t * n_regions).reshape(n_t, n_regions)
    with np.errstate(invalid="ignore", divide="ignore"):
        velocity = np.where(counts > 0, vsum / np.maximum(counts, 1), np.nan)
    return Fields(np.asarray(times, dtype=np.float64), counts.astype(np.int64), velocity, float(length), float(width))


def from_trajectory(times: np.ndarray, positions: np.ndarray, velocities: np.ndarray, *,
                    length: float, width: float, n_regions: int, sample_interval: float,
                    parameters: dict[str, Any] | None = None) -> Fields:
    """Fields every ``sample_interval`` s from trajectory frames (T, N, 2) (a whole multiple of their spacing)."""
    k = subsample_every(times, sample_interval)
    f = bin_fields(times[::k], positions[::k], velocities[::k], length=length, width=width, n_regions=n_regions)
    return Fields(f.times, f.counts, f.velocity, f.length, f.width, dict(parameters or {}))


def subsample_every(times: np.ndarray, sample_interval: float, *, rtol: float = 1e-6) -> int:
    """How many trajectory frames make one field sample of ``sample_interval`` seconds.

    Raises ValueError if ``sample_interval`` is not a whole multiple of the trajectory's spacing.
    """
    dt = float(np.median(np.diff(times)))
    ratio = sample_interval / dt
    k = int(round(ratio))
    if k < 1 or abs(ratio - k) > rtol * ratio:
        raise ValueError(
            f"sample_interval={sample_interval} s must be a whole multiple (>= 1) of the trajectory's "
            f"frame spacing {dt} s")
    return k


def save(path: str | Path, fields: Fields, prov: dict[str, Any]) -> Path:
    """Write fields to HDF5 atomically: datasets with ``unit`` attributes + provenance attrs."""
    import h5py

    with safe_write.atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as fh:
            for name, data, unit in (
                ("time", fields.times, "s"),
                ("region_centre", fields.region_centres, "cm"),
                ("count", fields.counts, "1"),
                ("density", fields.density, "cm-2"),
                ("velocity", fields.velocity, "cm s-1"),
            ):
                ds = fh.create_dataset(name, data=data, compression="gzip" if np.ndim(data) > 1 else None)
                ds.attrs["unit"] = unit
            fh["velocity"].attrs["empty_region"] = "NaN: a region holding no particle has no velocity"
            fh["count"].attrs["rule"] = "particle counted in the region of its centre, regions [kL/n,(k+1)L/n)"
            fh.attrs["length"] = fields.length
            fh.attrs["width"] = fields.width
            fh.attrs["n_regions"] = fields.n_regions
            params = fh.create_group("md_parameters")
            for key, value in fields.parameters.items():
                params.attrs[key] = value
            provenance.to_hdf5_attrs(fh, prov)
    return Path(path)


def load(path: str | Path) -> Fields:
    """Read a field file written by :func:`save` (checked first: kinwave.analysis.field_inputs)."""
    import h5py

    field_inputs.check_fields_file(path)
    with h5py.File(path, "r") as fh:
        params = {k: (v.item() if hasattr(v, "item") else v) for k, v in fh["md_parameters"].attrs.items()}
        return Fields(fh["time"][()], fh["count"][()], fh["velocity"][()],
                      float(fh.attrs["length"]), float(fh.attrs["width"]), params)


def from_h5md(path: str | Path, *, n_regions: int, sample_interval: float,
              require_catalogued: bool = False, scene: Mapping[str, float] | None = None) -> Fields:
    """Fields of an H5MD trajectory written by ``stages/md_run.py`` (MD contract layout).

    The tube size comes from the box edges [W, L]; the run's parameters are carried along in
    ``Fields.parameters`` (both read through :mod:`kinwave.md.h5md`). Before binning, the file and
    its frames are checked (:mod:`kinwave.analysis.field_inputs`: its catalogue hash, if it has an entry, which
    ``require_catalogued`` demands; HDF5 integrity; its datasets; at least 2 frames, finite values,
    no gaps; given ``scene`` (width, length, rho0), the run's scene against it) and
    the memory the frames need is compared with what there is; an incomplete trajectory is refused
    by the loader.
    """
    field_inputs.check_file(path, require_catalogued=require_catalogued)
    n_frames, n_discs = h5md.frame_shape(path)
    # the file's float32 frames and their float64 copies, positions and velocities
    fits_in_memory(f"binning {n_frames} frames of {n_discs} discs of {path}", n_frames * n_discs * 2 * 2 * 12)
    traj = h5md.load(path)
    field_inputs.check_frames(path, traj.times, traj.positions, traj.velocities)
    if scene is not None:
        field_inputs.check_scene(path, scene)
    width, length = (float(x) for x in h5md.box_edges(path))
    params = h5md.parameters(path)
    k = subsample_every(traj.times, sample_interval)
    if len(traj.times[::k]) < 2:
        raise field_inputs.TrajectoryError(f"trajectory {path}: {len(traj.times)} frames give "
                                           f"{len(traj.times[::k])} sample of {sample_interval:g} s; fields "
                                           f"need at least 2")
    return from_trajectory(traj.times, traj.positions, traj.velocities, length=length, width=width,
                           n_regions=n_regions, sample_interval=sample_interval, parameters=params)


def from_md_run(scene: Scene, rho0: float, seed: int, *, integrator: str, n_regions: int,
                sample_interval: float) -> Fields:
    """The density and mean velocity in ``n_regions`` regions every ``sample_interval`` s (the paper's
    Fig. 1 measurement) of one in-process run of ``scene`` (``integrator``) from the uniform start at
    ``rho0`` seeded by ``seed``; the fields' parameters record rho0, seed, dt, integrator, the disc
    mass m, W and L, as the scene's :meth:`~kinwave.md.scene.Scene.parameters` state them."""
    traj = scene.run(rho0, seed, integrator=integrator)
    recorded = scene.parameters(rho0, seed, integrator)
    params = {key: recorded[key] for key in _RUN_PARAMETERS}
    return from_trajectory(traj.times, traj.positions, traj.velocities, length=scene.tube.length,
                           width=scene.tube.width, n_regions=n_regions, sample_interval=sample_interval,
                           parameters=params)
