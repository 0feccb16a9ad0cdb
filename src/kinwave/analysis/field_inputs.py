"""What binning a trajectory into fields (kinwave.analysis.fields, the paper's Fig. 1 measurement)
checks before it trusts its input: the config of stage bin_fields, the trajectory file (its
catalogue hash, whether HDF5 reads it whole, whether its run finished, the datasets it must hold
with as many frames of each, its box against its parameters, its scene against the config's) and
its frames (enough of them, finite positions and velocities, evenly spaced in time); and what
reading a fields file (bin_fields' output, read by flux_density) checks of it. Each failure is
one line naming the file and what is wrong: a fields file given where a trajectory belongs, or
the reverse, is named as such.

A NaN in a velocity field means an empty region (kinwave.analysis.fields); a NaN coming in from the
trajectory would be indistinguishable from it, so it is refused here, named by file, frame and disc.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from kinwave.io import catalog
from kinwave.io import config_check as cc
from kinwave.io.hdf5_check import check_hdf5
from kinwave.md import h5md

# Frame times are written in double precision as origin + step dt: spacings agree to ~1e-12 relative;
# a missing frame is a spacing off by a whole frame.
_SPACING_RTOL = 1e-6


# What a fields file (kinwave.analysis.fields.save) holds that a trajectory does not; what binning
# reads of a trajectory is kinwave.md.h5md.DATASETS.
_FIELDS = ("time", "count", "velocity")
_FIELDS_ATTRS = ("length", "width", "n_regions")
# A box edge and the parameter W or L of the same run are the same double: any difference is another run.
_SCENE_RTOL = 1e-9


class TrajectoryError(ValueError):
    """A trajectory that cannot be binned; the message names the file (and the frame and disc)."""


class FieldsFileError(ValueError):
    """A fields file that cannot be read; the message names the file and what is wrong with it."""


def check_config(conf: Mapping[str, Any]) -> None:
    """Every value of a bin_fields config (conf/bin_fields.yaml), before any file is read."""
    cc.integer(conf, "seed", lo=0, hi=cc.SEED_MAX)
    cc.text(conf, "trajectory")
    cc.integer(conf, "fields.n_regions", lo=1, hi=100_000)
    cc.number(conf, "fields.sample_interval", lo=0.0, lo_open=True)
    t0 = cc.number(conf, "fig1.t_start", lo=0.0)
    cc.number(conf, "fig1.t_end", lo=t0, lo_open=True)
    for key in ("scene.width", "scene.length", "scene.rho0"):
        cc.number(conf, key, lo=0.0, lo_open=True)
    cc.text(conf, "out_dir")
    cc.text(conf, "figures_dir")


def check_file(path: str | Path, *, require_catalogued: bool) -> None:
    """The trajectory file is whole: registered with this content (its entry in the catalogue index
    of its folder, required if ``require_catalogued``), and every dataset readable
    (kinwave.io.hdf5_check)."""
    p = Path(path)
    if not p.is_file():
        raise TrajectoryError(f"trajectory {p}: no such file (run the md_run stage that writes it)")
    try:
        entry = catalog.entry_for(p.resolve(), p.resolve().parent, strict=require_catalogued)
    except catalog.CatalogError as exc:
        raise TrajectoryError(f"trajectory {p}: {exc}; restore it (git or dvc checkout) or rerun the md_run "
                              f"stage that wrote the trajectory") from None
    if entry is not None:
        if catalog.sha256_of(p) != entry["sha256"]:
            raise TrajectoryError(f"trajectory {p} has changed since it was registered (sha256 no longer "
                                  f"{entry['sha256'][:12]}...): rerun the stage that wrote it")
    elif require_catalogued:
        raise TrajectoryError(f"trajectory {p} has no catalogue entry (no index *{catalog.INDEX_SUFFIX} in "
                              f"{p.parent} lists it): it was not written by a finished md_run stage")
    check_layout(p, check_hdf5(p))


def check_layout(path: Path, shapes: Mapping[str, tuple[int, ...] | None]) -> None:
    """The datasets binning reads are there (``shapes``: every dataset of the file and its shape,
    kinwave.io.hdf5_check), with as many frames of positions as of velocities and times, the same
    discs in both, and box edges equal to the file's parameters W and L."""
    if not h5md.is_trajectory(shapes) and all(name in shapes for name in _FIELDS):
        raise TrajectoryError(f"{path} is a fields file (bin_fields' output), not a trajectory: give the "
                              f"trajectory.h5 of an md_run stage")
    missing = [name for name in h5md.DATASETS if name not in shapes]
    if missing:
        raise TrajectoryError(f"trajectory {path} lacks {', '.join('/' + m for m in missing)}: not a whole "
                              f"md_run trajectory")
    pos, vel, times = shapes[h5md.POSITIONS], shapes[h5md.VELOCITIES], shapes[h5md.TIMES]
    if pos is None or vel is None or times is None or len(pos) != 3 or pos != vel or times[0] != pos[0]:
        raise TrajectoryError(f"trajectory {path}: positions {pos}, velocities {vel} and times {times} do "
                              f"not agree (must be (frames, discs, 2), the same, and (frames,))")
    edges, params = h5md.box_edges(path).ravel(), h5md.parameters(path)
    if edges.shape != (2,) or not (edges > 0).all():
        raise TrajectoryError(f"trajectory {path}: box edges {edges.tolist()} are not [W, L] > 0")
    stated = [(name, float(params[name]), edge) for name, edge in zip(("W", "L"), edges) if name in params]
    off = [f"{name} = {value:g} but the box edge is {edge:g}" for name, value, edge in stated
           if not math.isclose(value, edge, rel_tol=_SCENE_RTOL)]
    if off:
        raise TrajectoryError(f"trajectory {path}: its parameters and its box disagree ({'; '.join(off)})")
    if "n_particles" in params and int(params["n_particles"]) != pos[1]:
        raise TrajectoryError(f"trajectory {path} holds {pos[1]} discs, its parameters say n_particles = "
                              f"{int(params['n_particles'])}")


