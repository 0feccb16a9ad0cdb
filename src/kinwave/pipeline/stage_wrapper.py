"""The one wrapper every Hydra stage in ``stages/`` runs under: config, outputs, timing, registration.

A stage is a function of its resolved config and an :class:`Outputs` collector::

    @stage_wrapper.stage("flux_density")
    def main(cfg: DictConfig, out: Outputs) -> None:
        curve = ...                                   # one library call
        out.json(Path(cfg.figures_dir) / "flux_density.json", curve)
        out.figure(Path(cfg.figures_dir) / "fig2_flux_density.png", md_figures.fig2(curve))

A stage script imports the library inside ``main`` (only the wrapper at its top), so that
``--help``, which prints the stage's parameters from its config file, answers at once.

What the wrapper guarantees, so that no stage has to:

- the resolved config is checked against the typed schema of its config file
  (:mod:`kinwave.pipeline.schemas`) before the stage function runs and before any file is touched:
  a string or NaN where a number belongs, a key the stage does not have, stops it naming the key;
  so does an output folder (``out_dir``, ``figures_dir``) it cannot write in;
- every output is written to a temporary file beside its final path and renamed onto it only when
  the stage function has returned: a stage that fails leaves every earlier result as it was and no
  half-written file behind (under ``dvc repro`` and ``dvc exp run`` too, for the outputs git tracks:
  dvc.yaml declares them ``persist: true``, so DVC does not delete them before the command; a folder
  DVC keeps in place is declared with :meth:`Outputs.folder`, which holds only the last run's files);
- before the first byte is written to a folder, the run holds a lock on it (a second run on the
  same output folder stops at once, naming the folder and the holder);
- after the renames, every output is registered in the catalogue (:mod:`kinwave.io.catalog`: one
  index per stage and output folder, holding only what config, seed, code and data determine);
- then what the stage asked to be done after its success is done (:meth:`Outputs.on_success`, e.g.
  removing the checkpoints of a finished run);
- a stage that fails on its input or its surroundings (a ValueError such as a config value out of
  range, one of kinwave's own errors, an OSError such as a full disk) ends with exit code 2 and
  one line naming the error, no traceback (``KINWAVE_TRACEBACK=1`` shows it); so does a command
  line Hydra cannot compose (an unknown key, an override it cannot parse), with Hydra's message;
  anything else is a bug and keeps its traceback (exit 1); Ctrl-C ends it with one line too (exit
  130): where it stopped and, for a stage that keeps checkpoints, what is kept and the command that
  resumes;
- the stage's wall time and the run's provenance that varies from run to run (time, host, commit)
  go to an untracked record under ``.kinwave/`` (:func:`write_run_record`), never into the outputs.

Each guarantee is kept by a module of its own, whose public names this one gathers for the stages:
the config (:mod:`~kinwave.pipeline.stage_config`), the outputs (:mod:`~kinwave.pipeline.outputs`),
the run record (:mod:`~kinwave.pipeline.run_record`, in the layout of :mod:`kinwave.io.kinwave_dir`),
the error policy (:mod:`~kinwave.pipeline.stage_errors`), the run (:mod:`~kinwave.pipeline.stage_run`)
and ``--help`` (:mod:`~kinwave.pipeline.stage_help`); this module holds the decorator. Importing it
registers the OmegaConf resolvers used in ``conf/`` (:mod:`~kinwave.pipeline.resolvers`).
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path

from omegaconf import DictConfig

from kinwave.pipeline import resolvers  # noqa: F401  (registers the resolvers of conf/)
from kinwave.pipeline.outputs import Outputs
from kinwave.pipeline.run_record import write_run_record
from kinwave.pipeline.stage_config import check_config, config_dict, project_root, provenance_record
from kinwave.pipeline.stage_help import stage_help
from kinwave.pipeline.stage_run import run_stage

__all__ = ["Outputs", "check_config", "config_dict", "project_root", "provenance_record", "run_stage",
           "stage", "write_run_record"]


def stage(name: str, config_name: str | None = None) -> Callable[[Callable[[DictConfig, Outputs], None]],
                                                                 Callable[[], None]]:
    """Make ``fn(cfg, out)`` a Hydra app reading ``conf/<config_name>.yaml`` (default: ``name``)
    from the repository of the stage script, run under :func:`run_stage`."""

    def decorate(fn: Callable[[DictConfig, Outputs], None]) -> Callable[[], None]:
        import hydra
        from hydra.core.hydra_config import HydraConfig

        conf_dir = Path(sys.modules[fn.__module__].__file__).resolve().parents[1] / "conf"  # type: ignore[arg-type]
        entered: list[bool] = []

        def task(cfg: DictConfig) -> None:
            entered.append(True)
            run_stage(name, fn, cfg, HydraConfig.get().job.config_name)  # --config-name may name another

        # Hydra names the job (hydra.job.name, the .hydra_runs/ folder) after the task's module.
        task.__module__ = f"stages.{name}"
        hydra_main = hydra.main(config_path=str(conf_dir), config_name=config_name or name, version_base="1.3")(task)

        @functools.wraps(fn)
        def main() -> None:
            if any(arg in ("--help", "-h") for arg in sys.argv[1:]):
                sys.stdout.write(stage_help(name, conf_dir, config_name or name))
                return
            try:
                hydra_main()
            except SystemExit as exc:
                # Hydra ends with 1 when it cannot compose the config (an unknown key, an override it
                # cannot parse), having printed why: that is bad input, the project's exit 2. Once
                # the stage has been entered, 1 is what Hydra makes of a bug (with its traceback).
                if exc.code == 1 and not entered:
                    raise SystemExit(2) from None
                raise

        return main

    return decorate
