"""Compute the stored reference of the analysis chain on the reduced scene (tests/analysis_reduced.py)
from a long run, with its provenance: `.venv/bin/python tests/reference/make_analysis_reduced.py`."""

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis_reduced import MD_SCENE, RHO0, ROOT, SCENE, run_chain  # noqa: E402

from kinwave.io import provenance, safe_write  # noqa: E402

DURATION, SEED = 120.0, 100   # a seed the test does not use: the reference is independent of the test run

if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        values = run_chain(Path(tmp), duration=DURATION, seed=SEED)
    safe_write.write_json(Path(__file__).with_name("analysis_reduced.json"), {
        "what": "analysis chain (md_run -> bin_fields -> flux_density; wave_velocity) on the reduced scene",
        "values": values,
        "provenance": {**provenance.record({"rho0": RHO0, "duration": DURATION, "wave_velocity_overrides": SCENE,
                                            "md_run_overrides": MD_SCENE}, SEED, "make_analysis_reduced", ROOT),
                       "command": ".venv/bin/python tests/reference/make_analysis_reduced.py"},
    })
