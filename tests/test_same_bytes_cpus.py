"""The same bytes on CPUs of other kinds, simulated on this one (docs/reproducibility.md).

Each simulated CPU switches off what such a CPU lacks in every library that picks its code at run
time: numpy's dispatch (``NPY_DISABLE_CPU_FEATURES``), OpenBLAS's kernels (``OPENBLAS_CORETYPE``),
glibc's libm variants (``GLIBC_TUNABLES``) and numba's code generation (``NUMBA_CPU_NAME`` with
``NUMBA_CPU_FEATURES``: the name alone would keep this CPU's features), on 1 or 2 threads. Every
stage process starts from an environment without kinwave's own pinning, so the test also checks
that the pinning reaches a stage run by hand.

- The bagnold stage, whose inputs are committed (``paper_figures/``), run as an x86-64-v3 (Haswell,
  AVX2 and FMA) and as an x86-64-v2 (Nehalem, SSE4.2, no FMA) CPU: every output the committed bytes.
- The reduced chain md_run -> bin_fields -> flux_density of tests/test_same_bytes.py, whose inputs
  a fresh clone does not have (``data/`` is empty there), on this CPU and as the x86-64-v2 CPU:
  every file the same bytes. A numba kernel compiled for a new target takes ~15 s of CPU, so the MD
  runs on two targets only, the two ends: this machine's and the one without FMA or AVX.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from test_same_bytes import CHAIN

ROOT = Path(__file__).resolve().parents[1]
# What kinwave sets itself (kinwave.pinned_environment): a stage starts without it, as by hand.
PINNING = ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "GLIBC_TUNABLES",
           "_KINWAVE_NUMERICS_RESTARTED", "KINWAVE_NUMERICS")
SSE42 = "+64bit,+cmov,+cx16,+cx8,+fxsr,+mmx,+popcnt,+sahf,+sse,+sse2,+sse3,+sse4.1,+sse4.2,+ssse3"
AVX2 = SSE42 + ",+avx,+avx2,+bmi,+bmi2,+f16c,+fma,+lzcnt,+movbe,+xsave"
CPUS = {
    "this CPU, 2 threads": {"NUMBA_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"},
    "x86-64-v3 (Haswell), 2 threads": {
        "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR", "OPENBLAS_CORETYPE": "Haswell",
        "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX512F,-AVX512VL,-AVX512BW,-AVX512DQ,-AVX512CD",
        "NUMBA_CPU_NAME": "haswell", "NUMBA_CPU_FEATURES": AVX2,
        "NUMBA_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"},
    "x86-64-v2 (Nehalem), 1 thread": {
        "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR", "OPENBLAS_CORETYPE": "Nehalem",
        "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX512F,-AVX512VL,-AVX2,-AVX,-FMA,-FMA4",
        "NUMBA_CPU_NAME": "nehalem", "NUMBA_CPU_FEATURES": SSE42,
        "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
}
HOST, V3, V2 = CPUS
BAGNOLD_INPUTS = ("flux_density.json", "wave_velocity.csv")


def _run(stage: str, args: list[str], cwd: Path, cpu: str) -> None:
    env = {k: v for k, v in os.environ.items() if k not in PINNING}
    env.update(CPUS[cpu], MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, f"{stage} as {cpu}:\n{proc.stderr[-3000:]}"


def _project(folder: Path) -> Path:
    folder.mkdir(parents=True)
    (folder / "dvc.yaml").write_text("stages: {}\n")
    return folder


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
@pytest.mark.parametrize("cpu", [V3, V2])
def test_bagnold_writes_the_committed_bytes_on_another_cpu(tmp_path, cpu):
    project = _project(tmp_path / "project")
    (project / "paper_figures").mkdir()
    for name in BAGNOLD_INPUTS:
        (project / "paper_figures" / name).write_bytes((ROOT / "paper_figures" / name).read_bytes())
    _run("bagnold", ["out_dir=out", "figures_dir=out"], project, cpu)
    written = _files(project / "out")
    assert "bagnold.json" in written and "bagnold.catalog.json" in written
    differ = [name for name, data in written.items() if (ROOT / "paper_figures" / name).read_bytes() != data]
    assert differ == [], f"bagnold outputs that differ from the committed ones as {cpu}: {differ}"


@pytest.mark.slow
def test_the_reduced_chain_gives_the_same_bytes_on_another_cpu(tmp_path):
    outputs = {}
    for k, cpu in enumerate((HOST, V2)):
        project = _project(tmp_path / f"cpu{k}")
        for stage, args in CHAIN[:3]:
            _run(stage, args, project, cpu)
        outputs[cpu] = _files(project / "data")
    here, there = outputs.values()
    assert {"md/trajectory.h5", "md/final_state.npz", "bf/fields.h5", "fd/flux_density.json"} <= set(here)
    assert sorted(here) == sorted(there)
    differ = [name for name in here if here[name] != there[name]]
    assert differ == [], f"reduced-chain outputs that differ between {HOST} and {V2}: {differ}"
