"""The files the bad inputs are given: a small hand-made trajectory, registered and then damaged one
way or another, and what flux_density is given as its fields file."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def make_trajectory(path: Path, damage: str | None = None) -> Path:
    """A small hand-made trajectory (4 discs, 40 frames of 5 ms), registered, then damaged."""
    from kinwave import md
    from kinwave.io import catalog
    from kinwave.md import h5md

    import h5py

    rng = np.random.default_rng(1)
    n = {"zero_frames": 0, "one_frame": 1}.get(damage or "", 40)
    times = np.arange(n) * 5e-3
    if damage == "gap":
        times[20:] += 0.25
    pos = np.stack([np.full((n, 4), 0.5), rng.uniform(0, 3, (n, 4))], axis=2)
    vel = rng.normal(0, 10, (n, 4, 2))
    if damage in ("nan_velocity", "inf_velocity"):
        vel[7, 2, 1] = np.nan if damage == "nan_velocity" else np.inf
    if damage == "nan_position":
        pos[7, 2, 0] = np.nan
    path.parent.mkdir(parents=True, exist_ok=True)
    params = {"dt": 5e-5, "W": 1.0, "L": 3.0, "rho0": 4 / 3.0, "n_particles": 4}
    w = h5md.Writer.create(path, n_particles=4, box=(1.0, 3.0), parameters=params)
    for k in range(n):
        w.append(md.State(pos[k], vel[k], time=float(times[k]), step=100 * k))
    w.close(complete=damage != "incomplete")
    stage = "md_run"
    if damage == "fields_file":   # the fields of this trajectory, where the trajectory belongs
        from kinwave.analysis import fields
        from kinwave.io import provenance

        binned = fields.from_h5md(path, n_regions=3, sample_interval=5e-3)
        path.unlink()
        fields.save(path, binned, provenance.record({}, 0, "bin_fields", path.parent))
        stage = "bin_fields"
    with h5py.File(path, "r+") as fh:   # damaged as written: registered as it is
        if damage in ("no_velocity", "no_box_edges", "no_position_time"):
            del fh[{"no_velocity": "particles/tube/velocity", "no_box_edges": "particles/tube/box/edges",
                    "no_position_time": "particles/tube/position/time"}[damage]]
        elif damage == "box_edges":
            fh["particles/tube/box/edges"][1] = 5.0
        elif damage == "frames_differ":
            fh["particles/tube/velocity/value"].resize(n - 3, axis=0)
    if damage != "unregistered":
        catalog.register(path, stage=stage, config={}, seed=0, root=path.parent)
    if damage == "damaged_index":
        index = path.parent / f"md_run{catalog.INDEX_SUFFIX}"
        index.write_text(index.read_text()[:40])
    if damage == "truncated":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    elif damage == "empty_file":
        path.write_bytes(b"")
    elif damage == "changed":
        with h5py.File(path, "r+") as fh:
            fh["particles/tube/velocity/value"][3, 1, 1] = 123.0
    return path


def make_fields_file(folder: Path, kind: str) -> Path:
    """What flux_density is given as its fields file: the trajectory itself, a fields file lacking
    its velocities or with fewer count frames than times, or nothing."""
    import h5py

    from kinwave.analysis import fields
    from kinwave.io import provenance

    traj = make_trajectory(folder / "t.h5")
    if kind == "trajectory":
        return traj
    if kind == "missing":
        return folder / "none.h5"
    path = fields.save(folder / "fields.h5", fields.from_h5md(traj, n_regions=3, sample_interval=5e-3),
                       provenance.record({}, 0, "bin_fields", folder))
    with h5py.File(path, "r+") as fh:
        if kind == "no_velocity":
            del fh["velocity"]
        else:
            short = fh["count"][:-2]
            del fh["count"]
            fh["count"] = short
    return path
