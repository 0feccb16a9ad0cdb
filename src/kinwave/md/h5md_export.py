"""Copy an H5MD trajectory into the form MDAnalysis reads (``kinwave export``).

MDAnalysis (2.x) opens an H5MD file only with a 3-D box whose edges are stored for every frame,
positions and velocities of shape (frames, N, 3), and units from its own short list (lengths in
Angstrom, nm, pm or fm; times in s, ps, fs, ns); it finds the atom count of a file given without a
topology in ``particles/trajectory``. Our trajectories are 2-D in CGS units (cm, cm s-1, s). The
export therefore writes, for each particle group of the source:

- ``particles/trajectory`` (the first group; later ones keep their names), a 3-D box
  ``[edges..., thickness]`` with the source's boundaries and ``"none"`` across the slab, stored
  per frame; positions in Angstrom with z at mid-slab, velocities in Angstrom ps-1 with zero z,
  time in the source's unit when MDAnalysis knows it;
- ``/h5md`` (author, creator, the units module) and the source's ``/parameters`` and root
  attributes unchanged, so the provenance travels with the copy.

Values are converted in double precision and stored in single precision: the copy agrees with
the source to float32 rounding (relative 6e-8), nothing else changes. The source is never modified.

The header and the names of our layout's groups come from :mod:`kinwave.md.h5md`; inside a
particles group the export reads H5MD's own structure (box, elements of value, step and time)
as the standard defines it, for any group the source holds, and writes MDAnalysis's form of it.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from kinwave.io import safe_write
from kinwave.md import h5md

# Length and time units, in Angstrom and ps.
LENGTH = {"m": 1e10, "cm": 1e8, "mm": 1e7, "um": 1e4, "nm": 10.0, "Angstrom": 1.0, "A": 1.0, "angstrom": 1.0}
TIME = {"s": 1e12, "ms": 1e9, "us": 1e6, "ns": 1e3, "ps": 1.0, "fs": 1e-3}
BLOCK_FRAMES = 100  # frames converted at a time: memory ~ BLOCK_FRAMES x N x 3 x 8 bytes


class ExportError(ValueError):
    """A source file the export cannot convert; the message names the file and what is missing."""


def _unit(ds: h5py.Dataset | h5py.Group, source: Path) -> str:
    unit = ds.attrs.get("unit")
    if unit is None:
        raise ExportError(f"{source}: {ds.name} has no 'unit' attribute; the export needs units to convert")
    return unit.decode() if isinstance(unit, bytes) else str(unit)


def length_factor(unit: str, where: str) -> float:
    """Angstrom per ``unit`` (``"cm"`` -> 1e8)."""
    if unit not in LENGTH:
        raise ExportError(f"{where}: length unit {unit!r} is not one of {', '.join(LENGTH)}")
    return LENGTH[unit]


def velocity_factor(unit: str, where: str) -> float:
    """Angstrom ps-1 per ``unit`` (``"cm s-1"`` -> 1e-4)."""
    m = re.fullmatch(r"(\S+) (\S+)-1", unit.strip())
    if not m or m.group(2) not in TIME:
        raise ExportError(f"{where}: velocity unit {unit!r} is not '<length> <time>-1' with time in "
                          f"{', '.join(TIME)}")
    return length_factor(m.group(1), where) / TIME[m.group(2)]


def _thickness(src: h5py.File, given: float | None, source: Path) -> float:
    """The slab thickness in the source's length unit: ``given``, else one disc diameter ``2 a``
    from the source's ``/parameters``."""
    if given is not None:
        if not (isinstance(given, (int, float)) and np.isfinite(given) and given > 0):
            raise ExportError(f"thickness must be a finite number > 0 (source length unit), got {given!r}")
        return float(given)
    a = src[h5md.PARAMETERS].attrs.get("a") if h5md.PARAMETERS in src else None
    if a is None:
        raise ExportError(f"{source}: no /parameters attribute 'a' (disc radius) to make the slab "
                          f"one diameter thick; give the thickness (kinwave export --thickness)")
    return 2.0 * float(a)


