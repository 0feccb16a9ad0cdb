"""Fault-and-fuzz harness of the MD stages (stages/md_run.py, stages/bin_fields.py).

Two parts:

- bad inputs: every case of :data:`MD_RUN_CASES`, :data:`MD_BLOW_UP_CASES`, :data:`INTERFACES_CASES`,
  :data:`BIN_FIELDS_CASES` and :data:`FLUX_DENSITY_CASES` (a config override, or a damaged or
  wrong input file), an empty multirun and a catalogue id shared by a lost copy, is tried and
  classed as *clear* (the stage fails, or for a coarse dt warns, with a message that names the key
  or the file and shows no traceback), *unclear* (it fails otherwise) or *silent* (it succeeds,
  or a warning expected is not given). ``--inputs process`` runs each case as the stage in a
  subprocess; the default, ``--inputs library``, makes the same checks in this process (the calls
  the stage makes before it writes anything; a blow-up runs the engine on the small scene), ~100x faster.
- faults: random SIGKILLs of real runs (seeded), some also damaging the newest checkpoint, each
  resumed and compared bit for bit with an uninterrupted run; a second run on a live output folder;
  mistyped reruns over a finished run; kills of bin_fields; kills of ``dvc repro``; Ctrl-C of a
  run, resumed by the command its one line names; a full disk (a small tmpfs, as root) while the
  run checkpoints and while it writes its trajectory. A fault is *survived* when nothing finished was lost and every resumed
  run is bit for bit the uninterrupted one.

    python -m tests.fault_fuzz                       # library inputs, 20 kills, every fault
    python -m tests.fault_fuzz --inputs process --kills 60 --seed 1

Prints the tables in Markdown and the counts as the last line (JSON). Runs the stages from a
throwaway project folder (``--work``, a temporary one by default), one at a time. Run from the
repository root. The cases are in :mod:`.cases`, their probes in :mod:`.inputs` (the files they are
given in :mod:`.files`), the faults in :mod:`.faults`, the report in :mod:`.__main__`.
"""