def check_scene(path: str | Path, scene: Mapping[str, float]) -> None:
    """The trajectory is of the scene the config names (``scene.width``, ``scene.length``,
    ``scene.rho0`` against the file's parameters W, L, rho0): a trajectory of another scene would
    be binned into regions of another size without a word."""
    params = h5md.parameters(path)
    keys = (("width", "W"), ("length", "L"), ("rho0", "rho0"))
    absent = [symbol for _, symbol in keys if symbol not in params]
    if absent:
        raise TrajectoryError(f"trajectory {path} records no {', '.join(absent)} in /parameters: not "
                              f"written by md_run, its scene unknown")
    off = [(key, symbol, float(params[symbol])) for key, symbol in keys
           if not math.isclose(float(params[symbol]), float(scene[key]), rel_tol=_SCENE_RTOL)]
    if off:
        said = "; ".join(f"{symbol} = {value:g} (config scene.{key} = {scene[key]:g})" for key, symbol, value in off)
        fix = " ".join(f"scene.{key}={value:g}" for key, _, value in off)
        raise TrajectoryError(f"trajectory {path} is of another scene: {said}; to bin it, pass {fix}")


def check_fields_file(path: str | Path) -> None:
    """A fields file (kinwave.analysis.fields.save) that reads whole, with its datasets, attributes
    and shapes: times (frames,), counts and velocities (frames, n_regions)."""
    p = Path(path)
    if not p.is_file():
        raise FieldsFileError(f"fields file {p}: no such file (run the bin_fields stage that writes it)")
    shapes = check_hdf5(p)
    if h5md.is_trajectory(shapes):
        raise FieldsFileError(f"{p} is a trajectory (md_run's output), not a fields file: bin it with the "
                              f"bin_fields stage and give its fields.h5")
    missing = [f"/{name}" for name in _FIELDS if name not in shapes]
    with h5py.File(p, "r") as fh:
        missing += [f"attribute {name}" for name in _FIELDS_ATTRS if name not in fh.attrs]
        missing += [] if "md_parameters" in fh else ["/md_parameters"]
        n_regions = int(fh.attrs["n_regions"]) if "n_regions" in fh.attrs else None
    if missing:
        raise FieldsFileError(f"fields file {p} lacks {', '.join(missing)}: not written by bin_fields")
    times, counts, velocity = (shapes[name] for name in _FIELDS)
    if times is None or counts is None or len(times) != 1 or counts != (times[0], n_regions) or velocity != counts:
        raise FieldsFileError(f"fields file {p}: time {times}, count {counts} and velocity {velocity} do not "
                              f"agree with its {n_regions} regions (must be (frames,), (frames, regions) twice)")


def check_frames(path: str | Path, times: np.ndarray, positions: np.ndarray, velocities: np.ndarray) -> None:
    """At least 2 frames, finite positions and velocities, and evenly spaced times."""
    n = len(times)
    if n < 2:
        raise TrajectoryError(f"trajectory {path} holds {n} frame{'s' if n != 1 else ''}: fields need at "
                              f"least 2 (an interval between samples)")
    for name, data in (("position", positions), ("velocity", velocities)):
        bad = ~np.isfinite(data).all(axis=2)
        if bad.any():
            frame, disc = (int(k) for k in np.argwhere(bad)[0])
            raise TrajectoryError(f"trajectory {path}: frame {frame} (t = {times[frame]:.6g} s), disc {disc} "
                                  f"has a non-finite {name} {tuple(float(c) for c in data[frame, disc])} "
                                  f"({int(bad.sum())} such disc-frames in all)")
    gaps = np.diff(times)
    spacing = float(np.median(gaps))
    if not spacing > 0:
        raise TrajectoryError(f"trajectory {path}: frame times do not increase (median spacing {spacing:g} s)")
    off = np.abs(gaps - spacing) > _SPACING_RTOL * spacing
    if off.any():
        k = int(np.argmax(off))
        raise TrajectoryError(f"trajectory {path}: frames {k} and {k + 1} are {gaps[k]:.6g} s apart "
                              f"(t = {times[k]:.6g} .. {times[k + 1]:.6g} s), the others {spacing:.6g} s: "
                              f"frames are missing or out of order ({int(off.sum())} such gaps)")


def check_window(path: str | Path, times: np.ndarray, t_start: float, t_end: float) -> None:
    """The window [t_start, t_end) of a figure lies within the record and holds a sample."""
    if t_start > times[-1] or not ((times >= t_start) & (times < t_end)).any():
        raise cc.ConfigError(f"config keys 'fig1.t_start' = {t_start!r}, 'fig1.t_end' = {t_end!r}: the "
                             f"window holds no sample of {path}, which runs from {times[0]:g} to {times[-1]:g} s")
    if t_end > times[-1] + float(np.median(np.diff(times))) * (1 + 1e-9):
        raise cc.ConfigError(f"config key 'fig1.t_end' = {t_end!r}: past the end of {path} "
                             f"({times[-1]:g} s); must be <= {times[-1]:g} s + one sample interval")