def _copy_element(src: h5py.Group, dst: h5py.Group, scale: float, fill_z: float) -> None:
    """A time-dependent element (value, step, time) padded to 3-D and scaled, block by block."""
    value = src["value"]
    frames, n, dim = value.shape
    out = dst.create_dataset("value", shape=(frames, n, 3), dtype=np.float32,
                             chunks=(max(1, min(BLOCK_FRAMES, frames)), n, 3),
                             compression="gzip", compression_opts=4, shuffle=True)
    for start in range(0, frames, BLOCK_FRAMES):
        block = value[start:start + BLOCK_FRAMES].astype(np.float64)
        full = np.full((len(block), n, 3), fill_z, dtype=np.float64)
        full[:, :, :dim] = block * scale
        out[start:start + len(block)] = full.astype(np.float32)
    for name in ("step", "time"):
        ds = dst.create_dataset(name, data=src[name][...])
        for key, val in src[name].attrs.items():
            ds.attrs[key] = val


def export_for_mdanalysis(source: str | os.PathLike[str], target: str | os.PathLike[str], *,
                          thickness: float | None = None) -> Path:
    """Write ``target`` (suffix ``.h5md``, so MDAnalysis recognises it) from the H5MD file
    ``source``; see the module docstring. Written to a temporary file and renamed when whole."""
    src_p, dst_p = Path(source), Path(target)
    if dst_p.suffix != ".h5md":
        raise ExportError(f"target {dst_p}: name it *.h5md (MDAnalysis picks its reader by the suffix)")
    if src_p.resolve() == dst_p.resolve():
        raise ExportError(f"target {dst_p} is the source itself")
    with h5py.File(src_p, "r") as src, safe_write.atomic_path(dst_p) as tmp, h5py.File(tmp, "w") as dst:
        if h5md.PARTICLES not in src or not len(src[h5md.PARTICLES]):
            raise ExportError(f"{src_p}: no /{h5md.PARTICLES} group, not an H5MD trajectory")
        for key, val in src.attrs.items():
            dst.attrs[key] = val
        h5md.write_header(dst, author=h5md.author(src), creator="kinwave export")
        if h5md.PARAMETERS in src:
            src.copy(src[h5md.PARAMETERS], dst, h5md.PARAMETERS)
        slab = _thickness(src, thickness, src_p)
        for i, name in enumerate(src[h5md.PARTICLES]):
            _export_group(src[h5md.PARTICLES][name],
                          dst.create_group(f"{h5md.PARTICLES}/{'trajectory' if i == 0 else name}"), slab, src_p)
    return dst_p


def _export_group(grp: h5py.Group, out: h5py.Group, slab: float, source: Path) -> None:
    where = f"{source}:{grp.name}"
    if "box" not in grp or "edges" not in grp["box"] or "position" not in grp:
        raise ExportError(f"{where}: needs box/edges and position (H5MD particles group)")
    pos = grp["position"]
    scale = length_factor(_unit(pos["value"], source), where)
    time_unit = _unit(pos["time"], source)
    if time_unit not in TIME:
        raise ExportError(f"{where}: time unit {time_unit!r} is not one of {', '.join(TIME)}")
    edges_src: Any = grp["box/edges"]
    fixed = isinstance(edges_src, h5py.Dataset)
    edges = np.asarray(edges_src[...] if fixed else edges_src["value"][...], dtype=np.float64)
    dim = int(grp["box"].attrs["dimension"])
    if dim not in (2, 3) or edges.shape[-1] != dim:
        raise ExportError(f"{where}: box dimension {dim} with edges of shape {edges.shape}; "
                          f"the export handles 2-D and 3-D rectangular boxes")
    frames = pos["value"].shape[0]
    if dim == 2:
        edges = np.concatenate([edges, np.full(edges.shape[:-1] + (1,), slab)], axis=-1)
    if fixed:
        edges = np.broadcast_to(edges, (frames, 3))
    box = out.create_group("box")
    box.attrs["dimension"] = 3
    boundary = [b.decode() if isinstance(b, bytes) else str(b) for b in grp["box"].attrs["boundary"]]
    box.attrs["boundary"] = np.array(boundary + ["none"] * (3 - len(boundary)), dtype=h5py.string_dtype())
    eg = box.create_group("edges")
    eg.create_dataset("value", data=(edges * scale).astype(np.float32)).attrs["unit"] = "Angstrom"
    eg.create_dataset("step", data=pos["step"][...])
    eg.create_dataset("time", data=pos["time"][...])
    _copy_element(pos, out.create_group("position"), scale, fill_z=0.5 * slab * scale)
    out["position/value"].attrs["unit"] = "Angstrom"
    if "velocity" in grp:
        vel = grp["velocity"]
        _copy_element(vel, out.create_group("velocity"), velocity_factor(_unit(vel["value"], source), where), 0.0)
        out["velocity/value"].attrs["unit"] = "Angstrom ps-1"
