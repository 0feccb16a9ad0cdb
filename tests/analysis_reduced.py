"""The reduced MD scene of the analysis reference tests and the chain that runs it through the
stages (md_run -> bin_fields -> flux_density, and wave_velocity on the same trajectory).

Reduced scene: L = 7.5 cm, W = 1.2 cm, 5 regions of 1.5 cm (area 1.8 cm^2: neither the region
length nor its area is 1, so a unit error in either shows), rho0 = 15 (N = 135), the paper's grains
and dt; one run of a few seconds takes ~1-2 s of CPU. Used by
tests/test_analysis_reference.py (short run) and tests/reference/make_analysis_reduced.py (the long
run whose values are stored as the reference).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RHO0 = 15.0
SCENE = ["md.tube.length=7.5", "md.tube.width=1.2", "fields.n_regions=5", "waves.modes=[1,2]"]
MD_SCENE = ["tube.length=7.5", "tube.width=1.2"]
MIN_N = 200   # j(rho) points compared: those behind >= 200 (region, time) samples (a 10 s run has 10000)


def _run(stage: str, args: list[str], cwd: Path) -> None:
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], cwd=cwd,
                          capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        raise RuntimeError(f"stage {stage} {args} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")


def run_chain(work: Path, *, duration: float, seed: int, in_process: bool = False) -> dict[str, Any]:
    """Run the reduced scene for ``duration`` s through the stages in ``work``; return the measured values.

    ``in_process``: also run wave_velocity with the MD in-process (no trajectory), to
    ``wv_in_process/wave.json``, which must give what the md_run trajectory gives.
    """
    work.mkdir(parents=True, exist_ok=True)
    md = work / "md"
    _run("md_run", [f"rho0={RHO0}", f"seed={seed}", f"duration={duration}", *MD_SCENE, f"out_dir={md}"], ROOT)
    traj = md / "trajectory.h5"
    _run("bin_fields", [f"trajectory={traj}", "fields.n_regions=5", "fig1.t_end=1.0", "scene.length=7.5",
                        "scene.width=1.2", f"scene.rho0={RHO0}",
                        f"out_dir={work / 'bf'}", f"figures_dir={work / 'bf'}"], ROOT)
    _run("flux_density", [f"fields_file={work / 'bf' / 'fields.h5'}", "flux.n_blocks=10",
                          f"out_dir={work / 'fd'}", f"figures_dir={work / 'fd'}"], ROOT)
    _run("wave_velocity", [f"rho0={RHO0}", f"seed={seed}", f"trajectory={traj}", *SCENE,
                           f"out_dir={work / 'wv'}"], ROOT)
    if in_process:
        _run("wave_velocity", [f"rho0={RHO0}", f"seed={seed}", f"md.duration={duration}", *SCENE,
                               f"out_dir={work / 'wv_in_process'}"], ROOT)
    fd = json.loads((work / "fd" / "flux_density.json").read_text())
    wv = json.loads((work / "wv" / "wave.json").read_text())
    long = fd["long"]
    return {
        "steady_state_time": fd["steady_state_time"],
        "flux_points": {str(r): {"j": j, "j_err": e, "n": n}
                        for r, j, e, n in zip(long["rho"], long["j"], long["j_err"], long["n"]) if n >= MIN_N},
        "U": wv["U"], "U_err": wv["U_err"],
        "mode_U": wv["mode_U"], "mode_U_err": wv["mode_U_err"],
    }
