"""What binning a trajectory into fields (kinwave.analysis.fields, the paper's Fig. 1 measurement)
checks before it trusts its input: the config of stage bin_fields, the trajectory file (its
catalogue hash, whether HDF5 reads it whole, whether its run finished) and its frames (enough of
them, finite positions and velocities, evenly spaced in time).

A NaN in a velocity field means an empty region (kinwave.analysis.fields); a NaN coming in from the
trajectory would be indistinguishable from it, so it is refused here, named by file, frame and disc.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from kinwave.io import catalog
from kinwave.io import config_check as cc
from kinwave.io.hdf5_check import check_hdf5

# Frame times are written in double precision as origin + step dt: spacings agree to ~1e-12 relative;
# a missing frame is a spacing off by a whole frame.
_SPACING_RTOL = 1e-6


class TrajectoryError(ValueError):
    """A trajectory that cannot be binned; the message names the file (and the frame and disc)."""


def check_config(conf: Mapping[str, Any]) -> None:
    """Every value of a bin_fields config (conf/bin_fields.yaml), before any file is read."""
    cc.integer(conf, "seed", lo=0)
    cc.text(conf, "trajectory")
    cc.integer(conf, "fields.n_regions", lo=1, hi=100_000)
    cc.number(conf, "fields.sample_interval", lo=0.0, lo_open=True)
    t0 = cc.number(conf, "fig1.t_start", lo=0.0)
    cc.number(conf, "fig1.t_end", lo=t0, lo_open=True)
    cc.text(conf, "out_dir")
    cc.text(conf, "figures_dir")


def check_file(path: str | Path, *, require_catalogued: bool) -> None:
    """The trajectory file is whole: registered with this content (its entry in the catalogue index
    of its folder, required if ``require_catalogued``), and every dataset readable
    (kinwave.io.hdf5_check)."""
    p = Path(path)
    if not p.is_file():
        raise TrajectoryError(f"trajectory {p}: no such file (run the md_run stage that writes it)")
    entry = catalog.entry_for(p.resolve(), p.resolve().parent)
    if entry is not None:
        if catalog.sha256_of(p) != entry["sha256"]:
            raise TrajectoryError(f"trajectory {p} has changed since it was registered (sha256 no longer "
                                  f"{entry['sha256'][:12]}...): rerun the stage that wrote it")
    elif require_catalogued:
        raise TrajectoryError(f"trajectory {p} has no catalogue entry (no index *{catalog.INDEX_SUFFIX} in "
                              f"{p.parent} lists it): it was not written by a finished md_run stage")
    check_hdf5(p)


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
