"""Imported by pytest before any test module: kinwave first, so that numpy loads with the numerics
pinned (kinwave's docstring, docs/reproducibility.md), in this process and in every process it
starts (pytest-xdist's workers, the stages run as subprocesses)."""

import kinwave  # noqa: F401
