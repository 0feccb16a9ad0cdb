"""What a study of the interface model will cost before it starts: peak memory against the memory
available (refused with the config key named when it cannot fit) and the expected wall time.

Memory of one run: the kernel's records (``kernel.BYTES_PER_INTERFACE`` a interface), its heap of
the near future (at most one node of 16 bytes per ``kernel.TIER_FRACTION`` interfaces, doubled
when it grows), the snapshots when kept (16 bytes an interface at each requested time) and N(t),
M(t) (16 bytes a requested time). An ensemble holds every run's N(t), M(t) in the parent process,
twice while they are stacked into arrays, and runs ``workers`` runs at a time.

Time: at most N0 - 2 collisions a run, at ``SECONDS_PER_EVENT`` each (measured by
``kinwave bench interfaces`` at N0 = 10^7 on one core of the project's machine: ~1 microsecond;
fewer at smaller N0, where the records stay in cache), spread over the workers.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from kinwave.interfaces import kernel
from kinwave.io import config_check

SECONDS_PER_EVENT = 1.0e-6
BYTES_PER_TIME = 16  # N(t) (int64) and M(t) (float64)
# Marching costs about this per interface and step (an estimate: O(N) per step, in cache)
SECONDS_PER_INTERFACE_STEP = 2.0e-9
# A study expected to take longer than this says so before it starts
LONG_RUN_SECONDS = 60.0


def run_bytes(n0: int, n_times: int, *, snapshots: bool = False) -> int:
    """Peak bytes of one run of ``n0`` interfaces sampled at ``n_times`` times."""
    heap = 2 * 16 * (n0 // kernel.TIER_FRACTION + 16)
    snap = 16 * n0 * n_times if snapshots else 0
    return kernel.BYTES_PER_INTERFACE * n0 + heap + snap + BYTES_PER_TIME * n_times + 8 * n_times


def _ensemble(what: str, n0_key: str, n0: int, n_times: int, times_key: str, times_value: Any, runs: int,
              workers: int) -> tuple[str, int, float]:
    held = 2 * BYTES_PER_TIME * runs * n_times  # results in the parent, twice while stacked
    per_run = run_bytes(n0, n_times)
    need = min(workers, runs) * per_run + held
    key = f"config key '{n0_key}' = {n0}" if per_run >= held else f"config key '{times_key}' = {times_value}"
    return f"{key} ({what}: {runs} runs of N0 = {n0} at {n_times} times)", need, runs * n0 * SECONDS_PER_EVENT / max(
        1, min(workers, runs))


def study_cost(conf: Mapping[str, Any]) -> tuple[int, float]:
    """(peak bytes, expected seconds) of :func:`kinwave.interfaces.ensemble.study` on ``conf``;
    ResourceError naming the key when one of its parts needs more memory than is available."""
    c, sl, late, cnt, mc = conf["contrast"], conf["slope"], conf["late"], conf["count"], conf["march"]
    workers, n0 = int(conf["workers"]), int(conf["n0"])
    n_log = int(c["n_log"]) + 1 + len(late["times"])
    parts = [
        (f"config key 'fig3.n0' = {conf['fig3']['n0']} (Fig. 3's run)", run_bytes(int(conf["fig3"]["n0"]), 2, snapshots=True),
         int(conf["fig3"]["n0"]) * SECONDS_PER_EVENT),
        _ensemble("Fig. 4(a)", "n0", n0, int(c["n_linear"]), "contrast.n_linear", c["n_linear"], int(c["runs_paper"]), workers),
        _ensemble("Fig. 4(b)", "n0", n0, n_log, "contrast.n_log", c["n_log"], int(c["runs_many"]), workers),
        _ensemble("slope", "n0", n0, 1 + len(sl["t_over_tc"]), "slope.t_over_tc", sl["t_over_tc"], int(sl["runs"]), workers),
        _ensemble("count", "count.n0", int(cnt["n0"]), 1, "count.t", cnt["t"], int(cnt["seeds"]), workers),
        # marching: the exact run, then the march kernel's copies of x, rho and U (24 bytes each)
        (f"config key 'march.n0' = {mc['n0']} (marching comparison at {n_log} times)",
         run_bytes(int(mc["n0"]), n_log) + 40 * int(mc["n0"]),
         (1 + int(mc["repeats"])) * int(mc["n0"]) * (SECONDS_PER_EVENT + SECONDS_PER_INTERFACE_STEP * sum(mc["steps"]))),
    ]
    have = config_check.available_memory()
    for what, need, _ in parts:
        config_check.fits_in_memory(what, need, have)
    return max(need for _, need, _ in parts), sum(seconds for _, _, seconds in parts)


def announce(need: int, seconds: float) -> str | None:
    """The line to print before a study expected to take longer than LONG_RUN_SECONDS, else None."""
    if seconds <= LONG_RUN_SECONDS:
        return None
    return f"interface study: about {need / 1e9:.3g} GB at peak, expected {seconds / 60:.3g} min"
