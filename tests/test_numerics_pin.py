"""Importing kinwave pins the numerics (its docstring, docs/reproducibility.md): the variables it
sets, how it merges them with those already set, and the restart of a script started without
glibc's tunables."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from test_same_bytes_cpus import PINNING

import kinwave

# A script that reports what its process was started with and what numpy and OpenBLAS run.
PROBE = """
import json, os, kinwave
from numpy._core._multiarray_umath import __cpu_features__ as features
from threadpoolctl import threadpool_info
start = dict(item.split("=", 1) for item in open("/proc/self/environ").read().split("\\0") if "=" in item)
print(json.dumps({"tunables": start.get("GLIBC_TUNABLES"), "marker": start.get("ARGS_KEPT"),
                  "argv": __import__("sys").argv[1:], "X86_V3": features["X86_V3"],
                  "coretype": os.environ.get("OPENBLAS_CORETYPE"),
                  "blas": sorted({(i["architecture"], i["num_threads"]) for i in threadpool_info()})}))
"""


def _probe(tmp_path, **env: str) -> dict:
    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    clean = {k: v for k, v in os.environ.items() if k not in PINNING}
    out = subprocess.run([sys.executable, str(script), "a=1", "b c"], env={**clean, **env, "ARGS_KEPT": "yes"},
                         capture_output=True, text=True, timeout=120, check=True).stdout
    return json.loads(out)


def test_the_pinned_environment_adds_to_what_is_set():
    env = kinwave.pinned_environment({"NPY_DISABLE_CPU_FEATURES": "X86_V4,AVX512_SPR", "OPENBLAS_CORETYPE": "Zen",
                                      "GLIBC_TUNABLES": "glibc.malloc.check=3:glibc.cpu.hwcaps=-AVX2", "HOME": "/h"})
    assert env["NPY_DISABLE_CPU_FEATURES"].split() == ["X86_V4", "AVX512_SPR", "X86_V3", "AVX512_ICL"]
    assert env["OPENBLAS_CORETYPE"] == "Nehalem" and env["OPENBLAS_NUM_THREADS"] == "1" and env["HOME"] == "/h"
    assert env["GLIBC_TUNABLES"] == "glibc.malloc.check=3:glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4"
    assert kinwave.pinned_environment({})["GLIBC_TUNABLES"] == "glibc.cpu.hwcaps=-FMA,-FMA4"
    assert kinwave.pinned_environment(env) == env  # pinning twice changes nothing


def test_a_script_started_without_the_tunables_restarts_with_them(tmp_path):
    seen = _probe(tmp_path)
    assert seen["tunables"] == "glibc.cpu.hwcaps=-FMA,-FMA4"  # in the environment it was started with
    assert seen["marker"] == "yes" and seen["argv"] == ["a=1", "b c"]
    assert seen["X86_V3"] is False and seen["blas"] == [["Nehalem", 1]]


def test_host_numerics_leave_the_process_as_it_is(tmp_path):
    seen = _probe(tmp_path, KINWAVE_NUMERICS="host")
    assert seen["tunables"] is None and seen["coretype"] is None
