"""The data catalogue: every output a stage writes is registered in an index, and can be queried.

One index per stage and output folder, ``<folder>/<stage>.catalog.json``. Why not one file for the
whole repository: DVC gives every output to exactly one stage and deletes it before rerunning that
stage, and a sweep stage (``md_sweep``) runs as many Hydra jobs in as many folders; an index per
(stage, folder) is an output of the one DVC stage that writes the folder, so rerunning a stage
never touches another stage's entries, and two Hydra jobs in two folders never share a file.
Indexes hold only what config, seed, code and data determine; time, host, commit and wall time are
in the untracked run records (``.kinwave/runs/``, written by the stage wrapper), which :func:`scan`
joins to the entries they made.

The parts, one job each:

- :mod:`~kinwave.io.catalog.schema`: what a registered file holds (datasets, columns, keys);
- :mod:`~kinwave.io.catalog.index`: writing and reading the index files (:func:`register_run`);
- :mod:`~kinwave.io.catalog.records`: reading the stage wrapper's run records;
- :mod:`~kinwave.io.catalog.entries`: the registered files (:func:`scan`, :func:`find`,
  :func:`status`, :func:`open`, which serves a file after checking its hash);
- :mod:`~kinwave.io.catalog.terms`: the conditions ``KEY OP VALUE``;
- :mod:`~kinwave.io.catalog.query`: :func:`search`, one row per file, with its run's parameters
  and results;
- :mod:`~kinwave.io.catalog.export`: the search table as CSV/Parquet/JSON or an intake 2 catalogue.

An index that cannot be read is named, skipped and reported as damaged; the rest keeps answering.
"""

from kinwave.io.catalog.entries import Scan, Status, copies, entry_for, find, list_entries, open, scan, status
from kinwave.io.catalog.errors import CatalogError, CatalogWarning
from kinwave.io.catalog.export import INTAKE_FORMATS, TABLE_FORMATS, export
from kinwave.io.catalog.index import INDEX_SUFFIX, find_root, register, register_run
from kinwave.io.catalog.query import search
from kinwave.io.catalog.schema import schema_of
from kinwave.io.catalog.terms import parse_term
from kinwave.io.provenance import sha256_of

__all__ = [
    "INDEX_SUFFIX",
    "INTAKE_FORMATS",
    "TABLE_FORMATS",
    "CatalogError",
    "CatalogWarning",
    "Scan",
    "Status",
    "copies",
    "entry_for",
    "export",
    "find",
    "find_root",
    "list_entries",
    "open",
    "parse_term",
    "register",
    "register_run",
    "scan",
    "schema_of",
    "search",
    "sha256_of",
    "status",
]
