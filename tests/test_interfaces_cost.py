"""The interface study's cost estimate: what cannot fit in memory is refused with its config key
named, before anything is computed; a long study says its memory and time before it starts."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf
from stage_config import stage_config

from kinwave.interfaces import cost, kernel
from kinwave.io import config_check


def _conf(*overrides):
    return OmegaConf.to_container(stage_config("interfaces", list(overrides)), resolve=True)


def test_run_bytes_is_the_record_size_plus_a_small_heap():
    n0 = 10**7
    per = cost.run_bytes(n0, 3) / n0
    assert kernel.BYTES_PER_INTERFACE <= per <= kernel.BYTES_PER_INTERFACE + 5  # heap: 16 B / TIER_FRACTION, doubled


def test_the_estimate_counts_the_bytes_the_kernel_allocates():
    """The per-interface size the estimate uses is the record array the kernel really allocates
    (kernel.new_state), not a number of its own."""
    n = 1000
    records, _, _ = kernel.new_state(n)
    assert records.nbytes == kernel.BYTES_PER_INTERFACE * n
    assert cost.run_bytes(n, 3) >= records.nbytes


@pytest.mark.parametrize(("override", "key"), [
    ("n0=2147483647", "config key 'n0' = 2147483647"),                          # too many interfaces a run
    ("contrast.n_log=1000000000", "config key 'contrast.n_log' = 1000000000"),  # too many sampled times
    ("march.n0=2147483647", "config key 'march.n0' = 2147483647"),
    ("fig3.n0=2147483647", "config key 'fig3.n0' = 2147483647"),
])
def test_what_cannot_fit_is_refused_with_the_key_named(override, key):
    with pytest.raises(config_check.ResourceError, match="needs about .* of memory; .* is available") as err:
        cost.study_cost(_conf(override))
    assert str(err.value).startswith(key)


def test_the_committed_config_fits_and_a_long_study_says_so_first():
    need, seconds = cost.study_cost(_conf())
    assert need < 1e9 and cost.announce(need, seconds) is None  # the paper's study: well under a minute
    need, seconds = cost.study_cost(_conf("n0=100000000"))
    line = cost.announce(need, seconds)
    assert line is not None and "GB at peak" in line and "min" in line
